"""Paper §5 — how well the 2DOF surrogate tracks the full model (Figs 9 and 10) — and the
same study over every component of the FEMA P695 far-field and near-field suites.

A hundred random shear buildings (stories uniform in 5–15, aspect ratio uniform in 5–10,
T_1 uniform in 0.4–2 s; a fixed, printed seed) on a foundation (aspect ratio ``h*_1/B``)
and on a podium of story-high columns (aspect ratio ``H/B``, γ = 10, cap beam of one
floor mass). The foundation runs the record unscaled, the podium scaled by 0.2 (as the
paper does with Northridge). For each building the full model and the 2DOF surrogate
give ``u_max`` (peak roof displacement) and ``θ_max``.

The coefficient of determination is taken about the 1:1 line (the surrogate as a
predictor of the full model): ``R² = 1 − Σ(y − x)² / Σ(x − x̄)²`` over the buildings
that overturned in neither model; overturned cases are counted and drawn, not dropped
silently. The squared Pearson correlation is reported beside it.
"""
from __future__ import annotations

import functools
import multiprocessing
from pathlib import Path

import numpy as np

from ..io.records import Record
from ..studies.executors import get_executor

SEED = 20260511
"""Seed of the random buildings (printed in the report)."""
FOUNDATION_SCALE = 1.0
PODIUM_SCALE = 0.2
STORY_HEIGHT = 3.0
STORY_MASS = 1.0e5
DAMPING = 0.05
PAPER_R2 = {"foundation": {"u_max": 0.95, "theta_max": 0.999}, "podium": {"u_max": 0.86, "theta_max": 0.82}}
BASES = ("foundation", "podium")
QUANTITIES = ("u_max", "theta_max")


def random_buildings(n: int, seed: int = SEED) -> dict[str, np.ndarray]:
    """The random building parameters: stories, aspect_ratio, period (arrays of n)."""
    rng = np.random.default_rng(seed)
    return {"stories": rng.integers(5, 16, n), "aspect_ratio": rng.uniform(5.0, 10.0, n),
            "period": rng.uniform(0.4, 2.0, n)}


def _systems(params: dict[str, np.ndarray]):
    from ..io.systems import system_from_dict
    out = {b: [] for b in BASES}
    for N, ar, T in zip(params["stories"], params["aspect_ratio"], params["period"]):
        building = {"kind": "shear", "stories": int(N), "period": float(T), "story_height": STORY_HEIGHT,
                    "story_mass": STORY_MASS, "damping": DAMPING}
        out["foundation"].append(system_from_dict(
            {"building": building, "base": {"kind": "foundation", "aspect_ratio": float(ar)}}))
        out["podium"].append(system_from_dict(
            {"building": building, "base": {"kind": "podium", "column_half_height": STORY_HEIGHT / 2,
                                            "aspect_ratio": float(ar), "gamma": 10.0}}))
    return out


class _Buildings:
    """The random buildings, shared by every task: their hybrid systems (both bases, full
    model and 2DOF surrogate) are built once in each process that runs tasks."""

    def __init__(self, params: dict[str, np.ndarray]):
        self.params = params

    @functools.cached_property
    def hybrid(self) -> dict:
        from ..model.hybrid import HybridSystem
        systems = _systems(self.params)
        return {b: [(HybridSystem(s, s.building.stories), HybridSystem(s, 1)) for s in systems[b]]
                for b in BASES}


def _run_record(buildings: _Buildings, args):
    """All buildings, both bases, both models, for one record: arrays (base, model, building)."""
    time, accel = args
    from ..simulate import run_hybrid
    n = len(buildings.hybrid["foundation"])
    out = {q: np.zeros((2, 2, n)) for q in ("u_max", "theta_max", "overturned")}
    for ib, base in enumerate(BASES):
        scale = FOUNDATION_SCALE if base == "foundation" else PODIUM_SCALE
        rec = Record(time, accel * scale)
        for j, pair in enumerate(buildings.hybrid[base]):
            for im, hs in enumerate(pair):
                r = run_hybrid(hs, rec, series=False, energy=False)
                out["u_max"][ib, im, j] = r.roof_displacement_max
                out["theta_max"][ib, im, j] = r.theta_max
                out["overturned"][ib, im, j] = r.overturned
    return out


def run_study(params, records: list[Record], *, workers: int | None = None, progress=None):
    """Run every record; returns arrays (record, base, model[full, surrogate], building).
    ``workers``: local processes (default: every core this process may use; one record or
    one worker runs in this process), the executors of :mod:`rockflex.studies.executors`."""
    tasks = [(np.asarray(r.time), np.asarray(r.acceleration)) for r in records]
    results = []
    # the platform's default start method, as §5 always used — on Linux fork, even while
    # the paper's progress bar runs its thread: the workers only compute, and they inherit
    # the engine compiled by the Northridge run (forkserver workers would import and load
    # it again, ~8 s of a quick run)
    backend = get_executor(workers=workers, tasks=len(tasks), start_method=multiprocessing.get_start_method())
    with backend.open(_Buildings(params), len(tasks)) as session:
        for _, res in session.results(_run_record, tasks, ordered=True):
            results.append(res)
            if progress:
                progress()
    return {q: np.stack([r[q] for r in results]) for q in ("u_max", "theta_max", "overturned")}


