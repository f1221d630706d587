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

R² is a poor guide where rocking is marginal: a record under which the buildings barely
uplift gives a tiny Σ(x − x̄)², and one building whose 2DOF rocks to 1e-3 θ_ov while its
full model only grazes (3e-6 θ_ov) makes R² −44 635 (FEMA P695 NF08a, podium,
``--quick``). Beside it, per
(building, record) run, the ratio ``θ_max,2DOF / θ_max,full`` over the runs that rock
(``θ_max,full > THETA_FLOOR · θ_ov``, neither model overturned) and ``u_max,2DOF /
u_max,full`` over every run that overturned in neither model: their median, 10–90 %
band and the fraction within ±10 % (``|ratio − 1| ≤ 0.1``), per record and pooled over
the suites, with the runs that rock in one model only counted beside them
(:func:`peak_ratios`, :func:`ratio_summary`).

The podium's ``gamma`` input is the cap over the columns, ``m_b/(N_c m_c)``; the γ that
governs the Makris–Vassiliou frame (frequency ``p̂² = p²(1 + 2γ)/(1 + 3γ)``,
restitution) is the whole mass the columns carry — cap and superstructure — over the
columns, ``(m_b + ιᵀm_sι)/(N_c m_c)`` (:func:`governing_gamma`, :func:`podium_gamma`).
"""
from __future__ import annotations

import functools
import multiprocessing
from pathlib import Path

import numpy as np

from ..constants import G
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
THETA_FLOOR = 1e-3
"""A run rocks when ``θ_max > THETA_FLOOR · θ_ov`` (θ_ov of its building; about
0.1–0.2 mrad here). Below it an uplift only grazes: the podium's full model reaches 3e-6 θ_ov under
NF08a (the record of R² = −44 635), a 2DOF 1e-11 θ_ov under NF15a; a ratio of two such
grazes is noise. A choice, not a measurement: rocking that shows in Figs 9–10 starts near
1e-2 θ_ov, and the few runs between the floor and that are kept (they are marginal
rocking, which is what the metric is for)."""
WITHIN = 0.10
"""A ratio is "within 10 %" when ``|ratio − 1| ≤ WITHIN``."""
TRUST_FRACTION = 0.8
"""The report's reading of the ratio: a reduced model passes for a quantity when at least
this fraction of the runs counted is within ±WITHIN (a bar, chosen, not measured)."""


def random_buildings(n: int, seed: int = SEED) -> dict[str, np.ndarray]:
    """The random building parameters: stories, aspect_ratio, period (arrays of n)."""
    rng = np.random.default_rng(seed)
    return {"stories": rng.integers(5, 16, n), "aspect_ratio": rng.uniform(5.0, 10.0, n),
            "period": rng.uniform(0.4, 2.0, n)}


def random_systems(params: dict[str, np.ndarray]) -> dict:
    """The random buildings on both bases: {base: [system, …]} (the same order as ``params``)."""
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
        systems = random_systems(self.params)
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
                r = run_hybrid(hs, rec, series=False, energy=False, warn=False)
                out["u_max"][ib, im, j] = r.roof_displacement_max
                out["theta_max"][ib, im, j] = r.theta_max
                out["overturned"][ib, im, j] = r.overturned
    return out


def run_study(params, records: list[Record], *, workers: int | None = None, progress=None):
    """Run every record; returns arrays (record, base, model[full, surrogate], building).
    ``workers``: local processes (default: every core this process may use; one record or
    one worker runs in this process), the executors of :mod:`rockflex.studies.executors`."""
    return run_records(_Buildings(params), _run_record, records, ("u_max", "theta_max", "overturned"),
                       workers=workers, progress=progress)


def run_records(context, run_record, records: list[Record], quantities, *, workers: int | None = None,
                progress=None) -> dict:
    """``run_record(context, (time, accel))`` for every record on the executors of
    :mod:`rockflex.studies.executors` (§5 and §6); the ``quantities`` of its results
    stacked on a leading record axis."""
    tasks = [(np.asarray(r.time), np.asarray(r.acceleration)) for r in records]
    results = []
    # the platform's default start method, as §5 always used — on Linux fork, even while
    # the paper's progress bar runs its thread: the workers only compute, and they inherit
    # the engine compiled by the Northridge run (forkserver workers would import and load
    # it again, ~8 s of a quick run)
    backend = get_executor(workers=workers, tasks=len(tasks), start_method=multiprocessing.get_start_method())
    with backend.open(context, len(tasks)) as session:
        for _, res in session.results(run_record, tasks, ordered=True):
            results.append(res)
            if progress:
                progress()
    return {q: np.stack([r[q] for r in results]) for q in quantities}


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


# ---- the ratio metric ---------------------------------------------------------------

def ratio_summary(ratios) -> dict:
    """Median, 10th and 90th percentiles and the fraction within ±WITHIN of 1 of
    ``ratios`` (reduced/full, dimensionless, any shape; NaN entries are not counted);
    ``n`` the number counted. With none, every statistic is NaN (null in results.json)."""
    r = np.asarray(ratios, float).ravel()
    r = r[np.isfinite(r)]
    if r.size == 0:
        return {"n": 0, "median": float("nan"), "p10": float("nan"), "p90": float("nan"),
                "within_10pct": float("nan")}
    return {"n": int(r.size), "median": float(np.median(r)), "p10": float(np.percentile(r, 10)),
            "p90": float(np.percentile(r, 90)),
            # the 1e-12 keeps a ratio of exactly 1 ± WITHIN inside despite its rounding
            "within_10pct": float(np.mean(np.abs(r - 1.0) <= WITHIN + 1e-12))}


def peak_ratios(res: dict, irecs, theta_ov: dict) -> dict:
    """Per base and quantity, the ratios reduced/full of the runs of records ``irecs``
    that count (1-D, record-major) and the runs that do not, counted.

    θ_max counts over the runs that rock in the full model (``θ_max,full > THETA_FLOOR ·
    θ_ov``) and overturned in neither model; a 2DOF that does not rock there gives a ratio
    near 0 (kept: it is a miss). u_max counts over every run that overturned in neither
    model. Returned per base and quantity: ``ratios`` and ``counts`` {``runs``,
    ``overturned`` (either model), and for θ_max ``rocks_neither``, ``rocks_full_only``
    (in ``ratios``), ``rocks_reduced_only`` (not in ``ratios``: the 2DOF rocks, the full
    model does not — an infinite ratio)}.

    Parameters
    ----------
    res : arrays (record, base, model[full, surrogate], building) from :func:`run_study`
    irecs : record indices to pool (a list; one index for one record)
    theta_ov : {base: (building,) overturning angles θ_ov [rad]}
    """
    irecs = list(irecs)
    out = {}
    for ib, base in enumerate(BASES):
        ov = (res["overturned"][irecs, ib, 0] + res["overturned"][irecs, ib, 1]) > 0
        floor = THETA_FLOOR * np.asarray(theta_ov[base], float)[None, :]
        th_f, th_r = res["theta_max"][irecs, ib, 0], res["theta_max"][irecs, ib, 1]
        rocks_f, rocks_r = (th_f > floor) & ~ov, (th_r > floor) & ~ov
        u_f, u_r = res["u_max"][irecs, ib, 0], res["u_max"][irecs, ib, 1]
        keep_u = ~ov & (u_f > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            out[base] = {
                "theta_max": {"ratios": (th_r / th_f)[rocks_f],
                              "counts": {"runs": int(ov.size), "overturned": int(ov.sum()),
                                         "rocks_neither": int((~rocks_f & ~rocks_r & ~ov).sum()),
                                         "rocks_full_only": int((rocks_f & ~rocks_r).sum()),
                                         "rocks_reduced_only": int((rocks_r & ~rocks_f).sum())}},
                "u_max": {"ratios": (u_r / u_f)[keep_u],
                          "counts": {"runs": int(ov.size), "overturned": int(ov.sum())}}}
    return out


def ratio_metrics(res: dict, irecs, theta_ov: dict) -> dict:
    """:func:`ratio_summary` of :func:`peak_ratios`, with its counts: {base: {quantity: {n,
    median, p10, p90, within_10pct, runs, overturned, …}}} (the JSON of results.json)."""
    pr = peak_ratios(res, irecs, theta_ov)
    return {base: {q: {**ratio_summary(pr[base][q]["ratios"]), **pr[base][q]["counts"]} for q in QUANTITIES}
            for base in BASES}


def overturning_angles(params: dict[str, np.ndarray]) -> dict:
    """θ_ov [rad] of every random building, per base: {base: (building,)}."""
    systems = random_systems(params)
    return {b: np.array([s.overturning_angle for s in systems[b]]) for b in BASES}


# ---- the podium's governing γ -----------------------------------------------------------

def governing_gamma(podium) -> float:
    """The γ of the Makris–Vassiliou rocking frame: the mass the columns carry (cap beam
    and superstructure, rigidly attached) over the total column mass,
    ``(m_b + ιᵀm_sι) / (N_c m_c)`` (inf for massless columns). rockflex's ``gamma`` input
    (``Podium.gamma``) is ``m_b / (N_c m_c)``: it leaves the superstructure out."""
    columns = podium.columns * podium.column_mass
    carried = podium.cap_mass + podium.building.total_mass
    return carried / columns if columns > 0 else float("inf")


def frame_p2(podium, gamma: float) -> float:
    """Makris–Vassiliou ``p̂² = p²(1 + 2γ)/(1 + 3γ)`` [s⁻²] with the linearized column
    ``p² = 3 g H / (4 R²)`` (``3g/(4R)`` times cos α), signed as ``RockingSystem.p2``
    (negative: the unstable rocking mode). Equals ``podium.p2`` for the governing γ."""
    H, R = podium.column_half_height, podium.R
    p2 = 3.0 * G * H / (4.0 * R**2)
    if not np.isfinite(gamma):
        return -p2 * 2.0 / 3.0
    return float(-p2 * (1.0 + 2.0 * gamma) / (1.0 + 3.0 * gamma))


def frame_restitution(podium, gamma: float) -> float:
    """Makris–Vassiliou restitution ``(1 − 1.5 sin²α + 3γ cos 2α)/(1 + 3γ)``. Equals
    ``podium.restitution`` (Eq 21) for the governing γ."""
    a = podium.alpha
    if not np.isfinite(gamma):
        return float(np.cos(2 * a))
    return float((1.0 - 1.5 * np.sin(a) ** 2 + 3.0 * gamma * np.cos(2 * a)) / (1.0 + 3.0 * gamma))


def podium_gamma(podium) -> dict:
    """The podium's γ input and governing γ, the frame's p̂² and restitution from each,
    beside rockflex's own ``p2`` and ``restitution`` (which the governing γ reproduces)."""
    g_in, g_gov = podium.gamma, governing_gamma(podium)
    return {"gamma_input": float(g_in), "gamma_governing": float(g_gov),
            "p2": float(podium.p2), "restitution": float(podium.restitution),
            "p2_frame_governing": frame_p2(podium, g_gov), "p2_frame_input": frame_p2(podium, g_in),
            "restitution_frame_governing": frame_restitution(podium, g_gov),
            "restitution_frame_input": frame_restitution(podium, g_in)}


