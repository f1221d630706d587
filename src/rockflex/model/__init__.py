"""The physics: fixed-base buildings, rocking foundations and podiums, uplifted modes, the
piecewise-linear hybrid system, the one exact first-order hold and SDOF spectra.

numpy/scipy only; no I/O, no plotting. Imports only the core (``errors``, ``constants``,
``validate``).
"""
