"""rockflex's full model against OpenSeesPy, on rocking foundations and podiums (a
script, not a test).

    python benchmarks/opensees.py                  # 8 foundations + 4 podiums x 5 records + the studies
    python benchmarks/opensees.py --quick          # 1 foundation + 1 podium x 2 records, no studies (~2 min)
    python benchmarks/opensees.py --out fig.png --jobs 2 --json results.json

What it runs
    Buildings: shear and flexural, 5 and 15 stories (T_1 = 0.1 N s, story height 3 m,
    floors of 1e5 kg, ζ = 5 %), on a rocking foundation with h*_1/B = 3 and 6 and a base
    of one floor mass; and on a rocking podium of four story-high columns (2H = 3 m,
    H/B = 5, cap of one floor mass, γ = 10; the paper's §3 and §5 podium). Records: five
    FEMA P695 far-field components of five different earthquakes (FF01a Northridge,
    FF06a Imperial Valley, FF14a Loma Prieta, FF17a Superstition Hills, FF22a Friuli),
    cut 5 s after 95 % of their Arias intensity (both programs get the same cut record).
    Each record is scaled, per building, to ``--intensity`` (default 3; podiums
    ``--podium-intensity``, default 2) times the smallest scale at which rockflex's
    building uplifts (bisection on rockflex's full model).

    rockflex: ``rf.simulate(system, record, model="full", series=False, energy=False)``,
    the compiled engine loaded beforehand.
    OpenSees: the script of :func:`rockflex.opensees.export_opensees` at its own default
    step (no ``--dt``: the contact-spring rule of the script); and, as the check that this
    step is converged, the same script at half the step.

    Speed: both run side by side in this one process, case by case: rockflex's
    ``simulate`` ``--repeat`` times, OpenSees' ``time_history`` (the exported script
    loaded as a module) ``--repeat-opensees`` times; the medians are compared. OpenSees'
    time is its transient analysis alone (``seconds``: no model building, gravity step or
    record reading), rockflex's a whole ``simulate`` call.

Studies (not with --quick): contact stiffness (``contact_ratio`` 5…80), contact damping,
P-Δ (``gravity="p-delta"``), OpenSees' ``modalDamping`` instead of rockflex's damping,
each with its step halved from the default until converged; and the loss per impact in
free rocking after a pulse (foundation: VVEL vs elastic vs damped contact; podium:
Housner's r vs the contact damping).

Columns: θ_max and roof displacement of both, their ratios (OpenSees / rockflex), the
default step and the change of θ_max when it is halved, wall times and their ratio,
rockflex's impacts, and (foundations) ``N_min``: the smallest vertical reaction of
rockflex's pivot over the weight, ``1 + (B/g) d²|θ|/dt²`` — negative where a no-tension
contact would let the base lift off both pivots. For the cases that differ by more than
2 % (foundation) or 10 % (podium), the time at which θ(t) of the two programs part.

Output: a table on stdout, the figure (``--out``, default benchmarks/out/opensees.png:
θ_max and roof displacement, rockflex vs OpenSees, foundations and podiums), the θ(t)
of the worst case (``<out>-worst.png``) and a JSON file of every number (``--json``,
default beside the figure).
"""
from __future__ import annotations

import argparse
import concurrent.futures
import json
import math
import os
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import rockflex as rf
from rockflex.opensees import export_opensees, run_model, write_record

RECORDS = ["FF01a", "FF06a", "FF14a", "FF17a", "FF22a"]
TOLERANCE = 0.02          # studies: time-step convergence of OpenSees' θ_max and roof displacement
MAX_HALVINGS = 5
AGREEMENT = {"foundation": 0.02, "podium": 0.10}     # the θ_max targets of the default run


# --------------------------------------------------------------------------- inputs
def building_dict(kind: str, stories: int, aspect: float) -> dict:
    return {"building": {"kind": kind, "stories": stories, "period": 0.1 * stories, "story_height": 3.0,
                         "story_mass": 1.0e5, "damping": 0.05},
            "base": {"kind": "foundation", "aspect_ratio": aspect, "mass": 1.0e5}}


def podium_dict(kind: str, stories: int, aspect: float = 5.0, half_height: float = 1.5) -> dict:
    """The paper's §3/§5 podium: four story-high columns (2H = 3 m), cap of one floor
    mass, γ = 10."""
    data = building_dict(kind, stories, 1.0)
    data["base"] = {"kind": "podium", "columns": 4, "column_half_height": half_height, "aspect_ratio": aspect,
                    "cap_mass": 1.0e5, "gamma": 10.0}
    return data


def buildings(quick: bool) -> list[tuple[str, dict]]:
    if quick:
        grid = [("shear", 5, 6.0)]
        podiums = [("shear", 5)]
    else:
        grid = [(k, n, a) for k in ("shear", "flexural") for n in (5, 15) for a in (3.0, 6.0)]
        podiums = [(k, n) for k in ("shear", "flexural") for n in (5, 15)]
    return ([(f"{k} {n}st h/B={a:g}", building_dict(k, n, a)) for k, n, a in grid]
            + [(f"{k} {n}st podium H/B=5", podium_dict(k, n)) for k, n in podiums])


