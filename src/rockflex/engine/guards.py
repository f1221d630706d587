"""Guards on the exact solution (compiled): their values, rates and first crossings.

A guard (:class:`~rockflex.engine.events.Guard`) fires when it crosses zero upwards. It
is evaluated at the end of every (sub)step, and inside it whenever the end values and
slopes allow a crossing that the ends do not show (an interior extremum), then located by
bracketed root finding to ``TIME_TOLERANCE``. A phase that starts on its own guard
(rocking starts at ``θ = θ̇ = θ̈ = 0``; DESIGN.md §1 note 12) looks for the guard's first
dip below zero on a geometric grid from the phase start, so that the phase start is
never taken for a crossing and time always advances.

Every function takes the phase's output rows ``rows`` (6, m) and its
:class:`~rockflex.engine.records.Propagator` ``prop``, the numbers of the guards as a
:class:`~rockflex.engine.records.Contact` ``c``, the pivot ``sgn`` and a state ``y0`` at
the start of a (sub)step whose ground acceleration starts at ``uc`` with slope
``slope``; ``work`` is scratch space of y's size.
"""
from __future__ import annotations

from numba import njit

from ..model.hybrid import OUT_MO, OUT_THETA, OUT_THETA_DOT
from .events import GUARD_IMPACT, GUARD_UPLIFT_LEFT, GUARD_UPLIFT_RIGHT
from .propagation import advance, dot_re, dot_re_rate

__all__ = ["TIME_TOLERANCE", "INTERIOR_SCAN", "guard", "guard_rate", "guard_at", "locate", "predicted_return",
           "first_crossing", "bounce_return", "hermite_may_cross"]

TIME_TOLERANCE = 1e-12
"""Events are located to this many seconds."""

INTERIOR_SCAN = 16
"""Sub-intervals scanned for the crossing of an interior maximum that may cross
(:func:`first_crossing`)."""


@njit(cache=True, forceinline=True)
def guard(gk, rows, c, sgn, y, u):
    """Value of guard ``gk`` in state y with ground acceleration u: uplift left
    ``M_o − M_r``, uplift right ``−M_o − M_r``, impact ``−sθ``, overturn ``sθ − θ_ov``."""
    if gk == GUARD_UPLIFT_LEFT:
        return dot_re(rows[OUT_MO], y) + c.mo_ground * u - c.m_r
    if gk == GUARD_UPLIFT_RIGHT:
        return -(dot_re(rows[OUT_MO], y) + c.mo_ground * u) - c.m_r
    th = dot_re(rows[OUT_THETA], y)
    if gk == GUARD_IMPACT:
        return -sgn * th
    return sgn * th - c.theta_bound


@njit(cache=True, forceinline=True)
def guard_rate(gk, rows, prop, c, sgn, y, u, slope):
    """Time derivative of guard ``gk`` (ü_g rising at ``slope``)."""
    if gk == GUARD_UPLIFT_LEFT:
        return dot_re_rate(rows[OUT_MO], prop, sgn, y, u) + c.mo_ground * slope
    if gk == GUARD_UPLIFT_RIGHT:
        return -(dot_re_rate(rows[OUT_MO], prop, sgn, y, u) + c.mo_ground * slope)
    thd = dot_re_rate(rows[OUT_THETA], prop, sgn, y, u)
    if gk == GUARD_IMPACT:
        return -sgn * thd
    return sgn * thd


@njit(cache=True, forceinline=True)
def guard_at(gk, rows, prop, c, sgn, y0, tau, uc, slope, work):
    """Guard ``gk`` a time τ into the (sub)step (``work`` ← the state there)."""
    advance(prop, sgn, y0, tau, uc, slope, work)
    return guard(gk, rows, c, sgn, work, uc + slope * tau)


