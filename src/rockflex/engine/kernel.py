"""The one event-driven integrator of rockflex: its loop (compiled with numba).

:func:`run` integrates a record sample by sample. Like the loop of scipy's
``solve_ivp`` it delegates each step between two samples to named steps:

1. fast step (:func:`fast_rest_step`, :func:`fast_rock_step`) — a whole nominal step that
   starts no phase and that no guard can have crossed (checked on the step's end values
   and a cubic Hermite bound), by the precomputed coefficients of
   :class:`~rockflex.engine.records.Step`, O(m);
2. otherwise next event (:func:`next_uplift`, :func:`next_rocking_event`) — the exact
   solution to the end of the (sub)step (:mod:`.propagation`) and the earliest guard
   crossing in it (:mod:`.guards`); without one the sub-step is taken, with one the
   state goes to the event and the event's reset (:mod:`.resets`) starts the phase that
   follows, from which the step goes on;
3. record sample — the peaks (:func:`update_peaks`) and the stored series at the sample.

The energy balance, the peaks and the counters are accumulated by one helper each
(:func:`~rockflex.engine.energy.add_work`, :func:`update_peaks`, ``counts[COUNT_*]``).

Speed. The named steps are inlined into :func:`run` (``forceinline``). A compiled
function increfs each array argument on entry and decrefs it on exit, atomically;
inlined, a step's pairs cancel only where it is simple, so the steps of every sample
take the few arrays they read, never a whole record, and the phase's arrays are taken
apart once per phase change (:func:`phase_views`).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..model.hybrid import OUT_MO, OUT_POWER, OUT_ROOF, OUT_SHEAR, OUT_THETA, OUT_THETA_DOT, REST, ROCK
from .energy import add_work, energy_quadrature, fast_energy
from .events import EVENTS_FULL, GUARD_IMPACT, GUARD_OVERTURN, GUARD_UPLIFT_LEFT, GUARD_UPLIFT_RIGHT, OK
from .guards import bounce_return, first_crossing, guard, hermite_may_cross
from .propagation import advance, dot_re, fast_step_outputs, flush_tiny_parts, to_state
from .records import (
    COUNT_GENERAL,
    PEAK_ROOF,
    PEAK_SHEAR,
    PEAK_THETA,
    WORK_DAMPING,
    WORK_GROSS,
    WORK_IMPACT_LOSS,
    WORK_INPUT,
    EnergyView,
    NominalView,
    Outcome,
    Propagator,
)
from .resets import come_to_rest, impact, lift_off, overturn, undo_uplift, uplift_pivot

__all__ = ["run", "phase_views", "is_nominal", "fast_rest_step", "fast_rock_step", "accept", "carried_guard",
           "next_uplift", "next_rocking_event", "update_peaks", "sample_outputs", "store_sample", "outcome",
           "NOMINAL_RTOL", "STAMP_ULPS", "FLUSH_INTERVAL", "EVENT_RESERVE"]

NOMINAL_RTOL = 1e-12
"""A step is nominal when its length is the nominal one to this relative tolerance..."""
STAMP_ULPS = 8.0 * 2.220446049250313e-16
"""... plus 8 ulps of its end time (the precision of the time stamps themselves)."""

FLUSH_INTERVAL = 256
"""Samples between two flushes of the subnormal parts of y (a power of two)."""

EVENT_RESERVE = 3
"""Free event slots a reset needs (impact, rest, uplift at one instant)."""


@njit(cache=True)
def run(time, accel, phases, contact, inertia, step, buffers):
    """Integrate one record.

    time, accel : (samples,) [s], [m/s²]; the ground acceleration is linear between samples
    phases : :class:`~rockflex.model.hybrid.Phases`; contact : :class:`~rockflex.engine.records.Contact`;
        inertia : :class:`~rockflex.engine.records.Inertia`
    step : :class:`~rockflex.engine.records.Step` of the nominal step length ``step.h``
    buffers : :class:`~rockflex.engine.records.Buffers`, filled with the series (when
        ``store``: y at each sample and the pivot s, 0 at rest) and the events

    Returns an :class:`~rockflex.engine.records.Outcome`: its status is EVENTS_FULL
    when the event buffers are too short (run again with longer ones), else OK.
    """
    n = phases.lam.shape[1]
    nk = contact.modes + 1
    zero = np.zeros(n, dtype=np.complex128)
    y = np.zeros(n, dtype=np.complex128)
    ynew = np.zeros(n, dtype=np.complex128)
    work = np.zeros(n, dtype=np.complex128)
    x = np.zeros(phases.V.shape[1])
    peaks = np.zeros(3)
    counts = np.zeros(3, dtype=np.int64)
    acc = np.zeros(4)                  # work accumulators WORK_*
    events = buffers.events
    mass, damping, lever = inertia
    # views taken once (a view costs reference counting)
    V_rock, W_rock, W_rest = phases.V[ROCK], phases.W[ROCK], phases.W[REST]
    mo_row_rest = phases.outputs[REST, OUT_MO]
    n_ev = 0
    phase = REST
    sgn = 0.0                          # pivot
    fresh = False                      # the rocking phase started at θ = 0 at the current instant
    lifted = False                     # ... by an uplift (θ̇ = 0), so it may be a graze
    armed = True                       # the uplift guards are armed
    # the guarded output and its rate at the start of the step (M_o, Ṁ_o at rest; θ, θ̇ rocking)
    g_prev = contact.mo_ground * accel[0]
    r_prev = 0.0
    if abs(g_prev) > contact.m_r:      # a record that starts above the threshold
        phase, sgn, fresh, lifted = ROCK, -np.sign(g_prev), True, True
        n_ev = lift_off(W_rock, events, counts, n_ev, time[0], sgn, x, y, nk)
    if buffers.store:
        store_sample(buffers.series, buffers.series_pivot, 0, y, sgn)
    done = 1
    # the phase's live arrays, taken only when the phase changes (taking a view costs
    # reference counting: too much for every step)
    p = phase
    m, V_p, rows, prop, nv, ev, fastable = phase_views(phases, step, zero, nk, p)
    th1 = roof1 = vb1 = 0.0            # θ, roof displacement, base shear at the end of the step
    for j in range(time.size - 1):
        t0 = time[j]
        h = time[j + 1] - t0
        u0 = accel[j]
        u1 = accel[j + 1]
        slope = (u1 - u0) / h
        nominal = is_nominal(h, step.h, time[j + 1])
        fast = False                   # the step went by the fast path (outputs in hand)
        tc = 0.0                       # time into the step
        while True:
            if phase != p:
                p = phase
                m, V_p, rows, prop, nv, ev, fastable = phase_views(phases, step, zero, nk, p)
            # ---- fast step: a whole nominal step, by its precomputed coefficients ------
            if tc == 0.0 and nominal and fastable and not fresh:
                if p == REST:
                    suspect, armed, g1, r1, roof1, vb1 = fast_rest_step(nv, rows, contact, armed, sgn, g_prev,
                                                                        r_prev, y, ynew, u0, u1, h, slope)
                    th1 = 0.0
                else:
                    suspect, g1, r1, roof1, vb1 = fast_rock_step(nv, rows, contact, sgn, g_prev, r_prev,
                                                                 y, ynew, u0, u1, h)
                    th1 = g1
                if not suspect:
                    if buffers.energy:
                        add_work(acc, fast_energy(ev.EN, ev.A0, ev.A1, ev.AC, step.GT, step.GW, sgn, y, u0, u1, h,
                                                  rows[OUT_POWER], ev.Vvel, damping, work))
                    accept(y, ynew, m)
                    g_prev, r_prev = g1, r1
                    fast = True
                    break
            # ---- next event: from tc to the end of the step, guards located ------------
            counts[COUNT_GENERAL] += 1
            tau = h - tc
            uc = u0 + slope * tc
            at_event = False           # ynew holds the state at the event already
            if p == REST:
                t_ev = -1.0
                g_ev = -1
                advance(prop, sgn, y, tau, uc, slope, ynew)
                if armed:
                    for gk in range(GUARD_UPLIFT_LEFT, GUARD_UPLIFT_RIGHT + 1):
                        g_end = guard(gk, rows, contact, sgn, ynew, u1)
                        tt = first_crossing(gk, rows, prop, contact, sgn, y, tau, uc, slope, g_end, False, work)
                        if tt >= 0.0 and (t_ev < 0.0 or tt < t_ev):
                            t_ev, g_ev = tt, gk
                elif (guard(GUARD_UPLIFT_LEFT, rows, contact, sgn, ynew, u1) < 0.0 and
                        guard(GUARD_UPLIFT_RIGHT, rows, contact, sgn, ynew, u1) < 0.0):
                    armed = True
            else:
                t_ev, g_ev, at_event = next_rocking_event(rows, prop, contact, sgn, fresh, lifted, y, ynew, work,
                                                          tau, uc, slope, u1)
                if fresh and lifted and g_ev < 0 and sgn * dot_re(rows[OUT_THETA], ynew) <= 0.0:
                    # an uplift whose rocking never takes θ off zero was a graze: it did
                    # not happen (DESIGN.md §1 note 12); wait for M_o to fall back first
                    n_ev = undo_uplift(V_rock, W_rest, counts, n_ev, x, y)
                    phase, sgn, fresh, armed = REST, 0.0, False, False
                    continue
            if buffers.energy:
                add_work(acc, energy_quadrature(prop, rows[OUT_POWER], ev.Vvel, sgn, y, tau if t_ev < 0.0 else t_ev,
                                                uc, slope, damping, step.nodes, step.weights, work))
            if t_ev < 0.0:
                for i in range(m):
                    y[i] = ynew[i]
                if p == REST:
                    g_prev = guard(GUARD_UPLIFT_LEFT, rows, contact, sgn, y, u1) + contact.m_r
                    r_prev = dot_re(nv.mo_rate, y) + nv.mo_rate_beta * u1 + contact.mo_ground * slope
                else:
                    g_prev = dot_re(rows[OUT_THETA], y)
                    r_prev = dot_re(rows[OUT_THETA_DOT], y)
                fresh = False
                break
            # ---- the state at the event, and its reset ---------------------------------
            if not at_event:
                advance(prop, sgn, y, t_ev, uc, slope, ynew)
            to_state(V_p, ynew, x)
            tc += t_ev
            te = t0 + tc
            fresh = False
            ue = u0 + slope * tc
            update_peaks(peaks, sgn * contact.theta_ov if g_ev == GUARD_OVERTURN else x[0],
                         dot_re(rows[OUT_ROOF], ynew), dot_re(rows[OUT_SHEAR], ynew))
            if n_ev + EVENT_RESERVE > events.time.size:
                return outcome(EVENTS_FULL, n_ev, done, peaks, counts, False, acc, x)
            if g_ev == GUARD_UPLIFT_LEFT or g_ev == GUARD_UPLIFT_RIGHT:
                phase, sgn, fresh, lifted = ROCK, uplift_pivot(g_ev), True, True
                n_ev = lift_off(W_rock, events, counts, n_ev, te, sgn, x, y, nk)
                continue
            if g_ev == GUARD_OVERTURN:
                n_ev = overturn(contact, events, n_ev, te, sgn, x)
                return outcome(OK, n_ev, done, peaks, counts, True, acc, x)
            to_rest, n_ev = impact(rows[OUT_THETA_DOT], prop, W_rock, contact, mass, lever, events, counts,
                                   n_ev, te, ue, sgn, x, y, acc)
            if not to_rest:
                phase, sgn, fresh, lifted = ROCK, -sgn, True, False
                continue
            n_ev = come_to_rest(W_rest, contact, events, n_ev, te, x, y)
            phase, sgn, armed = REST, 0.0, True
            mo = dot_re(mo_row_rest, y) + contact.mo_ground * ue
            if abs(mo) > contact.m_r:  # it may lift off at once (DESIGN.md §1 note 9)
                phase, sgn, fresh, lifted = ROCK, -np.sign(mo), True, True
                n_ev = lift_off(W_rock, events, counts, n_ev, te, sgn, x, y, nk)
        # ---- record sample j+1 (the step only ends on a sub-step without event: p == phase)
        if not fast:
            th1 = dot_re(rows[OUT_THETA], y) if p == ROCK else 0.0
            roof1 = dot_re(rows[OUT_ROOF], y)
            vb1 = dot_re(rows[OUT_SHEAR], y)
        update_peaks(peaks, th1, roof1, vb1)
        if j & (FLUSH_INTERVAL - 1) == FLUSH_INTERVAL - 1:
            flush_tiny_parts(y)
        if buffers.store:
            store_sample(buffers.series, buffers.series_pivot, j + 1, y, sgn)
        done = j + 2
    to_state(V_p, y, x)
    return outcome(OK, n_ev, done, peaks, counts, False, acc, x)


@njit(cache=True, forceinline=True)
def phase_views(phases, step, zero, nk, p):
    """Phase p's live arrays (the first ``m = sizes[p]`` entries; ``zero``: the rest
    phase's γ): m, V[p] (n, m), its output rows (6, m), :class:`~rockflex.engine.records.Propagator`,
    :class:`~rockflex.engine.records.NominalView` and :class:`~rockflex.engine.records.EnergyView`,
    and whether it may take the fast path (not dense)."""
    m = phases.sizes[p]
    gam = phases.gam_rock[:m] if p == ROCK else zero[:m]
    Z = phases.Z_rock if p == ROCK else phases.Z_rest
    prop = Propagator(phases.lam[p, :m], phases.beta[p, :m], gam, Z)
    nv = NominalView(step.E[p, :m], step.C0[p, :m], step.C1[p, :m], step.CC[p, :m],
                     phases.mo_rate_row[REST, :m], phases.mo_rate_beta[REST])
    ev = EnergyView(step.EN[p, :, :m], step.A0[p, :, :m], step.A1[p, :, :m], step.AC[p, :, :m],
                    phases.V[p, nk:, :m])
    return m, phases.V[p], phases.outputs[p, :, :m], prop, nv, ev, Z.shape[0] == 0


@njit(cache=True, forceinline=True)
def is_nominal(h, h0, t1):
    """Is a step of length h ending at t1 [s] the nominal one h0, to the precision of the
    time stamps themselves?"""
    return abs(h - h0) <= NOMINAL_RTOL * h0 + STAMP_ULPS * abs(t1)


@njit(cache=True, forceinline=True)
def fast_rest_step(nv, rows, c, armed, sgn, mo_prev, dmo_prev, y, ynew, u0, u1, h, slope):
    """The nominal step at rest by its precomputed coefficients (ynew ← the state after
    it): (suspect: an uplift guard may have fired in it, armed, M_o and Ṁ_o, roof
    displacement, base shear at the end). Disarmed uplift guards re-arm once both are
    below zero at a step's end."""
    mo1, dmo1, roof1, vb1 = fast_step_outputs(nv.E, nv.C0, nv.C1, nv.CC, sgn, y, u0, u1, ynew,
                                              rows[OUT_MO], nv.mo_rate, rows[OUT_ROOF], rows[OUT_SHEAR])
    mo1 += c.mo_ground * u1
    dmo1 += nv.mo_rate_beta * u1 + c.mo_ground * slope
    m_r = c.m_r
    suspect = False
    if armed:
        suspect = (mo1 - m_r > 0.0 or -mo1 - m_r > 0.0
                   or hermite_may_cross(mo_prev - m_r, dmo_prev, mo1 - m_r, dmo1, h)
                   or hermite_may_cross(-mo_prev - m_r, -dmo_prev, -mo1 - m_r, -dmo1, h))
    elif mo1 - m_r < 0.0 and -mo1 - m_r < 0.0:
        armed = True
    return suspect, armed, mo1, dmo1, roof1, vb1


