"""The one event-driven integrator of rockflex: its loop (compiled with numba).

:func:`run` integrates a record sample by sample. Like the loop of scipy's
``solve_ivp`` it hands each step between two samples to named steps:

1. :func:`fast_step` — a whole nominal step that starts no phase and that no guard can
   have crossed (checked on the step's end values and a cubic Hermite bound), by the
   precomputed coefficients of :class:`~rockflex.engine.records.Step`, O(m);
2. otherwise :func:`next_event` — the exact solution to the end of the (sub)step
   (:mod:`.propagation`) and the earliest guard crossing in it (:mod:`.guards`); without
   one :func:`finish_substep`, with one :func:`handle_event`: the state at the event and
   its reset (:mod:`.resets`), from which the step goes on in the phase that follows;
3. :func:`record_sample` — the peaks and the stored series at the sample.

The loop, :func:`run_from`, can also be entered mid-record by a run whose steps up to
there were taken elsewhere by the same arithmetic (:mod:`.shared`: the rest phase that a
sweep's systems share). It carries the discrete state in a
:class:`~rockflex.engine.records.Mode`; the
peaks and the work are accumulated by one helper each (:func:`update_peaks`,
:func:`~rockflex.engine.energy.add_work`).

Speed. The kernel allocates nothing (every array, scratch space included, is the caller's)
and is compiled without numba's runtime (``_nrt=False``), so no reference count is taken
or dropped in the loop: each is a call, dozens per general step, which took 55 % of a 2DOF
general step at rest (0.7 → 0.3 µs without them). A run of fast steps is one call,
:func:`fast_run`, whose loop has the registers to itself (inlined into :func:`run` it shared
them with the general path: a sweep's batch at rest took 8 % longer); it is given the nominal
step length, not the whole :class:`~rockflex.engine.records.Step`. The steps taken at events
(:func:`next_event`, :func:`handle_event`) are inlined into the loop, and so are the small
functions they are made of (the propagation, the guards and their rates): a call copies
every array of its arguments (seven words or more each), and as calls they cost more than
their work. The podium's 2DOF has an impact every 44 steps under El Centro ×20: with the
two event steps as calls, the loop's own function had 47 % of its samples (perf, by compiled
function), most of them copying arguments, and the run took about 1.7× as long
(benchmarks/RESULTS-engine.md).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..model.hybrid import OUT_MO, OUT_POWER, OUT_ROOF, OUT_SHEAR, OUT_THETA, OUT_THETA_DOT, REST, ROCK
from .energy import TAYLOR_ANGLE, add_work, block_work, energy_quadrature, taylor_work
from .events import EVENTS_FULL, GUARD_IMPACT, GUARD_OVERTURN, GUARD_UPLIFT_LEFT, GUARD_UPLIFT_RIGHT, OK
from .guards import bounce_return, first_crossing, guard, hermite_may_cross
from .propagation import (
    advance,
    copy_into,
    dot_re,
    dot_re_rate,
    fast_step_outputs,
    flush_tiny_parts,
    to_state,
)
from .records import (
    COUNT_GENERAL,
    PEAK_LIFT_OFF_TIME,
    PEAK_REACTION,
    PEAK_ROOF,
    PEAK_SHEAR,
    PEAK_THETA,
    STEP_BLOCK,
    EnergyView,
    Mode,
    NominalView,
    Outcome,
    PhaseView,
    Propagator,
)
from .resets import come_to_rest, impact, lift_off, overturn, undo_uplift, uplift_pivot

__all__ = ["run", "run_from", "phase_views", "is_nominal", "fast_run", "fast_step", "fast_rest_outputs",
           "fast_rock_outputs", "add_block_work", "substep_work", "next_event", "next_uplift",
           "next_rocking_event", "finish_substep", "handle_event", "update_peaks", "track_reaction",
           "pivot_acceleration", "record_sample", "NOMINAL_RTOL", "STAMP_ULPS", "FLUSH_INTERVAL",
           "EVENT_RESERVE", "GO_ON"]

NOMINAL_RTOL = 1e-12
"""A step is nominal when its length is the nominal one to this relative tolerance..."""
STAMP_ULPS = 8.0 * 2.220446049250313e-16
"""... plus 8 ulps of its end time (the precision of the time stamps themselves)."""

FLUSH_INTERVAL = 256
"""Samples between two flushes of the subnormal parts of y (a power of two)."""

EVENT_RESERVE = 3
"""Free event slots a reset needs (impact, rest, uplift at one instant)."""

GO_ON = -1
"""Not a :class:`~rockflex.engine.events.Status`: the run goes on after an event."""


@njit(cache=True, _nrt=False)      # no reference counts: every array is the caller's
def run(time, accel, phases, contact, inertia, step, buf):
    """Integrate one record.

    time, accel : (samples,) [s], [m/s²]; the ground acceleration is linear between samples
    phases : :class:`~rockflex.model.hybrid.Phases`; contact : :class:`~rockflex.engine.records.Contact`;
        inertia : :class:`~rockflex.engine.records.Inertia`
    step : :class:`~rockflex.engine.records.Step` of the nominal step length ``step.h``
    buf : :class:`~rockflex.engine.records.Buffers` (zeroed), filled with the series
        (when ``store``), the events, the final state, peaks, counts and work

    Returns an :class:`~rockflex.engine.records.Outcome`: its status is EVENTS_FULL
    when ``buf.events`` is too short (run again with more room), else OK.
    """
    y, x = buf.workspace.y, buf.state
    nk = contact.modes + 1
    W_rock = phases.W_columns[ROCK]
    n_ev = 0
    s0 = buf.start_pivot
    mode = Mode(REST if s0 == 0.0 else ROCK, s0, False, False, True)
    p = mode.phase
    ph = phase_views(phases, step, buf, nk, p)
    # the guarded output and its rate at the start of the step (M_o, Ṁ_o at rest; θ, θ̇ rocking)
    if p == ROCK:                                      # a run continued while rocking
        g_prev, r_prev = dot_re(ph.rows[OUT_THETA], y), dot_re(ph.rows[OUT_THETA_DOT], y)
    else:                                              # from rest, or continued at rest
        g_prev = dot_re(ph.rows[OUT_MO], y) + contact.mo_ground * accel[0]
        r_prev = 0.0
        if time.size > 1 and any_nonzero(y):           # continued at rest: Ṁ_o at the start
            r_prev = (dot_re(ph.nominal.mo_rate, y) + ph.nominal.mo_rate_beta * accel[0]
                      + contact.mo_ground * (accel[1] - accel[0]) / (time[1] - time[0]))
        if abs(g_prev) > contact.m_r:                  # a record that starts above the threshold
            n_ev, mode = lift_off(W_rock, buf.events, buf.counts, n_ev, time[0], -np.sign(g_prev), x, y, nk,
                                  mode)
            p = mode.phase
            ph = phase_views(phases, step, buf, nk, p)
    done = record_sample(buf, y, -1, mode.pivot, False, 0.0, 0.0, 0.0, p, ph, contact.lift_accel, time[0],
                         accel[0])
    return run_from(time, accel, phases, contact, inertia, step, buf, 0, mode, g_prev, r_prev, done, n_ev)


@njit(cache=True, _nrt=False)
def run_from(time, accel, phases, contact, inertia, step, buf, j, mode, g_prev, r_prev, done, n_ev):
    """The loop of :func:`run` from sample j on, the state y in ``buf.workspace`` and the run so far
    in ``buf`` (its peaks and counts, ``n_ev`` events), in ``mode``, the guarded output and
    its rate ``g_prev, r_prev`` at sample j as the fast path carries them, ``done``
    samples done: a run started by :func:`run`, or one whose steps up to j were taken
    elsewhere by the same arithmetic (:mod:`.shared`). Returns the
    :class:`~rockflex.engine.records.Outcome` of the whole run."""
    y, x = buf.workspace.y, buf.state
    nk = contact.modes + 1
    p = mode.phase
    ph = phase_views(phases, step, buf, nk, p)
    last = time.size - 1
    due = 0                                            # fast steps of phase p whose work is due
    while j < last:
        if ph.fastable and not mode.fresh:             # as many fast steps in a row as it takes
            j, mode, g_prev, r_prev, done, due = fast_run(ph, contact, step.h, buf, mode, g_prev, r_prev,
                                                          time, accel, j, p, done, due)
            if j == last:
                break
        t0, u0, u1 = time[j], accel[j], accel[j + 1]
        h = time[j + 1] - t0
        slope = (u1 - u0) / h
        tc = 0.0                                       # time into the step
        while True:
            if mode.phase != p:                        # the phase's views, only when it changes
                due = add_block_work(ph, buf.workspace, due, p, buf.work)
                p = mode.phase
                ph = phase_views(phases, step, buf, nk, p)
            buf.counts[COUNT_GENERAL] += 1
            tau = h - tc
            uc = u0 + slope * tc
            t_ev, g_ev, at_event, graze, mode = next_event(ph, contact, buf.workspace, mode, tau, uc, slope,
                                                           u1)
            if graze:
                n_ev, mode = undo_uplift(phases.V_columns[ROCK], phases.W_columns[REST], buf.counts, n_ev, x,
                                         y, mode)
                continue
            if t_ev < 0.0:
                g_prev, r_prev = finish_substep(ph, contact, inertia, buf, p, mode.pivot, tau, uc,
                                                slope, u1)
                mode = Mode(mode.phase, mode.pivot, False, mode.lifted, mode.armed)
                break
            tc += t_ev
            status, n_ev, mode = handle_event(ph, phases, contact, inertia, buf, n_ev, mode, g_ev, at_event,
                                              t_ev, uc, slope, t0 + tc, u0 + slope * tc)
            if status != GO_ON:
                add_block_work(ph, buf.workspace, due, p, buf.work)
                return Outcome(status, n_ev, done, status == OK, mode.pivot)
        done = record_sample(buf, y, j, mode.pivot, False, 0.0, 0.0, 0.0, p, ph, contact.lift_accel,
                             time[j + 1], u1)
        j += 1
    add_block_work(ph, buf.workspace, due, p, buf.work)
    to_state(ph.V, y, x)
    return Outcome(OK, n_ev, done, False, mode.pivot)


@njit(cache=True, forceinline=True)
def any_nonzero(y):
    """Is any entry of y non-zero? (np.any(y != 0) would allocate.)"""
    for i in range(y.size):
        if y[i] != 0.0:
            return True
    return False


@njit(cache=True)
def fast_run(ph, c, h0, buf, mode, g_prev, r_prev, time, accel, j, p, done, due):
    """Steps j, j+1, … of phase p by :func:`fast_step` and :func:`record_sample` while
    each is nominal and no guard can have fired in it: the loop of the common case, a call
    of its own apart from the general path. ``due``: the steps of phase p in the workspace's
    block whose work is still to be taken. Returns (the first step not taken: refused by the
    fast path, not nominal, or the record's last sample; the Mode; the guarded output and
    its rate there; samples done; the steps whose work is due).

    The phase and the energy switch cannot change in a run of fast steps, so the loop
    (:func:`fast_loop`) is compiled once for each of the four cases, each with its own work
    only: one loop for all four kept the other phase's and the energy's values live in its
    registers (a 2DOF step at rest without energy took 30 ns in it, 25 in its own)."""
    if p == REST:
        if buf.energy:
            return fast_loop(ph, c, h0, buf, mode, g_prev, r_prev, time, accel, j, REST, True, done, due)
        return fast_loop(ph, c, h0, buf, mode, g_prev, r_prev, time, accel, j, REST, False, done, due)
    if buf.energy:
        return fast_loop(ph, c, h0, buf, mode, g_prev, r_prev, time, accel, j, ROCK, True, done, due)
    return fast_loop(ph, c, h0, buf, mode, g_prev, r_prev, time, accel, j, ROCK, False, done, due)


@njit(cache=True, forceinline=True)
def fast_loop(ph, c, h0, buf, mode, g_prev, r_prev, time, accel, j, p, energy, done, due):
    """The loop of :func:`fast_run` for phase p (REST or ROCK) with the energy balance on
    or off, both constants where it is inlined. The state and the next one trade places
    after a step instead of being copied (a copy put a second store and load on the chain
    from one step to the next); the state is in ``workspace.y`` again on return. With the
    energy balance, each step's state, inputs and pivot wait in the workspace's
    block, whose work :func:`~rockflex.engine.energy.block_work` takes when it is full; the
    steps left in it on return wait for the next run of fast steps of the phase
    (:func:`run_from` takes them when the phase changes and at the end). A podium rocks ~7
    steps between impacts: a block flushed at each run's end took a call and its loops'
    set-up for every 7 steps. The state goes into the block in the step's own pass
    (:func:`~rockflex.engine.propagation.fast_step_outputs`), which reads it anyway: a loop
    of its own after the step was the largest piece of the energy's cost at rest."""
    ws = buf.workspace
    y, flat, flat_new = ws.y, ws.flat, ws.flat_new
    n = 2 * ph.m
    moved = False                                      # the state is in ws.ynew's memory
    last = time.size - 1
    while j < last:
        u0, u1 = accel[j], accel[j + 1]
        h = time[j + 1] - time[j]
        if not is_nominal(h, h0, time[j + 1]):
            break
        taken, mode, g1, r1, th1, roof1, vb1 = fast_step(ph, c, mode, g_prev, r_prev, u0, u1, h,
                                                         (u1 - u0) / h, p, flat, flat_new, energy,
                                                         ws.block_z, due)
        if not taken:
            break
        if energy:
            ws.block_u[0, due], ws.block_u[1, due], ws.block_u[2, due] = u0, u1, mode.pivot
            due += 1
            if due == STEP_BLOCK:
                due = add_block_work(ph, ws, due, p, buf.work)
        flat, flat_new = flat_new, flat
        moved = not moved
        y = ws.ynew if moved else ws.y
        g_prev, r_prev = g1, r1
        done = record_sample(buf, y, j, mode.pivot, True, th1, roof1, vb1, p, ph, c.lift_accel, time[j + 1],
                             u1)
        j += 1
    if moved:
        copy_into(ws.flat, flat[:n])
    return j, mode, g_prev, r_prev, done, due