@njit(cache=True)
def locate(gk, rows, prop, c, sgn, y0, uc, slope, lo, glo, hi, ghi, work):
    """Root of a guard bracketed by g(lo) ≤ 0 < g(hi): Newton's method on the exact
    solution, kept inside the bracket (bisection when a Newton step leaves it or
    converges slowly). Returns a time within TIME_TOLERANCE of the crossing at which the
    guard is ≥ 0 (the event has happened)."""
    t = hi - ghi * (hi - lo) / (ghi - glo) if ghi != glo else 0.5 * (lo + hi)
    if not (lo < t < hi):
        t = 0.5 * (lo + hi)
    step_old = hi - lo
    for _ in range(100):
        advance(prop, sgn, y0, t, uc, slope, work)
        u = uc + slope * t
        g = guard(gk, rows, c, sgn, work, u)
        if g > 0.0:
            hi, ghi = t, g
        else:
            lo, glo = t, g
        if hi - lo <= TIME_TOLERANCE:
            break
        r = guard_rate(gk, rows, prop, c, sgn, work, u, slope)
        tn = t - g / r if r != 0.0 else lo - 1.0
        if r != 0.0 and abs(tn - t) <= 0.25 * TIME_TOLERANCE:
            # Newton has converged: step onto the event side of the crossing
            return t if g > 0.0 else min(t + TIME_TOLERANCE, hi)
        if not (lo < tn < hi) or abs(tn - t) > 0.5 * step_old:
            tn = 0.5 * (lo + hi)                     # bisect
        step_old = abs(tn - t)
        t = tn
    return hi


@njit(cache=True, forceinline=True)
def predicted_return(rows, prop, c, sgn, y0, uc, slope):
    """``t_r = −2θ̇₀/θ̈₀``, where θ ≈ θ̇₀t + θ̈₀t²/2 of an excursion that leaves θ = 0
    (``s·θ̇₀ > 0``) and is pulled back (``s·θ̈₀ < 0``) returns to zero; −1 if it is not."""
    v0 = -guard_rate(GUARD_IMPACT, rows, prop, c, sgn, y0, uc, slope)           # s·θ̇₀
    a0 = dot_re_rate(rows[OUT_THETA_DOT], prop, sgn, y0, uc) * sgn    # s·θ̈₀
    if v0 > 0.0 and a0 < 0.0:
        return -2.0 * v0 / a0
    return -1.0


@njit(cache=True)
def first_crossing(gk, rows, prop, c, sgn, y0, tau, uc, slope, g_end, y_end, fresh, work):
    """Earliest upward crossing of guard ``gk`` in (0, τ], or −1 (``g_end``: the guard at τ,
    ``y_end`` the state there, which the caller has in hand).

    ``fresh``: the guard starts at zero with the phase (look for its first dip below
    zero near the start on a geometric grid before accepting a crossing)."""
    g0 = guard(gk, rows, c, sgn, y0, uc)
    lo = 0.0
    glo = g0
    if fresh and g_end <= 0.0:
        # a rocking phase that left θ = 0 cannot cross it again inside the step and be
        # back on its own side at the end: past zero the linear phase runs away
        return -1.0
    if fresh or g0 > 0.0:
        # The guard starts at zero (or at round-off above it): find a point where it is
        # clearly negative, then march forward to the first point where it is positive.
        # After a podium impact θ ≈ θ̇₀t + θ̈₀t²/2 returns to zero near t_r = −2θ̇₀/θ̈₀,
        # which sets the scale of both searches; after an uplift the scale is the step.
        t = tau
        if gk == GUARD_IMPACT:
            t_r = predicted_return(rows, prop, c, sgn, y0, uc, slope)
            if t_r > 0.0:
                t = min(t_r, tau)
        found = False
        for _ in range(60):
            t *= 0.5
            gt = guard_at(gk, rows, prop, c, sgn, y0, t, uc, slope, work)
            if gt < 0.0:
                lo, glo, found = t, gt, True
                break
        if not found:
            return -1.0
        prev_t, prev_g = lo, glo
        for _ in range(80):
            t = min(1.5 * prev_t, tau)
            gt = g_end if t == tau else guard_at(gk, rows, prop, c, sgn, y0, t, uc, slope, work)
            if gt > 0.0:
                return locate(gk, rows, prop, c, sgn, y0, uc, slope, prev_t, prev_g, t, gt, work)
            if t == tau:
                return -1.0
            prev_t, prev_g = t, gt
        return -1.0
    if g_end > 0.0:
        return locate(gk, rows, prop, c, sgn, y0, uc, slope, lo, glo, tau, g_end, work)
    # both ends ≤ 0: an interior maximum can still cross
    r0 = guard_rate(gk, rows, prop, c, sgn, y0, uc, slope)
    if r0 <= 0.0:
        return -1.0
    r1 = guard_rate(gk, rows, prop, c, sgn, y_end, uc + slope * tau, slope)
    if r1 >= 0.0:
        return -1.0
    # cubic Hermite bound of the interior maximum; scan only if it might cross
    gmax = max(g0, g_end) + 0.5 * tau * (r0 - r1)
    if gmax <= 0.0:
        return -1.0
    nsub = INTERIOR_SCAN
    prev_t, prev_g = 0.0, g0
    for j in range(1, nsub):
        t = tau * j / nsub
        gt = guard_at(gk, rows, prop, c, sgn, y0, t, uc, slope, work)
        if gt > 0.0:
            return locate(gk, rows, prop, c, sgn, y0, uc, slope, prev_t, prev_g, t, gt, work)
        prev_t, prev_g = t, gt
    return -1.0


