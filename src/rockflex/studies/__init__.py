"""Studies composed of many analyses: spectra over parameter grids and record suites,
overturning fragility, frequency-ratio maps. Imports everything below (``simulate``,
``io``, ``plotting``, ``model``); nothing below imports it.

A sweep flows one way: ``spec`` (validate; ``axes``, ``record_set``) → ``plan`` (chunks,
identity) → ``tasks`` (pure chunk functions) on ``executors`` (serial, processes, Dask),
driven by ``runner`` with the ``store`` of chunk files → ``spectra`` (assemble,
summarize) and ``fragility`` (``collapse`` searches, ``lognormal`` fits), which imports
``spectra``, never the reverse. ``sweep`` re-exports the public names of a spectrum sweep."""