@njit(cache=True, forceinline=True)
def add_block_work(ph, ws, due, p, acc):
    """The work of the ``due`` steps of phase p waiting in the workspace's block, added to
    ``acc``; returns 0, the steps then due."""
    if due > 0:
        ev = ph.energy
        block_work(ev.hold, ev.damping, ev.coupled, ws.block_z, ws.block_u, ws.block_forms, due, 2 * ph.m,
                   p == ROCK, acc)
    return 0


@njit(cache=True, forceinline=True)
def phase_views(phases, step, buf, nk, p):
    """The :class:`~rockflex.engine.records.PhaseView` of phase p: its live arrays (the
    first ``m = sizes[p]`` entries; ``zero``: the rest phase's γ)."""
    m = phases.sizes[p]
    gam = phases.gam_rock[:m] if p == ROCK else buf.workspace.zero[:m]
    Z = phases.Z_rock if p == ROCK else phases.Z_rest
    prop = Propagator(phases.lam[p, :m], phases.beta[p, :m], gam, Z, buf.workspace.dense)
    nv = NominalView(step.E[p, :m], step.C0[p, :m], step.C1[p, :m], step.CC[p, :m], step.accel[p, :m],
                     step.accel_ground[p], step.accel_pivot[p], phases.mo_rate_row[REST, :m],
                     phases.mo_rate_beta[REST])
    ev = EnergyView(step.hold[p], step.damping[p], step.coupled[p], step.lam_max[p], step.taylor[p])
    return PhaseView(phases.V_columns[p], phases.outputs[p, :, :m], prop, nv, ev, m, Z.shape[0] == 0,
                     phases.out_ground[p], phases.out_pivot[p])


