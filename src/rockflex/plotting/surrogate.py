"""Figures of how well the k-mode surrogate tracks the full model (paper §5, Figs 9 and 10,
and the R² per record over a record suite); they take arrays as data."""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_surrogate_scatter", "plot_suite_r2"]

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


def plot_suite_r2(r2: dict, paper_r2: dict, scales: dict, path: Path) -> Path:
    """Distribution of the surrogate's R² per record (u_max and θ_max), one panel per base;
    ``path`` (.png) and the same name in .pdf.

    Parameters
    ----------
    r2 : {base: {"u_max": array over records, "theta_max": ...}} (NaN: no R²)
    paper_r2 : {base: {"u_max": R², "theta_max": R²}} (the paper's, on Northridge)
    scales : {base: factor on the records}
    """
    plt = _plt()
    path = Path(path)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True, sharey=True)
    for ax, base in zip(axes, r2):
        data, labels = [], []
        for q, _, _, _ in _PEAKS:
            v = np.asarray(r2[base][q], float)
            data.append(v[np.isfinite(v)])
            labels.append("u_max" if q == "u_max" else "θ_max")
        ax.boxplot(data, showfliers=True)
        ax.set_xticks([1, 2], labels)
        for i, v in enumerate(data, start=1):
            ax.scatter(np.full(v.size, i) + np.random.default_rng(0).uniform(-0.12, 0.12, v.size), v, s=8,
                       alpha=0.5, color="C0")
        for q_i, (q, _, _, _) in enumerate(_PEAKS, start=1):
            ax.scatter([q_i], [paper_r2[base][q]], marker="*", s=120, color="C3", zorder=5,
                       label="paper (Northridge)" if q_i == 1 else None)
        ax.axhline(0.8, color="grey", lw=0.8, ls="--")
        ax.set_title(f"{base} ({'×%g' % scales[base]} records)")
        ax.set_ylabel("R² of the 2DOF surrogate, per record")
        ax.set_ylim(min(0.0, *(np.min(d) for d in data if d.size)) - 0.02, 1.02)
        ax.legend(fontsize=8, loc="lower left")
        ax.grid(alpha=0.3)
    fig.suptitle("FEMA P695 far-field + near-field components: surrogate R² per record", fontsize=11)
    fig.savefig(path, dpi=150)
    fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)
    return path
