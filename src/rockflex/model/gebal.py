"""The sweeps of LAPACK's xGEBAL (job 'S'), :func:`rockflex.model.balance_loop.balance_sweeps`,
compiled (numba): imported by :func:`~rockflex.model.linalg.balance_scaling` only where
numba is loaded already (building a system's modes does not load it). As Python they cost
1–2 ms per 22×22 matrix, a tenth of a sweep's analyses of the full 10-story model."""
from __future__ import annotations

from numba import njit

from .balance_loop import balance_sweeps

__all__ = ["balance_in_place"]

balance_in_place = njit(cache=True)(balance_sweeps)