@njit(cache=True, forceinline=True)
def is_nominal(h, h0, t1):
    """Is a step of length h ending at t1 [s] the nominal one h0, to the precision of the
    time stamps themselves?"""
    return abs(h - h0) <= NOMINAL_RTOL * h0 + STAMP_ULPS * abs(t1)


@njit(cache=True, forceinline=True)
def fast_step(ph, c, mode, g_prev, r_prev, u0, u1, h, slope, p, flat, flat_new, keep, block, col):
    """A whole nominal step by its precomputed coefficients from the state ``flat`` (y read as
    floats) to ``flat_new``, taken when no guard can have fired in it; the caller makes
    ``flat_new`` the state (and takes its work). With ``keep`` (a constant where it is
    inlined: the energy balance is on) the starting state goes into column ``col`` of
    ``block``, in the step's own pass. Returns (taken,
    Mode, the guarded output and its rate at the end (carried to the next step), θ, roof
    displacement, base shear at the end)."""
    rows, nv = ph.rows, ph.nominal
    sgn, armed = mode.pivot, mode.armed
    if p == REST:
        suspect, armed, g1, r1, roof1, vb1 = fast_rest_outputs(nv, rows, c, armed, sgn, g_prev, r_prev,
                                                               flat, flat_new, u0, u1, h, slope, keep, block,
                                                               col)
        th1 = 0.0
    else:
        suspect, g1, r1, roof1, vb1 = fast_rock_outputs(nv, rows, c, sgn, g_prev, r_prev, flat, flat_new,
                                                        u0, u1, h, keep, block, col)
        th1 = g1
    mode = Mode(mode.phase, sgn, mode.fresh, mode.lifted, armed)
    if suspect:
        return False, mode, g_prev, r_prev, th1, roof1, vb1
    roof1 += ph.ground[OUT_ROOF] * u1 + ph.pivot[OUT_ROOF] * sgn
    vb1 += ph.ground[OUT_SHEAR] * u1 + ph.pivot[OUT_SHEAR] * sgn
    return True, mode, g1, r1, th1, roof1, vb1


