"""Beyond the paper — the accuracy–cost frontier of the reduced models.

The random buildings of §5 (same seed, bases and scales) under the FEMA P695 suites, run
with the full model and with k = 1 … :data:`K_MAX` fixed-base modes
(``model="surrogate"``; k = 1 is the paper's 2DOF).

A *rocking case* is a (building, record) run whose full model rocks (``θ_max,full >
THETA_FLOOR · θ_ov``, the floor of §5) and does not overturn. A reduced model is *right*
on it when it does not overturn either and both its θ_max and u_max are within ±10 % of
the full model's (§5's WITHIN). For each model and base: the fraction right, the fractions
within ±10 % for θ_max and u_max alone, their median ratios, and the speed, analyses per
second, timed side by side (every model of a building runs the same record in turn, in one
process). The *cheapest right model* of a base is the model with the fewest coordinates
that is right in at least :data:`RIGHT_FRACTION` of the rocking cases; the measured speeds
show what fewer coordinates buy.
"""
from __future__ import annotations

import functools
import time
from pathlib import Path

import numpy as np

from ..io.records import Record
from . import section5 as s5

K_MAX = 5
"""Largest k measured. Beyond it little is left to gain: over 20 buildings × the 100 FEMA
P695 components k = 5 is right in 100 % (foundation) and 98 % (podium) of the rocking
cases (docs/surrogate-accuracy.md), and every building here has at least 5 stories
(k = N is the full model)."""
RIGHT_FRACTION = 0.9
"""A model is "right for 90 % of cases" on a base when at least this fraction of the
rocking cases is right (a bar, chosen by the question asked)."""
MODELS = tuple(("surrogate", k) for k in range(1, K_MAX + 1)) + (("surrogate-ma", 1), ("full", None))
"""(model, k) of every model measured, the full model last; ("surrogate-ma", 1) is the 2DOF
with the truncated modes' quasi-static response recovered (:mod:`rockflex.model.residual`)."""
QUICK_BUILDINGS = 10
"""Buildings of ``--quick`` (the first of §5's random buildings; the full run: all 100)."""


def model_label(model: str, k: int | None) -> str:
    if model == "surrogate-ma":
        return f"k = {k} + mode acceleration"
    return "full" if model == "full" else f"k = {k}"


def _hybrid(system, model: str, k: int | None):
    from ..model.hybrid import HybridSystem
    from ..model.residual import ModeAccelerationSystem
    if model == "surrogate-ma":
        return ModeAccelerationSystem(system, k)
    return HybridSystem(system, system.building.stories if k is None else k)


class _Buildings:
    """The random buildings' hybrid systems of every model (built once per process)."""

    def __init__(self, params: dict[str, np.ndarray]):
        self.params = params

    @functools.cached_property
    def hybrid(self) -> dict:
        return {base: [[_hybrid(s, model, k) for model, k in MODELS]
                       for s in systems] for base, systems in s5.random_systems(self.params).items()}


def _run_record(buildings: _Buildings, args):
    """One record, every building, base and model, each model timed side by side:
    arrays (base, model, building) and the seconds per (base, model)."""
    time_, accel = args
    from ..simulate import run_hybrid
    n = len(buildings.hybrid["foundation"])
    out = {q: np.zeros((2, len(MODELS), n)) for q in ("u_max", "theta_max", "overturned")}
    seconds = np.zeros((2, len(MODELS)))
    for ib, base in enumerate(s5.BASES):
        scale = s5.FOUNDATION_SCALE if base == "foundation" else s5.PODIUM_SCALE
        rec = Record(time_, accel * scale)
        warm_up = Record(time_[:3], accel[:3] * scale)     # the record's step: compiled, coefficients cached
        for j, row in enumerate(buildings.hybrid[base]):
            for hs in row:
                run_hybrid(hs, warm_up, series=False, energy=False, warn=False)
            for im, hs in enumerate(row):
                t0 = time.perf_counter()
                r = run_hybrid(hs, rec, series=False, energy=False, warn=False)
                seconds[ib, im] += time.perf_counter() - t0
                out["u_max"][ib, im, j] = r.roof_displacement_max
                out["theta_max"][ib, im, j] = r.theta_max
                out["overturned"][ib, im, j] = r.overturned
    out["seconds"] = seconds
    return out


def run_study(params, records: list[Record], *, workers: int | None = None, progress=None) -> dict:
    """Every record: arrays (record, base, model, building) and ``seconds`` (record, base, model)."""
    return s5.run_records(_Buildings(params), _run_record, records,
                          ("u_max", "theta_max", "overturned", "seconds"), workers=workers, progress=progress)


