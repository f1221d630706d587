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
    backend = get_executor(workers=workers, tasks=len(tasks))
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


# ---- figures ----------------------------------------------------------------------

def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def scatter_figure(res, irec, base, path: Path, title: str):
    """Full model vs 2DOF surrogate, u_max and θ_max, 1:1 line, R², overturned marked."""
    plt = _plt()
    ib = BASES.index(base)
    ov_f = res["overturned"][irec, ib, 0].astype(bool)
    ov_s = res["overturned"][irec, ib, 1].astype(bool)
    keep = ~ov_f & ~ov_s
    agr = agreement(res, irec)[base]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), constrained_layout=True)
    for ax, q, unit, fac in ((axes[0], "u_max", "mm", 1e3), (axes[1], "theta_max", "mrad", 1e3)):
        x, y = res[q][irec, ib, 0] * fac, res[q][irec, ib, 1] * fac
        ax.scatter(x[keep], y[keep], s=16, color="C0", label=f"{keep.sum()} buildings")
        if (~keep).any():
            ax.scatter(x[~keep], y[~keep], s=30, marker="x", color="C3",
                       label=f"overturned: full {ov_f.sum()}, 2DOF {ov_s.sum()} (excluded from R²)")
        hi = max(np.max(x), np.max(y)) * 1.05 if x.size else 1.0
        ax.plot([0, hi], [0, hi], color="k", lw=0.8, label="1:1")
        ax.set_xlim(0, hi)
        ax.set_ylim(0, hi)
        ax.set_aspect("equal")
        name = "u_max (roof)" if q == "u_max" else "θ_max"
        ax.set_xlabel(f"full model {name} [{unit}]")
        ax.set_ylabel(f"2DOF surrogate {name} [{unit}]")
        ax.set_title(f"{name}: R² = {agr[q]['r2']:.3f} (paper {PAPER_R2[base][q]})", fontsize=10)
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=11)
    fig.savefig(path, dpi=150)
    fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)


