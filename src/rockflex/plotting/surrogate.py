"""Figures of how well the k-mode surrogate tracks the full model (paper §5, Figs 9 and 10,
the R² per record over a record suite, and the distributions of the peak ratios
reduced/full); they take arrays as data."""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_surrogate_scatter", "plot_suite_r2", "suite_r2_figure", "plot_peak_ratios", "off_scale",
           "R2_LOWER", "RATIO_LIMITS"]

R2_LOWER = -1.0
"""Lower limit of the R² axis. R² runs from 1 down to −∞, and where rocking is marginal
it does go there (−44 635 for one podium record of ``paper --quick``): a record whose
buildings barely uplift has almost no variance to explain. A symmetric-log axis would
show such a value, but it spends most of the height on decades that mean the same thing
(worse than predicting every building's mean) and squeezes 0.8–1, where the paper's
values and the useful distinctions are, into a sliver. So the axis is linear from −1
(error variance twice the variance of the response; R² < 0 is already a fail) to 1, and
the points below are drawn on the lower edge as ▼, counted and the lowest value printed."""
RATIO_LIMITS = (0.2, 5.0)
_RATIO_TICKS = (0.2, 0.5, 0.8, 1.0, 1.25, 2.0, 5.0)
"""x-range of the ratio figure (reduced/full, log axis); ratios outside are drawn at the
edges and counted."""

_PEAKS = (("u_max", "u_max (roof)", "mm", 1e3), ("theta_max", "θ_max", "mrad", 1e3))


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_surrogate_scatter(values: dict, overturned: tuple, r2: dict, paper_r2: dict, path: Path,
                           title: str) -> Path:
    """Full model vs 2DOF surrogate, u_max and θ_max, 1:1 line, R², overturned marked;
    ``path`` (.png) and the same name in .pdf.

    Parameters
    ----------
    values : {"u_max": (full, surrogate) [m], "theta_max": (full, surrogate) [rad]},
        arrays over the buildings
    overturned : (full, surrogate), bool arrays over the buildings
    r2, paper_r2 : {"u_max": R², "theta_max": R²}, ours (about the 1:1 line) and the paper's
    """
    plt = _plt()
    path = Path(path)
    ov_f, ov_s = (np.asarray(o).astype(bool) for o in overturned)
    keep = ~ov_f & ~ov_s
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), constrained_layout=True)
    for ax, (q, name, unit, fac) in zip(axes, _PEAKS):
        x, y = values[q][0] * fac, values[q][1] * fac
        ax.scatter(x[keep], y[keep], s=16, color="C0", label=f"{keep.sum()} buildings")
        if (~keep).any():
            ax.scatter(x[~keep], y[~keep], s=30, marker="x", color="C3",
                       label=f"overturned: full {ov_f.sum()}, 2DOF {ov_s.sum()} (excluded from R²)")
        hi = max(np.max(x), np.max(y)) * 1.05 if x.size else 1.0
        ax.plot([0, hi], [0, hi], color="k", lw=0.8, label="1:1")
        ax.set_xlim(0, hi)
        ax.set_ylim(0, hi)
        ax.set_aspect("equal")
        ax.set_xlabel(f"full model {name} [{unit}]")
        ax.set_ylabel(f"2DOF surrogate {name} [{unit}]")
        ax.set_title(f"{name}: R² = {r2[q]:.3f} (paper {paper_r2[q]})", fontsize=10)
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=11)
    fig.savefig(path, dpi=150)
    fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)
    return path


def _number(x: float) -> str:
    """A value for an annotation: −44,635 rather than −4.464e+04."""
    return f"{x:,.0f}" if abs(x) >= 1000 else f"{x:.3g}"