def frontier(res: dict, theta_ov: dict) -> dict:
    """Per base and model: the rocking cases, the fraction right, within ±10 % for θ_max
    and u_max, their median ratios reduced/full, overturning disagreements; and the
    ``analyses_per_second`` (timing). ``res`` from :func:`run_study`, ``theta_ov``
    {base: (building,) [rad]}."""
    full = len(MODELS) - 1
    runs = res["u_max"].shape[0] * res["u_max"].shape[3]
    out = {}
    for ib, base in enumerate(s5.BASES):
        floor = s5.THETA_FLOOR * np.asarray(theta_ov[base], float)[None, :]
        th_f, u_f = res["theta_max"][:, ib, full], res["u_max"][:, ib, full]
        ov_f = res["overturned"][:, ib, full] > 0
        cases = (th_f > floor) & ~ov_f
        rows = []
        for im, (model, k) in enumerate(MODELS):
            ov = res["overturned"][:, ib, im] > 0
            with np.errstate(divide="ignore", invalid="ignore"):
                rt = (res["theta_max"][:, ib, im] / th_f)[cases]
                ru = (res["u_max"][:, ib, im] / u_f)[cases]
            ok_t = (np.abs(rt - 1.0) <= s5.WITHIN + 1e-12) & ~ov[cases]
            ok_u = (np.abs(ru - 1.0) <= s5.WITHIN + 1e-12) & ~ov[cases]
            n = int(cases.sum())
            rows.append({"model": model, "modes": k, "label": model_label(model, k),
                         "coordinates": None if k is None else k + 1,
                         "cases": n, "right": _fraction(ok_t & ok_u), "theta_within_10pct": _fraction(ok_t),
                         "u_within_10pct": _fraction(ok_u),
                         "theta_median_ratio": float(np.median(rt)) if n else float("nan"),
                         "u_median_ratio": float(np.median(ru)) if n else float("nan"),
                         "overturning_disagrees": int((ov != ov_f).sum()),
                         "analyses_per_second": float(runs / res["seconds"][:, ib, im].sum()),
                         # per record, full-model time over this model's (robust to a varying load)
                         "speed_ratio": {"analyses_per_second": float(np.median(
                             res["seconds"][:, ib, full] / res["seconds"][:, ib, im]))}})
        out[base] = {"runs": runs, "rocking_cases": int(cases.sum()), "models": rows,
                     "cheapest_right": cheapest_right(rows)}
    return out


def _fraction(mask) -> float:
    return float(mask.mean()) if mask.size else float("nan")


def cheapest_right(rows: list[dict]) -> str:
    """Label of the model with the fewest coordinates right in ≥ RIGHT_FRACTION of the
    rocking cases ("full" if none is)."""
    passing = [r for r in rows if r["model"] != "full" and r["cases"] and r["right"] >= RIGHT_FRACTION]
    return min(passing, key=lambda r: r["modes"])["label"] if passing else "full"


def run(out_dir: Path, *, quick: bool, records: dict, progress=None, suite: list[Record] | None = None,
        workers: int | None = None) -> dict:
    """The frontier over the suite (nothing to do without one)."""
    out_dir = Path(out_dir)
    if not suite:
        return {"results": {}, "figures": [], "tables": [], "notes": ["No record suite: no frontier."]}
    n = QUICK_BUILDINGS if quick else 100
    params = s5.random_buildings(n)
    res = run_study(params, suite, workers=1 if quick else workers, progress=progress)
    fr = frontier(res, s5.overturning_angles(params))
    path = out_dir / "frontier.png"
    from ..plotting.frontier import plot_frontier
    plot_frontier(fr, path, right_fraction=RIGHT_FRACTION,
                  title=f"Accuracy against speed, {n} buildings × {len(suite)} FEMA P695 components")
    results = {"seed": s5.SEED, "buildings": n, "records": [r.name for r in suite],
               "right_fraction": RIGHT_FRACTION, "within": s5.WITHIN,
               "theta_floor_over_theta_ov": s5.THETA_FLOOR,
               "k_max": K_MAX, "frontier": fr}
    figures = [{"path": path, "caption": f"The accuracy–cost frontier: the fraction of rocking cases where "
                                         f"θ_max and u_max are both within ±{s5.WITHIN:.0%} of the full "
                                         f"model, "
                                         f"against analyses per second (timed side by side), {n} buildings × "
                                         f"{len(suite)} records. Dashed: {RIGHT_FRACTION:.0%}."}]
    tables = [{"title": f"Beyond the paper: which reduced model is right? ({n} buildings × {len(suite)} "
                        f"FEMA P695 components)", "text": _text(fr), "markdown": _table(fr)}]
    return {"results": results, "figures": figures, "tables": tables, "notes": []}


def _text(fr: dict) -> str:
    parts = ["A rocking case is a run whose full model rocks (θ_max,full > "
             f"{s5.THETA_FLOOR:g} θ_ov) and stays up; a reduced model is right on it when it stays up too "
             f"and its θ_max and u_max are both within ±{s5.WITHIN:.0%} of the full model's. Speeds are "
             "analyses per second of one process, every model timed on the same runs in turn after a warm-up "
             "that compiles the engine and caches each model's step; 'speed / full' is the median over the "
             "records of the full model's time over the model's (robust to a varying machine load)."]
    for base in s5.BASES:
        d = fr[base]
        best = d["cheapest_right"]
        row = next(r for r in d["models"] if r["label"] == best)
        parts.append(f"On a {base} ({d['rocking_cases']} rocking cases of {d['runs']} runs) the cheapest "
                     f"model right for {RIGHT_FRACTION:.0%} of them is **{best}** ({row['right']:.0%} right, "
                     f"{row['speed_ratio']['analyses_per_second']:.1f}× the full model's speed).")
    return " ".join(parts)


def _table(fr: dict) -> str:
    def f(x, spec=".3f"):
        return format(x, spec) if x is not None and np.isfinite(x) else "—"

    out = ["| base | model | coordinates | right (θ and u within ±10 %) | θ_max within ±10 % | "
           "u_max within ±10 % | median θ ratio | median u ratio | overturning disagrees | analyses/s | "
           "speed / full |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for base in s5.BASES:
        d = fr[base]
        for r in d["models"]:
            mark = " ✔" if r["label"] == d["cheapest_right"] else ""
            coords = "N + 1" if r["coordinates"] is None else str(r["coordinates"])
            out.append(f"| {base} | {r['label']}{mark} | {coords} | {f(r['right'], '.0%')} | "
                       f"{f(r['theta_within_10pct'], '.0%')} | {f(r['u_within_10pct'], '.0%')} | "
                       f"{f(r['theta_median_ratio'])} | {f(r['u_median_ratio'])} | "
                       f"{r['overturning_disagrees']} | "
                       f"{r['analyses_per_second']:.0f} | {r['speed_ratio']['analyses_per_second']:.2f} |")
    return "\n".join(out)
