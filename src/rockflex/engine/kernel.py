"""The one event-driven integrator of rockflex (compiled with numba).

Between events every phase is linear time-invariant and the ground acceleration is
linear between samples, so in the eigenbasis ``y = W x`` of the phase's state matrix
the solution over a time ``τ`` from a state ``y_0`` is exact and diagonal::

    y(τ) = e^{λτ} y_0 + β (u_c τ φ₁(λτ) + σ τ² φ₂(λτ)) + s γ τ φ₁(λτ)

with ``φ₁(z) = (eᶻ − 1)/z``, ``φ₂(z) = (eᶻ − 1 − z)/z²``, ``u_c`` the ground
acceleration at the start, ``σ`` its slope, ``β = W b_g``, ``γ = W b_r`` and ``s`` the
pivot. Every output is a linear functional ``Re(o·y)``.

Guards are evaluated on this exact solution: at the end of every (sub)step, and inside
it whenever the end values and slopes allow a crossing that the ends do not show (an
interior extremum), then located by bracketed root finding to ``TIME_TOLERANCE``. A
phase that starts on its own guard (rocking starts at ``θ = θ̇ = θ̈ = 0``; DESIGN.md §1
note 12) looks for the guard's first dip below zero on a geometric grid from the phase
start, so that the phase start is never taken for a crossing and time always advances.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.first_order_hold import TINY
from ..model.hybrid import OUT_MO, OUT_POWER, OUT_ROOF, OUT_SHEAR, OUT_THETA, OUT_THETA_DOT, ZENO_AMPLITUDE  # noqa: F401
from .coefficients import ENERGY_PANEL_ANGLE

TIME_TOLERANCE = 1e-12
"""Events are located to this many seconds."""



# event kinds
EV_UPLIFT, EV_IMPACT, EV_REST, EV_OVERTURN = 0, 1, 2, 3
EVENT_NAMES = ("uplift", "impact", "rest", "overturn")

# status codes
OK, EVENTS_FULL = 0, 1


_INV_FACT2 = np.array([1.0 / math.factorial(m + 2) for m in range(18)])   # φ₂ = Σ zᵐ/(m+2)!


@njit(cache=True, inline="always")
def _exp_phi(z):
    """eᶻ, φ₁(z), φ₂(z) without cancellation near z = 0: there φ₂ by Horner's rule with
    as many terms as |z| needs for full precision (|z|ᵗ/(t+2)! < 1e-17), then
    φ₁ = 1 + z φ₂ and eᶻ = 1 + z φ₁."""
    r = abs(z)
    if r < 1.0:
        if r > 0.25:
            top = 17
        elif r > 0.05:
            top = 12
        elif r > 5e-3:
            top = 8
        elif r > 1e-4:
            top = 5
        else:
            top = 3
        p2 = complex(_INV_FACT2[top])
        for m in range(top - 1, -1, -1):
            p2 = p2 * z + _INV_FACT2[m]
        p1 = 1.0 + z * p2
        return 1.0 + z * p1, p1, p2
    ez = np.exp(z)
    iz = 1.0 / z
    p1 = (ez - 1.0) * iz
    return ez, p1, (p1 - 1.0) * iz


EXPM_TERMS = 18
"""Taylor terms of the matrix exponential after scaling to norm ≤ 1/2 (error < 1e-21)."""


@njit(cache=True)
def _expm(Z, tau):
    """exp(Zτ) by scaling and squaring of its Taylor series (Horner's rule)."""
    n = Z.shape[0]
    norm = 0.0
    for i in range(n):
        norm = max(norm, np.abs(Z[i]).sum() * tau)
    squarings = 0
    while norm > 0.5:
        norm *= 0.5
        squarings += 1
    X = Z * (tau / 2.0**squarings)
    eye = np.eye(n)
    F = eye.copy()
    for term in range(EXPM_TERMS, 0, -1):       # F ← I + X F / term
        F = eye + (X @ F) / term
    for _ in range(squarings):
        F = F @ F
    return F


@njit(cache=True)
def _advance_dense(Z, sgn, y0, tau, uc, slope, out):
    """out ← x(τ) of a dense phase (y = x): the exponential of its augmented matrix
    ``Z`` acting on ``[x, ü_g, ü_g', s]`` (the expm fallback)."""
    n = Z.shape[0] - 3
    F = _expm(Z, tau)
    for i in range(n):
        acc = F[i, n] * uc + F[i, n + 1] * slope + F[i, n + 2] * sgn
        for j in range(n):
            acc += F[i, j] * y0[j].real
        out[i] = acc


@njit(cache=True)
def _advance(lam, beta, gam, Zp, sgn, y0, tau, uc, slope, out):
    """out ← y(τ) from y0 (see module docstring); a dense phase (``Zp`` not empty) by
    :func:`_advance_dense`."""
    if Zp.shape[0] > 0:
        _advance_dense(Zp, sgn, y0, tau, uc, slope, out)
        return
    for i in range(lam.size):
        ez, p1, p2 = _exp_phi(lam[i] * tau)
        out[i] = ez * y0[i] + beta[i] * (uc * tau * p1 + slope * tau * tau * p2) + sgn * gam[i] * tau * p1


@njit(cache=True)
def _dot_re(o, y):
    acc = 0.0
    for i in range(o.size):
        acc += o[i].real * y[i].real - o[i].imag * y[i].imag
    return acc


@njit(cache=True)
def _dot_re_rate(o, lam, beta, gam, Zp, sgn, y, u):
    """Re(o · ẏ) with ẏ = λ y + β u + s γ (a dense phase: ẏ = A y + b_g u + s b_r)."""
    acc = 0.0
    if Zp.shape[0] > 0:
        n = Zp.shape[0] - 3
        for i in range(n):
            v = Zp[i, n] * u + Zp[i, n + 2] * sgn
            for j in range(n):
                v += Zp[i, j] * y[j].real
            acc += o[i].real * v
        return acc
    for i in range(o.size):
        v = lam[i] * y[i] + beta[i] * u + sgn * gam[i]
        acc += o[i].real * v.real - o[i].imag * v.imag
    return acc


@njit(cache=True)
def _guard(gk, out_rows, y, u, mo_ground, m_r, theta_ov, sgn):
    """Guard value; fires when it crosses zero upwards.
    gk: 0 uplift left (M_o − M_r), 1 uplift right (−M_o − M_r), 2 impact (−sθ), 3 overturn (sθ − θ_ov)."""
    if gk == 0:
        return _dot_re(out_rows[4], y) + mo_ground * u - m_r
    if gk == 1:
        return -(_dot_re(out_rows[4], y) + mo_ground * u) - m_r
    th = _dot_re(out_rows[0], y)
    if gk == 2:
        return -sgn * th
    return sgn * th - theta_ov


@njit(cache=True)
def _guard_rate(gk, out_rows, lam, beta, gam, Zp, sgn, y, u, slope, mo_ground):
    if gk == 0:
        return _dot_re_rate(out_rows[4], lam, beta, gam, Zp, sgn, y, u) + mo_ground * slope
    if gk == 1:
        return -(_dot_re_rate(out_rows[4], lam, beta, gam, Zp, sgn, y, u) + mo_ground * slope)
    thd = _dot_re_rate(out_rows[0], lam, beta, gam, Zp, sgn, y, u)
    if gk == 2:
        return -sgn * thd
    return sgn * thd


@njit(cache=True)
def _guard_at(gk, tau, lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows, mo_ground, m_r, theta_ov, work):
    _advance(lam, beta, gam, Zp, sgn, y0, tau, uc, slope, work)
    return _guard(gk, out_rows, work, uc + slope * tau, mo_ground, m_r, theta_ov, sgn)


@njit(cache=True)
def _locate(gk, lo, glo, hi, ghi, lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows, mo_ground, m_r,
            theta_ov, work):
    """Root of a guard bracketed by g(lo) ≤ 0 < g(hi): Newton's method on the exact
    solution, kept inside the bracket (bisection when a Newton step leaves it or
    converges slowly). Returns a time within TIME_TOLERANCE of the crossing at which the
    guard is ≥ 0 (the event has happened)."""
    t = hi - ghi * (hi - lo) / (ghi - glo) if ghi != glo else 0.5 * (lo + hi)
    if not (lo < t < hi):
        t = 0.5 * (lo + hi)
    step_old = hi - lo
    for _ in range(100):
        _advance(lam, beta, gam, Zp, sgn, y0, t, uc, slope, work)
        u = uc + slope * t
        g = _guard(gk, out_rows, work, u, mo_ground, m_r, theta_ov, sgn)
        if g > 0.0:
            hi, ghi = t, g
        else:
            lo, glo = t, g
        if hi - lo <= TIME_TOLERANCE:
            break
        r = _guard_rate(gk, out_rows, lam, beta, gam, Zp, sgn, work, u, slope, mo_ground)
        tn = t - g / r if r != 0.0 else lo - 1.0
        if r != 0.0 and abs(tn - t) <= 0.25 * TIME_TOLERANCE:
            # Newton has converged: step onto the event side of the crossing
            return t if g > 0.0 else min(t + TIME_TOLERANCE, hi)
        if not (lo < tn < hi) or abs(tn - t) > 0.5 * step_old:
            tn = 0.5 * (lo + hi)                     # bisect
        step_old = abs(tn - t)
        t = tn
    return hi


@njit(cache=True)
def _predicted_return(lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows, mo_ground):
    """``t_r = −2θ̇₀/θ̈₀``, where θ ≈ θ̇₀t + θ̈₀t²/2 of an excursion that leaves θ = 0
    (``s·θ̇₀ > 0``) and is pulled back (``s·θ̈₀ < 0``) returns to zero; −1 if it is not."""
    v0 = -_guard_rate(2, out_rows, lam, beta, gam, Zp, sgn, y0, uc, slope, mo_ground)    # s·θ̇₀
    a0 = _dot_re_rate(out_rows[1], lam, beta, gam, Zp, sgn, y0, uc) * sgn                 # s·θ̈₀
    if v0 > 0.0 and a0 < 0.0:
        return -2.0 * v0 / a0
    return -1.0


@njit(cache=True)
def _first_crossing(gk, tau, g_end, fresh, lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows, mo_ground,
                    m_r, theta_ov, work):
    """Earliest upward crossing of guard ``gk`` in (0, τ], or −1.

    ``fresh``: the guard starts at zero with the phase (look for its first dip below
    zero near the start on a geometric grid before accepting a crossing)."""
    g0 = _guard(gk, out_rows, y0, uc, mo_ground, m_r, theta_ov, sgn)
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
        if gk == 2:
            t_r = _predicted_return(lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows, mo_ground)
            if t_r > 0.0:
                t = min(t_r, tau)
        found = False
        for _ in range(60):
            t *= 0.5
            gt = _guard_at(gk, t, lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows, mo_ground, m_r,
                           theta_ov, work)
            if gt < 0.0:
                lo, glo, found = t, gt, True
                break
        if not found:
            return -1.0
        prev_t, prev_g = lo, glo
        for _ in range(80):
            t = min(1.5 * prev_t, tau)
            gt = g_end if t == tau else _guard_at(gk, t, lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows,
                                                  mo_ground, m_r, theta_ov, work)
            if gt > 0.0:
                return _locate(gk, prev_t, prev_g, t, gt, lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows,
                               mo_ground, m_r, theta_ov, work)
            if t == tau:
                return -1.0
            prev_t, prev_g = t, gt
        return -1.0
    if g_end > 0.0:
        return _locate(gk, lo, glo, tau, g_end, lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows, mo_ground,
                       m_r, theta_ov, work)
    # both ends ≤ 0: an interior maximum can still cross
    r0 = _guard_rate(gk, out_rows, lam, beta, gam, Zp, sgn, y0, uc, slope, mo_ground)
    if r0 <= 0.0:
        return -1.0
    _advance(lam, beta, gam, Zp, sgn, y0, tau, uc, slope, work)
    r1 = _guard_rate(gk, out_rows, lam, beta, gam, Zp, sgn, work, uc + slope * tau, slope, mo_ground)
    if r1 >= 0.0:
        return -1.0
    # cubic Hermite bound of the interior maximum; scan only if it might cross
    gmax = max(g0, g_end) + 0.5 * tau * (r0 - r1)
    if gmax <= 0.0:
        return -1.0
    nsub = 16
    prev_t, prev_g = 0.0, g0
    for j in range(1, nsub):
        t = tau * j / nsub
        gt = _guard_at(gk, t, lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows, mo_ground, m_r, theta_ov,
                       work)
        if gt > 0.0:
            return _locate(gk, prev_t, prev_g, t, gt, lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows,
                           mo_ground, m_r, theta_ov, work)
        prev_t, prev_g = t, gt
    return -1.0


@njit(cache=True)
def _bounce_return(tau, lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows, mo_ground, m_r, theta_ov, work):
    """The return to θ = 0 of a rocking phase that starts at an impact (podium), or −1.

    It leaves zero with ``s·θ̇₀ > 0`` and, while its excursion is small, comes back near
    ``t_r = −2θ̇₀/θ̈₀`` (θ ≈ θ̇₀t + θ̈₀t²/2): Newton's method on the exact solution from
    ``t_r``. Tails of Zeno sequences need two or three evaluations this way. Returns −1
    when the prediction does not hold and the general search must take over: no return
    predicted inside the step, the guard not rising towards it, or Newton leaving
    ``[t_r/2, min(2t_r, τ)]``. The time returned is within TIME_TOLERANCE past the
    crossing; ``work`` then holds the state at it (the second value is True) or at the
    last Newton iterate."""
    t_r = _predicted_return(lam, beta, gam, Zp, sgn, y0, uc, slope, out_rows, mo_ground)
    if t_r < 0.0:
        return -1.0, False
    lo = 0.5 * t_r
    top = min(2.0 * t_r, tau)
    if t_r >= top:
        return -1.0, False
    t = t_r
    for _ in range(12):
        _advance(lam, beta, gam, Zp, sgn, y0, t, uc, slope, work)
        u = uc + slope * t
        g = _guard(2, out_rows, work, u, mo_ground, m_r, theta_ov, sgn)
        r = _guard_rate(2, out_rows, lam, beta, gam, Zp, sgn, work, u, slope, mo_ground)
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
        thdd = _dot_re_rate(out_rows[1], lam, beta, gam, Zp, sgn, work, u) * sgn      # s·θ̈ = −g''
        if abs(thdd) * step * step <= 0.2 * r * TIME_TOLERANCE:
            return tn + 0.5 * TIME_TOLERANCE, False
        t = tn
    return -1.0, False


@njit(cache=True)
def _to_state(V, y, x):
    for i in range(x.size):
        acc = 0.0
        for j in range(y.size):
            acc += V[i, j].real * y[j].real - V[i, j].imag * y[j].imag
        x[i] = acc


@njit(cache=True)
def _to_modal(W, x, y):
    for i in range(y.size):
        acc = 0j
        for j in range(x.size):
            acc += W[i, j] * x[j]
        y[i] = acc


@njit(cache=True)
def _energy_quadrature(lam, beta, gam, Zp, sgn, y0, tau, uc, slope, out_rows, Vvel, damp, nodes, weights,
                       work):
    """∫ input power, ∫ damping power and ∫ |input power| over (0, τ) by 4-point Gauss–Legendre on the
    exact solution, on panels short enough that the fastest mode turns by at most
    ENERGY_PANEL_ANGLE radians in each (so the error stays near round-off)."""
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
            _advance(lam, beta, gam, Zp, sgn, y0, t, uc, slope, work)
            u = uc + slope * t
            pin = -u * _dot_re(out_rows[5], work)
            w_in += 0.5 * width * weights[g] * pin
            w_abs += 0.5 * width * weights[g] * abs(pin)
            pd = 0.0
            for i in range(1, nv):
                v = _dot_re(Vvel[i], work)
                pd += damp[i] * v * v
            w_d += 0.5 * width * weights[g] * pd
    return w_in, w_d, w_abs


@njit(cache=True)
def _fast_step(E, C0, C1, CC, sgn, y, u0, u1, out):
    """out ← y after one nominal step (precomputed e^{λh} and input coefficients)."""
    for i in range(E.size):
        out[i] = E[i] * y[i] + C0[i] * u0 + C1[i] * u1 + sgn * CC[i]


@njit(cache=True)
def _fast_step_outputs(E, C0, C1, CC, sgn, y, u0, u1, out, ra, rb, rc, rd):
    """One nominal step (out ← y after it) and four outputs Re(r·out), in one pass."""
    a = 0.0
    b = 0.0
    c = 0.0
    d = 0.0
    for i in range(E.size):
        v = E[i] * y[i] + C0[i] * u0 + C1[i] * u1 + sgn * CC[i]
        out[i] = v
        a += ra[i].real * v.real - ra[i].imag * v.imag
        b += rb[i].real * v.real - rb[i].imag * v.imag
        c += rc[i].real * v.real - rc[i].imag * v.imag
        d += rd[i].real * v.real - rd[i].imag * v.imag
    return a, b, c, d


@njit(cache=True)
def _fast_energy(EN, A0, A1, AC, GT, GW, sgn, y, u0, u1, h, power_row, Vvel, damp, work):
    """∫ input power, ∫ damping power and ∫ |input power| over one nominal step, at
    precomputed quadrature nodes (times GT, weights GW)."""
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
            v = _dot_re(Vvel[i], work)
            pd += damp[i] * v * v
        pin = -u * _dot_re(power_row, work)
        w_in += GW[g] * pin
        w_abs += GW[g] * abs(pin)
        w_d += GW[g] * pd
    return w_in, w_d, w_abs


@njit(cache=True)
def _flush_tiny(y):
    """Zero the parts of y below TINY: a free vibration decaying in a long zero tail
    would otherwise end in subnormal numbers, whose arithmetic is ~100× slower (and
    which round to themselves under the decay, so they never reach zero)."""
    for i in range(y.size):
        re, im = y[i].real, y[i].imag
        if abs(re) < TINY or abs(im) < TINY:
            y[i] = complex(0.0 if abs(re) < TINY else re, 0.0 if abs(im) < TINY else im)


@njit(cache=True)
def _kinetic(x, Mmat, nk):
    ke = 0.0
    for a in range(nk):
        for b in range(nk):
            ke += 0.5 * x[nk + a] * Mmat[a, b] * x[nk + b]
    return ke


@njit(cache=True)
def _record_event(n_ev, ev_time, ev_kind, ev_pivot, ev_state, t, kind, pivot, x):
    ev_time[n_ev] = t
    ev_kind[n_ev] = kind
    ev_pivot[n_ev] = pivot
    if ev_state.shape[0] > 1:          # states are kept only with the time series
        ev_state[n_ev, :] = x
    return n_ev + 1


@njit(cache=True, inline="always")
def _track_reaction(peaks, s_thdd, t, lift_accel):
    """Keep the least s·θ̈ (peaks[3]) and the first time it fell below lift_accel (peaks[4])."""
    if s_thdd < peaks[3]:
        peaks[3] = s_thdd
    if s_thdd < lift_accel and peaks[4] < 0.0:
        peaks[4] = t


@njit(cache=True)
def _hermite_may_cross(g0, r0, g1, r1, h):
    """Can a guard that is ≤ 0 at both ends of a step of length h cross zero inside it?
    Only with an interior maximum (rising at the start, falling at the end) high enough."""
    if r0 <= 0.0 or r1 >= 0.0:
        return False
    return max(g0, g1) + 0.5 * h * (r0 - r1) > 0.0


@njit(cache=True)
def run(time, accel, lam, V, W, beta, gam_rock, outputs, mo_rate_row, mo_rate_beta, sizes,
        Z_rest, Z_rock, mo_ground, m_r, theta_ov, theta_bound, lift_accel, k, impact_kind, restitution,
        lever, rest_velocity, Mmat, damp,
        h0, E, C0, C1, CC, EN, A0, A1, AC, GT, GW, store, energy,
        series, series_phase, ev_time, ev_kind, ev_pivot, ev_state, nodes, weights):
    """Integrate one record. Returns (status, n_events, n_samples_done, peaks(3),
    counts(2), overturned, input work, damping work, impact loss, final x).

    ``E, C0, C1, CC`` (2, n): one step of the nominal length ``h0`` in each phase;
    ``EN, A0, A1, AC`` (2, G, n) the same to the energy quadrature nodes at times
    ``GT`` (G,) with weights ``GW`` (G,). ``series`` (n_samples, n) complex receives y
    at each sample when ``store``; ``series_phase`` the pivot s (0 rest). Phase p uses
    the first ``sizes[p]`` coordinates; ``Z_rest``, ``Z_rock``: the augmented matrix
    of a phase advanced by matrix exponentials (y = x there), or (0, 0). ``theta_ov`` is
    the overturning angle (it scales the podium's end of Zeno); ``theta_bound`` the |θ| at
    which the overturn guard stops the run (θ_ov for the threshold rule, beyond it for
    the free-motion rule, see :mod:`rockflex.model.overturning`). ``peaks[3]`` receives the
    least ``s·θ̈`` over the rocking samples and events (0 if it never falls below: at rest
    the contacts carry the weight), ``peaks[4]`` the first time it fell below
    ``lift_accel`` (a contact reaction turned negative, :mod:`rockflex.model.contact`) or
    −1."""
    n = lam.shape[1]
    nk = k + 1
    zero = np.zeros(n, dtype=np.complex128)
    y = np.zeros(n, dtype=np.complex128)
    ynew = np.zeros(n, dtype=np.complex128)
    work = np.zeros(n, dtype=np.complex128)
    x = np.zeros(V.shape[1])
    peaks = np.zeros(5)
    peaks[4] = -1.0
    counts = np.zeros(3, dtype=np.int64)   # uplifts, impacts, general (sub)steps
    w_in = 0.0
    w_d = 0.0
    w_gross = 0.0      # ∫ |input power| dt: the scale of the energy balance
    loss = 0.0
    n_ev = 0
    cap = ev_time.size
    phase = 0          # 0 rest, 1 rock
    sgn = 0.0          # pivot
    fresh = False      # the rocking phase started at θ = 0 at the current instant
    lifted = False     # ... and it was started by an uplift (θ̇ = 0), so it may be a graze
    uplift_armed = True
    overturned = False
    nsamp = time.size
    # guard values and rates at the start of the current step (carried between steps)
    mo_prev = mo_ground * accel[0]
    dmo_prev = 0.0
    th_prev = 0.0
    thd_prev = 0.0

    if abs(mo_prev) > m_r:                 # a record that starts above the threshold
        phase, sgn, fresh, lifted = 1, -np.sign(mo_prev), True, True
        counts[0] += 1
        n_ev = _record_event(n_ev, ev_time, ev_kind, ev_pivot, ev_state, time[0], EV_UPLIFT, sgn, x)
    if store:
        series[0, :] = y
        series_phase[0] = sgn
    done = 1
    p = -1
    m = sizes[0]
    rows, lam_p, beta_p, gam = outputs[0, :, :m], lam[0, :m], beta[0, :m], zero[:m]
    Zp = Z_rest
    fastable = Zp.shape[0] == 0          # a dense phase takes the general path
    E_p, C0_p, C1_p, CC_p = E[0, :m], C0[0, :m], C1[0, :m], CC[0, :m]
    EN_p, A0_p, A1_p, AC_p, Vvel_p = EN[0, :, :m], A0[0, :, :m], A1[0, :, :m], AC[0, :, :m], V[0, nk:, :m]
    mo_rate_p = mo_rate_row[0, :m]
    for j in range(nsamp - 1):
        t0 = time[j]
        h = time[j + 1] - t0
        u0 = accel[j]
        u1 = accel[j + 1]
        slope = (u1 - u0) / h
        # a nominal step, to the precision of the time stamps themselves
        nominal = abs(h - h0) <= 1e-12 * h0 + 8.0 * 2.220446049250313e-16 * abs(time[j + 1])
        fast = False                   # the step went by the fast path (outputs in hand)
        tc = 0.0                       # time into the step
        while True:
            if phase != p:
                # views of the phase's arrays, taken only when the phase changes (taking a
                # view costs reference counting: too much for every step)
                # (and only the phase's live entries, sizes[p])
                p = phase
                m = sizes[p]
                rows, lam_p, beta_p = outputs[p, :, :m], lam[p, :m], beta[p, :m]
                gam = gam_rock[:m] if p == 1 else zero[:m]
                Zp = Z_rock if p == 1 else Z_rest
                fastable = Zp.shape[0] == 0
                E_p, C0_p, C1_p, CC_p = E[p, :m], C0[p, :m], C1[p, :m], CC[p, :m]
                EN_p, A0_p, A1_p, AC_p = EN[p, :, :m], A0[p, :, :m], A1[p, :, :m], AC[p, :, :m]
                Vvel_p = V[p, nk:, :m]
                mo_rate_p = mo_rate_row[0, :m]
            # ---- fast path: a whole nominal step that starts no phase ------------
            if tc == 0.0 and nominal and fastable and not fresh:
                suspect = -1
                if p == 0:
                    mo1, dmo1, roof1, vb1 = _fast_step_outputs(E_p, C0_p, C1_p, CC_p, sgn, y, u0, u1, ynew,
                                                               rows[OUT_MO], mo_rate_p, rows[OUT_ROOF],
                                                               rows[OUT_SHEAR])
                    mo1 += mo_ground * u1
                    dmo1 += mo_rate_beta[0] * u1 + mo_ground * slope
                    th1 = 0.0
                    if uplift_armed:
                        if (mo1 - m_r > 0.0 or -mo1 - m_r > 0.0
                                or _hermite_may_cross(mo_prev - m_r, dmo_prev, mo1 - m_r, dmo1, h)
                                or _hermite_may_cross(-mo_prev - m_r, -dmo_prev, -mo1 - m_r, -dmo1, h)):
                            suspect = 1
                    elif mo1 - m_r < 0.0 and -mo1 - m_r < 0.0:
                        uplift_armed = True
                else:
                    th1, thd1, roof1, vb1 = _fast_step_outputs(E_p, C0_p, C1_p, CC_p, sgn, y, u0, u1, ynew,
                                                               rows[OUT_THETA], rows[OUT_THETA_DOT],
                                                               rows[OUT_ROOF], rows[OUT_SHEAR])
                    if (-sgn * th1 > 0.0 or sgn * th1 - theta_bound > 0.0
                            or _hermite_may_cross(-sgn * th_prev, -sgn * thd_prev, -sgn * th1, -sgn * thd1, h)
                            or _hermite_may_cross(sgn * th_prev - theta_bound, sgn * thd_prev,
                                                  sgn * th1 - theta_bound,
                                                  sgn * thd1, h)):
                        suspect = 1
                if suspect < 0:
                    if energy:
                        a_, b_, c_ = _fast_energy(EN_p, A0_p, A1_p, AC_p, GT, GW, sgn, y, u0, u1, h,
                                              rows[OUT_POWER], Vvel_p, damp, work)
                        w_in += a_
                        w_d += b_
                        w_gross += c_
                    for i in range(m):
                        y[i] = ynew[i]
                    if p == 0:
                        mo_prev, dmo_prev = mo1, dmo1
                    else:
                        th_prev, thd_prev = th1, thd1
                    fast = True
                    break
            # ---- general path: from tc to the end of the step, guards located ----
            counts[2] += 1
            tau = h - tc
            uc = u0 + slope * tc
            t_ev = -1.0
            g_ev = -1
            at_event = False               # ynew already holds the state at the event
            if p == 1 and fresh and not lifted:
                # a rocking phase started by an impact: its return to θ = 0, predicted
                tb, in_work = _bounce_return(tau, lam_p, beta_p, gam, Zp, sgn, y, uc, slope, rows, mo_ground,
                                             m_r, theta_bound, work)
                if tb > 0.0:
                    if in_work:
                        for i in range(m):
                            ynew[i] = work[i]
                    else:
                        _advance(lam_p, beta_p, gam, Zp, sgn, y, tb, uc, slope, ynew)
                    # no overturning before it (cubic Hermite bound of the excursion on (0, tb))
                    if not _hermite_may_cross(sgn * _dot_re(rows[OUT_THETA], y) - theta_bound,
                                              sgn * _dot_re(rows[OUT_THETA_DOT], y),
                                              sgn * _dot_re(rows[OUT_THETA], ynew) - theta_bound,
                                              sgn * _dot_re(rows[OUT_THETA_DOT], ynew), tb):
                        t_ev, g_ev, at_event = tb, 2, True
            if at_event:
                pass
            elif p == 0:
                _advance(lam_p, beta_p, gam, Zp, sgn, y, tau, uc, slope, ynew)
                if uplift_armed:
                    for gk in range(2):
                        g_end = _guard(gk, rows, ynew, u1, mo_ground, m_r, theta_bound, sgn)
                        tt = _first_crossing(gk, tau, g_end, False, lam_p, beta_p, gam, Zp, sgn, y, uc, slope,
                                             rows, mo_ground, m_r, theta_bound, work)
                        if tt >= 0.0 and (t_ev < 0.0 or tt < t_ev):
                            t_ev, g_ev = tt, gk
                else:
                    # re-arm once both uplift guards are below zero at the end of the step
                    if (_guard(0, rows, ynew, u1, mo_ground, m_r, theta_bound, sgn) < 0.0 and
                            _guard(1, rows, ynew, u1, mo_ground, m_r, theta_bound, sgn) < 0.0):
                        uplift_armed = True
            else:
                _advance(lam_p, beta_p, gam, Zp, sgn, y, tau, uc, slope, ynew)
                for gk in range(2, 4):
                    g_end = _guard(gk, rows, ynew, u1, mo_ground, m_r, theta_bound, sgn)
                    tt = _first_crossing(gk, tau, g_end, fresh and gk == 2, lam_p, beta_p, gam, Zp, sgn, y,
                                         uc,
                                         slope, rows, mo_ground, m_r, theta_bound, work)
                    if tt >= 0.0 and (t_ev < 0.0 or tt < t_ev):
                        t_ev, g_ev = tt, gk
                if fresh and lifted and g_ev < 0 and sgn * _dot_re(rows[OUT_THETA], ynew) <= 0.0:
                    # an uplift whose rocking never takes θ off zero was a graze: it did
                    # not happen (DESIGN.md §1 note 12); wait for M_o to fall back first
                    _to_state(V[p], y, x)
                    phase, sgn, fresh, uplift_armed = 0, 0.0, False, False
                    counts[0] -= 1
                    n_ev -= 1
                    _to_modal(W[0], x, y)
                    continue
            if t_ev < 0.0:
                if energy:
                    a_, b_, c_ = _energy_quadrature(lam_p, beta_p, gam, Zp, sgn, y, tau, uc, slope, rows,
                                                Vvel_p, damp, nodes, weights, work)
                    w_in += a_
                    w_d += b_
                    w_gross += c_
                for i in range(m):
                    y[i] = ynew[i]
                fresh = False
                if p == 0:
                    mo_prev = _guard(0, rows, y, u1, mo_ground, m_r, theta_bound, sgn) + m_r
                    dmo_prev = _dot_re(mo_rate_p, y) + mo_rate_beta[0] * u1 + mo_ground * slope
                else:
                    th_prev = _dot_re(rows[OUT_THETA], y)
                    thd_prev = _dot_re(rows[OUT_THETA_DOT], y)
                break
            # ---- advance to the event and apply its reset -------------------------
            if energy:
                a_, b_, c_ = _energy_quadrature(lam_p, beta_p, gam, Zp, sgn, y, t_ev, uc, slope, rows,
                                            Vvel_p, damp, nodes, weights, work)
                w_in += a_
                w_d += b_
                w_gross += c_
            if not at_event:
                _advance(lam_p, beta_p, gam, Zp, sgn, y, t_ev, uc, slope, ynew)
            _to_state(V[p], ynew, x)
            tc += t_ev
            te = t0 + tc
            fresh = False
            ue = u0 + slope * tc
            th = sgn * theta_bound if g_ev == 3 else x[0]
            if abs(th) > peaks[0]:
                peaks[0] = abs(th)
            roof = _dot_re(rows[OUT_ROOF], ynew)
            if abs(roof) > peaks[1]:
                peaks[1] = abs(roof)
            vb = _dot_re(rows[OUT_SHEAR], ynew)
            if abs(vb) > peaks[2]:
                peaks[2] = abs(vb)
            if p == 1:
                s_thdd = sgn * _dot_re_rate(rows[OUT_THETA_DOT], lam_p, beta_p, gam, Zp, sgn, ynew, ue)
                _track_reaction(peaks, s_thdd, te, lift_accel)
            if n_ev + 3 > cap:
                return EVENTS_FULL, n_ev, done, peaks, counts, overturned, w_in, w_d, loss, w_gross, x
            if g_ev <= 1:
                # uplift: about the left pivot when M_o > 0 (guard 0), right when M_o < 0
                sgn = -1.0 if g_ev == 0 else 1.0
                phase, fresh, lifted = 1, True, True
                counts[0] += 1
                x[0] = 0.0
                x[nk] = 0.0
                n_ev = _record_event(n_ev, ev_time, ev_kind, ev_pivot, ev_state, te, EV_UPLIFT, sgn, x)
                _to_modal(W[1], x, y)
                continue
            if g_ev == 3:
                overturned = True
                x[0] = sgn * theta_bound
                n_ev = _record_event(n_ev, ev_time, ev_kind, ev_pivot, ev_state, te, EV_OVERTURN, sgn, x)
                return OK, n_ev, done, peaks, counts, overturned, w_in, w_d, loss, w_gross, x
            # impact at θ = 0
            counts[1] += 1
            ke_before = _kinetic(x, Mmat, nk)
            thd = x[nk]
            x[0] = 0.0
            n_ev = _record_event(n_ev, ev_time, ev_kind, ev_pivot, ev_state, te, EV_IMPACT, sgn, x)
            if impact_kind == 0:
                for i in range(k):                     # VVEL, Eq 18
                    x[nk + 1 + i] += lever[i] * thd
                x[nk] = 0.0
                to_rest = True
            else:
                x[nk] = restitution * thd              # Eq 21
                to_rest = abs(x[nk]) < rest_velocity
                if not to_rest:
                    # the sequence also ends when the rebound θ̇₊²/(2|θ̈₊|) is below
                    # ZENO_AMPLITUDE·θ_ov: the superstructure can hold |θ̇₊| above the
                    # velocity threshold while pushing θ back at once, and bounces far
                    # below the resolution of θ would chatter on without end
                    _to_modal(W[1], x, y)
                    thdd = -sgn * _dot_re_rate(rows[OUT_THETA_DOT], lam_p, beta_p, gam, Zp, -sgn, y, ue)
                    to_rest = thdd < 0.0 and x[nk] * x[nk] < -2.0 * thdd * ZENO_AMPLITUDE * theta_ov
                if to_rest:
                    x[nk] = 0.0
            loss += ke_before - _kinetic(x, Mmat, nk)
            if not to_rest:
                sgn = -sgn
                phase, fresh, lifted = 1, True, False
                s_thdd = sgn * _dot_re_rate(rows[OUT_THETA_DOT], lam_p, beta_p, gam, Zp, sgn, y, ue)
                _track_reaction(peaks, s_thdd, te, lift_accel)
                continue
            if impact_kind == 1:               # the end of a podium's Zeno sequence
                n_ev = _record_event(n_ev, ev_time, ev_kind, ev_pivot, ev_state, te, EV_REST, 0.0, x)
            phase, sgn = 0, 0.0
            uplift_armed = True
            _to_modal(W[0], x, y)
            # uplift check at once (DESIGN.md §1 note 9)
            mo = _dot_re(outputs[0][OUT_MO], y) + mo_ground * ue
            if abs(mo) > m_r:
                sgn = -np.sign(mo)
                phase, fresh, lifted = 1, True, True
                counts[0] += 1
                n_ev = _record_event(n_ev, ev_time, ev_kind, ev_pivot, ev_state, te, EV_UPLIFT, sgn, x)
                _to_modal(W[1], x, y)
        # sample j+1 (the step loop only ends on a sub-step without event: p == phase)
        if fast:
            th, roof, vb = th1, roof1, vb1
        else:
            th = _dot_re(rows[OUT_THETA], y) if p == 1 else 0.0
            roof = _dot_re(rows[OUT_ROOF], y)
            vb = _dot_re(rows[OUT_SHEAR], y)
        if abs(th) > peaks[0]:
            peaks[0] = abs(th)
        if abs(roof) > peaks[1]:
            peaks[1] = abs(roof)
        if abs(vb) > peaks[2]:
            peaks[2] = abs(vb)
        if p == 1:
            s_thdd = sgn * _dot_re_rate(rows[OUT_THETA_DOT], lam_p, beta_p, gam, Zp, sgn, y, u1)
            _track_reaction(peaks, s_thdd, time[j + 1], lift_accel)
        if j & 255 == 255:
            _flush_tiny(y)
        if store:
            series[j + 1, :] = y
            series_phase[j + 1] = sgn
        done = j + 2
    _to_state(V[phase], y, x)
    return OK, n_ev, done, peaks, counts, overturned, w_in, w_d, loss, w_gross, x