@njit(cache=True, forceinline=True)
def fast_rock_step(nv, rows, c, sgn, th_prev, thd_prev, y, ynew, u0, u1, h):
    """The nominal step rocking by its precomputed coefficients (ynew ← the state after
    it): (suspect: the impact or overturning guard may have fired in it, θ, θ̇, roof
    displacement, base shear at the end)."""
    th1, thd1, roof1, vb1 = fast_step_outputs(nv.E, nv.C0, nv.C1, nv.CC, sgn, y, u0, u1, ynew,
                                              rows[OUT_THETA], rows[OUT_THETA_DOT], rows[OUT_ROOF],
                                              rows[OUT_SHEAR])
    theta_ov = c.theta_ov
    suspect = (-sgn * th1 > 0.0 or sgn * th1 - theta_ov > 0.0
               or hermite_may_cross(-sgn * th_prev, -sgn * thd_prev, -sgn * th1, -sgn * thd1, h)
               or hermite_may_cross(sgn * th_prev - theta_ov, sgn * thd_prev, sgn * th1 - theta_ov,
                                    sgn * thd1, h))
    return suspect, th1, thd1, roof1, vb1


@njit(cache=True, forceinline=True)
def accept(y, ynew, m):
    """y[:m] ← ynew[:m] (m live coordinates): the (sub)step is taken."""
    for i in range(m):
        y[i] = ynew[i]