def cut_record(name: str) -> rf.Record:
    """The FEMA P695 component, cut 5 s after 95 % of its Arias intensity."""
    rec = rf.get_record(name)
    ia = np.cumsum(rec.acceleration**2)
    end = rec.time[np.searchsorted(ia, 0.95 * ia[-1])] + 5.0
    keep = rec.time <= end
    return rf.Record(rec.time[keep], rec.acceleration[keep], name=rec.name, event=rec.event,
                     station=rec.station)


def uplift_scale(system, record, rel: float = 1e-3) -> float:
    """Smallest scale at which rockflex's full model uplifts (bisection)."""
    def lifts(s):
        return rf.simulate(system, record, model="full", scale=s, series=False, energy=False).uplifts > 0
    lo, hi = 0.0, 1.0
    while not lifts(hi):
        lo, hi = hi, 2.0 * hi
    while hi - lo > rel * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if lifts(mid) else (mid, hi)
    return hi


def time_rockflex(system, record, scale, repeat, energy=False):
    """rockflex's full model, ``repeat`` runs: (response, median [s], best [s]);
    ``energy`` adds the energy balance (a diagnostic OpenSees does not compute)."""
    times, resp = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        resp = rf.simulate(system, record, model="full", scale=scale, series=False, energy=energy)
        times.append(time.perf_counter() - t0)
    return resp, float(np.median(times)), min(times)


def time_engine(system, record, scale, repeat):
    """rockflex's engine alone: ``run_hybrid`` on a prepared HybridSystem (what sweeps
    do: the eigendecompositions of the phases are made once per system) [s], median."""
    from rockflex.simulate import run_hybrid
    hs = rf.HybridSystem(system, system.building.stories)
    hs.eigen()
    scaled = record.scaled(scale)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run_hybrid(hs, scaled, model="full", series=False, energy=False)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def pivot_reaction(system, record, scale, series: bool = False):
    """Smallest vertical reaction of the pivot while rockflex's foundation rocks, over its
    weight: ``N / (m_t g) = 1 + (B/g) d²|θ|/dt²`` (all masses rise by ``B|θ|``). rockflex's
    pivot is a hinge that can pull; a negative N is where a no-tension contact (OpenSees)
    lets the base lift off both pivots. Returns (min N/(m_t g), first time N < 0 or None)
    and, with ``series``, the (times, N/(m_t g)) it was taken from. (None, None) for a
    podium."""
    if system.kind != "foundation":
        return (None, None, (np.zeros(0), np.zeros(0))) if series else (None, None)
    r = rf.simulate(system, record, model="full", scale=scale, series=True, energy=False)
    t, thd, piv = r.time, r.theta_dot, r.pivot
    dt = np.diff(t)
    same = (piv[1:] == piv[:-1]) & (piv[1:] != 0) & (dt > 1e-9)
    if not same.any():
        return (None, None, (np.zeros(0), np.zeros(0))) if series else (None, None)
    acc = np.diff(thd)[same] / dt[same] * piv[1:][same]          # d²|θ|/dt²
    ratio = 1.0 + system.half_width * acc / rf.G
    tm = (0.5 * (t[1:] + t[:-1]))[same]
    negative = np.flatnonzero(ratio < 0.0)
    out = float(ratio.min()), (float(tm[negative[0]]) if negative.size else None)
    return out + ((tm, ratio),) if series else out


# --------------------------------------------------------------------------- OpenSees
def load_script(path):
    """An exported script as a module of this process (it imports openseespy; rockflex
    itself never does this)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(f"opensees_model_{abs(hash(str(path)))}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def side_by_side(system, record, record_file, scale, script, repeat_rockflex, repeat_opensees):
    """rockflex and OpenSees (at its default step) in this process, alternately; the
    medians of their times [s] and OpenSees' last output."""
    model = load_script(script)
    times, accel = model.read_record(str(record_file))
    rf_times, os_times, os_walls, out = [], [], [], None
    resp = None
    for i in range(max(repeat_rockflex, repeat_opensees)):
        if i < repeat_rockflex:
            t0 = time.perf_counter()
            resp = rf.simulate(system, record, model="full", scale=scale, series=False, energy=False)
            rf_times.append(time.perf_counter() - t0)
        if i < repeat_opensees:
            t0 = time.perf_counter()
            out = model.time_history(times, accel, None, scale)
            os_walls.append(time.perf_counter() - t0)
            os_times.append(out["seconds"])
    return resp, {"rockflex_seconds": float(np.median(rf_times)), "rockflex_best": min(rf_times),
                  "opensees_seconds": float(np.median(os_times)),
                  "opensees_wall_seconds": float(np.median(os_walls)), "opensees": out}


