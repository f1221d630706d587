"""The energy balance of a run (compiled): the work of the ground and of damping over a
(sub)step — a nominal step in closed form (the Step's quadratic forms), any other by Gauss
quadrature on the exact solution — and the kinetic energy at impacts.

The input power is ``P_in = −ü_g eᵀż`` (``OUT_POWER``), the damping power ``żᵀ C ż``
with the rocking-phase C's diagonal (the only damping of the modal coordinates); θ̇ has
no damping, so its term is skipped. Each function returns ``(∫ P_in, ∫ P_d, |∫ P_in|)``;
the kernel adds them up with :func:`add_work` (the last, summed over the (sub)steps, is the
gross input work: the scale of the balance).
"""
from __future__ import annotations

from numba import njit

from .coefficients import ENERGY_PANEL_ANGLE
from .propagation import advance, dot_re
from .records import WORK_DAMPING, WORK_GROSS, WORK_INPUT

__all__ = ["energy_quadrature", "form_work", "kinetic", "add_work"]


@njit(cache=True)
def energy_quadrature(prop, power_row, Vvel, sgn, y0, tau, uc, slope, damp, nodes, weights, work):
    """∫ input power, ∫ damping power and |∫ input power| over (0, τ) by 4-point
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
    nv = damp.size
    for pnl in range(panels):
        left = pnl * width
        for g in range(nodes.size):
            t = left + 0.5 * width * (1.0 + nodes[g])
            advance(prop, sgn, y0, t, uc, slope, work)
            u = uc + slope * t
            w_in -= 0.5 * width * weights[g] * u * dot_re(power_row, work)
            pd = 0.0
            for i in range(1, nv):
                v = dot_re(Vvel[i], work)
                pd += damp[i] * v * v
            w_d += 0.5 * width * weights[g] * pd
    return w_in, w_d, abs(w_in)


@njit(cache=True)
def form_work(hold, form, band, y, u0, u1, sgn, z):
    """∫ input power, ∫ damping power and |∫ input power| over one nominal step from y, in
    closed form: the Step's forms of ``z = [Re y_1, Im y_1, …, u_0, u_1, s]``
    (:func:`~rockflex.engine.coefficients.work_forms`; row r of the damping form's coordinate
    block read within ``band[:, r]``; ``z`` the scratch of the coordinates)."""
    n = band.shape[1]
    for j in range(n >> 1):               # z ← [Re y_1, Im y_1, …]: the coordinates of the forms
        z[2 * j] = y[j].real
        z[2 * j + 1] = y[j].imag
    f = hold.shape[1] - 3
    p0 = hold[0, f] * u0 + hold[0, f + 1] * u1 + hold[0, f + 2] * sgn
    p1 = hold[1, f] * u0 + hold[1, f + 1] * u1 + hold[1, f + 2] * sgn
    w_d = 0.0
    for r in range(n):
        row = form[r]
        zr = z[r]
        p0 += hold[0, r] * zr
        p1 += hold[1, r] * zr
        acc = 2.0 * (row[f] * u0 + row[f + 1] * u1 + row[f + 2] * sgn)
        for c in range(band[0, r], band[1, r]):
            acc += row[c] * z[c]
        w_d += zr * acc
    Qf0, Qf1, Qf2 = form[f], form[f + 1], form[f + 2]
    w_d += (Qf0[f] * u0 + 2.0 * (Qf0[f + 1] * u1 + Qf0[f + 2] * sgn)) * u0
    w_d += (Qf1[f + 1] * u1 + 2.0 * Qf1[f + 2] * sgn) * u1 + Qf2[f + 2] * sgn * sgn
    w_in = u0 * p0 + u1 * p1
    return w_in, w_d, abs(w_in)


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