@njit(cache=True, forceinline=True)
def carried_guard(rows, mo_rate, mo_rate_beta, c, p, sgn, y, u, slope):
    """The guarded output and its rate in the state y at the end of a step (M_o, Ṁ_o at
    rest; θ, θ̇ rocking), carried to the next step's fast path."""
    if p == REST:
        mo = guard(GUARD_UPLIFT_LEFT, rows, c, sgn, y, u) + c.m_r
        return mo, dot_re(mo_rate, y) + mo_rate_beta * u + c.mo_ground * slope
    return dot_re(rows[OUT_THETA], y), dot_re(rows[OUT_THETA_DOT], y)


@njit(cache=True, forceinline=True)
def next_uplift(rows, prop, c, armed, sgn, y, ynew, work, tau, uc, slope, u1):
    """At rest, from y over (0, τ]: ynew ← the state at τ, and the earliest crossing of
    the armed uplift guards, (time or −1, Guard or −1, armed). Disarmed guards (after a
    graze) re-arm once both are below zero at the end of the step."""
    t_ev = -1.0
    g_ev = -1
    advance(prop, sgn, y, tau, uc, slope, ynew)
    if armed:
        for gk in range(GUARD_UPLIFT_LEFT, GUARD_UPLIFT_RIGHT + 1):
            g_end = guard(gk, rows, c, sgn, ynew, u1)
            tt = first_crossing(gk, rows, prop, c, sgn, y, tau, uc, slope, g_end, False, work)
            if tt >= 0.0 and (t_ev < 0.0 or tt < t_ev):
                t_ev, g_ev = tt, gk
    elif (guard(GUARD_UPLIFT_LEFT, rows, c, sgn, ynew, u1) < 0.0 and
            guard(GUARD_UPLIFT_RIGHT, rows, c, sgn, ynew, u1) < 0.0):
        armed = True
    return t_ev, g_ev, armed


