"""The regression snapshot: what rockflex prints today, to be kept bit for bit.

``python tests/regression/snapshot.py`` rewrites ``snapshot.json`` beside this file (do
that only where a change of output is intended, and say so in the commit); the test
``tests/test_regression_snapshot.py`` compares the current outputs with it exactly on a
machine like the one that wrote it (:func:`machine`: the CPU that numba compiles for and
OpenBLAS picks its kernels by, and the versions of the numerical libraries), and to
:data:`MACHINE_RTOL` elsewhere: another CPU's BLAS and LAPACK kernels round differently,
and a run carries that round-off into its peaks (measured between a Zen 3 and a Rocket
Lake, same library versions: at most 4.8e-9 of a value, no count, flag or event changed).

It holds the ``--json`` of ``rockflex modes`` and ``rockflex simulate`` for every preset
and example on both default records ("El Centro", "Northridge") and both models; a small
``rockflex spectrum`` dataset (every variable's values, as floats); and ``rockflex paper
--quick``'s ``results.json``. Wall times and rates are dropped: they are not results.
"""
from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SNAPSHOT = HERE / "snapshot.json"
RECORDS = ("El Centro", "Northridge")
MODELS = ("full", "surrogate")
# keys whose values are measurements of the machine, not results
TIMING_KEYS = {"wall_time_seconds", "seconds", "analyses_per_second", "workers", "out", "files", "backend"}
# keys whose values are measures of round-off (a relative error near 1e-12): compared to
# ROUNDOFF_ATOL across machines, where they change by as much as themselves
ROUNDOFF_KEYS = {"energy_balance_error", "max_relative_difference"}
MACHINE_RTOL = 1e-7
"""Relative tolerance of a number compared on another machine than the snapshot's (20× the
largest difference measured between two CPUs)."""
ROUNDOFF_ATOL = 1e-10
"""Absolute tolerance there of a measure of round-off (the energy balance's relative error is
held below 1e-9 by the tests that check it)."""

SPECTRUM_SPEC = {
    "system": {"building": {"kind": "shear", "stories": 5, "story_mass": 1.0e5, "damping": 0.05},
               "base": {"kind": "foundation"}},
    "sweep": {"period": [0.3, 1.0, 2.5], "aspect_ratio": [3, 6]},
    "records": {"names": ["El Centro", "Northridge", "FF01a"], "scale": 1.5},
    "model": {"kind": "full"},
}


def machine() -> dict:
    """What decides the last bits of rockflex's numbers: the CPU (numba compiles for it,
    OpenBLAS picks its kernels by it) and the versions of the numerical libraries."""
    import platform

    import llvmlite
    import numba
    import numpy
    import scipy
    from llvmlite import binding
    return {"cpu": binding.get_host_cpu_name(), "arch": platform.machine(), "numpy": numpy.__version__,
            "scipy": scipy.__version__, "numba": numba.__version__, "llvmlite": llvmlite.__version__}


def differences(stored, current, where: str = "", rtol: float = 0.0) -> list[str]:
    """The places where ``current`` differs from ``stored``: exactly (``rtol`` 0, NaN equal
    to NaN), or numbers to ``rtol`` of the larger and measures of round-off
    (:data:`ROUNDOFF_KEYS`; ``rtol`` < 0 within one) to :data:`ROUNDOFF_ATOL`; counts, flags,
    names and the structure always exactly."""
    if isinstance(stored, dict) and isinstance(current, dict):
        if sorted(stored) != sorted(current):
            return [f"{where}: keys {sorted(set(stored) ^ set(current))}"]
        return [d for k in stored
                for d in differences(stored[k], current[k], f"{where}/{k}",
                                     -1.0 if rtol != 0.0 and k in ROUNDOFF_KEYS else rtol)]
    if isinstance(stored, list) and isinstance(current, list):
        if len(stored) != len(current):
            return [f"{where}: length {len(stored)} → {len(current)}"]
        return [d for i, (a, b) in enumerate(zip(stored, current))
                for d in differences(a, b, f"{where}[{i}]", rtol)]
    if json.dumps(stored, allow_nan=True) == json.dumps(current, allow_nan=True):
        return []
    if rtol != 0.0 and all(isinstance(v, float) for v in (stored, current)):
        bound = ROUNDOFF_ATOL if rtol < 0.0 else rtol * max(abs(stored), abs(current))
        if abs(stored - current) <= bound:
            return []
    return [f"{where}: {stored!r} → {current!r}"]


def _cli(args: list[str]) -> str:
    """stdout of one in-process ``rockflex`` call; fails on a non-zero exit."""
    import contextlib
    import io

    from rockflex.cli import main
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(args)
    if code != 0:
        raise RuntimeError(f"rockflex {' '.join(args)} exited {code}")
    return buf.getvalue()


def _strip(doc):
    if isinstance(doc, dict):
        return {k: _strip(v) for k, v in doc.items() if k not in TIMING_KEYS}
    if isinstance(doc, list):
        return [_strip(v) for v in doc]
    return doc


def systems() -> list[str]:
    from rockflex.io.systems import PRESETS
    examples = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "examples").iterdir()
                      if p.suffix in (".json", ".toml") and p.stem != "spectrum"
                      and not p.stem.startswith(("assess-", "design-")))
    return list(PRESETS) + examples


def cli_outputs() -> dict:
    """modes and simulate --json, as printed, for every preset and example."""
    import os
    out = {}
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for s in systems():
            out[f"modes {s}"] = json.loads(_cli(["modes", s, "--json"]))
            for rec in RECORDS:
                for model in MODELS:
                    key = f"simulate {s} --record {rec} --model {model}"
                    out[key] = json.loads(_cli(["simulate", s, "--record", rec, "--model", model, "--json"]))
    finally:
        os.chdir(cwd)
    return out


def spectrum_output() -> dict:
    import xarray as xr
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "spec.json"
        spec.write_text(json.dumps(SPECTRUM_SPEC))
        doc = json.loads(_cli(["spectrum", str(spec), "--out", str(Path(tmp) / "out"), "--workers", "1",
                               "--json"]))
        nc = sorted((Path(tmp) / "out").glob("*.nc"))
        data = {}
        for f in nc:
            with xr.open_dataset(f) as ds:
                data[f.name] = {name: {"dims": list(ds[name].dims), "values": _values(ds[name])}
                                for name in list(ds.variables)}
    return {"summary": _strip(doc), "datasets": data}


def _values(var) -> list:
    kind = float if var.dtype.kind in "fiub" else str
    return var.values.astype(kind).ravel().tolist()


def paper_output() -> dict:
    from rockflex.paper.report import run_paper
    with tempfile.TemporaryDirectory() as tmp:
        run_paper(Path(tmp), quick=True, workers=1)
        return _strip(json.loads((Path(tmp) / "results.json").read_text()))


def current() -> dict:
    return {"machine": machine(), "cli": cli_outputs(), "spectrum": spectrum_output(),
            "paper": paper_output()}


if __name__ == "__main__":
    SNAPSHOT.write_text(json.dumps(current(), indent=1, sort_keys=True, allow_nan=True) + "\n")
    print(f"wrote {SNAPSHOT}", file=sys.stderr)
