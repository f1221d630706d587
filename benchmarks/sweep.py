"""Throughput of a 2DOF response spectrum on 1 and on 2 cores (a script, not a test).

    python benchmarks/sweep.py            # 100 periods x 44 far-field components x 5 aspect ratios
    python benchmarks/sweep.py --quick    # 10 x 44 x 2
    python benchmarks/sweep.py --cores 1,2,4 --dask
    python benchmarks/sweep.py --model full   # the same sweep with the full 10-story model
    python benchmarks/sweep.py --thirty       # the records as 30 s at dt = 0.01 s (the target's)
    python benchmarks/sweep.py --thirty --baseline /path/to/other/src   # per-core rate against it
    python benchmarks/sweep.py --thirty --baseline SRC --first baseline  # its engine loaded first

The system is the 10-story shear building of the paper on a rocking foundation (base of
one floor mass), surrogate model with one mode (2DOF), T_1 from 0.2 to 4 s, h*_1/B from
3 to 11, the FEMA P695 far-field records unscaled. Every row runs the whole grid through
:func:`rockflex.studies.sweep.run_spectrum` with chunk files written to a fresh folder (what
``rockflex spectrum`` does), and checks that the results are identical to the first
row's ("identical") (one-time costs — imports, loading the compiled engine — are paid before the
timing, also on the Dask workers). "engine" is the bare loop over ``run_hybrid`` (one HybridSystem per system
point, no chunks, no files) on one core: the ceiling the sweep machinery is measured
against.

With ``--baseline SRC`` (the ``src`` of another checkout, e.g. a worktree of an older commit) a
second table times the 1-core sweep of that rockflex beside ours, both loaded in this process
and run in turns (``--repeats`` rounds, medians): ours under the default overturning rule and
under ``threshold`` (the rule of a baseline that predates the free-motion rule), their
θ_max compared. The engine named by ``--first`` (default ours) is loaded first: in one
process the one loaded second can run slower, whichever it is (baseline.py), so quote both
orders. ``--first isolated`` runs each rockflex in a process of its own instead, in turns:
each loaded alone, as in a user's process (ours timed under its default rule, and run once
under the baseline's threshold rule for the θ_max comparison).
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
import tempfile
import time
import warnings

import numpy as np


def spec(quick: bool, model: str = "surrogate", thirty: bool = False, rf=None) -> dict:
    n_periods, ratios = (10, [3.0, 11.0]) if quick else (100, [3.0, 5.0, 7.0, 9.0, 11.0])
    return {"system": {"building": {"kind": "shear", "stories": 10, "story_height": 3.0, "story_mass": 1e5,
                                    "damping": 0.05},
                       "base": {"kind": "foundation", "mass": 1e5}},
            "sweep": {"period": {"start": 0.2, "stop": 4.0, "num": n_periods}, "aspect_ratio": ratios},
            "records": thirty_second_records(rf) if thirty else {"suite": "far-field"},
            "model": {"kind": "surrogate", "modes": 1} if model == "surrogate" else {"kind": "full"}}


def thirty_second_records(rf=None):
    """The 44 far-field components as the target's records: 30 s at dt = 0.01 s (3,000
    samples), resampled linearly, zero after a record's end (``rf``: the package whose
    Record to make, default rockflex)."""
    if rf is None:
        import rockflex as rf
    t = np.arange(3000) * 0.01
    return [rf.Record(t, np.interp(t, r.time, r.acceleration, right=0.0), name=r.name)
            for r in rf.suite_records("far-field")]


def engine_only(s) -> tuple[float, int]:
    import rockflex as rf
    from rockflex.simulate import run_hybrid
    from rockflex.studies.spec import build_system
    n = 0
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for idx in np.ndindex(*[len(a[2]) for a in s.axes]):
            hs = rf.HybridSystem(build_system(s, idx), 1)
            for rec in s.records:
                run_hybrid(hs, rec, series=False, energy=False)
                n += 1
    return time.perf_counter() - t0, n


def warm():
    """Import rockflex and load the compiled engine (and the NetCDF writer) in this
    process: the one-time costs that the rows below should not measure."""
    import tempfile

    import numpy as np
    import xarray as xr

    import rockflex as rf
    rf.simulate(rf.system_from_dict(rf.preset("section3-foundation")), rf.sine_pulse(1.0, 1.0, dt=0.01),
                series=False, energy=False)
    with tempfile.TemporaryDirectory() as d:
        xr.Dataset({"a": ("x", np.zeros(2))}).to_netcdf(f"{d}/warm.nc")
    return True


def warm_sweep(pkg):
    """A small spectrum on package ``pkg`` (rockflex or the baseline): its sweep's compiled
    engine loaded (two bases on each building: the shared rest phase's too)."""
    mod = importlib.import_module(pkg.__name__ + ".studies.sweep")
    t = np.arange(300) * 0.01
    recs = [pkg.Record(t, np.sin(t * w) * 3.0, name=f"warm {w}") for w in (4.0, 9.0)]
    small = dict(spec(True), records=recs, sweep={"period": [0.5, 1.0], "aspect_ratio": [3.0, 5.0]})
    for model in ({"kind": "surrogate", "modes": 1}, {"kind": "full"}):
        with tempfile.TemporaryDirectory() as out:
            mod.run_spectrum(mod.spec_from_dict(dict(small, model=model)), out=out, workers=1)


def baseline_table(args, con):
    """Our 1-core sweep beside the baseline's, in turns; medians of ``args.repeats`` rounds."""
    import statistics

    from baseline import load_baseline, warm_engines
    from rich.table import Table

    import rockflex as rf
    from rockflex.studies import sweep as sw
    base = load_baseline(args.baseline)
    base_sw = importlib.import_module("rockflex_baseline.studies.sweep")
    warm_engines(args.first, rf, base, warm_sweep)
    ours = sw.spec_from_dict(spec(args.quick, args.model, args.thirty))
    theirs = base_sw.spec_from_dict(spec(args.quick, args.model, args.thirty, rf=base))
    thr = sw.spec_from_dict(dict(spec(args.quick, args.model, args.thirty),
                                 model=dict(spec(args.quick, args.model)["model"], overturning="threshold")))
    runs = {"ours": (sw, ours), "ours, threshold rule": (sw, thr), "baseline": (base_sw, theirs)}
    times = {k: [] for k in runs}
    results = {}
    for i in range(args.repeats + 1):                 # round 0 warms every engine up
        for k in (list(runs) if i % 2 else list(runs)[::-1]):
            mod, sp = runs[k]
            with tempfile.TemporaryDirectory() as out:
                t0 = time.perf_counter()
                ds, _ = mod.run_spectrum(sp, out=out, workers=1)
                if i:
                    times[k].append(time.perf_counter() - t0)
            results[k] = ds
    n = ours.size
    med = {k: statistics.median(v) for k, v in times.items()}
    table = Table(title=f"1-core sweep against the baseline {args.baseline}: {n} analyses, medians of "
                        f"{args.repeats} rounds in turns")
    for col in ("run", "wall s", "analyses/s", "× baseline", "θ_max = baseline's"):
        table.add_column(col, justify="right")
    for k in runs:
        same = np.array_equal(results[k]["theta_max"].values, results["baseline"]["theta_max"].values)
        table.add_row(k, f"{med[k]:.2f}", f"{n / med[k]:,.0f}", f"{med['baseline'] / med[k]:.2f}",
                      "-" if k == "baseline" else ("yes" if same else "no"))
    con.print(table)


def isolated_table(args, con):
    """Our 1-core sweep beside the baseline's, each run in a process of its own that loads
    that rockflex alone (as a user's process does), the two in turns (``args.repeats``
    rounds, medians): the load order of :func:`baseline_table` cannot favour either. The
    baseline is copied once into a folder of this run, so its compiled engine is cached
    there for every process after the first."""
    import statistics
    import subprocess

    from baseline import alternating_processes
    from rich.table import Table
    here = os.path.abspath(__file__)
    common = ["--model", args.model, "--baseline", args.baseline] + (["--thirty"] if args.thirty else []) \
        + (["--quick"] if args.quick else [])
    with tempfile.TemporaryDirectory(prefix="rockflex-isolated-") as work:
        def command(who):
            return [sys.executable, here, *common, "--child", who, "--child-folder", work,
                    "--child-out", os.path.join(work, f"{who}.npy")]
        runs = alternating_processes(command, args.repeats)
        times = {who: [doc["seconds"] for doc in docs] for who, docs in runs.items()}
        theta = {who: np.load(os.path.join(work, f"{who}.npy")) for who in runs}
        subprocess.run(command("ours-threshold"), check=True, capture_output=True, text=True)
        same = np.array_equal(np.load(os.path.join(work, "ours-threshold.npy")), theta["baseline"])
    n = theta["ours"].size
    med = {k: statistics.median(v) for k, v in times.items()}
    table = Table(title=f"1-core sweep against the baseline {args.baseline}, each in a process of its own: "
                        f"{n} analyses, medians of {args.repeats} rounds in turns")
    for col in ("run", "wall s", "analyses/s", "× baseline", "θ_max = baseline's (threshold rule)"):
        table.add_column(col, justify="right")
    for k in ("ours", "baseline"):
        table.add_row(k, f"{med[k]:.2f}", f"{n / med[k]:,.0f}", f"{med['baseline'] / med[k]:.2f}",
                      "-" if k == "baseline" else ("yes" if same else "no"))
    con.print(table)


def child_run(args):
    """One timed 1-core sweep of ``args.child`` (ours, ours under the threshold rule, or the
    baseline) in this process, after a small one that loads its compiled engine: prints
    {"seconds": …} and saves θ_max."""
    import json
    if args.child.startswith("ours"):
        import rockflex as pkg
    else:
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        from baseline import load_baseline
        pkg = load_baseline(args.baseline, folder=args.child_folder)
    mod = importlib.import_module(pkg.__name__ + ".studies.sweep")
    warm_sweep(pkg)
    d = spec(args.quick, args.model, args.thirty, rf=pkg)
    if args.child == "ours-threshold":
        d["model"] = dict(d["model"], overturning="threshold")
    sp = mod.spec_from_dict(d)
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        ds, _ = mod.run_spectrum(sp, out=out, workers=1)
        seconds = time.perf_counter() - t0
    np.save(args.child_out, ds["theta_max"].values)
    print(json.dumps({"seconds": seconds}))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="10 periods x 44 records x 2 aspect ratios")
    ap.add_argument("--cores", default="1,2", help="comma-separated worker counts (default 1,2)")
    ap.add_argument("--dask", action="store_true",
                    help="also run on a dask LocalCluster of the largest count")
    ap.add_argument("--no-engine", action="store_true", help="skip the engine-only row")
    ap.add_argument("--model", choices=["surrogate", "full"], default="surrogate",
                    help="the 2DOF surrogate (default) or the full 10-story model")
    ap.add_argument("--thirty", action="store_true",
                    help="the records resampled to 30 s at dt = 0.01 s (the throughput target's records)")
    ap.add_argument("--baseline", help="the src folder of another rockflex: its 1-core sweep beside ours")
    ap.add_argument("--repeats", type=int, default=3, help="rounds of the baseline comparison (default 3)")
    ap.add_argument("--baseline-only", action="store_true", help="only the baseline comparison")
    ap.add_argument("--first", choices=["ours", "baseline", "isolated"], default="ours",
                    help="which engine the baseline comparison loads first (order matters; run both), or "
                         "'isolated': each in a process of its own, in turns")
    ap.add_argument("--child", choices=["ours", "ours-threshold", "baseline"], help=argparse.SUPPRESS)
    ap.add_argument("--child-folder", help=argparse.SUPPRESS)
    ap.add_argument("--child-out", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child_run(args)
        return

    from rich.console import Console
    if args.baseline:
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        con = Console(width=max(120, Console().width))
        (isolated_table if args.first == "isolated" else baseline_table)(args, con)
        if args.baseline_only:
            return
    from rich.table import Table

    from rockflex.studies import sweep as sw

    t0 = time.perf_counter()
    s = sw.spec_from_dict(spec(args.quick, args.model, args.thirty))
    load = time.perf_counter() - t0
    warm()                    # forked workers inherit the loaded engine
    cores = [int(c) for c in args.cores.split(",")]
    rows, reference = [], None
    if not args.no_engine:
        cpu0 = time.process_time()
        secs, n = engine_only(s)
        rows.append(("engine", 1, n, secs, n / secs, None, "-", time.process_time() - cpu0))
    base_rate = None
    runs = [(f"sweep {c} core{'s' * (c > 1)}", c, None) for c in cores]
    if args.dask:
        runs.append((f"dask {max(cores)} workers", max(cores), "dask"))
    for label, c, kind in runs:
        cpu0 = os.times()
        with tempfile.TemporaryDirectory() as out:
            if kind == "dask":
                from distributed import Client, LocalCluster
                with LocalCluster(n_workers=c, threads_per_worker=1, dashboard_address=None) as cl, \
                        Client(cl) as client:
                    client.run(warm)
                    ds, info = sw.run_spectrum(s, out=out, client=client)
            else:
                ds, info = sw.run_spectrum(s, out=out, workers=c)
        if reference is None:
            reference, same = ds, "-"
        else:
            same = "yes" if ds.identical(reference) else "NO"
        cpu1 = os.times()
        times = ("user", "system", "children_user", "children_system")
        cpu = None if kind == "dask" else sum(getattr(cpu1, k) - getattr(cpu0, k) for k in times)
        rate = info["rate"]
        if c == 1 and base_rate is None:
            base_rate = rate
        eff = None if base_rate is None else rate / (c * base_rate)
        rows.append((label, c, info["units"], info["seconds"], rate, eff, same, cpu))

    con = Console(width=max(120, Console().width))
    table = Table(title=f"2DOF spectrum: {s.shape[0]} periods x {s.shape[1]} aspect ratios x "
                        f"{s.shape[2]} records = {s.size} analyses (records loaded in {load:.1f} s)")
    for col in ("run", "cores", "analyses", "wall s", "analyses/s", "parallel efficiency", "CPU s",
                "analyses/CPU-s", "identical"):
        table.add_column(col, justify="right")
    for label, c, n, secs, rate, eff, same, cpu in rows:
        table.add_row(label, str(c), str(n), f"{secs:.2f}", f"{rate:,.0f}",
                      "-" if eff is None else f"{eff:.0%}", "-" if cpu is None else f"{cpu:.1f}",
                      "-" if cpu is None else f"{n / cpu:,.0f}", same)
    con.print(table)
    load = os.getloadavg()
    con.print(f"load average at the end {load[0]:.1f} on {os.cpu_count()} CPUs (other processes distort the "
              f"wall-clock rates; CPU s counts this process and its worker processes)")
    con.print(f"overturned: {float(reference['overturned'].mean()):.1%} of the analyses; "
              f"chunks of {sw.default_chunk_size(s.size)} analyses")
    steps = float(np.mean([r.npts for r in s.records]))
    con.print(f"records: {steps:,.0f} samples on average; per 30 s record at dt = 0.01 s (3,000 samples) "
              f"the 1-core sweep rate is {base_rate * steps / 3000:,.0f} analyses/s"
              if base_rate else f"records: {steps:,.0f} samples on average")


if __name__ == "__main__":
    main()