@njit(cache=True, forceinline=True)
def fast_rest_outputs(nv, rows, c, armed, sgn, mo_prev, dmo_prev, y, ynew, u0, u1, h, slope, keep, block,
                      col):
    """The nominal step at rest (ynew ← the state after it; both read as floats, as
    :func:`~rockflex.engine.propagation.fast_step_outputs` takes them): (suspect: an uplift guard
    may have fired in it, armed, M_o and Ṁ_o, roof displacement, base shear at the end).
    Disarmed uplift guards re-arm once both are below zero at a step's end."""
    mo1, dmo1, roof1, vb1 = fast_step_outputs(nv.E, nv.C0, nv.C1, nv.CC, sgn, y, u0, u1, ynew, rows[OUT_MO],
                                              nv.mo_rate, rows[OUT_ROOF], rows[OUT_SHEAR], False, keep, block,
                                              col)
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
def fast_rock_outputs(nv, rows, c, sgn, th_prev, thd_prev, y, ynew, u0, u1, h, keep, block, col):
    """The nominal step rocking (ynew ← the state after it; read as floats): (suspect: the impact or
    overturning guard may have fired in it, θ, θ̇, roof displacement, base shear at the end)."""
    th1, thd1, roof1, vb1 = fast_step_outputs(nv.E, nv.C0, nv.C1, nv.CC, sgn, y, u0, u1, ynew,
                                              rows[OUT_THETA], rows[OUT_THETA_DOT], rows[OUT_ROOF],
                                              rows[OUT_SHEAR], True, keep, block, col)
    bound = c.theta_bound
    suspect = (-sgn * th1 > 0.0 or sgn * th1 - bound > 0.0
               or hermite_may_cross(-sgn * th_prev, -sgn * thd_prev, -sgn * th1, -sgn * thd1, h)
               or hermite_may_cross(sgn * th_prev - bound, sgn * thd_prev, sgn * th1 - bound,
                                    sgn * thd1, h))
    return suspect, th1, thd1, roof1, vb1


