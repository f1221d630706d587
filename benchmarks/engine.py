"""Engine benchmark, side by side in one process (medians of interleaved repeats):

1. the default call (series and energy on) against the energy-off call (``energy=False``,
   its series still on: *def/eoff*, target ≤ 1.3) and against the peaks-only call (series and
   energy off: *def/peaks*), steps/s, on El Centro repeated 20× and on a 3,000 s band-limited
   noise record at 0.35 g (heavy rocking), for the surrogate (k = 1) and the full 10-story
   model of both section-4 systems;
2. each beside its floor: a tight compiled loop doing only one complex multiply-add per
   carried coordinate plus the input terms per step — the fraction of the floor reached;
3. the peaks-only engine against another rockflex's (``--baseline SRC``, e.g. the ``src`` of
   a worktree of today's main), loaded by path into this process (target: ≥ 1.5× faster),
   the engine named by ``--first`` loaded first: the one loaded second can run slower,
   whichever it is (baseline.py), so quote both orders; ``--first isolated`` times the two
   peaks-only engines each in a process of its own instead, in turns (``--rounds``), and with
   them ours' def/eoff in each of its processes (the median of the rounds and their range:
   the ratio moves from one process to the next by more than most changes to the engine);
4. the full 10-story model's default call against the solve_ivp reference
   (tests/reference.py) on the same two records (target ≥ 1000×). The reference runs on the
   first ``--reference-seconds`` of each record and its time is scaled to the whole record
   by the number of samples (it is restarted at every sample, so its cost per sample is
   nearly constant); the printed peaks compare the two on that leading window.

    python benchmarks/engine.py [--repeats 5] [--baseline /path/to/other/src [--first baseline]]
"""
from __future__ import annotations

import argparse
import importlib
import importlib.util
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit
from scipy import signal

import rockflex as rf

RUN_HYBRID = importlib.import_module("rockflex.simulate").run_hybrid  # the module, not rf.simulate
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference import reference_response  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from baseline import alternating_processes, load_baseline, warm_engines  # noqa: E402

SYSTEMS = ("section4-foundation", "section4-podium")


def noise_record(duration=3000.0, pga=0.35, dt=0.01, band=(0.3, 8.0), seed=15):
    """Band-limited (Butterworth, ``band`` Hz) Gaussian noise scaled to ``pga`` [g]."""
    rng = np.random.default_rng(seed)
    sos = signal.butter(4, band, btype="bandpass", fs=1.0 / dt, output="sos")
    a = signal.sosfiltfilt(sos, rng.standard_normal(int(round(duration / dt)) + 1))
    return rf.Record(np.arange(a.size) * dt, a * pga * 9.81 / np.abs(a).max())


def records(copies):
    el = rf.get_record("El Centro")
    return {f"El Centro x{copies}": rf.Record(np.arange(el.npts * copies) * el.dt,
                                              np.tile(el.acceleration, copies)),
            "noise 3000 s 0.35 g": noise_record()}


def interleaved(fns, repeats):
    """Median seconds of each callable, run in turns (one warm-up each first)."""
    for f in fns.values():
        f()
    times = {k: [] for k in fns}
    for i in range(repeats):
        for k in (list(fns) if i % 2 == 0 else list(fns)[::-1]):
            t = time.perf_counter()
            fns[k]()
            times[k].append(time.perf_counter() - t)
    return {k: statistics.median(v) for k, v in times.items()}


@njit(cache=True)
def floor_loop(E, C0, C1, y, accel):
    """The floor of a step: y ← E y + C0 u_0 + C1 u_1, one complex multiply-add per coordinate
    plus the input terms."""
    for j in range(accel.size - 1):
        u0, u1 = accel[j], accel[j + 1]
        for i in range(y.size):
            y[i] = E[i] * y[i] + C0[i] * u0 + C1[i] * u1
    return y[0]


def floor_seconds(hs, rec, repeats):
    """The floor loop's median time over the record, with the rocking phase's live coordinates."""
    m = int(hs.kernel_arrays().sizes.max())
    rng = np.random.default_rng(0)
    E = np.exp((rng.standard_normal(m) * 0.01 - 0.1j) * 0.01 * np.arange(1, m + 1))
    C0, C1 = rng.standard_normal(m) + 0j, rng.standard_normal(m) + 0j
    y = np.zeros(m, complex)
    return interleaved({"floor": lambda: floor_loop(E, C0, C1, y, rec.acceleration)}, repeats)["floor"]


def warm_engine(pkg):
    """One short run of every kind the speed table times, on package ``pkg``'s engine."""
    sim = importlib.import_module(pkg.__name__ + ".simulate")
    s = pkg.load_system(SYSTEMS[0])
    rec = pkg.Record(np.arange(200) * 0.01, np.sin(np.arange(200) * 0.05) * 5.0)
    for k in (1, s.building.stories):
        hs = pkg.HybridSystem(s, k)
        for series, energy in ((True, True), (True, False), (False, False)):
            sim.run_hybrid(hs, rec, series=series, energy=energy)