def converge(script, record_file, scale, dt0=None, timeout=3600):
    """Halve OpenSees' step from dt0 (default: the script's own) until θ_max and the roof
    displacement both change by less than TOLERANCE (θ_max alone can agree by chance
    between two coarse steps)."""
    runs = [run_model(script, record_file, scale=scale, dt=dt0, timeout=timeout)]

    def close(a, b, key):
        return abs(a[key] - b[key]) <= TOLERANCE * abs(b[key])

    for _ in range(MAX_HALVINGS):
        runs.append(run_model(script, record_file, scale=scale, dt=runs[-1]["dt"] / 2, timeout=timeout))
        if close(runs[-2], runs[-1], "theta_max") and close(runs[-2], runs[-1], "roof_displacement_max"):
            break
    coarse, fine = runs[-2], runs[-1]
    converged = close(coarse, fine, "theta_max") and close(coarse, fine, "roof_displacement_max")
    return {"theta_max": fine["theta_max"], "roof_displacement_max": fine["roof_displacement_max"],
            "dt": coarse["dt"], "seconds": coarse["seconds"], "converged": converged,
            "overturned": fine["overturned"], "failed": any(r["failed"] for r in runs),
            "runs": [{k: r[k] for k in ("dt", "theta_max", "roof_displacement_max", "seconds", "steps",
                                         "rescued_steps", "failed", "overturned", "uplifted")} for r in runs]}


def half_step(script, record_file, scale, dt, timeout=3600):
    """The default run's check: the same script at half its step."""
    r = run_model(script, record_file, scale=scale, dt=dt / 2, timeout=timeout)
    return {k: r[k] for k in ("dt", "theta_max", "roof_displacement_max", "seconds", "steps", "failed",
                              "overturned", "uplifted")}


def pool_map(fn, jobs: dict, workers: int) -> dict:
    with concurrent.futures.ThreadPoolExecutor(workers) as pool:
        futures = {key: pool.submit(fn, *args) for key, args in jobs.items()}
        out = {}
        for key, f in futures.items():
            out[key] = f.result()
        return out


# --------------------------------------------------------------------------- studies
def free_rocking(folder: Path, workers: int) -> dict:
    """Loss per impact: a stiff squat building (10-story shear, T_1 = 0.2 s, h*_1/B = 3,
    m_t B²/I_θ = 0.12) set rocking by one cycle of a 1 s sine pulse at twice its uplift
    scale, then rocking freely; the successive peaks of |θ| with rockflex's VVEL,
    OpenSees' elastic contact and OpenSees' damped contact (the default), OpenSees at
    dt = 0.5 ms."""
    data = building_dict("shear", 10, 3.0)
    data["building"]["period"] = 0.2
    system = rf.system_from_dict(data)
    pulse = rf.sine_pulse(1.0, 1.0, dt=0.002, duration=10.0)
    scale = 2.0 * uplift_scale(system, pulse)
    resp = rf.simulate(system, pulse, model="full", scale=scale, series=True)
    rec_file = write_record(pulse, folder / "pulse.txt")
    out = {"system": "shear 10st T1=0.2s h/B=3", "pulse": "sine, 1 s, 1 cycle", "scale": scale,
           "vertical_energy_fraction": system.total_mass * system.half_width**2 / system.inertia,
           "rockflex": {"theta_peaks": _peaks(resp.time, resp.theta), "impacts": resp.impacts}}
    jobs = {}
    for label, opts in (("elastic", {"contact_damping": 0.0}), ("damped", {})):
        script = export_opensees(system, folder / f"free-{label}.py", **opts)
        jobs[label] = (script, rec_file, scale)
    out.update(pool_map(_series_peaks, jobs, workers))
    for k in ("rockflex", "elastic", "damped"):
        peaks = [p[1] for p in out[k]["theta_peaks"] if p[0] > 1.0 and p[1] > 0.05 * resp.theta_max]
        out[k]["decay_per_half_cycle"] = (float(np.exp(np.mean(np.diff(np.log(peaks)))))
                                          if len(peaks) > 1 else None)
    return out


def _peaks(t, theta, count=10):
    """The first ``count`` extrema of |θ| between its returns to zero: [time, |θ|]."""
    t, theta = np.asarray(t), np.asarray(theta)
    out, i, n = [], 0, len(theta)
    while i < n and len(out) < count:
        if abs(theta[i]) <= 1e-6:
            i += 1
            continue
        j = i
        while j < n and np.sign(theta[j]) == np.sign(theta[i]) and abs(theta[j]) > 1e-7:
            j += 1
        k = i + int(np.argmax(np.abs(theta[i:j])))
        if abs(theta[k]) > 1e-5:
            out.append([float(t[k]), float(abs(theta[k]))])
        i = j
    return out


def _series_peaks(script, record_file, scale, dt=0.0005):
    """Peaks of θ(t) of an exported model at the step ``dt`` (default 0.5 ms)."""
    t, th = opensees_series(script, record_file, scale, dt)
    return {"theta_peaks": _peaks(t, th)}