@njit(cache=True, forceinline=True)
def next_rocking_event(rows, prop, c, sgn, fresh, lifted, y, ynew, work, tau, uc, slope, u1):
    """Rocking, from y over (0, τ]: the earliest crossing of the impact and overturning
    guards, (time or −1, Guard or −1, ynew at the event), ynew ← the state at τ (or at
    the event when the third value is True). A rocking phase started by an impact
    (``fresh`` and not ``lifted``) first tries its predicted return to θ = 0
    (:func:`~rockflex.engine.guards.bounce_return`), taken when no overturning can come
    before it (cubic Hermite bound of the excursion)."""
    if fresh and not lifted:
        tb, in_work = bounce_return(rows, prop, c, sgn, y, tau, uc, slope, work)
        if tb > 0.0:
            if in_work:
                accept(ynew, work, prop.lam.size)
            else:
                advance(prop, sgn, y, tb, uc, slope, ynew)
            if not hermite_may_cross(sgn * dot_re(rows[OUT_THETA], y) - c.theta_ov,
                                     sgn * dot_re(rows[OUT_THETA_DOT], y),
                                     sgn * dot_re(rows[OUT_THETA], ynew) - c.theta_ov,
                                     sgn * dot_re(rows[OUT_THETA_DOT], ynew), tb):
                return tb, GUARD_IMPACT, True
    t_ev = -1.0
    g_ev = -1
    advance(prop, sgn, y, tau, uc, slope, ynew)
    for gk in range(GUARD_IMPACT, GUARD_OVERTURN + 1):
        g_end = guard(gk, rows, c, sgn, ynew, u1)
        tt = first_crossing(gk, rows, prop, c, sgn, y, tau, uc, slope, g_end, fresh and gk == GUARD_IMPACT, work)
        if tt >= 0.0 and (t_ev < 0.0 or tt < t_ev):
            t_ev, g_ev = tt, gk
    return t_ev, g_ev, False


