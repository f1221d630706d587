"""The one event-driven integrator of rockflex: its loop (compiled with numba).

:func:`run` integrates a record sample by sample. Like the loop of scipy's
``solve_ivp`` it delegates each step between two samples to named steps:

1. :func:`fast_step` — a whole nominal step that starts no phase and that no guard can
   have crossed (checked on the step's end values and a cubic Hermite bound): the
   precomputed coefficients of :class:`~rockflex.engine.records.Step`, O(m);
2. otherwise :func:`next_event` — the exact solution to the end of the (sub)step
   (:mod:`.propagation`) and the earliest guard crossing in it (:mod:`.guards`); with
   none, :func:`finish_substep`; with one, :func:`advance_to_event` and the event's
   reset (:mod:`.resets`), and on from the event in the phase that follows;
3. :func:`record_sample` — the peaks and the stored series at the sample.

The energy balance, the peaks and the counters are accumulated by one helper each
(:func:`~rockflex.engine.energy.add_work`, :func:`update_peaks`, ``counts[COUNT_*]``).

The named steps are compiled into :func:`run` (``inline="always"``): numba increfs every
array of a record on entry to a function, which a separate function per step would pay
on every sample. The numerics they call (:mod:`.propagation`, :mod:`.guards`,
:mod:`.energy`) are functions of their own, taking the few arrays they read.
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
    EnergyView,
    NominalView,
    PEAK_ROOF,
    PEAK_SHEAR,
    PEAK_THETA,
    WORK_DAMPING,
    WORK_GROSS,
    WORK_IMPACT_LOSS,
    WORK_INPUT,
    Outcome,
    PhaseView,
)
from .resets import come_to_rest, impact, lift_off, overturn, undo_uplift, uplift_pivot

__all__ = ["run", "phase_views", "is_nominal", "fast_step", "fast_rest_outputs", "fast_rock_outputs",
           "next_event", "next_uplift", "next_rocking_event", "finish_substep", "advance_to_event",
           "update_peaks", "record_sample", "outcome", "NOMINAL_RTOL", "STAMP_ULPS", "FLUSH_INTERVAL",
           "EVENT_RESERVE"]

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
        n_ev = lift_off(phases.W[ROCK], buffers, counts, n_ev, time[0], sgn, x, y, nk)
    if buffers.store:
        store_sample(buffers.series, buffers.series_pivot, 0, y, sgn)
    done = 1
    # the phase's live arrays, taken only when the phase changes (taking a view costs
    # reference counting: too much for every step)
    p = phase
    ph, nv, ev, fastable = phase_views(phases, step, zero, nk, p)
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
                ph, nv, ev, fastable = phase_views(phases, step, zero, nk, p)
            if tc == 0.0 and nominal and fastable and not fresh:
                if p == REST:
                    suspect, armed, g1, r1, roof1, vb1 = fast_rest_step(nv, ph.rows, contact, armed, sgn, g_prev,
                                                                        r_prev, y, ynew, u0, u1, h, slope)
                    th1 = 0.0
                else:
                    suspect, g1, r1, roof1, vb1 = fast_rock_step(nv, ph.rows, contact, sgn, g_prev, r_prev,
                                                                 y, ynew, u0, u1, h)
                    th1 = g1
                if not suspect:
                    if buffers.energy:
                        add_work(acc, fast_energy(ev.EN, ev.A0, ev.A1, ev.AC, step.GT, step.GW, sgn, y, u0, u1, h,
                                                  ph.rows[OUT_POWER], ev.Vvel, inertia.damping, work))
                    accept(y, ynew)
                    g_prev, r_prev = g1, r1
                    fast = True
                    break
            # ---- general path: from tc to the end of the step, guards located --------
            counts[COUNT_GENERAL] += 1
            tau = h - tc
            uc = u0 + slope * tc
            t_ev, g_ev, at_event, armed = next_event(ph, contact, p, sgn, fresh, lifted, armed, y, ynew, work,
                                                     tau, uc, slope, u1)
            if p == ROCK and fresh and lifted and g_ev < 0 and sgn * dot_re(ph.rows[OUT_THETA], ynew) <= 0.0:
                # an uplift whose rocking never takes θ off zero was a graze: it did not
                # happen (DESIGN.md §1 note 12); wait for M_o to fall back first
                n_ev = undo_uplift(phases.V[ROCK], phases.W[REST], counts, n_ev, x, y)
                phase, sgn, fresh, armed = REST, 0.0, False, False
                continue
            t_end = tau if t_ev < 0.0 else t_ev
            if buffers.energy:
                add_work(acc, energy_quadrature(ph, ev.Vvel, sgn, y, t_end, uc, slope, inertia.damping, step.nodes,
                                                step.weights, work))
            if t_ev < 0.0:
                accept(y, ynew)
                g_prev, r_prev = carried_guard(ph, nv, contact, p, sgn, y, u1, slope)
                fresh = False
                break
            # ---- advance to the event and apply its reset -----------------------------
            if not at_event:
                advance(ph, sgn, y, t_ev, uc, slope, ynew)
            to_state(phases.V[p], ynew, x)
            tc += t_ev
            te = t0 + tc
            fresh = False
            ue = u0 + slope * tc
            update_peaks(peaks, sgn * contact.theta_ov if g_ev == GUARD_OVERTURN else x[0],
                         dot_re(ph.rows[OUT_ROOF], ynew), dot_re(ph.rows[OUT_SHEAR], ynew))
            if n_ev + EVENT_RESERVE > buffers.event_time.size:
                return outcome(EVENTS_FULL, n_ev, done, peaks, counts, False, acc, x)
            if g_ev == GUARD_UPLIFT_LEFT or g_ev == GUARD_UPLIFT_RIGHT:
                phase, sgn, fresh, lifted = ROCK, uplift_pivot(g_ev), True, True
                n_ev = lift_off(phases.W[ROCK], buffers, counts, n_ev, te, sgn, x, y, nk)
                continue
            if g_ev == GUARD_OVERTURN:
                n_ev = overturn(contact, buffers, n_ev, te, sgn, x)
                return outcome(OK, n_ev, done, peaks, counts, True, acc, x)
            to_rest, n_ev = impact(ph, phases.W[ROCK], contact, inertia, buffers, counts, n_ev, te, ue, sgn,
                                   x, y, acc)
            if not to_rest:
                phase, sgn, fresh, lifted = ROCK, -sgn, True, False
                continue
            n_ev = come_to_rest(phases.W[REST], contact, buffers, n_ev, te, x, y)
            phase, sgn, armed = REST, 0.0, True
            mo = dot_re(phases.outputs[REST][OUT_MO], y) + contact.mo_ground * ue
            if abs(mo) > contact.m_r:  # it may lift off at once (DESIGN.md §1 note 9)
                phase, sgn, fresh, lifted = ROCK, -np.sign(mo), True, True
                n_ev = lift_off(phases.W[ROCK], buffers, counts, n_ev, te, sgn, x, y, nk)
        # sample j+1 (the step loop only ends on a sub-step without event: p == phase)
        if not fast:
            th1, roof1, vb1 = sample_outputs(ph.rows, p, y)
        update_peaks(peaks, th1, roof1, vb1)
        if j & (FLUSH_INTERVAL - 1) == FLUSH_INTERVAL - 1:
            flush_tiny_parts(y)
        if buffers.store:
            store_sample(buffers.series, buffers.series_pivot, j + 1, y, sgn)
        done = j + 2
    to_state(phases.V[phase], y, x)
    return outcome(OK, n_ev, done, peaks, counts, False, acc, x)


@njit(cache=True, forceinline=True)
def phase_views(phases, step, zero, nk, p):
    """The :class:`~rockflex.engine.records.PhaseView`, :class:`~rockflex.engine.records.NominalView`
    and :class:`~rockflex.engine.records.EnergyView` of phase p (the first ``sizes[p]``
    entries of its arrays and of its nominal step; ``zero``: the rest phase's γ), and
    whether it may take the fast path (not dense)."""
    m = phases.sizes[p]
    gam = phases.gam_rock[:m] if p == ROCK else zero[:m]
    Z = phases.Z_rock if p == ROCK else phases.Z_rest
    ph = PhaseView(phases.outputs[p, :, :m], phases.lam[p, :m], phases.beta[p, :m], gam, Z)
    nv = NominalView(step.E[p, :m], step.C0[p, :m], step.C1[p, :m], step.CC[p, :m],
                     phases.mo_rate_row[REST, :m], phases.mo_rate_beta[REST])
    ev = EnergyView(step.EN[p, :, :m], step.A0[p, :, :m], step.A1[p, :, :m], step.AC[p, :, :m],
                    phases.V[p, nk:, :m])
    return ph, nv, ev, Z.shape[0] == 0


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
def accept(y, ynew):
    """y ← ynew: the (sub)step is taken."""
    for i in range(y.size):
        y[i] = ynew[i]


@njit(cache=True, forceinline=True)
def carried_guard(ph, nv, c, p, sgn, y, u, slope):
    """The guarded output and its rate in the state y at the end of a step (M_o, Ṁ_o at
    rest; θ, θ̇ rocking), carried to the next step's fast path."""
    if p == REST:
        mo = guard(GUARD_UPLIFT_LEFT, ph, c, sgn, y, u) + c.m_r
        return mo, dot_re(nv.mo_rate, y) + nv.mo_rate_beta * u + c.mo_ground * slope
    return dot_re(ph.rows[OUT_THETA], y), dot_re(ph.rows[OUT_THETA_DOT], y)


@njit(cache=True, forceinline=True)
def next_event(ph, c, p, sgn, fresh, lifted, armed, y, ynew, work, tau, uc, slope, u1):
    """The general path from y over (0, τ]: ynew ← the state at τ (or at the event when
    the third value is True) and the earliest guard crossing. Returns (event time in the
    sub-step or −1, its Guard or −1, ynew at the event, armed)."""
    if p == REST:
        t_ev, g_ev, armed = next_uplift(ph, c, armed, sgn, y, ynew, work, tau, uc, slope, u1)
        return t_ev, g_ev, False, armed
    t_ev, g_ev, at_event = next_rocking_event(ph, c, sgn, fresh, lifted, y, ynew, work, tau, uc, slope, u1)
    return t_ev, g_ev, at_event, armed


@njit(cache=True, forceinline=True)
def next_uplift(ph, c, armed, sgn, y, ynew, work, tau, uc, slope, u1):
    """At rest: the earliest crossing of the armed uplift guards, (time or −1, Guard or
    −1, armed). Disarmed guards (after a graze) re-arm once both are below zero at the
    end of the step."""
    t_ev = -1.0
    g_ev = -1
    advance(ph, sgn, y, tau, uc, slope, ynew)
    if armed:
        for gk in range(GUARD_UPLIFT_LEFT, GUARD_UPLIFT_RIGHT + 1):
            g_end = guard(gk, ph, c, sgn, ynew, u1)
            tt = first_crossing(gk, ph, c, sgn, y, tau, uc, slope, g_end, False, work)
            if tt >= 0.0 and (t_ev < 0.0 or tt < t_ev):
                t_ev, g_ev = tt, gk
    elif (guard(GUARD_UPLIFT_LEFT, ph, c, sgn, ynew, u1) < 0.0 and
            guard(GUARD_UPLIFT_RIGHT, ph, c, sgn, ynew, u1) < 0.0):
        armed = True
    return t_ev, g_ev, armed


@njit(cache=True, forceinline=True)
def next_rocking_event(ph, c, sgn, fresh, lifted, y, ynew, work, tau, uc, slope, u1):
    """Rocking: the earliest crossing of the impact and overturning guards, (time or −1,
    Guard or −1, ynew at the event). A rocking phase started by an impact (``fresh`` and
    not ``lifted``) first tries its predicted return to θ = 0 (:func:`bounce_return`),
    taken when no overturning can come before it (cubic Hermite bound of the excursion)."""
    if fresh and not lifted:
        tb, in_work = bounce_return(ph, c, sgn, y, tau, uc, slope, work)
        if tb > 0.0:
            if in_work:
                for i in range(ph.lam.size):
                    ynew[i] = work[i]
            else:
                advance(ph, sgn, y, tb, uc, slope, ynew)
            if not hermite_may_cross(sgn * dot_re(ph.rows[OUT_THETA], y) - c.theta_ov,
                                     sgn * dot_re(ph.rows[OUT_THETA_DOT], y),
                                     sgn * dot_re(ph.rows[OUT_THETA], ynew) - c.theta_ov,
                                     sgn * dot_re(ph.rows[OUT_THETA_DOT], ynew), tb):
                return tb, GUARD_IMPACT, True
    t_ev = -1.0
    g_ev = -1
    advance(ph, sgn, y, tau, uc, slope, ynew)
    for gk in range(GUARD_IMPACT, GUARD_OVERTURN + 1):
        g_end = guard(gk, ph, c, sgn, ynew, u1)
        tt = first_crossing(gk, ph, c, sgn, y, tau, uc, slope, g_end, fresh and gk == GUARD_IMPACT, work)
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
    series[i, :] = y
    series_pivot[i] = sgn


@njit(cache=True, forceinline=True)
def outcome(status, n_ev, done, peaks, counts, overturned, acc, x):
    """The :class:`~rockflex.engine.records.Outcome` of a run."""
    return Outcome(status, n_ev, done, peaks, counts, overturned, acc[WORK_INPUT], acc[WORK_DAMPING],
                   acc[WORK_IMPACT_LOSS], acc[WORK_GROSS], x)