def opensees_series(script, record_file, scale, dt):
    """θ(t) of an exported model (run in a child process, one step at a time)."""
    code = f"""
import importlib.util, json, sys
spec = importlib.util.spec_from_file_location("model", {str(script)!r})
m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m)
ops = m.ops
times, accel = m.read_record({str(record_file)!r})
series = []
orig = ops.analyze
def analyze(n, dt=None):
    if dt is None:
        return orig(n)
    for _ in range(n):
        ok = orig(1, dt)
        if ok != 0:
            return ok
        series.append((ops.getTime(), ops.nodeDisp(m.BASE, 3)))
    return 0
ops.analyze = analyze
m.time_history(times, accel, {dt!r}, {scale!r})
print(json.dumps(series))
"""
    import subprocess
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=3600)
    lines = [line for line in proc.stdout.splitlines() if line.startswith("[")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"series run of {script} failed: {proc.stderr[-500:]}")
    t, th = np.array(json.loads(lines[-1])).T
    return t, th


def podium_free_rocking(folder: Path, workers: int) -> dict:
    """Loss per impact of the podium: a stiff building (10-story shear, T_1 = 0.2 s) on
    the paper's §4 podium (H = 10 m, H/B = 5, γ = η = 10; rockflex's r = 0.923), set
    rocking by one cycle of a 1 s sine pulse at twice its uplift scale, then rocking
    freely: the successive peaks of |θ| with rockflex's restitution and with OpenSees'
    contact at several damping ratios, OpenSees at 1/20 of its vertical contact period
    (the impacts resolved). r_eff from successive peaks θ_n of the linearized block:
    θ_(n+1) (2 θ_ov − θ_(n+1)) = r² θ_n (2 θ_ov − θ_n)."""
    from rockflex.opensees import opensees_model
    data = podium_dict("shear", 10, 5.0, 10.0)
    data["building"]["period"] = 0.2
    data["base"].pop("cap_mass")
    data["base"]["eta"] = 10.0
    system = rf.system_from_dict(data)
    pulse = rf.sine_pulse(1.0, 1.0, dt=0.001, duration=10.0)
    scale = 2.0 * uplift_scale(system, pulse)
    resp = rf.simulate(system, pulse, model="full", scale=scale, series=True)
    rec_file = write_record(pulse, folder / "podium-pulse.txt")
    tov = system.overturning_angle

    def r_eff(peaks):
        th = [p[1] for p in peaks if p[0] > 1.0 and p[1] > 0.02 * resp.theta_max][:8]
        if len(th) < 2:
            return None
        pairs = zip(th, th[1:])
        return float(np.mean([math.sqrt(b * (2 * tov - b) / (a * (2 * tov - a))) for a, b in pairs]))

    out = {"system": "shear 10st T1=0.2s, podium H=10 m H/B=5 gamma=eta=10", "pulse": "sine, 1 s, 1 cycle",
           "scale": scale, "restitution": system.restitution,
           "rockflex": {"theta_peaks": _peaks(resp.time, resp.theta), "impacts": resp.impacts}}
    jobs = {}
    for zc in (0.05, 0.1, 0.3, 1.0):
        opts = {"contact_damping": zc}
        script = export_opensees(system, folder / f"podium-free-{zc:g}.py", **opts)
        dt = 2 * math.pi / opensees_model(system, **opts)["contact_frequency"] / 20
        jobs[f"zeta_c={zc:g}"] = (script, rec_file, scale, dt)
    out.update(pool_map(_series_peaks, jobs, workers))
    for k in ["rockflex", *jobs]:
        out[k]["r_eff"] = r_eff(out[k]["theta_peaks"])
    return out


def divergence(case, threshold: float = 0.05) -> dict:
    """θ(t) of both programs for one case (OpenSees at its default step): the first time
    they differ by more than ``threshold`` θ_max, and rockflex's last impact before it
    (and the uplift that followed that impact)."""
    system, record = case["_system"], case["_rec"]
    dt = case["opensees"]["dt"]
    t, th = opensees_series(case["_script"], case["_record"], case["scale"], dt)
    resp = rf.simulate(system, record, model="full", scale=case["scale"], series=True, energy=False)
    theta_os = -np.interp(resp.time, t, th)          # OpenSees θ is counter-clockwise positive
    gap = np.abs(theta_os - resp.theta)
    over = np.flatnonzero(gap > threshold * resp.theta_max)
    out = {"threshold": threshold, "dt": dt, "_t": t, "_theta": -th, "_resp": resp}
    if over.size == 0:
        return out | {"time": None}
    t_d = float(resp.time[over[0]])
    impacts = [e.time for e in resp.events if e.kind == "impact" and e.time <= t_d]
    out |= {"time": t_d, "impacts_before": len(impacts)}
    if impacts:
        t_i = impacts[-1]
        after = [e.time for e in resp.events if e.kind == "uplift" and e.time >= t_i]
        out |= {"last_impact": t_i, "after_impact": t_d - t_i,
                "reuplift_after": (after[0] - t_i) if after else None}
    return out


