"""Explorer benchmark: what one change on the page costs, beside the two simulations it
runs. Medians over repeats, all in one process; the ratios are the point, not the
absolute times.

- a change that keeps the building family (aspect ratio, scale, record): ``evaluate``
  (both models, uplifted modes, series envelopes; the ratio map cached), against the two
  bare ``rf.simulate`` calls (full + 2DOF, series kept);
- a change of family (kind, stories, γ, η): one new ratio map, against the same map by
  the secular equation (``frequency_ratios``, the paper's study).

    python benchmarks/explore.py [--repeats 7]
"""
from __future__ import annotations

import argparse
import copy

import numpy as np
from baseline import median_time  # benchmarks/baseline.py, beside this script

import rockflex as rf
from rockflex.explore import DEFAULTS, evaluate
from rockflex.explore.compute import MAP_GRID, MAP_RANGES, ratio_map
from rockflex.studies.frequency_study import frequency_ratios


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    a = ap.parse_args(argv)
    doc = copy.deepcopy(DEFAULTS)
    system = rf.system_from_dict(doc["system"])
    rec = rf.get_record(doc["record"])

    def bare():
        for model in ("full", "surrogate"):
            r = rf.simulate(system, rec, model=model, energy=False)
            r.theta, r.roof_displacement, r.base_shear      # noqa: B018 - the series the page draws

    t_eval = median_time(lambda: evaluate(doc), a.repeats)
    t_bare = median_time(bare, a.repeats)
    print(f"one change (same family)   evaluate {t_eval * 1e3:7.1f} ms   two simulations "
          f"{t_bare * 1e3:7.1f} ms   ratio {t_eval / t_bare:.2f}")

    ar = np.linspace(*MAP_RANGES["foundation"], MAP_GRID[0])
    T = np.linspace(*MAP_RANGES["period"], MAP_GRID[1])

    def new_map():
        ratio_map.cache_clear()
        ratio_map("flexural", 10, "foundation", 10.0, None)

    t_map = median_time(new_map, max(3, a.repeats // 2))
    t_sec = median_time(lambda: frequency_ratios("flexural", 10, "foundation", ar, T), max(3, a.repeats // 2))
    print(f"new family (one map {MAP_GRID[0]}x{MAP_GRID[1]})   eigenproblem {t_map * 1e3:7.1f} ms   "
          f"secular equation {t_sec * 1e3:7.1f} ms   ratio {t_sec / t_map:.1f}")


if __name__ == "__main__":
    main()
