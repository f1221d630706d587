"""Where the P-Δ (gravity) terms matter over the paper's Fig 3 grid.

The foundation map of §3 (10-story shear and flexural buildings, story height 3 m,
uniform floors, base of one floor mass; ``h*_1/B`` = 2.5–20, ``T_1`` = 0.4–4 s, ``B`` from
the elastic building's ``h*_1``), computed twice — the paper's equations
(``gravity="none"``) and with the linear gravity terms (``gravity="p-delta"``,
:mod:`rockflex.model.gravity`) — and compared:

- the relative change of the uplifted frequencies ``ω*_n`` (n = 1, 2) and of the
  fixed-base ``ω_1`` (which depends on ``T_1`` only);
- the relative change of ``θ_max`` under one record (:data:`RECORD`, the full model) on a
  coarser grid, where both runs rock and neither overturns.

``python -m rockflex.paper.pdelta --out docs/figures`` writes ``pdelta-fig3.png`` and
``pdelta-fig3.json`` (the numbers docs/physics.md quotes). Not part of ``paper --quick``.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ..io.records import load
from ..model.buildings import uniform_building
from ..model.gravity import with_gravity
from ..model.rocking import Foundation
from ..model.uplifted import uplifted_modes
from ..simulate import simulate
from .section3 import AR_RANGE, KIND_LABEL, KINDS, PERIOD_RANGE, STORIES

RECORD = "Northridge"
"""The record of the θ_max maps: NF10a (Sylmar, Northridge 1994), as recorded."""
FREQUENCY_GRID = {"full": (24, 19), "quick": (6, 5)}
"""(aspect ratio × period) points of the frequency maps (Fig 3's own grid when full)."""
THETA_GRID = {"full": (8, 10), "quick": (3, 3)}
"""(aspect ratio × period) points of the θ_max maps."""


def _grid(shape):
    return np.linspace(*AR_RANGE["foundation"], shape[0]), np.linspace(*PERIOD_RANGE, shape[1])


def _systems(kind: str, period: float, aspect_ratio: float) -> dict:
    """The Fig 3 system at one grid point, without and with the P-Δ terms."""
    b = uniform_building(kind, STORIES, period)
    s = Foundation(b, float(b.modes.effective_height[0]) / aspect_ratio, float(b.mass.mean()))
    return {"none": s, "p-delta": with_gravity(s, "p-delta")}


def frequency_changes(kind: str, shape, progress=None) -> dict:
    """``ω*_n`` (n = 1, 2) with and without P-Δ over the grid, and their relative change
    (``ω*_pΔ/ω* − 1``, arrays (2, aspect ratio, period)); ``fixed`` is ``ω_1,pΔ/ω_1 − 1``
    per period; ``ratio_change`` the change of Fig 3's ratio ``ω*_n/ω_n`` itself."""
    ar, T = _grid(shape)
    up = {g: np.empty((2, ar.size, T.size)) for g in ("none", "p-delta")}
    ratio = {g: np.empty((2, ar.size, T.size)) for g in ("none", "p-delta")}
    fixed = np.empty(T.size)
    for j, period in enumerate(T):
        for i, a in enumerate(ar):
            systems = _systems(kind, period, a)
            for g, s in systems.items():
                u = uplifted_modes(s)
                up[g][:, i, j] = u.frequencies[:2]
                ratio[g][:, i, j] = u.ratios[:2]
        w1 = {g: s.building.modes.frequencies[0] for g, s in systems.items()}
        fixed[j] = w1["p-delta"] / w1["none"] - 1.0
        if progress is not None:
            progress()
    return {"aspect_ratio": ar, "period": T, "change": up["p-delta"] / up["none"] - 1.0,
            "ratio_change": ratio["p-delta"] / ratio["none"] - 1.0, "fixed": fixed}


def theta_changes(kind: str, shape, record, progress=None) -> dict:
    """θ_max (full model) under ``record`` with and without P-Δ; ``change`` is
    ``θ_max,pΔ/θ_max − 1`` where both rock and neither overturns (NaN elsewhere)."""
    ar, T = _grid(shape)
    theta = {g: np.empty((ar.size, T.size)) for g in ("none", "p-delta")}
    valid = np.ones((ar.size, T.size), bool)
    for j, period in enumerate(T):
        for i, a in enumerate(ar):
            for g, s in _systems(kind, period, a).items():
                r = simulate(s, record, model="full", series=False, energy=False)
                theta[g][i, j] = r.theta_max
                valid[i, j] &= r.uplifts > 0 and not r.overturned
            if progress is not None:
                progress()
    change = np.where(valid, theta["p-delta"] / np.where(valid, theta["none"], 1.0) - 1.0, np.nan)
    return {"aspect_ratio": ar, "period": T, "change": change, "theta": theta["none"], "valid": valid}


def _panel(ax, T, ar, z, title, plt):
    from matplotlib.colors import TwoSlopeNorm
    finite = z[np.isfinite(z)]
    lim = max(float(np.abs(finite).max()) if finite.size else 1e-3, 1e-6)
    mesh = ax.pcolormesh(T, ar, 100.0 * z, shading="nearest", cmap="RdBu_r",
                         norm=TwoSlopeNorm(0.0, -100.0 * lim, 100.0 * lim))
    if finite.size and np.isfinite(z).all() and z.shape[0] > 2 and z.shape[1] > 2:
        cs = ax.contour(T, ar, 100.0 * z, colors="k", linewidths=0.5, levels=7)
        ax.clabel(cs, fmt="%.2f %%", fontsize=6)
    ax.set_title(title, fontsize=9)
    plt.colorbar(mesh, ax=ax, label="change [%]")


def pdelta_figure(freq: dict, theta: dict, path: Path) -> None:
    """Rows: the shear and the flexural building; columns: the change of ω*_1, of ω*_2 and
    of θ_max under :data:`RECORD` (grey: no rocking or overturned in either run)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 3, figsize=(14.0, 8.0), constrained_layout=True, sharey=True)
    for r, kind in enumerate(KINDS):
        f, t = freq[kind], theta[kind]
        for m in range(2):
            z = f["change"][m]
            _panel(axes[r, m], f["period"], f["aspect_ratio"], z,
                   f"ω*{'₁₂'[m]}: P-Δ change, {KIND_LABEL[kind]}\nrange {100 * z.min():.2f} to "
                   f"{100 * z.max():.2f} %", plt)
        ax = axes[r, 2]
        ax.set_facecolor("0.85")
        z = t["change"]
        fin = z[np.isfinite(z)]
        span = f"{100 * fin.min():.1f} to {100 * fin.max():.1f} %" if fin.size else "no rocking"
        _panel(ax, t["period"], t["aspect_ratio"], z,
               f"θ_max under {RECORD} (full model): P-Δ change, range {span}\n{KIND_LABEL[kind]}; "
               "grey: no uplift or overturned", plt)
        for a in axes[r]:
            a.set_ylabel("aspect ratio h*₁/B")
    for a in axes[1]:
        a.set_xlabel("fixed-base fundamental period T₁ [s] (without gravity)")
    fig.suptitle("Where the P-Δ terms matter on the paper's Fig 3 grid (10 stories on a rocking foundation): "
                 "gravity=\"p-delta\" relative to the paper's equations", fontsize=11)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def run(out_dir: Path, *, quick: bool = False, progress=None) -> dict:
    """Both studies for both buildings, the figure and a JSON summary in ``out_dir``."""
    key = "quick" if quick else "full"
    record = load(RECORD)
    freq = {k: frequency_changes(k, FREQUENCY_GRID[key], progress) for k in KINDS}
    theta = {k: theta_changes(k, THETA_GRID[key], record, progress) for k in KINDS}
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    pdelta_figure(freq, theta, out_dir / "pdelta-fig3.png")
    summary = {}
    for k in KINDS:
        f, t = freq[k], theta[k]
        fin = t["change"][np.isfinite(t["change"])]
        summary[k] = {
            "fixed_omega1_change": [float(f["fixed"].min()), float(f["fixed"].max())],
            "uplifted_omega1_change": [float(f["change"][0].min()), float(f["change"][0].max())],
            "uplifted_omega2_change": [float(f["change"][1].min()), float(f["change"][1].max())],
            "ratio1_change": [float(f["ratio_change"][0].min()), float(f["ratio_change"][0].max())],
            "theta_max_change": [float(fin.min()), float(fin.max())] if fin.size else None,
            "theta_max_change_median_abs": float(np.median(np.abs(fin))) if fin.size else None,
            "theta_points_rocking": int(t["valid"].sum()), "theta_points": int(t["valid"].size),
            "periods": t["period"].tolist(),
            "theta_max_change_median_abs_by_period": [_median_abs(c) for c in t["change"].T],
            "omega1_change_by_period": {
                "periods": f["period"].tolist(), "fixed": f["fixed"].tolist(),
                "uplifted_min": f["change"][0].min(axis=0).tolist(),
                "uplifted_max": f["change"][0].max(axis=0).tolist()},
        }
    doc = {"record": RECORD, "grid": key, "frequency_grid": list(FREQUENCY_GRID[key]),
           "theta_grid": list(THETA_GRID[key]), "buildings": summary}
    (out_dir / "pdelta-fig3.json").write_text(json.dumps(doc, indent=2))
    return doc


def _median_abs(x) -> float | None:
    x = x[np.isfinite(x)]
    return float(np.median(np.abs(x))) if x.size else None


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description="P-Δ changes over the paper's Fig 3 grid")
    p.add_argument("--out", type=Path, default=Path("docs/figures"))
    p.add_argument("--quick", action="store_true", help="coarse grids (seconds)")
    args = p.parse_args(argv)
    from rich.progress import Progress
    key = "quick" if args.quick else "full"
    total = len(KINDS) * (FREQUENCY_GRID[key][1] + THETA_GRID[key][0] * THETA_GRID[key][1])
    with Progress() as bar:
        task = bar.add_task("P-Δ over the Fig 3 grid", total=total)
        doc = run(args.out, quick=args.quick, progress=lambda: bar.advance(task))
    print(json.dumps(doc, indent=2))


if __name__ == "__main__":
    main()