def gamma_study(params: dict[str, np.ndarray]) -> dict:
    """:func:`podium_gamma` over the random podium buildings (range, median) and of the
    §4 preset (``section4-podium``)."""
    from ..io.systems import preset, system_from_dict
    rows = [podium_gamma(s) for s in random_systems(params)["podium"]]

    def spread(key):
        v = np.array([r[key] for r in rows])
        return {"min": float(v.min()), "median": float(np.median(v)), "max": float(v.max())}

    def worst(a, b):
        return float(max(abs(r[a] / r[b] - 1.0) for r in rows))

    random = {k: spread(k) for k in ("gamma_input", "gamma_governing", "p2", "restitution")}
    for q in ("p2", "restitution"):
        for which in ("governing", "input"):
            random[f"max_rel_diff_{q}_frame_{which}"] = worst(f"{q}_frame_{which}", q)
    return {"random_buildings": random,
            "section4_podium": podium_gamma(system_from_dict(preset("section4-podium")))}


# ---- figures (drawn by rockflex.plotting.surrogate) ----------------------------------

def scatter_figure(res, irec, base, path: Path, title: str):
    """Full model vs 2DOF surrogate, u_max and θ_max, 1:1 line, R², overturned marked."""
    from ..plotting.surrogate import plot_surrogate_scatter
    ib = BASES.index(base)
    agr = agreement(res, irec)[base]
    plot_surrogate_scatter({q: (res[q][irec, ib, 0], res[q][irec, ib, 1]) for q in QUANTITIES},
                           (res["overturned"][irec, ib, 0], res["overturned"][irec, ib, 1]),
                           {q: agr[q]["r2"] for q in QUANTITIES}, PAPER_R2[base], path, title)