def worst_case_figure(case, diverged: dict, path: Path):
    """θ(t) of the case where OpenSees and rockflex differ most, impacts marked."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    resp = diverged["_resp"]
    fig, ax = plt.subplots(figsize=(11, 4))
    impact = "VVEL" if case["base"] == "foundation" else "restitution r"
    ax.plot(resp.time, resp.theta, "k-", lw=1.2, label=f"rockflex full model ({impact})")
    ax.plot(diverged["_t"], diverged["_theta"], "C0--", lw=1.0,
            label=f"OpenSees, default contact and step, dt = {diverged['dt']:.3g} s")
    for e in resp.events:
        if e.kind == "impact":
            ax.axvline(e.time, color="C3", lw=0.5, alpha=0.6)
    _, _, (tn, n) = pivot_reaction(case["_system"], case["_rec"], case["scale"], series=True)
    if (n < 0).any():
        ax.fill_between(tn, 0, 1, where=n < 0, transform=ax.get_xaxis_transform(), color="C1", alpha=0.25,
                        lw=0, label="rockflex's pivot reaction tensile (N < 0)")
    if diverged.get("time") is not None:
        ax.axvline(diverged["time"], color="C2", lw=1.5, label="histories part (5 % of θ_max)")
    busy = resp.time[np.abs(resp.theta) > 0]
    if busy.size:
        ax.set_xlim(max(0.0, busy[0] - 1.0), min(resp.time[-1], busy[-1] + 1.0))
    ratio = case["opensees"]["theta_max"] / case["rockflex"]["theta_max"]
    ax.set_title(f"{case['building']}, {case['record']} x {case['scale']:.2f}: θ_max ratio {ratio:.3f} "
                 "(thin red lines: rockflex's impacts)", fontsize=10)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("θ [rad] (θ > 0: about the right pivot)")
    ax.legend(fontsize=8)
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# --------------------------------------------------------------------------- main
def ratio(case, key):
    return case["opensees"][key] / case["rockflex"][key]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="1 foundation + 1 podium x 2 records, no studies")
    p.add_argument("--out", default="benchmarks/out/opensees.png", help="figure (PNG)")
    p.add_argument("--json", default=None, help="results (default: the figure's path with .json)")
    p.add_argument("--jobs", type=int, default=2, help="OpenSees runs at a time (default 2)")
    p.add_argument("--intensity", type=float, default=3.0,
                   help="record scale / uplift scale, foundations (default 3)")
    p.add_argument("--podium-intensity", type=float, default=2.0,
                   help="record scale / uplift scale, podiums (default 2)")
    p.add_argument("--repeat", type=int, default=5, help="rockflex runs per case, median (default 5)")
    p.add_argument("--repeat-opensees", type=int, default=3,
                   help="OpenSees runs per case, median (default 3)")
    p.add_argument("--no-studies", action="store_true", help="skip the studies")
    args = p.parse_args(argv)
    warnings.simplefilter("ignore")
    out_png = Path(args.out)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    out_json = Path(args.json) if args.json else out_png.with_suffix(".json")
    started = time.perf_counter()

    folder = Path(tempfile.mkdtemp(prefix="rockflex-bench-"))
    names = RECORDS[:2] if args.quick else RECORDS
    records = {name: cut_record(name) for name in names}
    record_files = {name: write_record(rec, folder / f"{name}.txt") for name, rec in records.items()}
    systems = buildings(args.quick)
    # warm the compiled engine (one-time costs are not what we measure)
    rf.simulate(rf.system_from_dict(systems[0][1]), records[names[0]], model="full", series=False)

    cases = []
    for label, data in systems:
        system = rf.system_from_dict(data)
        stem = label.replace(" ", "_").replace("/", "")
        script = export_opensees(system, folder / f"{stem}.py")
        intensity = args.intensity if system.kind == "foundation" else args.podium_intensity
        for name, rec in records.items():
            scale = intensity * uplift_scale(system, rec)
            n_min, tensile = pivot_reaction(system, rec, scale)
            cases.append({"building": label, "base": system.kind, "record": name, "scale": scale,
                          "stories": system.building.stories, "theta_overturning": system.overturning_angle,
                          "rockflex": {"pivot_reaction_min": n_min, "pivot_tensile_at": tensile},
                          "_script": script, "_record": record_files[name], "_system": system, "_rec": rec})
    print(f"{len(cases)} cases set up in {time.perf_counter() - started:.0f} s; side by side ...", flush=True)

    # rockflex and OpenSees' default run, side by side in this process (one case at a time)
    for c in cases:
        resp, timing = side_by_side(c["_system"], c["_rec"], c["_record"], c["scale"], c["_script"],
                                    args.repeat, args.repeat_opensees)
        _, seconds_energy, _ = time_rockflex(c["_system"], c["_rec"], c["scale"], max(1, args.repeat // 2),
                                             energy=True)
        c["rockflex"] |= {"theta_max": resp.theta_max, "roof_displacement_max": resp.roof_displacement_max,
                          "seconds": timing["rockflex_seconds"], "seconds_best": timing["rockflex_best"],
                          "seconds_with_energy": seconds_energy,
                          "seconds_engine": time_engine(c["_system"], c["_rec"], c["scale"], args.repeat),
                          "uplifts": resp.uplifts, "impacts": resp.impacts, "overturned": resp.overturned}
        o = timing["opensees"]
        c["opensees"] = {k: o[k] for k in ("theta_max", "roof_displacement_max", "dt", "steps", "overturned",
                                           "uplifted", "failed", "rescued_steps")}
        c["opensees"] |= {"seconds": timing["opensees_seconds"],
                          "wall_seconds": timing["opensees_wall_seconds"]}
        print(f"  {c['building']:<26} {c['record']}: θ ratio {ratio(c, 'theta_max'):.3f}, "
              f"speed ratio {c['opensees']['seconds'] / c['rockflex']['seconds']:.0f}", flush=True)
    print(f"side by side done in {time.perf_counter() - started:.0f} s; half steps ...", flush=True)

    # the default step's check: half of it (subprocesses, --jobs at a time)
    jobs = {i: (c["_script"], c["_record"], c["scale"], c["opensees"]["dt"]) for i, c in enumerate(cases)}
    order = sorted(jobs, key=lambda i: -cases[i]["opensees"]["seconds"])
    for i, r in pool_map(half_step, {i: jobs[i] for i in order}, args.jobs).items():
        d = cases[i]["opensees"]
        cases[i]["opensees_half_step"] = r
        d["half_step_change"] = r["theta_max"] / d["theta_max"] - 1.0
        d["half_step_roof_change"] = r["roof_displacement_max"] / d["roof_displacement_max"] - 1.0
    print(f"half steps done in {time.perf_counter() - started:.0f} s", flush=True)

    # where OpenSees and rockflex differ by more than their target: when do the histories part?
    outliers = [i for i, c in enumerate(cases) if abs(ratio(c, "theta_max") - 1) > AGREEMENT[c["base"]]]
    parted = pool_map(lambda i: divergence(cases[i]), {i: (i,) for i in outliers}, args.jobs)
    for i, d in parted.items():
        cases[i]["divergence"] = {k: v for k, v in d.items() if not k.startswith("_")}
    worst = max(range(len(cases)), key=lambda i: abs(ratio(cases[i], "theta_max") - 1))
    worst_png = out_png.with_name(out_png.stem + "-worst" + out_png.suffix)
    worst_case_figure(cases[worst], parted.get(worst) or divergence(cases[worst]), worst_png)
    print(f"divergence checks done in {time.perf_counter() - started:.0f} s", flush=True)

    studies = {}
    if not (args.quick or args.no_studies):
        studies = run_studies(folder, records, args.jobs, args.intensity)
        print(f"studies done in {time.perf_counter() - started:.0f} s", flush=True)

    for c in cases:
        for k in ("_script", "_record", "_system", "_rec"):
            c.pop(k)
    summary = summarize(cases)
    report(cases, summary, studies)
    figure(cases, out_png)
    doc = {"cases": cases, "summary": summary, "studies": studies,
           "settings": {"records": names, "intensity": args.intensity,
                        "podium_intensity": args.podium_intensity, "repeat": args.repeat,
                        "repeat_opensees": args.repeat_opensees, "tolerance_studies": TOLERANCE,
                        "jobs": args.jobs, "openseespy": _openseespy_version(), "cpus": os.cpu_count(),
                        "wall_seconds": time.perf_counter() - started}}
    out_json.write_text(json.dumps(doc, indent=1, default=float))
    print(f"figures: {out_png}, {worst_png}   numbers: {out_json}   "
          f"total {time.perf_counter() - started:.0f} s")


def _openseespy_version():
    try:
        from importlib.metadata import version
        return version("openseespy")
    except Exception:                               # pragma: no cover
        return None


STUDY_VARIANTS = {
    "contact_ratio=5": {"contact_ratio": 5.0},
    "contact_ratio=10": {"contact_ratio": 10.0},
    "contact_ratio=20 (default)": {},
    "contact_ratio=40": {"contact_ratio": 40.0},
    "contact_ratio=80": {"contact_ratio": 80.0},
    "elastic contact (contact_damping=0)": {"contact_damping": 0.0},
    "contact_damping=0.3": {"contact_damping": 0.3},
    "gravity=p-delta": {"gravity": "p-delta"},
    "damping=modal (OpenSees modalDamping)": {"damping": "modal"},
}


def run_studies(folder: Path, records: dict, workers: int, intensity: float) -> dict:
    """One building (10-story shear, h*_1/B = 6), two records, the export's options
    varied one at a time, each halved from its default step until converged; and the
    free-rocking loss per impact, foundation and podium."""
    label, data = "shear 10st h/B=6", building_dict("shear", 10, 6.0)
    system = rf.system_from_dict(data)
    names = ["FF01a", "FF14a"]
    scripts = {v: export_opensees(system, folder / f"study-{i}.py", **o)
               for i, (v, o) in enumerate(STUDY_VARIANTS.items())}
    cases, jobs = {}, {}
    for name in names:
        rec = records.get(name) or cut_record(name)
        rfile = write_record(rec, folder / f"study-{name}.txt")
        scale = intensity * uplift_scale(system, rec)
        resp = rf.simulate(system, rec, model="full", scale=scale, series=False)
        cases[name] = {"scale": scale, "rockflex": {"theta_max": resp.theta_max,
                                                     "roof_displacement_max": resp.roof_displacement_max,
                                                     "impacts": resp.impacts}}
        for v, sc in scripts.items():
            jobs[(name, v)] = (sc, rfile, scale)
    res = pool_map(converge, jobs, workers)
    for (name, v), r in res.items():
        cases[name][v] = r
    return {"building": label, "variants": STUDY_VARIANTS, "cases": cases,
            "free_rocking": free_rocking(folder, workers),
            "podium_free_rocking": podium_free_rocking(folder, workers)}


def summarize(cases) -> dict:
    out = {}
    for base in ("foundation", "podium"):
        sel = [c for c in cases if c["base"] == base]
        if not sel:
            continue
        th = np.array([ratio(c, "theta_max") for c in sel])
        roof = np.array([ratio(c, "roof_displacement_max") for c in sel])
        half = np.array([abs(c["opensees"]["half_step_change"]) for c in sel])
        speed = np.array([c["opensees"]["seconds"] / c["rockflex"]["seconds"] for c in sel])
        speed_e = np.array([c["opensees"]["seconds"] / c["rockflex"]["seconds_with_energy"] for c in sel])
        speed_g = np.array([c["opensees"]["seconds"] / c["rockflex"]["seconds_engine"] for c in sel])
        dts = np.array([c["opensees"]["dt"] for c in sel])
        target = AGREEMENT[base]
        s = {"cases": len(sel), "target": target, "theta_ratios": th.tolist(),
             "theta_ratio_min": th.min(), "theta_ratio_max": th.max(),
             "theta_ratio_median": float(np.median(th)),
             "theta_within_target": int(np.sum(np.abs(th - 1) <= target)),
             "theta_within_2pct": int(np.sum(np.abs(th - 1) <= 0.02)),
             "theta_within_10pct": int(np.sum(np.abs(th - 1) <= 0.10)),
             "roof_ratio_min": roof.min(), "roof_ratio_max": roof.max(),
             "roof_ratio_median": float(np.median(roof)),
             "half_step_change_max": half.max(), "half_step_change_median": float(np.median(half)),
             "half_step_within_1pct": int(np.sum(half < 0.01)),
             "dt_min": dts.min(), "dt_max": dts.max(),
             "overturned_rockflex": int(sum(c["rockflex"]["overturned"] for c in sel)),
             "overturned_opensees": int(sum(c["opensees"]["overturned"] for c in sel)),
             "speedup_min": speed.min(), "speedup_median": float(np.median(speed)),
             "speedup_max": speed.max(),
             "speedup_with_energy_median": float(np.median(speed_e)),
             "speedup_engine_median": float(np.median(speed_g))}
        if base == "foundation":
            tensile = np.array([c["rockflex"]["pivot_tensile_at"] is not None for c in sel])
            s |= {"pivot_tensile_cases": int(tensile.sum()),
                  "theta_within_2pct_compressive_pivot": int(np.sum((np.abs(th - 1) <= 0.02) & ~tensile)),
                  "theta_worst_compressive_pivot": (float(np.max(np.abs(th[~tensile] - 1)))
                                                    if (~tensile).any() else None)}
        out[base] = s
    return out


def report(cases, summary, studies):
    head = (f"{'building':<26} {'rec':<6} {'scale':>6} {'θ rockflex':>10} {'θ OpenSees':>10} {'ratio':>6} "
            f"{'roof rf':>8} {'ratio':>6} {'dt OS':>8} {'dt/2 Δθ':>8} {'t rf ms':>8} {'t OS s':>7} "
            f"{'speed':>6} {'impacts':>7} {'N_min':>6}")
    print(head)
    print("-" * len(head))
    for c in cases:
        r, d = c["rockflex"], c["opensees"]
        flag = "  (overturned)" if r["overturned"] or d["overturned"] else ""
        print(f"{c['building']:<26} {c['record']:<6} {c['scale']:6.2f} {r['theta_max']:10.3e} "
              f"{d['theta_max']:10.3e} {ratio(c, 'theta_max'):6.3f} {r['roof_displacement_max']:8.4f} "
              f"{ratio(c, 'roof_displacement_max'):6.3f} {d['dt']:8.2e} {100 * d['half_step_change']:+7.2f}% "
              f"{1e3 * r['seconds']:8.2f} {d['seconds']:7.2f} {d['seconds'] / r['seconds']:6.0f} "
              f"{r['impacts']:7d} "
              + (f"{r['pivot_reaction_min']:6.2f}" if r["pivot_reaction_min"] is not None else f"{'':6}")
              + flag)
    for base, s in summary.items():
        print(f"{base} ({s['cases']} cases), OpenSees at its default step: θ ratio "
              f"{s['theta_ratio_min']:.3f}–{s['theta_ratio_max']:.3f} (median {s['theta_ratio_median']:.3f}; "
              f"{s['theta_within_2pct']} within 2 %, {s['theta_within_10pct']} within 10 %); roof ratio "
              f"{s['roof_ratio_min']:.3f}–{s['roof_ratio_max']:.3f} (median {s['roof_ratio_median']:.3f}); "
              f"default step {s['dt_min']:.2e}–{s['dt_max']:.2e} s, halving it changes θ_max by at most "
              f"{100 * s['half_step_change_max']:.2f} % ({s['half_step_within_1pct']} cases < 1 %); "
              f"speed ratio OpenSees/rockflex {s['speedup_min']:.0f}–{s['speedup_max']:.0f} "
              f"(median {s['speedup_median']:.0f}; with rockflex's energy balance "
              f"{s['speedup_with_energy_median']:.0f}; "
              f"rockflex's engine alone {s['speedup_engine_median']:.0f})")
        if base == "foundation" and s["theta_worst_compressive_pivot"] is not None:
            print(f"    {s['pivot_tensile_cases']} cases where rockflex's pivot reaction turns tensile "
                  f"(N_min < 0); worst with N > 0: {s['theta_worst_compressive_pivot']:.3f}")
    parted = [c for c in cases if "divergence" in c]
    if parted:
        print("\nCases beyond their target: where θ(t) of the two programs part (by 5 % of θ_max)")
        for c in parted:
            d = c["divergence"]
            if d.get("time") is None:
                print(f"  {c['building']}, {c['record']}: never by 5 %")
                continue
            line = (f"  {c['building']}, {c['record']}: at t = {d['time']:.3f} s, "
                    f"after {d['impacts_before']} impacts")
            if c["rockflex"]["pivot_tensile_at"] is not None:
                line += (f"; rockflex's pivot reaction tensile from "
                         f"t = {c['rockflex']['pivot_tensile_at']:.3f} s "
                         f"(min N/m_t g = {c['rockflex']['pivot_reaction_min']:.2f})")
            if d.get("last_impact") is not None:
                line += f"; {1e3 * d['after_impact']:.0f} ms after the impact at {d['last_impact']:.3f} s"
                if d.get("reuplift_after") is not None:
                    line += f" (uplift again {1e3 * d['reuplift_after']:.0f} ms after it)"
            print(line)
    if studies:
        print(f"\nStudies on {studies['building']} (θ_max and roof ratio OpenSees/rockflex; converged dt):")
        names = list(studies["cases"])
        print(f"{'variant':<40} " + " ".join(f"{n + ' θ':>9} {'roof':>6} {'dt':>8}" for n in names))
        for v in studies["variants"]:
            cells = []
            for n in names:
                c = studies["cases"][n]
                cells.append(f"{c[v]['theta_max'] / c['rockflex']['theta_max']:9.3f} "
                             f"{c[v]['roof_displacement_max'] / c['rockflex']['roof_displacement_max']:6.3f} "
                             f"{c[v]['dt']:8.1e}")
            print(f"{v:<40} " + " ".join(cells))
        fr = studies["free_rocking"]
        print(f"\nFree rocking after a pulse ({fr['system']}, "
              f"m_t B²/I_θ = {fr['vertical_energy_fraction']:.3f}): "
              "successive peaks of |θ| [rad] at [s]; mean ratio of successive peaks")
        for k in ("rockflex", "elastic", "damped"):
            peaks = fr[k]["theta_peaks"]
            r = fr[k]["decay_per_half_cycle"]
            print(f"  {k:<9} {r if r is None else round(r, 4)}  "
                  + "  ".join(f"{p[1]:.2e}@{p[0]:.2f}" for p in peaks))
        fp = studies["podium_free_rocking"]
        print(f"\nPodium free rocking ({fp['system']}, r = {fp['restitution']:.4f}): effective restitution "
              "from successive peaks")
        for k, v in fp.items():
            if isinstance(v, dict) and "r_eff" in v:
                print(f"  {k:<14} r_eff = {v['r_eff'] if v['r_eff'] is None else round(v['r_eff'], 4)}  "
                      + "  ".join(f"{p[1]:.2e}@{p[0]:.2f}" for p in v["theta_peaks"][:8]))


def figure(cases, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    for ax, key, label in ((axes[0], "theta_max", "θ_max [rad]"), (axes[1], "roof_displacement_max",
                                                                      "roof displacement max [m]")):
        x_all = []
        for base, color in (("foundation", "C0"), ("podium", "C2")):
            for kind, fill in (("shear", True), ("flexural", False)):
                sel = [c for c in cases if c["base"] == base and c["building"].startswith(kind)]
                if not sel:
                    continue
                x = [c["rockflex"][key] for c in sel]
                y = [c["opensees"][key] for c in sel]
                x_all += x + y
                ax.scatter(x, y, marker="o" if base == "foundation" else "s",
                           facecolors=color if fill else "none", edgecolors=color, s=30,
                           label=f"{kind} on a {base}")
        lo, hi = min(x_all) / 1.5, max(x_all) * 1.5
        grid = np.array([lo, hi])
        ax.plot(grid, grid, "k-", lw=0.8)
        ax.fill_between(grid, grid * 0.9, grid * 1.1, color="0.9", zorder=0, label="±10 %")
        ax.fill_between(grid, grid * 0.98, grid * 1.02, color="0.75", zorder=0, label="±2 %")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ax.set_xlabel(f"rockflex full model: {label}")
        ax.set_ylabel(f"OpenSees, its default step: {label}")
        ax.grid(True, which="both", lw=0.3)
    axes[0].legend(fontsize=7, loc="upper left")
    fig.suptitle("rockflex vs OpenSeesPy: buildings on rocking foundations and podiums, "
                 "FEMA P695 far-field records")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
