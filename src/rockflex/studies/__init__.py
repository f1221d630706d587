"""Studies composed of many analyses: spectra over parameter grids and record suites,
overturning fragility, frequency-ratio maps. Imports everything below (``simulate``,
``io``, ``plotting``, ``model``); nothing below imports it."""