@njit(cache=True, forceinline=True)
def update_peaks(peaks, th, roof, vb):
    """peaks ← max(peaks, |θ|, |u_N|, |V_b|) (PEAK_THETA, PEAK_ROOF, PEAK_SHEAR)."""
    if abs(th) > peaks[PEAK_THETA]:
        peaks[PEAK_THETA] = abs(th)
    if abs(roof) > peaks[PEAK_ROOF]:
        peaks[PEAK_ROOF] = abs(roof)
    if abs(vb) > peaks[PEAK_SHEAR]:
        peaks[PEAK_SHEAR] = abs(vb)


@njit(cache=True, forceinline=True)
def sample_outputs(rows, p, y):
    """θ, roof displacement and base shear in phase p with coordinates y (θ = 0 at rest)."""
    return dot_re(rows[OUT_THETA], y) if p == ROCK else 0.0, dot_re(rows[OUT_ROOF], y), dot_re(rows[OUT_SHEAR], y)


@njit(cache=True, forceinline=True)
def store_sample(series, series_pivot, i, y, sgn):
    """Sample i of the stored series: y and the pivot."""
    for k in range(y.size):
        series[i, k] = y[k]
    series_pivot[i] = sgn


@njit(cache=True, forceinline=True)
def outcome(status, n_ev, done, peaks, counts, overturned, acc, x):
    """The :class:`~rockflex.engine.records.Outcome` of a run."""
    return Outcome(status, n_ev, done, peaks, counts, overturned, acc[WORK_INPUT], acc[WORK_DAMPING],
                   acc[WORK_IMPACT_LOSS], acc[WORK_GROSS], x)