@njit(cache=True, forceinline=True)
def next_event(ph, c, ws, mode, tau, uc, slope, u1):
    """The general path from y over (0, τ]: ynew ← the state at τ (or at the event, when
    the third value is True) and the earliest guard crossing. Returns (event time in the
    sub-step or −1, its Guard or −1, ynew at the event, graze, Mode): a graze is an uplift
    whose rocking never takes θ off zero (DESIGN.md §1 note 12)."""
    rows, prop, m = ph.rows, ph.prop, ph.m
    sgn = mode.pivot
    if mode.phase == REST:
        t_ev, g_ev, armed = next_uplift(rows, prop, c, mode.armed, sgn, ws.y, ws.ynew, ws.work, tau, uc,
                                        slope, u1)
        return t_ev, g_ev, False, False, Mode(REST, sgn, mode.fresh, mode.lifted, armed)
    t_ev, g_ev, at_event = next_rocking_event(rows, prop, c, sgn, mode.fresh, mode.lifted, ws.y, ws.ynew,
                                              ws.work, m, tau, uc, slope, u1)
    graze = mode.fresh and mode.lifted and g_ev < 0 and sgn * dot_re(rows[OUT_THETA], ws.ynew) <= 0.0
    return t_ev, g_ev, at_event, graze, mode


