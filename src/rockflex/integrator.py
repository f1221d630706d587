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

import numpy as np
from numba import njit

TIME_TOLERANCE = 1e-12
"""Events are located to this many seconds."""

GAUSS_NODES = np.array([-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526])
GAUSS_WEIGHTS = np.array([0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538])

ENERGY_PANEL_ANGLE = 0.5
"""Largest |λ|·(panel width) of the energy quadrature."""

# event kinds
EV_UPLIFT, EV_IMPACT, EV_REST, EV_OVERTURN = 0, 1, 2, 3
EVENT_NAMES = ("uplift", "impact", "rest", "overturn")

# status codes
OK, EVENTS_FULL = 0, 1


@njit(cache=True, inline="always")
def _phi(z):
    """φ₁(z), φ₂(z) without cancellation near z = 0."""
    if abs(z) < 0.25:
        p1 = 0j
        p2 = 0j
        term = 1.0 + 0j         # z^m / m!
        fact1 = 1.0             # (m+1)
        for m in range(14):
            p1 += term / (m + 1.0)
            p2 += term / ((m + 1.0) * (m + 2.0))
            term *= z / (m + 1.0)
        return p1, p2
    ez = np.exp(z)
    return (ez - 1.0) / z, (ez - 1.0 - z) / (z * z)


@njit(cache=True)
def _advance(lam, beta, gam, sgn, y0, tau, uc, slope, out):
    """out ← y(τ) from y0 (see module docstring)."""
    for i in range(lam.size):
        z = lam[i] * tau
        p1, p2 = _phi(z)
        out[i] = np.exp(z) * y0[i] + beta[i] * (uc * tau * p1 + slope * tau * tau * p2) + sgn * gam[i] * tau * p1


@njit(cache=True)
def _dot_re(o, y):
    acc = 0.0
    for i in range(y.size):
        acc += o[i].real * y[i].real - o[i].imag * y[i].imag
    return acc


@njit(cache=True)
def _dot_re_rate(o, lam, beta, gam, sgn, y, u):
    """Re(o · ẏ) with ẏ = λ y + β u + s γ."""
    acc = 0.0
    for i in range(y.size):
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
def _guard_rate(gk, out_rows, lam, beta, gam, sgn, y, u, slope, mo_ground):
    if gk == 0:
        return _dot_re_rate(out_rows[4], lam, beta, gam, sgn, y, u) + mo_ground * slope
    if gk == 1:
        return -(_dot_re_rate(out_rows[4], lam, beta, gam, sgn, y, u) + mo_ground * slope)
    thd = _dot_re_rate(out_rows[0], lam, beta, gam, sgn, y, u)
    if gk == 2:
        return -sgn * thd
    return sgn * thd


@njit(cache=True)
def _guard_at(gk, tau, lam, beta, gam, sgn, y0, uc, slope, out_rows, mo_ground, m_r, theta_ov, work):
    _advance(lam, beta, gam, sgn, y0, tau, uc, slope, work)
    return _guard(gk, out_rows, work, uc + slope * tau, mo_ground, m_r, theta_ov, sgn)


@njit(cache=True)
def _locate(gk, lo, glo, hi, ghi, lam, beta, gam, sgn, y0, uc, slope, out_rows, mo_ground, m_r, theta_ov, work):
    """Bracketed root (Illinois false position, bisection guarded) of a guard with
    g(lo) ≤ 0 < g(hi); returns a time at which the guard is ≥ 0, within TIME_TOLERANCE
    of the crossing."""
    side = 0
    for _ in range(200):
        if hi - lo <= TIME_TOLERANCE:
            break
        if glo != ghi:
            mid = hi - ghi * (hi - lo) / (ghi - glo)
        else:
            mid = 0.5 * (lo + hi)
        if not (lo < mid < hi) or (hi - lo) < 64 * TIME_TOLERANCE * 0 + 0.0:
            mid = 0.5 * (lo + hi)
        gm = _guard_at(gk, mid, lam, beta, gam, sgn, y0, uc, slope, out_rows, mo_ground, m_r, theta_ov, work)
        if gm > 0.0:
            hi, ghi = mid, gm
            if side == 1:
                glo *= 0.5
            side = 1
        else:
            lo, glo = mid, gm
            if side == -1:
                ghi *= 0.5
            side = -1
        # fall back to bisection when false position stalls
        if _ % 8 == 7:
            mid = 0.5 * (lo + hi)
            gm = _guard_at(gk, mid, lam, beta, gam, sgn, y0, uc, slope, out_rows, mo_ground, m_r, theta_ov, work)
            if gm > 0.0:
                hi, ghi = mid, gm
            else:
                lo, glo = mid, gm
    return hi