def suite_figure(per_record: list[dict], path: Path) -> dict:
    """Distribution of R² per record (θ_max and u_max, both systems), the axis cut at
    ``R2_LOWER``; returns what the cut hides: {"lower_limit", base: {quantity: {"below",
    "min", "no_r2"}}} (``no_r2``: records without an R², nothing rocks or one building)."""
    from ..plotting.surrogate import R2_LOWER, off_scale, plot_suite_r2
    r2 = {base: {q: [a[base][q]["r2"] for a in per_record] for q in QUANTITIES} for base in BASES}
    plot_suite_r2(r2, PAPER_R2, {"foundation": FOUNDATION_SCALE, "podium": PODIUM_SCALE}, path)
    out = {"lower_limit": R2_LOWER}
    for base in BASES:
        out[base] = {}
        for q in QUANTITIES:
            c = off_scale(r2[base][q], R2_LOWER)
            out[base][q] = {"below": c["below"], "min": c["min"], "no_r2": c["missing"]}
    return out


def ratio_figure(res: dict, theta_ov: dict, path: Path, title: str, reference: dict | None = None,
                 reference_label: str = ""):
    """The peak ratios of every run of ``res`` (pooled over its records), per base and
    quantity; ``reference``: another ``res`` drawn as an outline (Northridge beside the suites)."""
    from ..plotting.surrogate import plot_peak_ratios
    irecs = range(res["u_max"].shape[0])
    pr = peak_ratios(res, irecs, theta_ov)
    ratios = {b: {q: pr[b][q]["ratios"] for q in QUANTITIES} for b in BASES}
    ref = None
    if reference is not None:
        rp = peak_ratios(reference, range(reference["u_max"].shape[0]), theta_ov)
        ref = {b: {q: rp[b][q]["ratios"] for q in QUANTITIES} for b in BASES}
    plot_peak_ratios(ratios, ratio_metrics(res, irecs, theta_ov), path, title=title, within=WITHIN,
                     reference=ref, reference_label=reference_label)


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
    theta_ov = overturning_angles(params)
    results["northridge"]["ratios"] = ratio_metrics(res, [0], theta_ov)
    results["ratio_definition"] = {"theta_floor_over_theta_ov": THETA_FLOOR, "within": WITHIN,
                                   "trust_fraction": TRUST_FRACTION}
    results["podium_gamma"] = gam = gamma_study(params)
    sres = None
    if suite:
        sres = run_study(params, suite, workers=workers, progress=progress)
        per = [agreement(sres, i) for i in range(len(suite))]
        path = out_dir / "suite_r2.png"
        r2_cut = suite_figure(per, path)
        figures.append({"path": path, "caption": f"Beyond the paper — R² of the 2DOF surrogate for each of "
                                                 f"{len(suite)} FEMA P695 components ({n} buildings each); "
                                                 f"the axis stops at {r2_cut['lower_limit']:g}, the records "
                                                 f"below are drawn on its edge (▼) and counted."})
        stats, stats_table = _r2_stats(per)
        conf, conf_table = _confusion(per)
        tables.append({"title": "Beyond the paper: R² per record over the FEMA P695 suites",
                       "markdown": stats_table})
        tables.append({"title": "Beyond the paper: does the 2DOF surrogate get overturning right? "
                                "(building × record cases)", "markdown": conf_table})
        results["suite"] = {"records": [r.name for r in suite], "per_record": per, "r2_stats": stats,
                            "confusion": conf, "worst_theta_records": _worst_theta(per, suite)}
        notes.append(_trust_statement(stats, conf))
        irecs = range(len(suite))
        results["suite"]["ratios"] = {"per_record": [ratio_metrics(sres, [i], theta_ov) for i in irecs],
                                      "pooled": ratio_metrics(sres, irecs, theta_ov)}
        results["suite"]["r2_figure"] = r2_cut
    t, f = _ratio_outputs(out_dir, n, res, sres, suite, theta_ov, results)
    tables += t
    figures += f
    tables.append({"title": "§5: the podium's governing γ beside its `gamma` input",
                   "text": _gamma_text(gam), "markdown": _gamma_table(gam, n)})
    return {"results": results, "figures": figures, "tables": tables, "notes": notes}


