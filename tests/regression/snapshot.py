"""The regression snapshot: what rockflex prints today, to be kept bit for bit.

``python tests/regression/snapshot.py`` rewrites ``snapshot.json`` beside this file (do
that only where a change of output is intended, and say so in the commit); the test
``tests/test_regression_snapshot.py`` compares the current outputs with it exactly.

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

SPECTRUM_SPEC = {
    "system": {"building": {"kind": "shear", "stories": 5, "story_mass": 1.0e5, "damping": 0.05},
               "base": {"kind": "foundation"}},
    "sweep": {"period": [0.3, 1.0, 2.5], "aspect_ratio": [3, 6]},
    "records": {"names": ["El Centro", "Northridge", "FF01a"], "scale": 1.5},
    "model": {"kind": "full"},
}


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
    return {"cli": cli_outputs(), "spectrum": spectrum_output(), "paper": paper_output()}


if __name__ == "__main__":
    SNAPSHOT.write_text(json.dumps(current(), indent=1, sort_keys=True, allow_nan=True) + "\n")
    print(f"wrote {SNAPSHOT}", file=sys.stderr)
