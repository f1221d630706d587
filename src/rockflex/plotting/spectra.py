"""Figures of response spectra (:func:`plot_spectra`, :func:`write_spectra_figures`): they
take the spectrum datasets of :mod:`rockflex.studies.spectra` as data."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.output import atomic_path, check_plot_path

__all__ = ["PLOT_VARIABLES", "plot_spectra", "write_spectra_figures"]

PLOT_VARIABLES = (("theta_ratio", "θ_max / θ_ov"), ("roof_drift_ratio", "roof drift ratio"),
                  ("base_shear_coefficient", "V_b,max / W"), ("overturned_fraction", "fraction overturned"),
                  ("overturned", "overturned"))
"""The panels, top to bottom (those the dataset holds): variable, axis label."""

MAX_FIGURES = 48
"""Combinations of the other swept dims that :func:`write_spectra_figures` draws at most."""


def plot_spectra(summary, path, *, x=None, dimensionless=False, select=None, title=""):
    """Spectra from a summary dataset (:func:`rockflex.studies.spectra.summarize`): one
    panel per response variable, the response against T_1 (or the pulse period), one
    curve per aspect ratio, the median with a 16–84 % band. ``dimensionless``: against
    p/ω_1 (records) or ω_p/p (pulses). ``select``: {dim: value} for the other dims
    (default: their first values). A :func:`~rockflex.studies.spectra.run_sweep` dataset
    works too (one curve per aspect ratio, no band; select the record). Returns the path."""
    from matplotlib.figure import Figure

    path = check_plot_path(path)
    s = summary
    if x is None:
        x = "pulse_period" if "pulse_period" in s.dims else "period"
    if x not in s.dims:
        raise InputError("plot", f"the spectrum has no {x} axis to plot against")
    hue = "aspect_ratio" if "aspect_ratio" in s.dims and x != "aspect_ratio" else None
    sel = {d: s[d].values[0] for d in s.dims if d not in (x, hue, "quantile")}
    sel.update(select or {})
    s = s.sel({k: v for k, v in sel.items() if k in s.dims})
    if dimensionless:
        xcoord, xlabel = ("omega_p_over_p", "ω_p / p") if x == "pulse_period" else ("p_over_omega1", "p / ω₁")
    else:
        xcoord, xlabel = x, {"period": "T₁ [s]", "pulse_period": "T_p [s]"}.get(x, x)
    hues = list(s[hue].values) if hue else [None]
    variables = [(v, lab) for v, lab in PLOT_VARIABLES if v in s]
    height = 2.4 * len(variables) + 0.6
    fig = Figure(figsize=(7.5, height))
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.45 / height, top=1 - 0.3 / height, hspace=0.1)
    axes = fig.subplots(len(variables), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (var, label) in zip(axes, variables):
        _panel(ax, s, var, label, xcoord, hue, hues)
    if hue:
        axes[0].legend(fontsize=7, ncol=min(4, len(hues)))
    axes[-1].set_xlabel(xlabel)
    where = ", ".join(f"{k} = {_fmt(v)}" for k, v in sel.items() if k in summary.dims)
    n_rec = int(summary.coords["records"]) if "records" in summary.coords else 0
    band = (f"median and 16–84 % of {n_rec} records" if n_rec > 1 else "") if "quantile" in s.dims else ""
    parts = [f"{summary.attrs.get('model', '')} model", band, where]
    axes[0].set_title(title or "; ".join(p for p in parts if p), fontsize=9)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format=path.suffix[1:].lower())
    return path


def _panel(ax, s, var: str, label: str, xcoord: str, hue, hues: list):
    """One variable against ``xcoord``, one curve per hue; the band between the first
    and last quantiles of a summary."""
    import matplotlib
    cmap = matplotlib.colormaps["viridis"]
    for i, h in enumerate(hues):
        c = cmap(i / max(1, len(hues) - 1) * 0.9)
        sub = s if h is None else s.sel({hue: h})
        xs = np.asarray(sub[xcoord].values, dtype=float)
        order = np.argsort(xs)
        xs = xs[order]
        name = None if h is None else f"{hue.replace('_', ' ')} {h:g}"
        if "quantile" in sub[var].dims:
            q = sub["quantile"].values
            med = sub[var].sel(quantile=0.5).values[order]
            lo, hi = sub[var].sel(quantile=q[0]).values[order], sub[var].sel(quantile=q[-1]).values[order]
            ax.fill_between(xs, lo, hi, color=c, alpha=0.18, lw=0)
            ax.plot(xs, med, color=c, lw=1.4, label=name)
        else:
            ax.plot(xs, sub[var].values.astype(float)[order], color=c, lw=1.4, label=name)
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
    if var in ("overturned_fraction", "overturned"):
        ax.set_ylim(-0.03, 1.03)


def _fmt(v):
    if isinstance(v, (float, np.floating)):
        return f"{float(v):g}"
    return str(v)


def _combinations(summary, x, hue, limit=MAX_FIGURES):
    others = [d for d in summary["theta_max"].dims if d not in (x, hue, "quantile")]
    if not others:
        return [{}]
    grids = [list(summary[d].values) for d in others]
    combos = []
    for vals in np.ndindex(*[len(g) for g in grids]):
        combos.append({d: grids[i][j] for i, (d, j) in enumerate(zip(others, vals))})
        if len(combos) >= limit:
            break
    return combos


def write_spectra_figures(summary, out_dir, ds=None) -> list[Path]:
    """``spectra[-<dims>].png`` (against T_1 or T_p) and ``spectra-dimensionless[-<dims>].png``
    (against p/ω_1 or ω_p/p), one pair per combination of the other swept dims (at most
    :data:`MAX_FIGURES`). Pulse sweeps plot ``ds`` (the
    :func:`~rockflex.studies.spectra.run_sweep` results) with one figure per pulse kind
    rather than statistics across kinds. Returns the paths."""
    out_dir = Path(out_dir)
    x = "pulse_period" if "pulse_period" in summary.dims else "period"
    if x == "pulse_period" and ds is not None:
        summary = ds
    if x not in summary.dims or summary.sizes[x] < 2:
        return []
    hue = "aspect_ratio" if "aspect_ratio" in summary.dims else None
    paths = []
    for combo in _combinations(summary, x, hue):
        tag = "".join(f"-{'' if d == 'record' else d}{_fmt(v)}" for d, v in combo.items()
                      if summary.sizes[d] > 1)
        tag = re.sub(r"[^A-Za-z0-9_.+-]", "_", tag)
        for dimless, stem in ((False, "spectra"), (True, "spectra-dimensionless")):
            paths.append(plot_spectra(summary, out_dir / f"{stem}{tag}.png", x=x, dimensionless=dimless,
                                      select=combo))
    return paths