def _ratio_outputs(out_dir: Path, n: int, res: dict, sres: dict | None, suite, theta_ov: dict,
                   results: dict) -> tuple[list, list]:
    """The ratio tables (pooled and per record) and figure, from the ratios in ``results``."""
    tables, figures = [], []
    agr = results["northridge"]["agreement"]
    ratio_rows = {"Northridge": results["northridge"]["ratios"]}
    lows = [agr[b]["theta_max"]["r2"] for b in BASES]
    ratio_per = None
    if sres is not None:
        ratio_per = results["suite"]["ratios"]["per_record"]
        ratio_rows[f"FEMA P695, {len(suite)} records pooled"] = results["suite"]["ratios"]["pooled"]
        lows = [results["suite"]["r2_figure"][b]["theta_max"]["min"] for b in BASES]
    lows = [x for x in lows if np.isfinite(x)]
    lowest = min(lows) if lows else None
    tables.append({"title": "§5 and beyond: the peak ratio 2DOF / full model per (building, record) run",
                   "text": _ratio_text(ratio_rows, n, lowest),
                   "markdown": _ratio_table(ratio_rows, ratio_per)})
    if sres is not None:
        tables.append({"title": "Beyond the paper: the peak ratio 2DOF / full model per record — median "
                                "(fraction within ±10 %, runs counted)",
                       "markdown": _ratio_record_table(ratio_per, suite)})
    path = out_dir / "surrogate_ratios.png"
    if sres is not None:
        ratio_figure(sres, theta_ov, path, f"2DOF / full model peaks, {n} buildings × {len(suite)} FEMA P695 "
                                           f"records (orange: Northridge)", reference=res,
                     reference_label="Northridge")
        what = f"{n} buildings × {len(suite)} FEMA P695 components (Northridge outlined)"
    else:
        ratio_figure(res, theta_ov, path, f"2DOF / full model peaks, {n} buildings, Northridge")
        what = f"{n} buildings under Northridge"
    figures.append({"path": path, "caption": f"The peak ratios 2DOF / full model, {what}: θ_max over "
                                             f"the runs that rock (θ_max,full > {THETA_FLOOR:g} θ_ov), u_max "
                                             f"over every run; neither overturned. Shaded: ±{WITHIN:.0%}."})
    return tables, figures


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
                 "displacement stays reliable. By R² alone one would trust the 2DOF for θ_max and u_max on a "
                 "foundation and for u_max on a podium; the run-by-run peak ratios below are the reading "
                 "to act on (a uniform bias hardly moves R²).")
    return " ".join(parts)


