"""What the benchmarks share: another rockflex in this process, for side-by-side runs (a
copy of its ``src`` loaded under the package name ``rockflex_baseline``, its numba cache
apart from ours), and the median time of a call.

Order matters. In one process the compiled engine loaded second can run slower than the
one loaded first, the same code included: of two copies of one ``src`` side by side, the
2DOF's peaks-only call took 1.3-1.4x as long in whichever copy was loaded second (AMD EPYC,
numba 0.68, El Centro x20), and the effect followed the load order, not the package. In the
whole benchmarks it is smaller and not always of that sign. Of three copies compiled one after
another, the first was the fast one and the other two equally slow (1.37x). Allocating their data
afresh in the other order did not change that, nor did aligning every loop head and function
to 64 bytes (benchmarks/RESULTS-engine.md). The side-by-side benchmarks therefore take
``--first ours|baseline`` (which engine :func:`warm_engines` loads first) and quote a ratio
with both orders: the one in ours' favour and the one against it. Both also take
``--first isolated``: each rockflex in a process of its own, in turns
(:func:`alternating_processes`; ``load_baseline(src, folder)`` reuses one copy and its
compiled cache across those processes)."""
from __future__ import annotations

import importlib.util
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def load_baseline(src, folder=None):
    """The baseline package (``rockflex_baseline``) loaded from the ``src`` folder of
    another checkout, e.g. a worktree of an older commit: copied into a fresh temporary
    folder, or into ``folder`` once and reused from there (its compiled engine cached
    beside it, for processes that load it one after another)."""
    tmp = Path(folder) if folder is not None else Path(tempfile.mkdtemp(prefix="rockflex-baseline-"))
    pkg = tmp / "rockflex_baseline"
    if not pkg.exists():
        shutil.copytree(Path(src) / "rockflex", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    spec = importlib.util.spec_from_file_location("rockflex_baseline", pkg / "__init__.py",
                                                  submodule_search_locations=[str(pkg)])
    mod = importlib.util.module_from_spec(spec)
    sys.modules["rockflex_baseline"] = mod
    spec.loader.exec_module(mod)
    return mod


def median_time(fn, repeats):
    """Median seconds of ``repeats`` calls of ``fn``, after one warm-up call."""
    fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def warm_engines(first: str, ours, baseline, run):
    """Load the compiled engines of ``ours`` and ``baseline`` (packages) in the order
    ``first`` ("ours" or "baseline") names, by ``run(package)`` (a short run on that
    package's engine that compiles or loads everything the benchmark times)."""
    for pkg in ((ours, baseline) if first == "ours" else (baseline, ours)):
        run(pkg)


def alternating_processes(command, rounds):
    """Run ``command(who)`` (an argv) for ours and the baseline each in a fresh process, in
    turns, ``rounds`` + 1 times; round 0 is not kept (it compiles what the others load from
    the cache). Returns ``{"ours": [...], "baseline": [...]}``: the JSON document each kept
    run printed last."""
    docs = {"ours": [], "baseline": []}
    for i in range(rounds + 1):
        for who in (("ours", "baseline") if i % 2 else ("baseline", "ours")):
            res = subprocess.run(command(who), check=True, capture_output=True, text=True)
            if i:
                docs[who].append(json.loads(res.stdout.strip().splitlines()[-1]))
    return docs
