"""Design benchmark: the full model against the 2DOF surrogate, side by side in one process
(alternated, medians over repeats, process CPU time and wall time) — one design step (the
11-record ASCE 7 assessment of ``examples/design-foundation.json`` at one half-width) and
one FEMA P695 collapse study (44 records, each searched for its first overturning scale).
Not a test: prints a table.

    python benchmarks/design.py [--repeats 3] [--collapse-repeats 1]
"""
from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

from rockflex.studies.collapse_margin import run_collapse_study
from rockflex.studies.design import evaluate, load_design

SPEC = Path(__file__).resolve().parents[1] / "examples" / "design-foundation.json"
VALUE = 2.76          # the foundation's answer [m] (docs/design.md §5)


def timed(fn):
    w, c = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w, time.process_time() - c


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--collapse-repeats", type=int, default=1)
    args = ap.parse_args()
    full = load_design(SPEC)
    specs = {"full": full, "surrogate": replace(full, assessment=replace(full.assessment, model="surrogate",
                                                                          modes=1))}
    from rockflex.io.systems import system_from_dict
    from rockflex.studies.design import system_at
    system = system_from_dict(system_at(full.system_document, full.path, VALUE))
    rows = {}
    for name, fn in (
            ("design step (11 records)",
             {m: (lambda s=s: evaluate(s, VALUE, workers=1)) for m, s in specs.items()}),
            ("P695 collapse study (44 records)",
             {m: (lambda m=m: run_collapse_study(system, full.assessment.collapse, model=m, workers=1))
              for m in specs})):
        for f in fn.values():       # warm up (compilation, caches)
            f()
        n = args.repeats if name.startswith("design") else args.collapse_repeats
        times = {m: [] for m in fn}
        for _ in range(n):
            for m, f in fn.items():
                times[m].append(timed(f))
        rows[name] = {m: (statistics.median(t[0] for t in v), statistics.median(t[1] for t in v))
                      for m, v in times.items()}
    head = ("full wall", "full CPU", "2DOF wall", "2DOF CPU", "CPU ratio")
    print(f"{'':34s} " + " ".join(f"{h:>10s}" for h in head))
    for name, r in rows.items():
        print(f"{name:34s} {r['full'][0]:10.2f} {r['full'][1]:10.2f} {r['surrogate'][0]:10.2f} "
              f"{r['surrogate'][1]:10.2f} {r['full'][1] / r['surrogate'][1]:10.2f}")


if __name__ == "__main__":
    main()