# ---- the ratio and γ tables -----------------------------------------------------------

_NAMES = {"u_max": "u_max", "theta_max": "θ_max"}


def _fmt(x, spec=".3f", none="—"):
    return format(x, spec) if x is not None and np.isfinite(x) else none


def _ratio_table(rows: dict, per_record: list[dict] | None) -> str:
    """One row per record set, base and quantity: the ratio statistics and what they leave out."""
    out = ["| system | quantity | records | runs counted (of) | median | 10–90 % | within ±10 % | "
           "rock in full only / in 2DOF only (θ) | records with < half the runs within ±10 % |",
           "|---|---|---|---|---|---|---|---|---|"]
    for label, m in rows.items():
        for base in BASES:
            for q in QUANTITIES:
                d = m[base][q]
                mis = (f"{d['rocks_full_only']} / {d['rocks_reduced_only']}" if q == "theta_max" else "—")
                poor = "—"
                if per_record is not None and label != "Northridge":
                    f = [r[base][q]["within_10pct"] for r in per_record if r[base][q]["n"]]
                    poor = f"{sum(x < 0.5 for x in f)} of {len(f)}"
                band = f"{_fmt(d['p10'], '.2f')}–{_fmt(d['p90'], '.2f')}"
                out.append(f"| {base} | {_NAMES[q]} | {label} | {d['n']} ({d['runs']}) | {_fmt(d['median'])} "
                           f"| {band} | {_fmt(d['within_10pct'], '.0%')} | {mis} | {poor} |")
    return "\n".join(out)


