"""The resets of the hybrid system at its events, and the event record (compiled).

Each reset acts on the real state ``x`` (``z = [θ, q_1…q_k]``, ``x = [z, ż]``) at the
event, records it, and leaves the modal coordinates ``y`` and the
:class:`~rockflex.engine.records.Mode` of the phase that follows: an uplift starts
rocking (``θ = θ̇ = 0``); an impact applies the model's
:class:`~rockflex.model.hybrid.ImpactRule` (VVEL, Eq 18, or restitution, Eq 21) and either
rocks on about the other pivot or comes to rest, where the system may lift off again at
once (DESIGN.md §1 note 9); a graze (an uplift whose rocking never takes θ off zero) is
undone.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..model.hybrid import REST, RESTITUTION, ROCK, VVEL
from .energy import impact_loss
from .events import EV_IMPACT, EV_OVERTURN, EV_REST, EV_UPLIFT, GUARD_UPLIFT_LEFT
from .propagation import copy_into, dot_re, dot_re_rate, to_modal, to_state
from .records import COUNT_IMPACTS, COUNT_UPLIFTS, WORK_IMPACT_LOSS, Mode

__all__ = ["record_event", "uplift_pivot", "lift_off", "undo_uplift", "overturn", "impact", "come_to_rest"]


@njit(cache=True)
def record_event(events, n_ev, t, kind, pivot, x):
    """Append an event (time t [s], EventKind, pivot, and the state x when the series is
    kept) to the :class:`~rockflex.engine.records.Events`; returns the new number of events."""
    events.time[n_ev] = t
    events.kind[n_ev] = kind
    events.pivot[n_ev] = pivot
    if events.state.shape[0] > 1:          # states are kept only with the time series
        copy_into(events.state[n_ev], x)
    return n_ev + 1


@njit(cache=True)
def uplift_pivot(g_ev):
    """The pivot of the rocking that an uplift guard starts: about the left pivot when
    M_o > 0 (GUARD_UPLIFT_LEFT), the right one when M_o < 0."""
    return -1.0 if g_ev == GUARD_UPLIFT_LEFT else 1.0


@njit(cache=True)
def lift_off(W_rock, events, counts, n_ev, t, sgn, x, y, nk, mode):
    """Uplift at time t about pivot ``sgn``: θ = θ̇ = 0 (θ̇ is ``x[nk]``), the uplift
    counted and recorded, y ← W_rock x (the rocking phase's coordinates). Returns the
    number of events and the fresh rocking :class:`~rockflex.engine.records.Mode`."""
    counts[COUNT_UPLIFTS] += 1
    x[0] = 0.0
    x[nk] = 0.0
    n_ev = record_event(events, n_ev, t, EV_UPLIFT, sgn, x)
    to_modal(W_rock, x, y)
    return n_ev, Mode(ROCK, sgn, True, True, mode.armed)


@njit(cache=True)
def undo_uplift(V_rock, W_rest, counts, n_ev, x, y, mode):
    """An uplift whose rocking never took θ off zero was a graze: it did not happen
    (DESIGN.md §1 note 12). Its count and record are withdrawn, y ← the rest phase's
    coordinates of the state (x = Re(V_rock y), y ← W_rest x), and the uplift guards wait
    for M_o to fall back below M_r (disarmed). Returns the number of events and the Mode."""
    to_state(V_rock, y, x)
    counts[COUNT_UPLIFTS] -= 1
    to_modal(W_rest, x, y)
    return n_ev - 1, Mode(REST, 0.0, False, mode.lifted, False)


@njit(cache=True)
def overturn(c, events, n_ev, t, sgn, x):
    """Overturning at time t: θ = s θ_ov, recorded. Returns the number of events."""
    x[0] = sgn * c.theta_bound
    return record_event(events, n_ev, t, EV_OVERTURN, sgn, x)


@njit(cache=True)
def impact(thd_row, prop, W_rock, c, inertia, events, counts, n_ev, t, ue, sgn, x, y, energy, work_done,
           before):
    """Impact at time t (ground acceleration ``ue``) while rocking about ``sgn``: counted
    and recorded with the state before the reset, then the impact rule. VVEL (Eq 18):
    ``q̇ += lever θ̇``, ``θ̇ = 0``, rest. Restitution (Eq 21): ``θ̇ ← r θ̇`` about the other
    pivot, or rest when |θ̇| falls below ``rest_velocity`` or the rebound θ̇₊²/(2|θ̈₊|)
    below ``rest_amplitude`` (the superstructure can hold |θ̇₊| above the velocity
    threshold while pushing θ back at once, and bounces far below the resolution of θ
    would chatter on without end). With the energy balance on (``energy``), the kinetic
    energy lost goes to ``work_done[WORK_IMPACT_LOSS]`` (:func:`~rockflex.engine.energy.impact_loss`,
    from the velocities before the reset, kept in the scratch ``before`` (k+1,)). Returns (to
    rest, number of events); when it rocks on, y holds the rocking phase's coordinates of x
    (θ̇ row ``thd_row`` of the phase ``prop``)."""
    nk = c.modes + 1
    counts[COUNT_IMPACTS] += 1
    if energy:
        copy_into(before, x[nk:])
    thd = x[nk]
    x[0] = 0.0
    n_ev = record_event(events, n_ev, t, EV_IMPACT, sgn, x)
    if c.impact == VVEL:
        for i in range(c.modes):                   # VVEL, Eq 18
            x[nk + 1 + i] += inertia.lever[i] * thd
        x[nk] = 0.0
        to_rest = True
    else:
        x[nk] = c.restitution * thd                # Eq 21
        to_rest = abs(x[nk]) < c.rest_velocity
        if not to_rest:
            to_modal(W_rock, x, y)
            thdd = -sgn * dot_re_rate(thd_row, prop, -sgn, y, ue)
            to_rest = thdd < 0.0 and x[nk] * x[nk] < -2.0 * thdd * c.rest_amplitude
        if to_rest:
            x[nk] = 0.0
    if energy:
        work_done[WORK_IMPACT_LOSS] += impact_loss(inertia.mass, before, x, nk)
    return to_rest, n_ev


@njit(cache=True)
def come_to_rest(W_rock, W_rest, mo_row, c, events, counts, n_ev, t, ue, x, y, mode):
    """The end of rocking at an impact at time t: a podium's (the end of its Zeno
    sequence) is recorded as a rest event; y ← W_rest x (the rest phase's coordinates)
    with the uplift guards armed; and if ``|M_o| > M_r`` already (``mo_row`` its row at
    rest, ground acceleration ``ue``) it lifts off again at once. Returns the number of
    events and the Mode."""
    if c.impact == RESTITUTION:
        n_ev = record_event(events, n_ev, t, EV_REST, 0.0, x)
    mode = Mode(REST, 0.0, False, mode.lifted, True)
    to_modal(W_rest, x, y)
    mo = dot_re(mo_row, y) + c.mo_ground * ue
    if abs(mo) > c.m_r:
        return lift_off(W_rock, events, counts, n_ev, t, -np.sign(mo), x, y, c.modes + 1, mode)
    return n_ev, mode
