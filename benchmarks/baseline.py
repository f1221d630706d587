"""What the benchmarks share: another rockflex in this process, for side-by-side runs (a
copy of its ``src`` loaded under the package name ``rockflex_baseline``, its numba cache
apart from ours), and the median time of a call."""
from __future__ import annotations

import importlib.util
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path


def load_baseline(src):
    """The baseline package (``rockflex_baseline``) loaded from the ``src`` folder of
    another checkout, e.g. a worktree of an older commit."""
    tmp = Path(tempfile.mkdtemp(prefix="rockflex-baseline-"))
    shutil.copytree(Path(src) / "rockflex", tmp / "rockflex_baseline",
                    ignore=shutil.ignore_patterns("__pycache__"))
    pkg = tmp / "rockflex_baseline"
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