def speed_table(recs, repeats, baseline):
    print(f"{'record':20s} {'system':20s} {'model':9s} {'default/s':>10s} {'eoff/s':>10s} {'peaks/s':>10s} "
          f"{'def/eoff':>8s} {'def/peaks':>9s} {'floor/s':>10s} {'peaks/floor':>11s} {'def/floor':>9s}"
          + (f" {'base/peaks':>10s} {'base/thr':>9s}" if baseline else ""))
    for rname, rec in recs.items():
        for name in SYSTEMS:
            s = rf.load_system(name)
            for label, k in (("surrogate", 1), ("full", s.building.stories)):
                hs = rf.HybridSystem(s, k)
                fns = {"default": lambda hs=hs, rec=rec: RUN_HYBRID(hs, rec, series=True, energy=True),
                       "eoff": lambda hs=hs, rec=rec: RUN_HYBRID(hs, rec, series=True, energy=False),
                       "off": lambda hs=hs, rec=rec: RUN_HYBRID(hs, rec, series=False, energy=False)}
                if baseline:
                    mod = baseline
                    base_run = importlib.import_module("rockflex_baseline.simulate").run_hybrid
                    hb = mod.HybridSystem(mod.load_system(name), k)
                    rb = mod.Record(rec.time, rec.acceleration)
                    fns["base"] = lambda hb=hb, rb=rb, f=base_run: f(hb, rb, series=False, energy=False)
                    # like for like: a baseline before the free-motion rule stops at the first |θ| = θ_ov
                    fns["thr"] = lambda hs=hs, rec=rec: RUN_HYBRID(hs, rec, series=False, energy=False,
                                                                   overturning="threshold")
                t = interleaved(fns, repeats)
                t_floor = floor_seconds(hs, rec, repeats)
                steps = rec.npts - 1
                line = (f"{rname:20s} {name:20s} {label:9s} {steps / t['default']:10.3g} "
                        f"{steps / t['eoff']:10.3g} {steps / t['off']:10.3g} {t['default'] / t['eoff']:8.2f} "
                        f"{t['default'] / t['off']:9.2f} {steps / t_floor:10.3g} "
                        f"{t_floor / t['off']:11.2f} {t_floor / t['default']:9.2f}")
                ratios = f" {t['base'] / t['off']:10.2f} {t['base'] / t['thr']:9.2f}" if baseline else ""
                print(line + ratios, flush=True)


def base_dict(s):
    if s.kind == "foundation":
        return {"kind": "foundation", "half_width": s.half_width, "mass": s.mass}
    return {"kind": "podium", "columns": s.columns, "column_half_height": s.column_half_height,
            "column_half_width": s.column_half_width, "column_mass": s.column_mass, "cap_mass": s.cap_mass}


def reference_table(recs, repeats, seconds):
    print(f"{'record':20s} {'system':20s} {'rockflex [s]':>12s} {'reference [s]':>13s} {'ratio':>8s} "
          f"{'|Δθ_max|/θ_max':>15s} {'|Δu_max|/u_max':>15s}  (reference: first {seconds:g} s, scaled)")
    for rname, rec in recs.items():
        m = min(rec.npts, int(round(seconds / (rec.time[1] - rec.time[0]))) + 1)
        head = rf.Record(rec.time[:m], rec.acceleration[:m])
        for name in SYSTEMS:
            s = rf.load_system(name)
            b = s.building
            hs = rf.HybridSystem(s, b.stories)
            t_ours = interleaved({"ours": lambda hs=hs, rec=rec: RUN_HYBRID(hs, rec)}, repeats)["ours"]
            ours = RUN_HYBRID(hs, head, series=False)
            t0 = time.perf_counter()
            ref = reference_response(b.mass, b.stiffness, b.damping_matrix, b.heights, base_dict(s),
                                     head.time, head.acceleration, rest_velocity=hs.rest_velocity,
                                     rest_amplitude=hs.rest_amplitude)
            t_ref = (time.perf_counter() - t0) * (rec.npts - 1) / (m - 1)
            dth = abs(ours.theta_max - ref["theta_max"]) / ref["theta_max"]
            du = abs(ours.roof_displacement_max - ref["roof_displacement_max"]) / ref["roof_displacement_max"]
            print(f"{rname:20s} {name:20s} {t_ours:12.4g} {t_ref:13.4g} {t_ref / t_ours:8.0f} {dth:15.1e} "
                  f"{du:15.1e}", flush=True)