@njit(cache=True)
def bounce_return(rows, prop, c, sgn, y0, tau, uc, slope, work):
    """The return to θ = 0 of a rocking phase that starts at an impact (podium), or −1.

    It leaves zero with ``s·θ̇₀ > 0`` and, while its excursion is small, comes back near
    ``t_r = −2θ̇₀/θ̈₀`` (θ ≈ θ̇₀t + θ̈₀t²/2): Newton's method on the exact solution from
    ``t_r``. Tails of Zeno sequences need two or three evaluations this way. Returns −1
    when the prediction does not hold and the general search must take over: no return
    predicted inside the step, the guard not rising towards it, or Newton leaving
    ``[t_r/2, min(2t_r, τ)]``. The time returned is within TIME_TOLERANCE past the
    crossing; ``work`` then holds the state at it (the second value is True) or at the
    last Newton iterate."""
    t_r = predicted_return(rows, prop, c, sgn, y0, uc, slope)
    if t_r < 0.0:
        return -1.0, False
    lo = 0.5 * t_r
    top = min(2.0 * t_r, tau)
    if t_r >= top:
        return -1.0, False
    t = t_r
    for _ in range(12):
        advance(prop, sgn, y0, t, uc, slope, work)
        u = uc + slope * t
        g = guard(GUARD_IMPACT, rows, c, sgn, work, u)
        r = guard_rate(GUARD_IMPACT, rows, prop, c, sgn, work, u, slope)
        if r <= 0.0:
            return -1.0, False              # the guard is not rising towards the return
        step = g / r
        if abs(step) <= 0.25 * TIME_TOLERANCE:
            # converged: t is within a quarter tolerance of the crossing
            return (t, True) if g > 0.0 else (t + TIME_TOLERANCE, False)
        tn = t - step
        if not (lo < tn < top):
            return -1.0, False
        # Newton's error after this step is about |g''/(2g')|·step²; past the crossing
        # by a tolerance it can stop without evaluating again
        thdd = dot_re_rate(rows[OUT_THETA_DOT], prop, sgn, work, u) * sgn      # s·θ̈ = −g''
        if abs(thdd) * step * step <= 0.2 * r * TIME_TOLERANCE:
            return tn + 0.5 * TIME_TOLERANCE, False
        t = tn
    return -1.0, False


@njit(cache=True, forceinline=True)
def hermite_may_cross(g0, r0, g1, r1, h):
    """Can a guard that is ≤ 0 at both ends of a step of length h cross zero inside it?
    Only with an interior maximum (rising at the start, falling at the end) high enough."""
    if r0 <= 0.0 or r1 >= 0.0:
        return False
    return max(g0, g1) + 0.5 * h * (r0 - r1) > 0.0