@njit(cache=True, forceinline=True)
def next_uplift(rows, prop, c, armed, sgn, y, ynew, work, tau, uc, slope, u1):
    """At rest: ynew ← the state at τ, and the earliest crossing of the armed uplift
    guards, (time or −1, Guard or −1, armed). Disarmed guards (after a graze) re-arm once
    both are below zero at the end of the step."""
    t_ev = -1.0
    g_ev = -1
    advance(prop, sgn, y, tau, uc, slope, ynew)
    if armed:
        for gk in range(GUARD_UPLIFT_LEFT, GUARD_UPLIFT_RIGHT + 1):
            g_end = guard(gk, rows, c, sgn, ynew, u1)
            tt = first_crossing(gk, rows, prop, c, sgn, y, tau, uc, slope, g_end, ynew, False, work)
            if tt >= 0.0 and (t_ev < 0.0 or tt < t_ev):
                t_ev, g_ev = tt, gk
    elif (guard(GUARD_UPLIFT_LEFT, rows, c, sgn, ynew, u1) < 0.0 and
            guard(GUARD_UPLIFT_RIGHT, rows, c, sgn, ynew, u1) < 0.0):
        armed = True
    return t_ev, g_ev, armed


@njit(cache=True, forceinline=True)
def next_rocking_event(rows, prop, c, sgn, fresh, lifted, y, ynew, work, m, tau, uc, slope, u1):
    """Rocking: the earliest crossing of the impact and overturning guards, (time or −1,
    Guard or −1, ynew at the event), ynew ← the state at τ or at the event. A rocking
    phase started by an impact (``fresh`` and not ``lifted``) first tries its predicted
    return to θ = 0 (:func:`~rockflex.engine.guards.bounce_return`), taken when no
    overturning can come before it (cubic Hermite bound of the excursion)."""
    if fresh and not lifted:
        tb, in_work = bounce_return(rows, prop, c, sgn, y, tau, uc, slope, work)
        if tb > 0.0:
            if in_work:
                copy_into(ynew, work[:m])
            else:
                advance(prop, sgn, y, tb, uc, slope, ynew)
            if not hermite_may_cross(sgn * dot_re(rows[OUT_THETA], y) - c.theta_bound,
                                     sgn * dot_re(rows[OUT_THETA_DOT], y),
                                     sgn * dot_re(rows[OUT_THETA], ynew) - c.theta_bound,
                                     sgn * dot_re(rows[OUT_THETA_DOT], ynew), tb):
                return tb, GUARD_IMPACT, True
    t_ev = -1.0
    g_ev = -1
    advance(prop, sgn, y, tau, uc, slope, ynew)
    for gk in range(GUARD_IMPACT, GUARD_OVERTURN + 1):
        g_end = guard(gk, rows, c, sgn, ynew, u1)
        tt = first_crossing(gk, rows, prop, c, sgn, y, tau, uc, slope, g_end, ynew,
                            fresh and gk == GUARD_IMPACT, work)
        if tt >= 0.0 and (t_ev < 0.0 or tt < t_ev):
            t_ev, g_ev = tt, gk
    return t_ev, g_ev, False