def off_scale(values, lower: float | None = None, upper: float | None = None) -> dict:
    """The finite ``values`` as drawn on an axis limited to [lower, upper] (None: no limit):
    ``shown`` (clipped onto the limits), ``below`` and ``above`` (counts clipped),
    ``min`` and ``max`` (of the finite values, NaN if none) and ``missing`` (NaN count)."""
    v = np.asarray(values, float).ravel()
    fin = v[np.isfinite(v)]
    lo = -np.inf if lower is None else lower
    hi = np.inf if upper is None else upper
    return {"shown": np.clip(fin, lo, hi), "below": int((fin < lo).sum()), "above": int((fin > hi).sum()),
            "min": float(fin.min()) if fin.size else float("nan"),
            "max": float(fin.max()) if fin.size else float("nan"), "missing": int(v.size - fin.size)}


def suite_r2_figure(r2: dict, paper_r2: dict, scales: dict, *, lower: float = R2_LOWER):
    """The figure of :func:`plot_suite_r2` (a matplotlib Figure, not saved; close it)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True, sharey=True)
    jitter = np.random.default_rng(0)
    for ax, base in zip(axes, r2):
        labels = []
        for i, (q, _, _, _) in enumerate(_PEAKS, start=1):
            labels.append("u_max" if q == "u_max" else "θ_max")
            v = np.asarray(r2[base][q], float)
            clip = off_scale(v, lower)
            fin = v[np.isfinite(v)]
            if fin.size:
                # the box holds every record's R² (its quartiles are the true ones; the axis cuts it)
                ax.boxplot([fin], positions=[i], showfliers=False, widths=0.5)
            x = np.full(fin.size, float(i)) + jitter.uniform(-0.12, 0.12, fin.size)
            on = fin >= lower
            ax.scatter(x[on], fin[on], s=8, alpha=0.5, color="C0")
            if clip["below"]:
                ax.scatter(x[~on], np.full(clip["below"], lower), marker="v", s=30, color="C3", zorder=4,
                           clip_on=False)
                ax.annotate(f"{clip['below']} below {lower:g}\n(min {_number(clip['min'])})", (i, lower),
                            xytext=(14, 2), textcoords="offset points", ha="left", va="bottom", fontsize=7,
                            color="C3")
            ax.annotate(f"{fin.size} records" + (f", {clip['missing']} without R² (nothing rocks)"
                                                 if clip["missing"] else ""),
                        (i, 1.0), xytext=(0, 9), textcoords="offset points", ha="center", va="bottom",
                        fontsize=7, color="0.3")
        ax.set_xticks([1, 2], labels)
        ax.set_xlim(0.4, 2.6)
        for q_i, (q, _, _, _) in enumerate(_PEAKS, start=1):
            ax.scatter([q_i], [paper_r2[base][q]], marker="*", s=120, color="C3", zorder=5,
                       label="paper (Northridge)" if q_i == 1 else None)
        ax.axhline(0.8, color="grey", lw=0.8, ls="--")
        ax.set_title(f"{base} ({'×%g' % scales[base]} records)")
        ax.set_ylabel(f"R² of the 2DOF surrogate, per record (▼: below {lower:g})")
        ax.set_ylim(lower - 0.03, 1.15)
        ax.legend(fontsize=8, loc="lower left")
        ax.grid(alpha=0.3)
    fig.suptitle("FEMA P695 far-field + near-field components: surrogate R² per record", fontsize=11)
    return fig


def plot_suite_r2(r2: dict, paper_r2: dict, scales: dict, path: Path, *, lower: float = R2_LOWER) -> Path:
    """Distribution of the surrogate's R² per record (u_max and θ_max), one panel per base,
    the axis cut at ``lower`` (:data:`R2_LOWER`; the records below are drawn on its edge and
    counted); ``path`` (.png) and the same name in .pdf.

    Parameters
    ----------
    r2 : {base: {"u_max": array over records, "theta_max": ...}} (NaN: no R²)
    paper_r2 : {base: {"u_max": R², "theta_max": R²}} (the paper's, on Northridge)
    scales : {base: factor on the records}
    """
    plt = _plt()
    path = Path(path)
    fig = suite_r2_figure(r2, paper_r2, scales, lower=lower)
    fig.savefig(path, dpi=150)
    fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)
    return path


def plot_peak_ratios(ratios: dict, summaries: dict, path: Path, *, title: str, within: float = 0.10,
                     reference: dict | None = None, reference_label: str = "") -> Path:
    """Distributions of the peak ratios reduced/full, one panel per base (rows) and
    quantity (columns), log x-axis, the ±``within`` band shaded, median and 10–90 % band
    marked, bars as shares of the runs; ratios outside :data:`RATIO_LIMITS` are drawn in
    the edge bins and counted.
    ``path`` (.png) and the same name in .pdf.

    Parameters
    ----------
    ratios : {base: {"u_max": ratios, "theta_max": ratios}} (1-D, dimensionless)
    summaries : {base: {quantity: {"n", "median", "p10", "p90", "within_10pct", …}}} of ``ratios``
    reference : optional second set of ratios, same layout (drawn as a step outline)
    """
    plt = _plt()
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter
    path = Path(path)
    lo, hi = RATIO_LIMITS
    bins = np.geomspace(lo, hi, 57)
    bases = list(ratios)
    fig, axes = plt.subplots(len(bases), 2, figsize=(10, 3.0 * len(bases) + 0.6), constrained_layout=True,
                             squeeze=False)
    for row, base in zip(axes, bases):
        for ax, (q, name, _, _) in zip(row, _PEAKS[::-1]):
            ax.axvspan(1 - within, 1 + within, color="C2", alpha=0.15, lw=0, label=f"±{within:.0%}")
            ax.axvline(1.0, color="k", lw=0.8)
            r = np.asarray(ratios[base][q], float)
            clip = off_scale(r, lo, hi)
            # shares of runs per bin, so that a reference of fewer runs has the same scale
            if clip["shown"].size:
                ax.hist(clip["shown"], bins=bins, weights=np.full(clip["shown"].size, 1 / clip["shown"].size),
                        color="C0", alpha=0.75, label=f"{r.size} runs")
            if reference is not None and np.size(reference[base][q]):
                ref = off_scale(reference[base][q], lo, hi)["shown"]
                ax.hist(ref, bins=bins, weights=np.full(ref.size, 1 / ref.size), histtype="step", color="C1",
                        lw=1.2, label=f"{reference_label} ({ref.size} runs)")
            st = summaries[base][q]
            if st["n"]:
                ax.axvline(st["median"], color="C3", lw=1.2, label="median")
                for p in ("p10", "p90"):
                    ax.axvline(st[p], color="C3", lw=0.8, ls="--", label="10–90 %" if p == "p10" else None)
                text = (f"median {st['median']:.3f}\n10–90 %: {st['p10']:.2f}–{st['p90']:.2f}\n"
                        f"within ±{within:.0%}: {st['within_10pct']:.0%}")
            else:
                text = "no run counts"
            if clip["below"] or clip["above"]:
                text += f"\noff scale: {clip['below']} < {lo:g}, {clip['above']} > {hi:g}"
            if q == "theta_max" and "rocks_reduced_only" in st:
                text += (f"\nrock in full only {st['rocks_full_only']},\n"
                         f"in 2DOF only {st['rocks_reduced_only']} (not shown)")
            ax.text(0.02, 0.97, text, transform=ax.transAxes, va="top", fontsize=7,
                    bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})
            ax.set_xscale("log")
            ax.set_xlim(lo, hi)
            ax.xaxis.set_major_locator(FixedLocator([t for t in _RATIO_TICKS if lo <= t <= hi]))
            ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.set_xlabel(f"{name}: 2DOF / full model")
            ax.set_ylabel("share of the runs")
            ax.set_title(f"{base}: {name}", fontsize=10)
            ax.legend(fontsize=7, loc="upper right")
            ax.grid(alpha=0.3, which="both")
    fig.suptitle(title, fontsize=11)
    fig.savefig(path, dpi=150)
    fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)
    return path
