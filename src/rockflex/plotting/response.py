"""Figures of a single time history (:func:`response_figure`, :func:`plot_response`)."""
from __future__ import annotations

from pathlib import Path

from ..io.output import atomic_path, check_plot_path

__all__ = ["response_figure", "plot_response"]

FIGURE_MIMES = ("image/png", "image/svg+xml", "application/pdf", "image/jpeg")
"""The formats IPython may show a matplotlib Figure in."""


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
    theta_ov = resp.hybrid.overturning_angle * 1e3
    if resp.theta_max > 0.5 * theta_ov * 1e-3:
        for sgn in (-1, 1):
            axes[0].axhline(sgn * theta_ov, color="C3", lw=0.8, ls="--", label="θ_ov" if sgn > 0 else None)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title or f"{resp.model} model ({resp.modes} mode{'s' * (resp.modes > 1)}); "
                      f"{resp.uplifts} uplifts, {resp.impacts} impacts"
                      + ("; OVERTURNED" if resp.overturned else ""), fontsize=10)
    _display_inline()
    return fig


def _display_inline() -> None:
    """In IPython (a notebook) with no figure format chosen yet — pyplot never imported,
    so ``%matplotlib inline`` never ran — show a returned Figure as a PNG, as that magic
    would; a format the user chose is left alone."""
    try:
        from IPython import get_ipython
        from IPython.core.pylabtools import select_figure_formats
    except ImportError:
        return
    shell = get_ipython()
    if shell is None:
        return
    from matplotlib.figure import Figure
    formatters = shell.display_formatter.formatters
    if not any(Figure in formatters[m].type_printers for m in FIGURE_MIMES if m in formatters):
        select_figure_formats(shell, {"png"})


def plot_response(resp, path, title: str = "") -> Path:
    """:func:`response_figure` written to ``path`` (format from the suffix)."""
    path = check_plot_path(path)
    fig = response_figure(resp, title)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130, format=path.suffix[1:].lower())
    return path
