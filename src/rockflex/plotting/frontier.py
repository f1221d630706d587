"""The accuracy–cost frontier of the reduced models (paper report, beyond §5): the fraction
of rocking cases a model gets right against its speed, one panel per base; it takes the
study's summary as data."""
from __future__ import annotations

from pathlib import Path

__all__ = ["plot_frontier"]

_STYLES = {"surrogate": ("C0", "o", "k fixed-base modes (k = 1: the paper's 2DOF)"),
           "surrogate-ma": ("C3", "s", "2DOF + mode-acceleration recovery")}


def plot_frontier(frontier: dict, path: Path, *, right_fraction: float, title: str) -> Path:
    """``path`` (.png) and the same name in .pdf.

    Parameters
    ----------
    frontier : {base: {"models": [{"model", "modes", "label", "right", "theta_within_10pct",
        "u_within_10pct", "analyses_per_second"}, …], "cheapest_right": label}}, the full model
        (``model == "full"``) among the models
    right_fraction : the bar drawn dashed (0–1)
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    path = Path(path)
    bases = list(frontier)
    fig, axes = plt.subplots(1, len(bases), figsize=(5.2 * len(bases), 4.4), constrained_layout=True,
                             squeeze=False)
    for ax, base in zip(axes[0], bases):
        rows = frontier[base]["models"]
        for model, (color, marker, label) in _STYLES.items():
            sel = [r for r in rows if r["model"] == model]
            x = [r["analyses_per_second"] for r in sel]
            ax.plot(x, [100 * r["right"] for r in sel], color=color, marker=marker, label=label)
            ax.plot(x, [100 * r["theta_within_10pct"] for r in sel], color=color, ls=":", lw=0.8,
                    marker="." if len(sel) == 1 else None,
                    label="θ_max alone within ±10 %" if model == "surrogate" else None)
            for r in sel:
                ax.annotate(str(r["modes"]), (r["analyses_per_second"], 100 * r["right"]), fontsize=7,
                            xytext=(3, -9), textcoords="offset points", color=color)
        full = next(r for r in rows if r["model"] == "full")
        ax.plot([full["analyses_per_second"]], [100 * full["right"]], "k*", ms=10, label="full model")
        best = next(r for r in rows if r["label"] == frontier[base]["cheapest_right"])
        ax.plot([best["analyses_per_second"]], [100 * best["right"]], "o", ms=14, mfc="none", mec="C2",
                mew=2, label=f"cheapest right: {best['label']}")
        ax.axhline(100 * right_fraction, color="k", ls="--", lw=0.8)
        ax.set_xscale("log")
        ax.set_ylim(0, 102)
        ax.set_xlabel("analyses per second (one process)")
        ax.set_ylabel("rocking cases right [%]: θ_max and u_max within ±10 %")
        ax.set_title(f"{base}: {frontier[base]['rocking_cases']} rocking cases", fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="lower left")
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=150)
    fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)
    return path
