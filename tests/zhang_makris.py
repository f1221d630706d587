"""An independent integration of the linearized rocking block of Zhang & Makris (2001),
"Rocking response of free-standing blocks under cycloidal pulses", J. Eng. Mech. 127(5),
and their closed form of the boundary of overturning without impact (their eq. 47).

Nothing here uses rockflex. The block has frequency parameter ``p`` [rad/s], slenderness
``alpha`` [rad] (the linearized overturning angle) and restitution ``r`` (velocity ratio).
Their linearized equations (eqs 23–24), rotating about the pivot ``s = sign(θ)``::

    θ̈ = p² (θ − s α) − p² a(t)/g

It lifts off from rest when ``|a| > g α``, rotating against the push (``s = −sign a``).
At ``θ = 0`` it impacts: ``θ̇ → r θ̇`` about the other pivot. **Overturning is decided in
the free motion after the pulse**: there ``θ(t) = s α + A e^{pt} + B e^{−pt}`` and the block
overturns if the growing part carries ``|θ|`` away (``s A > 0``); otherwise it returns to
``θ = 0`` and overturns on the other side iff it arrives there faster than ``pα/r`` (a block
that comes back from beyond α arrives faster than pα: for r near 1 it falls the other way).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

G = 9.81


def rock(p, alpha, r, time, accel):
    """Free-motion decision for a ground acceleration sampled at ``time`` (linear between
    samples; zero after the last sample). Returns ``(overturned, impacts, peak)`` with
    ``impacts`` counted up to the end of the record and ``peak`` = max |θ|/α over it."""
    def a(t):
        return float(np.interp(t, time, accel, right=0.0))

    t_end = float(time[-1])
    above = np.flatnonzero(np.abs(accel) > G * alpha)
    if above.size == 0:
        return False, 0, 0.0
    t, y, s, impacts, peak = float(time[above[0]]), np.zeros(2), 0.0, 0, 0.0
    i = above[0]
    if i > 0:                                         # the crossing of |a| = g α, on the linear input
        t = brentq(lambda tt: abs(a(tt)) - G * alpha, time[i - 1], time[i], xtol=1e-14)
    s = -math.copysign(1.0, a(t + 1e-9))
    while t < t_end:
        def rhs(tt, yy, s=s):
            return [yy[1], p * p * (yy[0] - s * alpha) - p * p * a(tt) / G]

        def impact(tt, yy, s=s):
            return yy[0]
        impact.terminal, impact.direction = True, -s
        sol = solve_ivp(rhs, (t, t_end), y, events=impact, method="DOP853", rtol=1e-12, atol=1e-15,
                        max_step=float(np.min(np.diff(time))))
        peak = max(peak, float(np.max(np.abs(sol.y[0]))) / alpha)
        if sol.status != 1:
            y = sol.y[:, -1]
            break
        impacts += 1
        t = float(sol.t_events[0][0])
        v = r * float(sol.y_events[0][0][1])
        s = -s
        y = np.array([0.0, v])
        if abs(v) < 1e-9 * p * alpha:                    # back at rest: lifts again only if pushed
            later = np.flatnonzero((time > t) & (np.abs(accel) > G * alpha))
            if later.size == 0:
                return False, impacts, peak
            t = float(time[later[0]])
            s = -math.copysign(1.0, a(t))
            y = np.zeros(2)
    return free_motion_overturns(p, alpha, r, y, s), impacts, peak


def free_motion_overturns(p, alpha, r, y, s):
    """Does the free motion from ``y = (θ, θ̇)`` about pivot ``s`` overturn? If the growing
    part carries |θ| away (``s A > 0``), yes. Otherwise the block reaches θ = 0, where the
    free motion's energy ``½θ̇² − ½p²(θ − sα)²`` gives ``θ̇₀² = θ̇² − p²(θ − sα)² + p²α²``;
    after the impact (``θ̇ → rθ̇₀``) it overturns on the other side iff ``r|θ̇₀| > pα``, and
    otherwise never (every later return is slower still)."""
    if y[0] == 0.0 and y[1] == 0.0:
        return False
    growing = 0.5 * ((y[0] - s * alpha) + y[1] / p)
    if s * growing > 0.0:
        return True
    v0_sq = y[1] ** 2 - p * p * (y[0] - s * alpha) ** 2 + p * p * alpha * alpha
    return bool(r * r * v0_sq > p * p * alpha * alpha)


def overturning_without_impact_amplitude(ratio: float) -> float:
    """Zhang & Makris (2001) eq. 47 for a one-sine pulse ``a_p sin(ω_p t)``: the least
    ``a_p/(g α)`` that overturns the block without an impact, for ``ω_p/p = ratio``.
    With ψ the phase at lift-off: ``(ω_p/p) sin ψ − cos ψ = −exp[−(p/ω_p)(2π − ψ)]``,
    ``a_p = g α / sin ψ``."""
    def f(psi):
        return ratio * math.sin(psi) - math.cos(psi) + math.exp(-(2.0 * math.pi - psi) / ratio)
    psi = brentq(f, 1e-12, 0.5 * math.pi, xtol=1e-15)
    return 1.0 / math.sin(psi)
