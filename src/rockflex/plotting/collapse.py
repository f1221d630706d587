"""Figures of a collapse (overturning) margin study and of a design search: the IDA curves
of every record (:func:`plot_ida`), the collapse fragility with S_MT marked
(:func:`plot_collapse_fragility`), and each design criterion against the varied field
(:func:`plot_design_curve`). They take plain data (the ``collapse`` and ``design.json``
documents)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.output import atomic_path, check_plot_path

__all__ = ["plot_ida", "plot_collapse_fragility", "plot_design_curve"]


def _save(fig, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    return path


def plot_ida(path, collapse: dict) -> Path:
    """θ_max/θ_ov against the record's Sa(T₁) [g] per record: the runs below the
    overturning scale (IDA points), the overturning point at θ/θ_ov = 1; S_MT and S_CT
    marked (the set's median Sa), on log axes of Sa."""
    from matplotlib.figure import Figure

    path = check_plot_path(path)
    fig = Figure(figsize=(7.5, 5.0), constrained_layout=True)
    ax = fig.subplots()
    import matplotlib
    cmap = matplotlib.colormaps["viridis"]
    recs = collapse["records"]
    for i, r in enumerate(recs):
        if r["censored"]:
            continue
        sa0 = r["sa_T1_stored"]
        pts = [p for p in r["ida"] if p["fraction"] < 1 and not p["overturned"]]
        x = [p["scale"] * sa0 for p in pts] + [r["collapse_sa"]]
        y = [p["theta_ratio"] for p in pts] + [1.0]
        c = cmap(i / max(len(recs) - 1, 1))
        ax.plot(x, y, "-", lw=0.8, color=c, alpha=0.8)
        ax.plot(x[-1], 1.0, "x", color=c, ms=4)
    ax.axvline(collapse["S_MT"], color="k", ls="--", lw=1.2, label=f"S_MT = {collapse['S_MT']:.3g} g")
    ax.axvline(collapse["S_CT"], color="C3", ls="-", lw=1.2, label=f"S_CT = {collapse['S_CT']:.3g} g")
    ax.axhline(1.0, color="0.5", lw=0.8)
    ax.set_xscale("log")
    ax.set_ylim(0, 1.08)
    ax.set_xlabel("Sa(T₁) of the record [g] (5 % damping)")
    ax.set_ylabel("θ_max / θ_ov")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(f"IDA of {len(recs)} records ({collapse['sdc']}); × overturning", fontsize=10)
    return _save(fig, path)


def plot_collapse_fragility(path, collapse: dict) -> Path:
    """The fraction of the set overturned against the set's median Sa(T₁) (steps), the
    P695 fragility (median SSF · S_CT, β_total), the record-to-record lognormal fit, and
    S_MT marked with P(overturn | MCE)."""
    from matplotlib.figure import Figure
    from scipy.stats import norm

    path = check_plot_path(path)
    snrt = collapse["SNRT_anchored"]
    x = np.sort([r["collapse_factor"] * snrt for r in collapse["records"] if not r["censored"]])
    n = len(collapse["records"])
    fig = Figure(figsize=(7.0, 4.6), constrained_layout=True)
    ax = fig.subplots()
    if x.size:
        ax.step(np.concatenate([[x[0] / 1.5], x]), np.arange(x.size + 1) / n, where="post", color="0.3",
                label="fraction of the set overturned")
    lo = min(collapse["S_MT"], x[0] if x.size else collapse["S_MT"]) / 3
    hi = max(collapse["S_CT"], x[-1] if x.size else collapse["S_CT"]) * 3
    s = np.geomspace(lo, hi, 300)
    med = collapse["SSF"] * collapse["S_CT"]
    ax.plot(s, norm.cdf(np.log(s / med) / collapse["beta_total"]), color="C3", lw=2,
            label=f"P695: median SSF·S_CT = {med:.3g} g, β_total = {collapse['beta_total']:.3g}")
    if collapse.get("fit_beta") and np.isfinite(collapse["fit_beta"]):
        ax.plot(s, norm.cdf(np.log(s / collapse["fit_median"]) / collapse["fit_beta"]), color="C0", ls="--",
                label=f"fit: median {collapse['fit_median']:.3g} g, β_RTR = {collapse['fit_beta']:.3g}")
    ax.axvline(collapse["S_MT"], color="k", ls=":", lw=1.2)
    ax.annotate(f"S_MT = {collapse['S_MT']:.3g} g\nP(overturn | MCE) = {collapse['probability_mce']:.2g}",
                (collapse["S_MT"], 0.6), xytext=(4, 0), textcoords="offset points", fontsize=8, ha="left")
    ax.set_xscale("log")
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("median Sa(T₁) of the normalized set [g]")
    ax.set_ylabel("P(overturn)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper left")
    verdict = "passes" if collapse["passes"] else "fails"
    ax.set_title(f"ACMR = {collapse['ACMR']:.3g} vs {collapse['ACMR_limit']:.3g} acceptable: {verdict}",
                 fontsize=10)
    return _save(fig, path)


def plot_design_curve(path, design: dict) -> Path:
    """Each criterion's value against the varied field (one panel each; grid points as
    dots, bisection points as crosses), its limit as a line and the answer marked."""
    from matplotlib.figure import Figure

    path = check_plot_path(path)
    names = list(design["criteria"])
    fig = Figure(figsize=(7.5, 1.9 + 1.9 * len(names)), constrained_layout=True)
    axes = np.atleast_1d(fig.subplots(len(names), 1, sharex=True))
    pts = sorted(design["curve"], key=lambda p: p["value"])
    for ax, name in zip(axes, names):
        for stage, marker in (("grid", "o"), ("bisection", "x")):
            sel = [p for p in pts if p["stage"] == stage and p["criteria"][name]["value"] is not None]
            ax.plot([p["value"] for p in sel], [p["criteria"][name]["value"] for p in sel], marker, ms=5,
                    color="C0" if stage == "grid" else "C1", label=stage)
        line = [p for p in pts if p["criteria"][name]["value"] is not None]
        ax.plot([p["value"] for p in line], [p["criteria"][name]["value"] for p in line], "-", lw=0.8,
                color="0.5")
        ax.axhline(design["criteria"][name]["limit"], color="C3", lw=1.2, ls="--", label="limit")
        if design["value"] is not None:
            ax.axvline(design["value"], color="k", lw=1.2, label=f"answer {design['value']:.4g}")
        ax.set_ylabel(name, fontsize=8)
        ax.grid(alpha=0.3)
        if design["criteria"][name].get("log"):
            ax.set_yscale("log")
    axes[0].legend(fontsize=7, loc="best")
    axes[-1].set_xlabel(design["field"])
    axes[0].set_title(f"design: {design['seek']} {design['field']} meeting every criterion", fontsize=10)
    return _save(fig, path)
