"""rockflex: seismic analysis of buildings that uplift — on a rocking foundation or a
rocking podium — by the full modal model and its component-mode-synthesis surrogate.

Conventions: SI units (m, s, kg, N, rad); records in g by default on input, m/s² inside;
``θ > 0`` is rotation about the right pivot; ``u_s`` are floor displacements relative
to the base (foundation) or cap beam (podium).
"""
from .constants import G
from .errors import InputError
from .io.records import (
                      Record,
                      cycloidal_pulse,
                      get_record,
                      list_records,
                      read_record,
                      ricker,
                      sine_pulse,
                      suite_records,
)
from .io.records import load as load_record
from .io.systems import PRESETS, load_system, preset, system_from_dict, system_to_dict
from .model.buildings import Building, ModalProperties, modal_properties, uniform_building
from .model.hybrid import HybridSystem, hybrid_system
from .model.rocking import Foundation, Podium, RockingSystem
from .model.sdof import pseudo_acceleration
from .model.uplifted import UpliftedModes, uplifted_modes
from .simulate import NumericalWarning, Response, simulate
from .studies.lognormal import fit_lognormal
from .studies.spec import load_spec
from .studies.spectra import run_sweep, summarize
from .version import __version__

__all__ = [
    "Building", "ModalProperties", "modal_properties", "uniform_building", "InputError",
    "HybridSystem", "hybrid_system", "Record", "cycloidal_pulse", "get_record", "list_records",
    "load_record", "read_record", "ricker", "sine_pulse", "suite_records", "G", "Foundation",
    "Podium", "RockingSystem", "NumericalWarning", "Response", "simulate", "PRESETS", "load_system", "preset",
    "system_from_dict", "system_to_dict", "UpliftedModes", "uplifted_modes",
    "load_spec", "run_sweep", "summarize", "fit_lognormal", "pseudo_acceleration", "__version__",
]