def r_squared(x: np.ndarray, y: np.ndarray) -> float:
    """R² of y as a predictor of x about the 1:1 line."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 2:
        return float("nan")
    ss_tot = np.sum((x - x.mean()) ** 2)
    return float(1.0 - np.sum((y - x) ** 2) / ss_tot) if ss_tot > 0 else float("nan")


def pearson_r2(x, y) -> float:
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 2 or np.std(x) == 0 or np.std(y) == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1] ** 2)


def agreement(res: dict, irec: int) -> dict:
    """R², Pearson r² and overturning confusion counts of one record, per base."""
    out = {}
    for ib, base in enumerate(BASES):
        ov_full = res["overturned"][irec, ib, 0].astype(bool)
        ov_sur = res["overturned"][irec, ib, 1].astype(bool)
        keep = ~ov_full & ~ov_sur
        d = {"n": int(keep.sum()),
             "confusion": {"both": int((ov_full & ov_sur).sum()), "full_only": int((ov_full & ~ov_sur).sum()),
                           "surrogate_only": int((~ov_full & ov_sur).sum()),
                           "neither": int((~ov_full & ~ov_sur).sum())}}
        for q in QUANTITIES:
            x = res[q][irec, ib, 0][keep]
            y = res[q][irec, ib, 1][keep]
            d[q] = {"r2": r_squared(x, y), "pearson_r2": pearson_r2(x, y)}
        out[base] = d
    return out


# ---- figures (drawn by rockflex.plotting.surrogate) ----------------------------------

def scatter_figure(res, irec, base, path: Path, title: str):
    """Full model vs 2DOF surrogate, u_max and θ_max, 1:1 line, R², overturned marked."""
    from ..plotting.surrogate import plot_surrogate_scatter
    ib = BASES.index(base)
    agr = agreement(res, irec)[base]
    plot_surrogate_scatter({q: (res[q][irec, ib, 0], res[q][irec, ib, 1]) for q in QUANTITIES},
                           (res["overturned"][irec, ib, 0], res["overturned"][irec, ib, 1]),
                           {q: agr[q]["r2"] for q in QUANTITIES}, PAPER_R2[base], path, title)


def suite_figure(per_record: list[dict], path: Path):
    """Distribution of R² per record (θ_max and u_max, both systems)."""
    from ..plotting.surrogate import plot_suite_r2
    r2 = {base: {q: [a[base][q]["r2"] for a in per_record] for q in QUANTITIES} for base in BASES}
    plot_suite_r2(r2, PAPER_R2, {"foundation": FOUNDATION_SCALE, "podium": PODIUM_SCALE}, path)


# ---- the section --------------------------------------------------------------------

def run(out_dir: Path, *, quick: bool, records: dict, progress=None, suite: list[Record] | None = None,
        workers: int | None = None) -> dict:
    """§5 on Northridge, then beyond the paper on the FEMA P695 suites (``suite``)."""
    out_dir = Path(out_dir)
    n = 20 if quick else 100
    params = random_buildings(n)
    northridge = records["northridge"]
    res = run_study(params, [northridge], workers=1 if quick else workers, progress=progress)
    agr = agreement(res, 0)
    figures, tables, notes = [], [], []
    for base, fig_no in (("foundation", 9), ("podium", 10)):
        path = out_dir / f"fig{fig_no}_{base}_surrogate_accuracy.png"
        scale = FOUNDATION_SCALE if base == "foundation" else PODIUM_SCALE
        scatter_figure(res, 0, base, path, f"Fig {fig_no}: {n} random shear buildings on a {base}, "
                                           f"{northridge.name or 'Northridge'} × {scale:g}")
        figures.append({"path": path, "caption": f"Fig {fig_no} — full model vs 2DOF surrogate, {n} random "
                                                 f"buildings on a {base} (seed {SEED})."})
    tables.append({"title": f"§5: R² of the 2DOF surrogate on {n} random buildings (seed {SEED})",
                   "markdown": _northridge_table(res, agr)})
    results = {"seed": SEED, "buildings": {k: v.tolist() for k, v in params.items()},
               "northridge": {"agreement": agr,
                              "u_max": res["u_max"][0].tolist(), "theta_max": res["theta_max"][0].tolist(),
                              "overturned": res["overturned"][0].astype(bool).tolist()}}
    if suite:
        sres = run_study(params, suite, workers=workers, progress=progress)
        per = [agreement(sres, i) for i in range(len(suite))]
        path = out_dir / "suite_r2.png"
        suite_figure(per, path)
        figures.append({"path": path, "caption": f"Beyond the paper — R² of the 2DOF surrogate for each of "
                                                 f"{len(suite)} FEMA P695 components ({n} buildings each)."})
        stats, stats_table = _r2_stats(per)
        conf, conf_table = _confusion(per)
        tables.append({"title": "Beyond the paper: R² per record over the FEMA P695 suites",
                       "markdown": stats_table})
        tables.append({"title": "Beyond the paper: does the 2DOF surrogate get overturning right? "
                                "(building × record cases)", "markdown": conf_table})
        results["suite"] = {"records": [r.name for r in suite], "per_record": per, "r2_stats": stats,
                            "confusion": conf, "worst_theta_records": _worst_theta(per, suite)}
        notes.append(_trust_statement(stats, conf))
    return {"results": results, "figures": figures, "tables": tables, "notes": notes}


def _northridge_table(res: dict, agr: dict) -> str:
    rows = ["| system | quantity | R² (ours, about 1:1) | Pearson r² (ours) | R² (paper) | buildings | "
            "overturned full / 2DOF |",
            "|---|---|---|---|---|---|---|"]
    for ib, base in enumerate(BASES):
        ovf, ovs = int(res["overturned"][0, ib, 0].sum()), int(res["overturned"][0, ib, 1].sum())
        for q in QUANTITIES:
            rows.append(f"| {base} | {q} | {agr[base][q]['r2']:.3f} | {agr[base][q]['pearson_r2']:.3f} | "
                        f"{PAPER_R2[base][q]} | {agr[base]['n']} | {ovf} / {ovs} |")
    return "\n".join(rows)


def _r2_stats(per: list[dict]) -> tuple[dict, str]:
    """Median, 10th percentile, minimum and count below 0.8 of the R² per record; the table."""
    rows = ["| system | quantity | median R² | 10th percentile | min | records with R² < 0.8 |",
            "|---|---|---|---|---|---|"]
    stats = {}
    for base in BASES:
        stats[base] = {}
        for q in QUANTITIES:
            v = np.array([a[base][q]["r2"] for a in per], float)
            v = v[np.isfinite(v)]
            st = {"median": float(np.median(v)), "p10": float(np.percentile(v, 10)),
                  "min": float(v.min()), "below_0.8": int((v < 0.8).sum()), "records": int(v.size)}
            stats[base][q] = st
            rows.append(f"| {base} | {q} | {st['median']:.3f} | {st['p10']:.3f} | {st['min']:.3f} | "
                        f"{st['below_0.8']} of {st['records']} |")
    return stats, "\n".join(rows)


def _confusion(per: list[dict]) -> tuple[dict, str]:
    """Overturning calls of the surrogate against the full model, summed over records; the table."""
    rows = ["| system | both overturn | only full overturns (surrogate misses) | "
            "only 2DOF overturns (false alarm) | neither | agreement |", "|---|---|---|---|---|---|"]
    conf = {}
    for base in BASES:
        c = {k: sum(a[base]["confusion"][k] for a in per)
             for k in ("both", "full_only", "surrogate_only", "neither")}
        conf[base] = c
        total = sum(c.values())
        rows.append(f"| {base} | {c['both']} | {c['full_only']} | {c['surrogate_only']} | "
                    f"{c['neither']} | {(c['both'] + c['neither']) / total:.1%} |")
    return conf, "\n".join(rows)


def _worst_theta(per: list[dict], suite: list[Record]) -> dict:
    """The three records of lowest θ_max R² (no R² counts as lowest), per base."""
    def r2(i, base):
        v = per[i][base]["theta_max"]["r2"]
        return v if np.isfinite(v) else -np.inf
    worst = {base: sorted(range(len(suite)), key=lambda i: r2(i, base))[:3] for base in BASES}
    return {b: [suite[i].name for i in w] for b, w in worst.items()}


def _trust_statement(stats, conf) -> str:
    parts = []
    for base in BASES:
        th, u = stats[base]["theta_max"], stats[base]["u_max"]
        c = conf[base]
        total = sum(c.values())
        parts.append(
            f"On a {base}, the 2DOF surrogate's θ_max has a median R² of {th['median']:.2f} across records "
            f"({th['below_0.8']} of {th['records']} records below 0.8) and its roof displacement "
            f"{u['median']:.2f} ({u['below_0.8']} below 0.8); it calls overturning the same way as the "
            f"full model in {(c['both'] + c['neither']) / total:.1%} of cases, missing {c['full_only']} "
            f"overturnings and raising {c['surrogate_only']} false alarms.")
    parts.append("Where the podium barely rocks (records scaled by 0.2 leave many buildings near the "
                 "uplift threshold, and records under which no building rocks give no R² at all), the "
                 "2DOF's θ_max error is of the size of θ_max itself and its R² is low; its roof "
                 "displacement stays reliable. In short: trust the 2DOF surrogate for θ_max and u_max on a "
                 "foundation and for u_max on a podium; check θ_max on a podium with the full model when "
                 "rocking is marginal.")
    return " ".join(parts)
