"""Input and output: ground-motion records, system and spec files (JSON/TOML), and the
writers of results (CSV, NPZ, NetCDF, JSON). Imports ``model`` and the core only."""
