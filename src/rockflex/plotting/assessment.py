"""Figures of a code assessment (``rockflex assess``): the scaled suite against its target
spectrum (:func:`plot_suite_spectra`) and each record's demands against the limits
(:func:`plot_demands`). They take arrays as data."""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from ..io.output import atomic_path, check_plot_path

__all__ = ["plot_suite_spectra", "plot_demands"]


def plot_suite_spectra(path, *, target_periods, target_sa, periods, spectra, names: Sequence[str], mean,
                       period_range, ratio: float = 0.9, T1: float | None = None, title: str = "") -> Path:
    """The target spectrum, each scaled record's spectrum and the suite mean over the
    scaling range, with ``ratio`` × target (the 90 % line of ASCE 7-16 §16.2.3.2).

    Parameters
    ----------
    target_periods, target_sa : the target on a wide grid [s], [g]
    periods : shape (m,) the scaling grid [s];  spectra : shape (n, m) [g];  mean : shape (m,) [g]
    names : n record names;  period_range : (lo, hi) [s];  T1 : marked if given
    """
    from matplotlib.figure import Figure

    path = check_plot_path(path)
    tp, ts = np.asarray(target_periods, float), np.asarray(target_sa, float)
    T, S = np.asarray(periods, float), np.asarray(spectra, float)
    fig = Figure(figsize=(8.5, 5.2), constrained_layout=True)
    ax = fig.subplots()
    import matplotlib
    cmap = matplotlib.colormaps["tab20"]
    for i, name in enumerate(names):
        ax.plot(T, S[i], lw=0.8, alpha=0.8, color=cmap(i % 20), label=name)
    lo, hi = period_range
    ax.axvspan(lo, hi, color="0.93", zorder=0)
    ax.plot(tp, ts, color="k", lw=2.0, label="target")
    inside = (tp >= lo * (1 - 1e-9)) & (tp <= hi * (1 + 1e-9))
    ax.plot(tp[inside], ratio * ts[inside], color="k", lw=1.2, ls="--", label=f"{ratio:.0%} of target")
    ax.plot(T, np.asarray(mean, float), color="C3", lw=2.2, label="suite mean")
    if T1 is not None:
        ax.axvline(T1, color="0.4", lw=0.8, ls=":")
        ax.annotate(f"T₁ = {T1:.3g} s", (T1, 0.02), xycoords=("data", "axes fraction"), fontsize=8,
                    rotation=90, ha="right", va="bottom", color="0.3")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("period T [s]")
    ax.set_ylabel("Sa [g] (5 % damping)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2, loc="lower left")
    ax.set_title(title or f"{len(names)} scaled records, period range [{lo:.3g}, {hi:.3g}] s (shaded)",
                 fontsize=10)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    return path


def plot_demands(path, *, names: Sequence[str], panels: Sequence[dict], unacceptable=None, overturned=None,
                 title: str = "") -> Path:
    """Each record's demand, one panel per quantity, against the limits.

    Parameters
    ----------
    names : the n records
    panels : dicts with ``label``, ``values`` (n,), and optionally ``limit`` (the limit on
        the mean, solid line), ``record_limit`` (above it a record is unacceptable,
        dashed), ``mean`` (the suite's mean as checked, dotted)
    unacceptable, overturned : n booleans (red bars; "OT" over an overturned record)
    """
    from matplotlib.figure import Figure

    path = check_plot_path(path)
    n = len(names)
    bad = np.zeros(n, bool) if unacceptable is None else np.asarray(unacceptable, bool)
    over = np.zeros(n, bool) if overturned is None else np.asarray(overturned, bool)
    height = 2.2 * len(panels) + 1.0
    fig = Figure(figsize=(max(7.0, 0.55 * n + 2), height), constrained_layout=True)
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    x = np.arange(n)
    for ax, p in zip(axes, panels):
        v = np.asarray(p["values"], float)
        ax.bar(x, v, color=np.where(bad, "C3", "C0"), width=0.7)
        for i in np.flatnonzero(over):
            ax.annotate("OT", (x[i], v[i]), ha="center", va="bottom", fontsize=7, color="C3")
        if p.get("limit") is not None:
            ax.axhline(p["limit"], color="k", lw=1.3, label=f"limit on the mean {p['limit']:.4g}")
        if p.get("record_limit") is not None:
            ax.axhline(p["record_limit"], color="C3", lw=1.0, ls="--",
                       label=f"unacceptable above {p['record_limit']:.4g}")
        if p.get("mean") is not None:
            ax.axhline(p["mean"], color="C2", lw=1.3, ls=":", label=f"suite mean {p['mean']:.4g}")
        lines = [float(p[k]) for k in ("limit", "record_limit", "mean") if p.get(k) is not None]
        tops = [float(np.nanmax(v)) if v.size else 0.0] + lines
        ax.set_ylim(0, 1.12 * max(tops) if max(tops) > 0 else 1)
        ax.set_ylabel(p["label"], fontsize=8)
        ax.grid(alpha=0.3, axis="y")
        if any(p.get(k) is not None for k in ("limit", "record_limit", "mean")):
            ax.legend(fontsize=7, loc="best")
    axes[-1].set_xticks(x)
    axes[-1].set_xticklabels(names, rotation=60, fontsize=8)
    if title:
        axes[0].set_title(title, fontsize=10)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    return path
