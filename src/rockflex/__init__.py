"""rockflex: seismic analysis of buildings that uplift — on a rocking foundation or a
rocking podium — by the full modal model and its component-mode-synthesis surrogate.

Conventions: SI units (m, s, kg, N, rad); records in g by default on input, m/s² inside;
``θ > 0`` is rotation about the right pivot; ``u_s`` are floor displacements relative
to the base (foundation) or cap beam (podium).

The public names are imported on first use (``rockflex.simulate`` loads the engine and
numba, ``rockflex.run_sweep`` xarray and dask, …), so ``import rockflex`` and the command
line start at once; ``dir(rockflex)`` and ``from rockflex import *`` see every name.
"""
import sys
import types
from importlib import import_module

from .constants import G
from .errors import InputError

# the module that defines each public name, imported when the name is first used
_HOMES = {
    "io.records": "Record cycloidal_pulse get_record list_records read_record ricker sine_pulse "
                  "suite_records",
    "io.systems": "PRESETS load_system preset system_from_dict system_to_dict",
    "model.buildings": "Building ModalProperties modal_properties uniform_building",
    "model.hybrid": "HybridSystem hybrid_system",
    "model.rocking": "Foundation Podium RockingSystem",
    "model.sdof": "pseudo_acceleration",
    "model.uplifted": "UpliftedModes uplifted_modes",
    "simulate": "NumericalWarning Response simulate",
    "studies.lognormal": "fit_lognormal",
    "studies.spec": "load_spec",
    "studies.spectra": "run_sweep summarize",
    "version": "__version__",
}
_LAZY = {name: (module, name) for module, names in _HOMES.items() for name in names.split()}
_LAZY["load_record"] = ("io.records", "load")
# the parts of the package reachable as attributes, as when every name was imported at once
_SUBPACKAGES = ("constants", "engine", "errors", "io", "model", "studies", "validate", "version")

__all__ = [
    "Building", "ModalProperties", "modal_properties", "uniform_building", "InputError",
    "HybridSystem", "hybrid_system", "Record", "cycloidal_pulse", "get_record", "list_records",
    "load_record", "read_record", "ricker", "sine_pulse", "suite_records", "G", "Foundation",
    "Podium", "RockingSystem", "NumericalWarning", "Response", "simulate", "PRESETS", "load_system", "preset",
    "system_from_dict", "system_to_dict", "UpliftedModes", "uplifted_modes",
    "load_spec", "run_sweep", "summarize", "fit_lognormal", "pseudo_acceleration", "__version__",
]


def __getattr__(name: str):
    """Import a public name (or a part of the package) on first use."""
    if name in _LAZY:
        module, attr = _LAZY[name]
        value = getattr(import_module(f".{module}", __name__), attr)
        globals()[name] = value              # later look-ups find it directly
        return value
    if name in _SUBPACKAGES:
        return import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    """The public names and the parts of the package (not the helpers of this file)."""
    dunders = {n for n in globals() if n.startswith("__") and n not in ("__getattr__", "__dir__")}
    return sorted(dunders | set(__all__) | set(_SUBPACKAGES))


class _Package(types.ModuleType):
    """The package's module object. Importing a submodule sets it as an attribute of its
    package; ``rockflex.simulate`` is both a submodule and the function, and the function
    wins (as it did when the package imported it at once), whichever is imported first."""

    def __setattr__(self, name, value):
        if name in _LAZY and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