@njit(cache=True)
def _first_crossing(gk, tau, g_end, fresh, lam, beta, gam, sgn, y0, uc, slope, out_rows, mo_ground,
                    m_r, theta_ov, work):
    """Earliest upward crossing of guard ``gk`` in (0, τ], or −1.

    ``fresh``: the guard starts at zero with the phase (look for its first dip below
    zero near the start on a geometric grid before accepting a crossing)."""
    g0 = _guard(gk, out_rows, y0, uc, mo_ground, m_r, theta_ov, sgn)
    lo = 0.0
    glo = g0
    if fresh or g0 > 0.0:
        # find a point where the guard is negative, scanning from the start
        # (the largest such point of a geometric grid: closer to the start the guard is
        # at the level of round-off and its sign means nothing)
        found = False
        t = tau
        for _ in range(48):
            t *= 0.5
            gt = _guard_at(gk, t, lam, beta, gam, sgn, y0, uc, slope, out_rows, mo_ground, m_r, theta_ov, work)
            if gt < 0.0:
                lo, glo, found = t, gt, True
                break
        if not found:
            for j in range(1, 16):
                t = tau * j / 16.0
                gt = _guard_at(gk, t, lam, beta, gam, sgn, y0, uc, slope, out_rows, mo_ground, m_r, theta_ov, work)
                if gt < 0.0:
                    lo, glo, found = t, gt, True
                    break
        if not found:
            return -1.0
        # from lo (g < 0) find the first point with g > 0
        nsub = 16
        prev_t, prev_g = lo, glo
        for j in range(1, nsub + 1):
            t = lo + (tau - lo) * j / nsub
            gt = g_end if j == nsub else _guard_at(gk, t, lam, beta, gam, sgn, y0, uc, slope, out_rows,
                                                     mo_ground, m_r, theta_ov, work)
            if gt > 0.0:
                return _locate(gk, prev_t, prev_g, t, gt, lam, beta, gam, sgn, y0, uc, slope, out_rows,
                               mo_ground, m_r, theta_ov, work)
            prev_t, prev_g = t, gt
        return -1.0
    if g_end > 0.0:
        return _locate(gk, lo, glo, tau, g_end, lam, beta, gam, sgn, y0, uc, slope, out_rows, mo_ground,
                       m_r, theta_ov, work)
    # both ends ≤ 0: an interior maximum can still cross
    r0 = _guard_rate(gk, out_rows, lam, beta, gam, sgn, y0, uc, slope, mo_ground)
    if r0 <= 0.0:
        return -1.0
    _advance(lam, beta, gam, sgn, y0, tau, uc, slope, work)
    r1 = _guard_rate(gk, out_rows, lam, beta, gam, sgn, work, uc + slope * tau, slope, mo_ground)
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
        gt = _guard_at(gk, t, lam, beta, gam, sgn, y0, uc, slope, out_rows, mo_ground, m_r, theta_ov, work)
        if gt > 0.0:
            return _locate(gk, prev_t, prev_g, t, gt, lam, beta, gam, sgn, y0, uc, slope, out_rows,
                           mo_ground, m_r, theta_ov, work)
        prev_t, prev_g = t, gt
    return -1.0


@njit(cache=True)
def _to_state(V, y, x):
    n = y.size
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += V[i, j].real * y[j].real - V[i, j].imag * y[j].imag
        x[i] = acc


@njit(cache=True)
def _to_modal(W, x, y):
    n = x.size
    for i in range(n):
        acc = 0j
        for j in range(n):
            acc += W[i, j] * x[j]
        y[i] = acc


