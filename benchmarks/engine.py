"""Engine benchmark: steps per second of the surrogate (k = 1) and of the full 10-story
model, and the time ratio against the solve_ivp reference (tests/reference.py) on the
same runs. Not a test: prints a table. Medians over repeats, all in one process.

    python benchmarks/engine.py [--repeats 5] [--reference-seconds 12]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import rockflex as rf
from rockflex.simulate import run_hybrid

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference import reference_response  # noqa: E402


def median_time(fn, repeats):
    fn()                                                   # warm-up (numba cache, allocations)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def base_dict(s):
    if s.kind == "foundation":
        return {"kind": "foundation", "half_width": s.half_width, "mass": s.mass}
    return {"kind": "podium", "columns": s.columns, "column_half_height": s.column_half_height,
            "column_half_width": s.column_half_width, "column_mass": s.column_mass, "cap_mass": s.cap_mass}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--copies", type=int, default=20, help="El Centro repeated this many times for steps/s")
    ap.add_argument("--reference-seconds", type=float, default=12.0)
    args = ap.parse_args(argv)

    el = rf.get_record("El Centro")
    long = rf.Record(np.arange(el.npts * args.copies) * el.dt, np.tile(el.acceleration, args.copies))
    print(f"steps/s: El Centro (dt {el.dt} s) repeated {args.copies}× = {long.npts} samples, "
          f"peaks only (series=False, energy=False), median of {args.repeats}")
    print(f"{'system':22s} {'model':10s} {'steps/s':>10s} {'uplifts':>8s} {'impacts':>8s}")
    rows = {}
    for name in ("section4-foundation", "section4-podium"):
        s = rf.load_system(name)
        for label, k in (("surrogate", 1), ("full", s.building.stories)):
            hs = rf.HybridSystem(s, k)
            r = run_hybrid(hs, long, series=False, energy=False)
            t = median_time(lambda hs=hs: run_hybrid(hs, long, series=False, energy=False), args.repeats)
            rows[(name, label)] = long.npts / t
            print(f"{name:22s} {label:10s} {long.npts / t:10.3g} {r.uplifts:8d} {r.impacts:8d}")

    print()
    print(f"against the solve_ivp reference (DOP853, rtol 1e-10, restarted at every sample), "
          f"Northridge and El Centro, first {args.reference_seconds:g} s, full model:")
    print(f"{'system':22s} {'record':12s} {'rockflex [s]':>12s} {'reference [s]':>13s} {'ratio':>8s} "
          f"{'|Δθ_max|/θ_max':>15s} {'|Δu_max|/u_max':>15s}")
    for name in ("section4-foundation", "section4-podium"):
        s = rf.load_system(name)
        b = s.building
        for rname in ("El Centro", "Northridge"):
            rec0 = rf.get_record(rname)
            m = int(round(args.reference_seconds / rec0.dt)) + 1
            rec = rf.Record(rec0.time[:m], rec0.acceleration[:m])
            hs = rf.HybridSystem(s, b.stories)
            ours = run_hybrid(hs, rec, series=False, energy=False)
            t_ours = median_time(lambda hs=hs, rec=rec: run_hybrid(hs, rec, series=False, energy=False),
                                 args.repeats)
            t0 = time.perf_counter()
            ref = reference_response(b.mass, b.stiffness, b.damping_matrix, b.heights, base_dict(s), rec.time,
                                     rec.acceleration, rest_velocity=hs.rest_velocity,
                                     rest_amplitude=hs.rest_amplitude)
            t_ref = time.perf_counter() - t0
            dth = abs(ours.theta_max - ref["theta_max"]) / ref["theta_max"]
            du = abs(ours.roof_displacement_max - ref["roof_displacement_max"]) / ref["roof_displacement_max"]
            print(f"{name:22s} {rname:12s} {t_ours:12.4g} {t_ref:13.4g} {t_ref / t_ours:8.0f} "
                  f"{dth:15.1e} {du:15.1e}")
    return rows


if __name__ == "__main__":
    main()