@njit(cache=True, forceinline=True)
def finish_substep(ph, c, inertia, buf, p, sgn, tau, uc, slope, u1):
    """The (sub)step to the end of the step without event: its work added, y ← ynew.
    Returns the guarded output and its rate at the end (M_o, Ṁ_o at rest; θ, θ̇
    rocking), carried to the next step's fast path."""
    rows, nv, m = ph.rows, ph.nominal, ph.m
    ws = buf.workspace
    y = ws.y
    if buf.energy:
        add_work(buf.work, substep_work(ph, ws, inertia, sgn, tau, uc, slope))
    copy_into(y, ws.ynew[:m])
    if p == REST:
        mo = guard(GUARD_UPLIFT_LEFT, rows, c, sgn, y, u1) + c.m_r
        return mo, dot_re(nv.mo_rate, y) + nv.mo_rate_beta * u1 + c.mo_ground * slope
    return dot_re(rows[OUT_THETA], y), dot_re(rows[OUT_THETA_DOT], y)


@njit(cache=True, forceinline=True)
def substep_work(ph, ws, inertia, sgn, tau, uc, slope):
    """The work of the general path's (sub)step of length τ from the state ``ws.y``
    (:mod:`.energy`): by the phase's Taylor rows where its fastest product of two
    coordinates turns by at most TAYLOR_ANGLE over it, else (a dense phase, or a longer
    substep) by Gauss quadrature on the exact solution."""
    ev = ph.energy
    if ph.fastable and 2.0 * ev.lam_max * tau <= TAYLOR_ANGLE:
        return taylor_work(ev.taylor, inertia.damping, ws.flat, 2 * ph.m, sgn, tau, uc, slope, ev.lam_max,
                           ws.taylor)
    return energy_quadrature(ph.prop, ph.rows[OUT_POWER], ph.V[:ph.m], sgn, ws.y, tau, uc, slope,
                             inertia.damping, ev.lam_max, ws.node, ws.form)


@njit(cache=True, forceinline=True)
def handle_event(ph, phases, c, inertia, buf, n_ev, mode, g_ev, at_event, t_ev, uc, slope, te, ue):
    """The (sub)step to its event at t_ev (its work added, x ← the state at the event,
    time ``te``, ground acceleration ``ue``), the peaks there, and the event's reset.
    Returns (GO_ON, or the Status the run ends with; the number of events; the Mode)."""
    rows, prop = ph.rows, ph.prop
    ws, x, sgn = buf.workspace, buf.state, mode.pivot
    if buf.energy:
        add_work(buf.work, substep_work(ph, ws, inertia, sgn, t_ev, uc, slope))
    if not at_event:
        advance(prop, sgn, ws.y, t_ev, uc, slope, ws.ynew)
    to_state(ph.V, ws.ynew, x)
    mode = Mode(mode.phase, sgn, False, mode.lifted, mode.armed)
    update_peaks(buf.peaks, sgn * c.theta_bound if g_ev == GUARD_OVERTURN else x[0],
                 output(ph, OUT_ROOF, sgn, ws.ynew, ue), output(ph, OUT_SHEAR, sgn, ws.ynew, ue))
    if mode.phase == ROCK:
        track_reaction(buf.peaks, sgn * dot_re_rate(rows[OUT_THETA_DOT], prop, sgn, ws.ynew, ue), te,
                       c.lift_accel)
    if n_ev + EVENT_RESERVE > buf.events.time.size:
        return EVENTS_FULL, n_ev, mode
    W = phases.W_columns
    nk = c.modes + 1
    if g_ev == GUARD_UPLIFT_LEFT or g_ev == GUARD_UPLIFT_RIGHT:
        n_ev, mode = lift_off(W[ROCK], buf.events, buf.counts, n_ev, te, uplift_pivot(g_ev), x, ws.y, nk,
                              mode)
        return GO_ON, n_ev, mode
    if g_ev == GUARD_OVERTURN:
        return OK, overturn(c, buf.events, n_ev, te, sgn, x), mode
    to_rest, n_ev = impact(rows[OUT_THETA_DOT], prop, W[ROCK], c, inertia, buf.events, buf.counts, n_ev, te,
                           ue, sgn, x, ws.y, buf.energy, buf.work, ws.form)
    if not to_rest:                                # rocks on about the other pivot
        track_reaction(buf.peaks, -sgn * dot_re_rate(rows[OUT_THETA_DOT], prop, -sgn, ws.y, ue), te,
                       c.lift_accel)
        return GO_ON, n_ev, Mode(ROCK, -sgn, True, False, mode.armed)
    n_ev, mode = come_to_rest(W[ROCK], W[REST], phases.outputs[REST, OUT_MO], c, buf.events, buf.counts,
                              n_ev, te, ue, x, ws.y, mode)
    return GO_ON, n_ev, mode