@njit(cache=True)
def _energy_quadrature(lam, beta, gam, sgn, y0, tau, uc, slope, out_rows, Vvel, damp, nodes, weights, work):
    """∫ input power and ∫ damping power over (0, τ) by 4-point Gauss–Legendre on the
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
    nv = damp.size
    for pnl in range(panels):
        left = pnl * width
        for g in range(nodes.size):
            t = left + 0.5 * width * (1.0 + nodes[g])
            _advance(lam, beta, gam, sgn, y0, t, uc, slope, work)
            u = uc + slope * t
            w_in += 0.5 * width * weights[g] * (-u * _dot_re(out_rows[5], work))
            pd = 0.0
            for i in range(1, nv):
                v = _dot_re(Vvel[i], work)
                pd += damp[i] * v * v
            w_d += 0.5 * width * weights[g] * pd
    return w_in, w_d


@njit(cache=True)
def run(time, accel, lam, V, W, beta, gam_rock, outputs, mo_ground, m_r, theta_ov, k,
        impact_kind, restitution, lever, rest_velocity, Mmat, damp, store, energy,
        series, series_phase, ev_time, ev_kind, ev_pivot, ev_state, nodes, weights):
    """Integrate one record. Returns (status, n_events, n_samples_done, peaks(3),
    counts(2), overturned, energy terms(3: input work, damping, impact loss), final x).

    ``series`` (n_samples, n) complex receives y at each sample when ``store``;
    ``series_phase`` the pivot s (0 rest) at each sample."""
    n = lam.shape[1]
    nk = k + 1
    zero = np.zeros(n, dtype=np.complex128)
    y = np.zeros(n, dtype=np.complex128)
    ynew = np.zeros(n, dtype=np.complex128)
    work = np.zeros(n, dtype=np.complex128)
    x = np.zeros(n)
    xstart = np.zeros(n)
    peaks = np.zeros(3)
    counts = np.zeros(2, dtype=np.int64)
    w_in = 0.0
    w_d = 0.0
    loss = 0.0
    n_ev = 0
    cap = ev_time.size
    phase = 0          # 0 rest, 1 rock
    sgn = 0.0          # pivot
    fresh = False      # current rocking phase started at θ = 0 and has not advanced yet
    uplift_armed = True
    overturned = False
    status = OK
    nsamp = time.size
    # node-grid velocity rows (rows nk.. of V) per phase for damping power
    Vvel0 = V[0, nk:, :]
    Vvel1 = V[1, nk:, :]

    # immediate uplift at the very start (a record starting above the threshold)
    mo0 = mo_ground * accel[0]
    if abs(mo0) > m_r:
        phase, sgn, fresh = 1, -np.sign(mo0), True
        counts[0] += 1
        if n_ev < cap:
            ev_time[n_ev], ev_kind[n_ev], ev_pivot[n_ev] = time[0], 0, sgn
            n_ev += 1
    if store:
        series[0, :] = y
        series_phase[0] = sgn
    done = 1
    for j in range(nsamp - 1):
        t0 = time[j]
        h = time[j + 1] - t0
        slope = (accel[j + 1] - accel[j]) / h
        tc = 0.0                       # time into the step
        while True:
            tau = h - tc
            uc = accel[j] + slope * tc
            p = phase
            gam = gam_rock if p == 1 else zero
            _advance(lam[p], beta[p], gam, sgn, y, tau, uc, slope, ynew)
            u1 = accel[j + 1]
            # earliest guard crossing in (0, τ]
            t_ev = -1.0
            g_ev = -1
            if p == 0:
                for gk in range(2):
                    if not uplift_armed:
                        break
                    g_end = _guard(gk, outputs[p], ynew, u1, mo_ground, m_r, theta_ov, sgn)
                    tt = _first_crossing(gk, tau, g_end, False, lam[p], beta[p], gam, sgn, y, uc, slope,
                                         outputs[p], mo_ground, m_r, theta_ov, work)
                    if tt >= 0.0 and (t_ev < 0.0 or tt < t_ev):
                        t_ev, g_ev = tt, gk
                if not uplift_armed:
                    # re-arm once both uplift guards are below zero at the end of the step
                    if (_guard(0, outputs[p], ynew, u1, mo_ground, m_r, theta_ov, sgn) < 0.0 and
                            _guard(1, outputs[p], ynew, u1, mo_ground, m_r, theta_ov, sgn) < 0.0):
                        uplift_armed = True
            else:
                for gk in range(2, 4):
                    g_end = _guard(gk, outputs[p], ynew, u1, mo_ground, m_r, theta_ov, sgn)
                    tt = _first_crossing(gk, tau, g_end, fresh and gk == 2, lam[p], beta[p], gam, sgn, y, uc,
                                         slope, outputs[p], mo_ground, m_r, theta_ov, work)
                    if tt >= 0.0 and (t_ev < 0.0 or tt < t_ev):
                        t_ev, g_ev = tt, gk
                if fresh and g_ev != 2:
                    # a rocking phase that never lifts θ off zero in this step was a graze:
                    # the uplift did not happen (DESIGN.md §1 note 12)
                    th_end = _dot_re(outputs[p][0], ynew)
                    if sgn * th_end <= 0.0 and g_ev < 0:
                        _to_state(V[p], y, x)
                        phase, sgn, fresh, uplift_armed = 0, 0.0, False, False
                        counts[0] -= 1
                        n_ev -= 1
                        _to_modal(W[0], x, y)
                        continue
            if t_ev < 0.0:
                if energy:
                    a, b = _energy_quadrature(lam[p], beta[p], gam, sgn, y, tau, uc, slope, outputs[p],
                                              Vvel1 if p == 1 else Vvel0, damp, nodes, weights, work)
                    w_in += a
                    w_d += b
                for i in range(n):
                    y[i] = ynew[i]
                fresh = False
                break
            # advance to the event
            if energy:
                a, b = _energy_quadrature(lam[p], beta[p], gam, sgn, y, t_ev, uc, slope, outputs[p],
                                          Vvel1 if p == 1 else Vvel0, damp, nodes, weights, work)
                w_in += a
                w_d += b
            _advance(lam[p], beta[p], gam, sgn, y, t_ev, uc, slope, ynew)
            _to_state(V[p], ynew, x)
            tc += t_ev
            te = t0 + tc
            fresh = False
            ue = accel[j] + slope * tc
            # peaks at the event instant (positions are continuous through resets)
            th = x[0]
            if g_ev == 3:
                th = sgn * theta_ov
            if abs(th) > peaks[0]:
                peaks[0] = abs(th)
            roof = _dot_re(outputs[p][2], ynew)
            if abs(roof) > peaks[1]:
                peaks[1] = abs(roof)
            vb = _dot_re(outputs[p][3], ynew)
            if abs(vb) > peaks[2]:
                peaks[2] = abs(vb)
            if n_ev >= cap:
                status = EVENTS_FULL
                return status, n_ev, done, peaks, counts, overturned, w_in, w_d, loss, x
            if g_ev <= 1:
                # uplift: about the left pivot when M_o > 0 (gk 0), right when M_o < 0
                sgn = -1.0 if g_ev == 0 else 1.0
                phase, fresh = 1, True
                counts[0] += 1
                ev_time[n_ev], ev_kind[n_ev], ev_pivot[n_ev] = te, 0, sgn
                ev_state[n_ev, :] = x
                n_ev += 1
                x[0] = 0.0
                x[nk] = 0.0
                _to_modal(W[1], x, y)
                continue
            if g_ev == 3:
                overturned = True
                ev_time[n_ev], ev_kind[n_ev], ev_pivot[n_ev] = te, 3, sgn
                ev_state[n_ev, :] = x
                n_ev += 1
                if energy:
                    # energy at the overturning instant is evaluated by the caller from x
                    pass
                return status, n_ev, done, peaks, counts, overturned, w_in, w_d, loss, x
            # impact
            counts[1] += 1
            ke_before = 0.0
            for a_ in range(nk):
                for b_ in range(nk):
                    ke_before += 0.5 * x[nk + a_] * Mmat[a_, b_] * x[nk + b_]
            thd = x[nk]
            x[0] = 0.0
            ev_time[n_ev], ev_kind[n_ev], ev_pivot[n_ev] = te, 1, sgn
            ev_state[n_ev, :] = x
            n_ev += 1
            if impact_kind == 0:
                for i in range(k):                     # VVEL, Eq 18
                    x[nk + 1 + i] += lever[i] * thd
                x[nk] = 0.0
                to_rest = True
            else:
                x[nk] = restitution * thd              # Eq 21
                to_rest = abs(x[nk]) < rest_velocity
                if to_rest:
                    x[nk] = 0.0
            ke_after = 0.0
            for a_ in range(nk):
                for b_ in range(nk):
                    ke_after += 0.5 * x[nk + a_] * Mmat[a_, b_] * x[nk + b_]
            loss += ke_before - ke_after
            if not to_rest:
                sgn = -sgn
                phase, fresh = 1, True
                _to_modal(W[1], x, y)
                continue
            if n_ev < cap:
                ev_time[n_ev], ev_kind[n_ev], ev_pivot[n_ev] = te, 2, 0.0
                ev_state[n_ev, :] = x
                n_ev += 1
            phase, sgn = 0, 0.0
            uplift_armed = True
            _to_modal(W[0], x, y)
            # uplift check at once (DESIGN.md §1 note 9)
            mo = _dot_re(outputs[0][4], y) + mo_ground * ue
            if abs(mo) > m_r:
                if n_ev >= cap:
                    status = EVENTS_FULL
                    return status, n_ev, done, peaks, counts, overturned, w_in, w_d, loss, x
                sgn = -np.sign(mo)
                phase, fresh = 1, True
                counts[0] += 1
                ev_time[n_ev], ev_kind[n_ev], ev_pivot[n_ev] = te, 0, sgn
                ev_state[n_ev, :] = x
                n_ev += 1
                _to_modal(W[1], x, y)
        # sample j+1
        p = phase
        th = _dot_re(outputs[p][0], y)
        if abs(th) > peaks[0]:
            peaks[0] = abs(th)
        roof = _dot_re(outputs[p][2], y)
        if abs(roof) > peaks[1]:
            peaks[1] = abs(roof)
        vb = _dot_re(outputs[p][3], y)
        if abs(vb) > peaks[2]:
            peaks[2] = abs(vb)
        if store:
            series[j + 1, :] = y
            series_phase[j + 1] = sgn
        done = j + 2
    _to_state(V[phase], y, x)
    return status, n_ev, done, peaks, counts, overturned, w_in, w_d, loss, x