def peaks_times(pkg, recs, repeats):
    """Median seconds of package ``pkg``'s peaks-only call on every case of the speed table
    (and, for rockflex, the same under overturning='threshold', the baseline's rule, and its
    default and energy-off calls), keyed "record|system|model"."""
    sim = importlib.import_module(pkg.__name__ + ".simulate")
    warm_engine(pkg)
    out = {}
    for rname, rec in recs.items():
        r = pkg.Record(rec.time, rec.acceleration)
        for name in SYSTEMS:
            s = pkg.load_system(name)
            for label, k in (("surrogate", 1), ("full", s.building.stories)):
                hs = pkg.HybridSystem(s, k)
                fns = {"peaks": lambda hs=hs, r=r: sim.run_hybrid(hs, r, series=False, energy=False)}
                if pkg is rf:
                    fns["thr"] = lambda hs=hs, r=r: sim.run_hybrid(hs, r, series=False, energy=False,
                                                                   overturning="threshold")
                times = out[f"{rname}|{name}|{label}"] = interleaved(fns, repeats)
                if pkg is rf:      # in turns apart from the peaks-only calls, which the baseline times alone
                    times.update(interleaved({"default": lambda hs=hs, r=r: sim.run_hybrid(hs, r),
                                              "eoff": lambda hs=hs, r=r: sim.run_hybrid(hs, r, energy=False)},
                                             repeats))
    return out


def isolated_table(args, recs):
    """The peaks-only engine against the baseline's, each in a process of its own that loads
    that rockflex alone, the two in turns (``args.rounds`` rounds; medians of the rounds'
    medians): neither is the one loaded second (baseline.py). The baseline is copied once,
    so its compiled engine is cached for every process after the first."""
    import tempfile
    here = str(Path(__file__).resolve())
    common = ["--repeats", str(args.repeats), "--copies", str(args.copies), "--baseline", args.baseline]
    with tempfile.TemporaryDirectory(prefix="rockflex-isolated-") as folder:
        runs = alternating_processes(lambda who: [sys.executable, here, *common, "--child", who,
                                                  "--child-folder", folder], args.rounds)
    print(f"\npeaks-only call, each rockflex in a process of its own, {args.rounds} rounds in turns "
          f"(medians of {args.repeats} repeats each): base/peaks, base/thr = the baseline's time over ours; "
          "def/eoff = ours' default call over its energy-off call in the same process, the median of the "
          "rounds' ratios and their range (it moves from process to process)")
    print(f"{'record':20s} {'system':20s} {'model':9s} {'peaks/s':>10s} {'base/s':>10s} {'base/peaks':>10s} "
          f"{'base/thr':>9s} {'def/eoff':>8s} {'range':>11s}")
    for case in runs["ours"][0]:
        rname, name, label = case.split("|")
        steps = recs[rname].npts - 1
        ours = statistics.median(r[case]["peaks"] for r in runs["ours"])
        thr = statistics.median(r[case]["thr"] for r in runs["ours"])
        base = statistics.median(r[case]["peaks"] for r in runs["baseline"])
        def_eoff = [r[case]["default"] / r[case]["eoff"] for r in runs["ours"]]
        print(f"{rname:20s} {name:20s} {label:9s} {steps / ours:10.3g} {steps / base:10.3g} "
              f"{base / ours:10.2f} {base / thr:9.2f} {statistics.median(def_eoff):8.2f} "
              f"{min(def_eoff):5.2f}-{max(def_eoff):.2f}", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--copies", type=int, default=20, help="El Centro repeated this many times")
    ap.add_argument("--baseline", help="the src directory of another rockflex (its energy-off engine "
                                       "is timed beside ours)")
    ap.add_argument("--reference-seconds", type=float, default=30.0)
    ap.add_argument("--no-reference", action="store_true", help="skip the solve_ivp comparison")
    ap.add_argument("--first", choices=["ours", "baseline", "isolated"], default="ours",
                    help="which engine is loaded first (baseline.py: order matters; run both), or "
                         "'isolated': the peaks-only engines each in a process of their own, in turns")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of the isolated comparison (default 3)")
    ap.add_argument("--child", choices=["ours", "baseline"], help=argparse.SUPPRESS)
    ap.add_argument("--child-folder", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    recs = records(args.copies)
    if args.child:
        import json
        pkg = rf if args.child == "ours" else load_baseline(args.baseline, folder=args.child_folder)
        print(json.dumps(peaks_times(pkg, recs, args.repeats)))
        return
    isolated = args.first == "isolated" and args.baseline
    baseline = load_baseline(args.baseline) if args.baseline and not isolated else None
    if baseline:
        warm_engines(args.first, rf, baseline, warm_engine)
        print(f"engines loaded in the order: {args.first} first (baseline.py: the one loaded second can run "
              "slower, whichever it is)")
    print(f"steps/s, medians of {args.repeats} interleaved repeats; default = series and energy on; "
          "eoff = energy off (series on); peaks = series and energy off"
          + ("; base = the baseline's peaks-only call; thr = ours, peaks only, under"
             " overturning='threshold' (the baseline's rule)" if baseline else ""))
    speed_table(recs, args.repeats, baseline)
    if isolated:
        isolated_table(args, recs)
    if not args.no_reference:
        print("\nfull model, default call, against the solve_ivp reference (DOP853, rtol 1e-10, restarted "
              "at every sample):")
        reference_table(recs, max(1, args.repeats // 2), args.reference_seconds)


if __name__ == "__main__":
    main()
