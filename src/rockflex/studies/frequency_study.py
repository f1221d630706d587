"""The parametric study of paper §3: uplifted-to-fixed frequency ratios over a grid of
aspect ratio × fundamental period (Figs 3 and 4).

On a foundation the ratios depend on the building type, ``h*_1/B`` and ``p/ω_1``; on a
podium also on ``γ`` and ``η``. Results are labeled arrays (xarray) with dims
``aspect_ratio`` and ``period``.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..model.buildings import uniform_building
from ..model.rocking import Foundation, Podium
from ..model.uplifted import secular_roots, secular_weights

FOUNDATION_ASPECT_RATIOS = np.linspace(2.5, 20.0, 36)
"""h*_1/B of Fig 3."""
PODIUM_ASPECT_RATIOS = np.linspace(3.0, 15.0, 25)
"""H/B of Fig 4."""
PERIODS = np.linspace(0.4, 4.0, 37)
"""T_1 [s] of Figs 3 and 4."""


def frequency_ratios(kind: str, stories: int, base: str, aspect_ratios=None, periods=None, *,
                     modes: int = 2, story_height: float = 3.0, story_mass: float = 1.0e5,
                     base_mass: float | None = None, gamma: float = 10.0, eta: float | None = None,
                     columns: int = 4, column_half_height: float | None = None) -> xr.Dataset:
    """ω*_n/ω_n for n = 1..``modes`` over aspect ratio × T_1.

    Parameters
    ----------
    kind : "shear" or "flexural" (or "frame" is not offered here: the paper's two extremes)
    stories : N
    base : "foundation" (aspect ratio ``h*_1/B``; base mass ``base_mass``, default one
        floor mass) or "podium" (aspect ratio ``H/B``; ``column_half_height`` H, default
        story-high columns; ``gamma`` = m_b/(N_c m_c); ``eta`` = ιᵀm_sι/m_b, default N,
        i.e. a cap beam of one floor mass)
    aspect_ratios, periods : grids (defaults: the paper's ranges)

    Returns
    -------
    xarray.Dataset with ``ratio`` (mode, aspect_ratio, period), ``p_over_omega1``
    (aspect_ratio, period) where ``p = √(−p²)``, and ``p2`` [s⁻²].
    """
    if base not in ("foundation", "podium"):
        raise ValueError(f"base must be 'foundation' or 'podium', got {base!r}")
    if aspect_ratios is None:
        aspect_ratios = FOUNDATION_ASPECT_RATIOS if base == "foundation" else PODIUM_ASPECT_RATIOS
    periods = PERIODS if periods is None else np.asarray(periods, float)
    aspect_ratios = np.asarray(aspect_ratios, float)
    ratio = np.empty((modes, aspect_ratios.size, periods.size))
    p_over = np.empty((aspect_ratios.size, periods.size))
    p2s = np.empty_like(p_over)
    template = uniform_building(kind, stories, 1.0, story_height=story_height, story_mass=story_mass)
    for j, T in enumerate(periods):
        b = template.with_period(T)
        w = b.modes.frequencies
        for i, ar in enumerate(aspect_ratios):
            if base == "foundation":
                B = b.modes.effective_height[0] / ar
                s = Foundation(b, B, story_mass if base_mass is None else base_mass)
            else:
                H = 0.5 * story_height if column_half_height is None else column_half_height
                cap = b.total_mass / (stories if eta is None else eta)
                s = Podium(b, columns, H, H / ar, cap / (columns * gamma), cap)
            _, roots = secular_roots(s.p2, w, secular_weights(s))
            ratio[:, i, j] = np.sqrt(roots[:modes]) / w[:modes]
            p_over[i, j] = np.sqrt(-s.p2) / w[0]
            p2s[i, j] = s.p2
    coords = {"mode": np.arange(1, modes + 1), "aspect_ratio": aspect_ratios, "period": periods}
    return xr.Dataset(
        {"ratio": (("mode", "aspect_ratio", "period"), ratio),
         "p_over_omega1": (("aspect_ratio", "period"), p_over),
         "p2": (("aspect_ratio", "period"), p2s)},
        coords=coords,
        attrs={"building": kind, "stories": stories, "base": base, "gamma": gamma,
               "eta": float(stories if eta is None else eta)},
    )
