"""Figures of overturning fragility (:func:`plot_fragility`, :func:`plot_fragility_medians`,
:func:`write_fragility_figures`): they take the fragility datasets of
:mod:`rockflex.studies.fragility` as data."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.output import atomic_path, check_plot_path

__all__ = ["plot_fragility", "plot_fragility_medians", "write_fragility_figures"]


def _lognormal_cdf(x, median: float, beta: float):
    """``Φ(ln(x / median) / β)``: the fitted fragility curve."""
    from scipy.stats import norm
    with np.errstate(divide="ignore"):
        return norm.cdf(np.log(np.asarray(x, dtype=float) / median) / beta)


def _py(v):
    return v.item() if isinstance(v, np.generic) else v


def plot_fragility(ds, path, select=None) -> Path:
    """Empirical fraction of records overturned against PGA and Sa(T_1) at overturning
    (one dot per record; censored records count in the denominator only) and the fitted
    lognormal curves, at one system point (``select``: {dim: value}; default the first).
    Returns the path."""
    from matplotlib.figure import Figure

    path = check_plot_path(path)
    sys_dims = list(ds["median_pga"].dims)
    sel = {d: ds[d].values[0] for d in sys_dims}
    sel.update(select or {})
    p = ds.sel(sel) if sel else ds
    fig = Figure(figsize=(9, 3.6), constrained_layout=True)
    axes = fig.subplots(1, 2)
    cens = p["censored"].values
    n = cens.size
    for ax, im, name, label in ((axes[0], "pga_collapse", "pga", "PGA [g]"),
                                (axes[1], "sa_collapse", "sa", "Sa(T₁, 5 %) [g]")):
        x = np.sort(p[im].values[~cens])
        frac = np.arange(1, x.size + 1) / n
        ax.plot(x, frac, "o", ms=3.5, color="C0", label="records (collapse intensity)")
        med, beta = float(p[f"median_{name}"]), float(p[f"beta_{name}"])
        if np.isfinite(med) and np.isfinite(beta) and beta > 0:
            grid = (np.geomspace(max(x.min() / 3, 1e-6), x.max() * 3, 300) if x.size
                    else np.geomspace(0.01, 10, 300))
            ax.plot(grid, _lognormal_cdf(grid, med, beta), color="C3", lw=1.5,
                    label=f"lognormal θ = {med:.3g} g, β = {beta:.3f}")
        ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="upper left")
    axes[0].set_ylabel("P(overturning)")
    where = ", ".join(f"{k} = {_py(v):g}" for k, v in sel.items())
    fig.suptitle(f"overturning fragility, {ds.attrs.get('model', '')} model, {n} records"
                 + (f" ({int(cens.sum())} censored)" if cens.any() else "") + (f"; {where}" if where else ""),
                 fontsize=9)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format=path.suffix[1:].lower())
    return path


def plot_fragility_medians(ds, path, select=None) -> Path:
    """Fragility medians (PGA and Sa(T_1)) and β against T_1, one curve per aspect
    ratio (a sweep with a ``period`` axis). Returns the path."""
    import matplotlib
    from matplotlib.figure import Figure

    path = check_plot_path(path)
    if "period" not in ds.dims:
        raise InputError("plot", "the fragility sweep has no period axis")
    hue = "aspect_ratio" if "aspect_ratio" in ds.dims else None
    sel = {d: ds[d].values[0] for d in ds["median_pga"].dims if d not in ("period", hue)}
    sel.update(select or {})
    p = ds.sel(sel) if sel else ds
    fig = Figure(figsize=(9, 6), constrained_layout=True)
    axes = fig.subplots(2, 2, sharex=True)
    hues = list(p[hue].values) if hue else [None]
    cmap = matplotlib.colormaps["viridis"]
    for i, h in enumerate(hues):
        q = p if h is None else p.sel({hue: h})
        c = cmap(i / max(1, len(hues) - 1) * 0.9)
        lab = None if h is None else f"aspect ratio {h:g}"
        for col, name in enumerate(("pga", "sa")):
            axes[0, col].plot(q["T1"], q[f"median_{name}"], color=c, lw=1.4, label=lab)
            axes[1, col].plot(q["T1"], q[f"beta_{name}"], color=c, lw=1.4)
    axes[0, 0].set_ylabel("median PGA at overturning [g]")
    axes[0, 1].set_ylabel("median Sa(T₁) at overturning [g]")
    for ax in axes[1]:
        ax.set_ylabel("β")
        ax.set_xlabel("T₁ [s]")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    if hue:
        axes[0, 0].legend(fontsize=7)
    where = ", ".join(f"{k} = {_py(v):g}" for k, v in sel.items())
    fig.suptitle(f"overturning fragility, {ds.attrs.get('model', '')} model"
                 + (f"; {where}" if where else ""), fontsize=9)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format=path.suffix[1:].lower())
    return path


def write_fragility_figures(ds, out_dir) -> list[Path]:
    """``fragility.png`` (the first system point) and, with a period axis of more than one
    value, ``fragility-medians.png``. Returns the paths."""
    out = Path(out_dir)
    files = [plot_fragility(ds, out / "fragility.png")]
    if "period" in ds.dims and ds.sizes["period"] > 1:
        files.append(plot_fragility_medians(ds, out / "fragility-medians.png"))
    return files
