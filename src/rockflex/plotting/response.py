"""Figures of a single time history (:func:`response_figure`, :func:`plot_response`)."""
from __future__ import annotations

from pathlib import Path

from ..io.output import atomic_path, check_plot_path

__all__ = ["response_figure", "plot_response"]


def response_figure(resp, title: str = ""):
    """θ(t), roof displacement and base shear, with the rocking intervals shaded: a
    :class:`matplotlib.figure.Figure` (built without pyplot, so it neither opens a window
    nor changes the backend; a notebook shows it inline)."""
    from matplotlib.figure import Figure

    t = resp.time
    rocking = resp.pivot != 0
    fig = Figure(figsize=(8, 7), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    panels = [(resp.theta * 1e3, "θ [mrad]"), (resp.roof_displacement * 1e3, "roof displacement [mm]"),
              (resp.base_shear / 1e3, "base shear [kN]")]
    for ax, (y, label) in zip(axes, panels):
        ax.plot(t, y, lw=0.8, color="C0")
        ax.fill_between(t, 0, 1, where=rocking, color="C1", alpha=0.15, transform=ax.get_xaxis_transform(),
                        step="post", label="rocking")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    theta_ov = resp.hybrid.system.overturning_angle * 1e3
    if resp.theta_max > 0.5 * theta_ov * 1e-3:
        for sgn in (-1, 1):
            axes[0].axhline(sgn * theta_ov, color="C3", lw=0.8, ls="--", label="θ_ov" if sgn > 0 else None)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title or f"{resp.model} model ({resp.modes} mode{'s' * (resp.modes > 1)}); "
                      f"{resp.uplifts} uplifts, {resp.impacts} impacts"
                      + ("; OVERTURNED" if resp.overturned else ""), fontsize=10)
    return fig


def plot_response(resp, path, title: str = "") -> Path:
    """:func:`response_figure` written to ``path`` (format from the suffix)."""
    path = check_plot_path(path)
    fig = response_figure(resp, title)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130, format=path.suffix[1:].lower())
    return path