def suite_figure(per_record: list[dict], path: Path):
    """Distribution of R² per record (θ_max and u_max, both systems)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True, sharey=True)
    for ax, base in zip(axes, BASES):
        data, labels = [], []
        for q in QUANTITIES:
            v = np.array([a[base][q]["r2"] for a in per_record], float)
            data.append(v[np.isfinite(v)])
            labels.append("u_max" if q == "u_max" else "θ_max")
        ax.boxplot(data, showfliers=True)
        ax.set_xticks([1, 2], labels)
        for i, v in enumerate(data, start=1):
            ax.scatter(np.full(v.size, i) + np.random.default_rng(0).uniform(-0.12, 0.12, v.size), v, s=8,
                       alpha=0.5, color="C0")
        for q_i, q in enumerate(QUANTITIES, start=1):
            ax.scatter([q_i], [PAPER_R2[base][q]], marker="*", s=120, color="C3", zorder=5,
                       label="paper (Northridge)" if q_i == 1 else None)
        ax.axhline(0.8, color="grey", lw=0.8, ls="--")
        ax.set_title(f"{base} ({'×%g' % (FOUNDATION_SCALE if base == 'foundation' else PODIUM_SCALE)} records)")
        ax.set_ylabel("R² of the 2DOF surrogate, per record")
        ax.set_ylim(min(0.0, *(np.min(d) for d in data if d.size)) - 0.02, 1.02)
        ax.legend(fontsize=8, loc="lower left")
        ax.grid(alpha=0.3)
    fig.suptitle("FEMA P695 far-field + near-field components: surrogate R² per record", fontsize=11)
    fig.savefig(path, dpi=150)
    fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)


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
    rows = ["| system | quantity | R² (ours, about 1:1) | Pearson r² (ours) | R² (paper) | buildings | overturned full / 2DOF |",
            "|---|---|---|---|---|---|---|"]
    for base in BASES:
        ib = BASES.index(base)
        ovf, ovs = int(res["overturned"][0, ib, 0].sum()), int(res["overturned"][0, ib, 1].sum())
        for q in QUANTITIES:
            rows.append(f"| {base} | {q} | {agr[base][q]['r2']:.3f} | {agr[base][q]['pearson_r2']:.3f} | "
                        f"{PAPER_R2[base][q]} | {agr[base]['n']} | {ovf} / {ovs} |")
    tables.append({"title": f"§5: R² of the 2DOF surrogate on {n} random buildings (seed {SEED})",
                   "markdown": "\n".join(rows)})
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
        summary_rows = ["| system | quantity | median R² | 10th percentile | min | records with R² < 0.8 |",
                        "|---|---|---|---|---|---|"]
        stats = {}
        for base in BASES:
            stats[base] = {}
            for q in QUANTITIES:
                v = np.array([a[base][q]["r2"] for a in per], float)
                v = v[np.isfinite(v)]
                st = {"median": float(np.median(v)), "p10": float(np.percentile(v, 10)), "min": float(v.min()),
                      "below_0.8": int((v < 0.8).sum()), "records": int(v.size)}
                stats[base][q] = st
                summary_rows.append(f"| {base} | {q} | {st['median']:.3f} | {st['p10']:.3f} | {st['min']:.3f} | "
                                    f"{st['below_0.8']} of {st['records']} |")
        tables.append({"title": "Beyond the paper: R² per record over the FEMA P695 suites",
                       "markdown": "\n".join(summary_rows)})
        conf_rows = ["| system | both overturn | only full overturns (surrogate misses) | "
                     "only 2DOF overturns (false alarm) | neither | agreement |", "|---|---|---|---|---|---|"]
        conf = {}
        for base in BASES:
            c = {k: sum(a[base]["confusion"][k] for a in per) for k in ("both", "full_only", "surrogate_only", "neither")}
            conf[base] = c
            total = sum(c.values())
            conf_rows.append(f"| {base} | {c['both']} | {c['full_only']} | {c['surrogate_only']} | {c['neither']} | "
                             f"{(c['both'] + c['neither']) / total:.1%} |")
        tables.append({"title": "Beyond the paper: does the 2DOF surrogate get overturning right? "
                                "(building × record cases)", "markdown": "\n".join(conf_rows)})
        worst = {base: sorted(range(len(suite)), key=lambda i: per[i][base]["theta_max"]["r2"]
                              if np.isfinite(per[i][base]["theta_max"]["r2"]) else -np.inf)[:3] for base in BASES}
        results["suite"] = {"records": [r.name for r in suite], "per_record": per, "r2_stats": stats,
                            "confusion": conf,
                            "worst_theta_records": {b: [suite[i].name for i in w] for b, w in worst.items()}}
        notes.append(_trust_statement(stats, conf))
    return {"results": results, "figures": figures, "tables": tables, "notes": notes}


def _trust_statement(stats, conf) -> str:
    parts = []
    for base in BASES:
        th, u = stats[base]["theta_max"], stats[base]["u_max"]
        c = conf[base]
        total = sum(c.values())
        parts.append(
            f"On a {base}, the 2DOF surrogate's θ_max has a median R² of {th['median']:.2f} across records "
            f"({th['below_0.8']} of {th['records']} records below 0.8) and its roof displacement "
            f"{u['median']:.2f} ({u['below_0.8']} below 0.8); it calls overturning the same way as the full "
            f"model in {(c['both'] + c['neither']) / total:.1%} of cases, missing {c['full_only']} overturnings "
            f"and raising {c['surrogate_only']} false alarms.")
    parts.append("Where the podium barely rocks (records scaled by 0.2 leave many buildings near the "
                 "uplift threshold, and records under which no building rocks give no R² at all), the "
                 "2DOF's θ_max error is of the size of θ_max itself and its R² is low; its roof displacement "
                 "stays reliable. In short: trust the 2DOF surrogate for θ_max and u_max on a foundation and "
                 "for u_max on a podium; check θ_max on a podium with the full model when rocking is marginal.")
    return " ".join(parts)