@njit(cache=True, forceinline=True)
def output(ph, row, sgn, y, u):
    """Output ``row`` of the phase in the state y under ground acceleration u and pivot s:
    Re(o·y) plus its ü_g and pivot terms (zero but for a mode-acceleration recovery)."""
    return dot_re(ph.rows[row], y) + (ph.ground[row] * u + ph.pivot[row] * sgn)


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
def track_reaction(peaks, s_thdd, t, lift_accel):
    """peaks[PEAK_REACTION] ← min(·, s·θ̈); peaks[PEAK_LIFT_OFF_TIME] ← t the first time
    s·θ̈ falls below ``lift_accel`` (a contact's reaction turns negative, model.contact)."""
    if s_thdd < peaks[PEAK_REACTION]:
        peaks[PEAK_REACTION] = s_thdd
    if s_thdd < lift_accel and peaks[PEAK_LIFT_OFF_TIME] < 0.0:
        peaks[PEAK_LIFT_OFF_TIME] = t


@njit(cache=True, forceinline=True)
def pivot_acceleration(ph, sgn, y, u):
    """s·θ̈ rocking about s in the state y under ground acceleration u: by the phase's
    precomputed θ̈ row (one dot product), or from the augmented matrix of a dense phase."""
    if ph.fastable:
        nv = ph.nominal
        return sgn * (dot_re(nv.accel, y) + nv.accel_ground * u) + nv.accel_pivot
    return sgn * dot_re_rate(ph.rows[OUT_THETA_DOT], ph.prop, sgn, y, u)


@njit(cache=True, forceinline=True)
def record_sample(buf, y, j, sgn, fast, th1, roof1, vb1, p, ph, lift_accel, t1, u1):
    """Sample j+1 (time t1, ground acceleration u1) reached in phase p: the peaks (from
    the fast step's outputs ``th1, roof1, vb1`` when it came by the fast path, else from
    y) and, rocking, the contact reaction's s·θ̈; a periodic flush of subnormal parts,
    the stored series; y is the state there. Sample 0 (j = −1) is stored only. Returns the
    number of samples done, j + 2."""
    rows = ph.rows
    if j >= 0:
        if not fast:
            th1 = dot_re(rows[OUT_THETA], y) if p == ROCK else 0.0
            roof1 = output(ph, OUT_ROOF, sgn, y, u1)
            vb1 = output(ph, OUT_SHEAR, sgn, y, u1)
        update_peaks(buf.peaks, th1, roof1, vb1)
        if p == ROCK:
            track_reaction(buf.peaks, pivot_acceleration(ph, sgn, y, u1), t1, lift_accel)
        if j & (FLUSH_INTERVAL - 1) == FLUSH_INTERVAL - 1:
            flush_tiny_parts(y)
    if buf.store:
        copy_into(buf.series[j + 1], y)
        buf.series_pivot[j + 1] = sgn
    return j + 2
