"""Parameter sweeps — the public face of the studies layer for response spectra: specify
(:mod:`.spec`), run (:mod:`.spectra`, on the executors of :mod:`.executors`), summarize.
Each name here is defined in the module that owns it; docs/sweeps.md is the user's guide."""
from __future__ import annotations

from ..plotting.spectra import plot_spectra, write_spectra_figures
from .executors import default_workers, get_executor
from .plan import default_chunk_size
from .spec import SYSTEM_AXES, SweepSpec, build_system, load_spec, spec_from_dict
from .spectra import QUANTILES, RESPONSE_VARIABLES, run_spectrum, run_sweep, summarize, system_coordinates

__all__ = ["SweepSpec", "load_spec", "spec_from_dict", "run_sweep", "run_spectrum", "summarize",
           "system_coordinates", "build_system", "default_chunk_size", "default_workers", "get_executor",
           "plot_spectra", "write_spectra_figures", "SYSTEM_AXES", "RESPONSE_VARIABLES", "QUANTILES"]