def _ratio_record_table(per_record: list[dict], suite: list[Record]) -> str:
    head = " | ".join(f"{b} {_NAMES[q]}" for b in BASES for q in QUANTITIES[::-1])
    out = [f"| record | {head} |", "|---|" + "---|" * (2 * len(BASES))]
    for rec, m in zip(suite, per_record):
        cells = []
        for b in BASES:
            for q in QUANTITIES[::-1]:
                d = m[b][q]
                cells.append(f"{_fmt(d['median'], '.2f')} ({_fmt(d['within_10pct'], '.0%')}, {d['n']})"
                             if d["n"] else "— (0)")
        out.append(f"| {rec.name} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def _verdict(d: dict) -> str:
    if not d["n"]:
        return "no run counts"
    word = "passes" if d["within_10pct"] >= TRUST_FRACTION else "fails"
    return (f"{word} ({d['within_10pct']:.0%} of {d['n']} runs within ±{WITHIN:.0%}, median "
            f"{d['median']:.2f}, 10–90 % {d['p10']:.2f}–{d['p90']:.2f})")


def _ratio_text(rows: dict, n: int, lowest_r2: float | None = None) -> str:
    label, m = list(rows.items())[-1]
    low = ""
    if lowest_r2 is not None and np.isfinite(lowest_r2):
        value = f"{lowest_r2:,.0f}" if abs(lowest_r2) >= 1000 else f"{lowest_r2:.3g}"
        low = f" (the lowest θ_max R² of a record here is {value})"
    parts = [
        f"R² compares the 2DOF's peaks across the {n} buildings of one record: where they barely rock, the "
        f"full model's θ_max hardly varies, and one building can decide R²{low}. The ratio "
        f"2DOF / full model asks, run by run, how far the 2DOF's peak is from the full model's: θ_max over "
        f"the runs that rock in the full model (θ_max,full > {THETA_FLOOR:g} θ_ov, neither model "
        f"overturned; a 2DOF that stays down there counts, as a ratio near 0), u_max over every run that "
        f"overturned in neither model. The runs that rock in the 2DOF only (an infinite ratio) are counted "
        f"beside, not hidden. Read with the bar 'within ±{WITHIN:.0%} in at least {TRUST_FRACTION:.0%} of "
        f"the runs', {label}:"]
    for base in BASES:
        parts.append(f"On a {base} the 2DOF's θ_max {_verdict(m[base]['theta_max'])}, its u_max "
                     f"{_verdict(m[base]['u_max'])}.")
    parts.append("A high R² does not mean a small error: R² weighs the errors against the spread of the "
                 "peaks across the buildings: +10 % on every building reads as R² = 1 − 0.01 (1 + 1/CV²), "
                 "0.95 to 0.98 for peaks with a coefficient of variation CV of 0.5 to 1, and a few µrad as "
                 "R² ≪ 0 where the peaks hardly spread. This reading can "
                 "therefore fail where the R² summary above trusts the 2DOF. Where it fails, run the full "
                 "model or a surrogate with more modes (docs/surrogate-accuracy.md measures k = 2 and 3).")
    return " ".join(parts)


def _gamma_text(gam: dict) -> str:
    rb, s4 = gam["random_buildings"], gam["section4_podium"]
    exact = max(rb["max_rel_diff_p2_frame_governing"], rb["max_rel_diff_restitution_frame_governing"])
    return (
        "rockflex's podium input `gamma` is the cap beam over the columns, m_b/(N_c m_c); it leaves the "
        "superstructure out. The γ of the Makris–Vassiliou rocking frame is the whole mass the columns "
        "carry over the columns: with the superstructure on the cap beam, (m_b + ιᵀm_sι)/(N_c m_c) = "
        "γ_input (1 + η). It governs the frame's frequency p̂² = p²(1 + 2γ)/(1 + 3γ) (p² = 3gH/(4R²) of the "
        "linearized column) — which is rockflex's |p²| = M_θ g H / I_θ,p, whose M_θ and I_θ,p hold the "
        "superstructure — and its restitution (1 − 1.5 sin²α + 3γ cos 2α)/(1 + 3γ), which is Eq 21; uplift "
        "(at g tan α) does not depend on it. With the governing γ these formulas give rockflex's p² and r "
        f"to {exact:.0e} "
        f"(relative, every random building); with the `gamma` input p² would be off by up to "
        f"{rb['max_rel_diff_p2_frame_input']:.1%} and r by {rb['max_rel_diff_restitution_frame_input']:.2%}. "
        f"Little here, because γ ≥ {rb['gamma_input']['min']:g} puts both near the γ → ∞ limits (2/3 and "
        f"cos 2α), but (1 + 2γ)/(1 + 3γ) is 0.75 at γ = 1 against 0.67 at γ = 21 (γ_input = 1, η = 20): "
        f"for a light cap the input γ misstates the frame. The §4 preset: γ_input {s4['gamma_input']:g}, "
        f"governing {s4['gamma_governing']:g}.")


def _gamma_table(gam: dict, n: int) -> str:
    rb, s4 = gam["random_buildings"], gam["section4_podium"]

    def rng(key, spec):
        d = rb[key]
        return f"{d['min']:{spec}} to {d['max']:{spec}} (median {d['median']:{spec}})"

    return "\n".join([
        "| podium | γ input m_b/(N_c m_c) | governing γ (m_b + ιᵀm_sι)/(N_c m_c) | p² [s⁻²] "
        "(rockflex = frame, governing γ) | p̂² with the input γ | r (rockflex = frame, governing γ) | "
        "r with the input γ |",
        "|---|---|---|---|---|---|---|",
        f"| §5, {n} random buildings (range) | {rng('gamma_input', 'g')} | {rng('gamma_governing', 'g')} | "
        f"{rng('p2', '.3f')} | off by ≤ {rb['max_rel_diff_p2_frame_input']:.1%} | "
        f"{rng('restitution', '.3f')} | off by ≤ {rb['max_rel_diff_restitution_frame_input']:.2%} |",
        f"| §4 preset (section4-podium) | {s4['gamma_input']:g} | {s4['gamma_governing']:g} | "
        f"{s4['p2']:.4f} = {s4['p2_frame_governing']:.4f} | {s4['p2_frame_input']:.4f} | "
        f"{s4['restitution']:.4f} = {s4['restitution_frame_governing']:.4f} | "
        f"{s4['restitution_frame_input']:.4f} |",
    ])
