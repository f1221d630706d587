"""The energy balance of a run (compiled): the work of the ground and of damping over a
(sub)step by Gauss quadrature on the exact solution, and the kinetic energy at impacts.

The input power is ``P_in = −ü_g eᵀż`` (``OUT_POWER``), the damping power ``żᵀ C ż``
with the rocking-phase C's diagonal (the only damping of the modal coordinates); θ̇ has
no damping, so its term is skipped. Each function returns ``(∫ P_in, ∫ P_d, ∫ |P_in|)``;
the kernel adds them up with :func:`add_work`.
"""
from __future__ import annotations

from numba import njit

from .coefficients import ENERGY_PANEL_ANGLE
from .propagation import advance, dot_re
from .records import WORK_DAMPING, WORK_GROSS, WORK_INPUT

__all__ = ["energy_quadrature", "fast_energy", "kinetic", "add_work"]


@njit(cache=True)
def energy_quadrature(prop, power_row, Vvel, sgn, y0, tau, uc, slope, damp, nodes, weights, work):
    """∫ input power, ∫ damping power and ∫ |input power| over (0, τ) by 4-point
    Gauss–Legendre on the exact solution (``power_row``: the OUT_POWER row, ``Vvel`` the
    velocity rows of V), on panels short enough that the fastest mode
    turns by at most ENERGY_PANEL_ANGLE radians in each (so the error stays near round-off)."""
    lam = prop.lam
    lam_max = 0.0
    for i in range(lam.size):
        if abs(lam[i]) > lam_max:
            lam_max = abs(lam[i])
    panels = int(lam_max * tau / ENERGY_PANEL_ANGLE) + 1
    width = tau / panels
    w_in = 0.0
    w_d = 0.0
    w_abs = 0.0
    nv = damp.size
    for pnl in range(panels):
        left = pnl * width
        for g in range(nodes.size):
            t = left + 0.5 * width * (1.0 + nodes[g])
            advance(prop, sgn, y0, t, uc, slope, work)
            u = uc + slope * t
            pin = -u * dot_re(power_row, work)
            w_in += 0.5 * width * weights[g] * pin
            w_abs += 0.5 * width * weights[g] * abs(pin)
            pd = 0.0
            for i in range(1, nv):
                v = dot_re(Vvel[i], work)
                pd += damp[i] * v * v
            w_d += 0.5 * width * weights[g] * pd
    return w_in, w_d, w_abs


@njit(cache=True)
def fast_energy(EN, A0, A1, AC, GT, GW, sgn, y, u0, u1, h, power_row, Vvel, damp, work):
    """∫ input power, ∫ damping power and ∫ |input power| over one nominal step, at
    precomputed quadrature nodes (times GT, weights GW; ``EN, A0, A1, AC`` the step to
    them, ``power_row`` the OUT_POWER row, ``Vvel`` the velocity rows of V)."""
    w_in = 0.0
    w_abs = 0.0
    w_d = 0.0
    nv = damp.size
    for g in range(GW.size):
        for i in range(EN.shape[1]):
            work[i] = EN[g, i] * y[i] + A0[g, i] * u0 + A1[g, i] * u1 + sgn * AC[g, i]
        u = u0 + (u1 - u0) * (GT[g] / h)
        pd = 0.0
        for i in range(1, nv):
            v = dot_re(Vvel[i], work)
            pd += damp[i] * v * v
        pin = -u * dot_re(power_row, work)
        w_in += GW[g] * pin
        w_abs += GW[g] * abs(pin)
        w_d += GW[g] * pd
    return w_in, w_d, w_abs


@njit(cache=True, forceinline=True)
def add_work(acc, w):
    """acc[WORK_INPUT, WORK_DAMPING, WORK_GROSS] += the three integrals ``w`` of a (sub)step."""
    acc[WORK_INPUT] += w[0]
    acc[WORK_DAMPING] += w[1]
    acc[WORK_GROSS] += w[2]


@njit(cache=True)
def kinetic(x, mass, nk):
    """½ żᵀ M ż of the state x (ż = x[nk:])."""
    ke = 0.0
    for a in range(nk):
        for b in range(nk):
            ke += 0.5 * x[nk + a] * mass[a, b] * x[nk + b]
    return ke
