"""Many records in one compiled call: the kernel's :func:`~rockflex.engine.kernel.run`
over a batch of records on one system and one nominal step.

A sweep runs thousands of 30 s records on each system. Called one by one from Python, each
run pays numba's dispatch (typing the records' dozens of arrays), fresh buffers and its
result object — about as much again as a 2DOF run itself. :func:`run_batch` pays them once
per batch: the records are laid end to end in one time and one acceleration array, every
run starts from buffers zeroed as :func:`~rockflex.engine.records.empty_buffers` makes
them, and its peaks, counts, final state and :class:`~rockflex.engine.records.Outcome` are
copied to its row. Each record is integrated by the same compiled ``run`` on the same
numbers as a call of its own, so its results are the same bit for bit.
"""
from __future__ import annotations

from numba import njit

from .kernel import run
from .propagation import copy_into
from .records import PEAK_LIFT_OFF_TIME
from .shared import run_shared

__all__ = ["run_batch", "reset_buffers", "OUTCOME_STATUS", "OUTCOME_EVENTS", "OUTCOME_SAMPLES",
           "OUTCOME_OVERTURNED", "OUTCOME_PIVOT", "OUTCOME_FIELDS"]

# the columns of run_batch's ``outcomes`` (int64): the Outcome of each record's run
OUTCOME_STATUS, OUTCOME_EVENTS, OUTCOME_SAMPLES, OUTCOME_OVERTURNED, OUTCOME_PIVOT = 0, 1, 2, 3, 4
OUTCOME_FIELDS = 5


@njit(cache=True)
def reset_buffers(buf, n_events):
    """``buf`` as :func:`~rockflex.engine.records.empty_buffers` makes it (the ``n_events``
    event slots a run wrote, zeroed; the series untouched: a batch keeps none)."""
    ev = buf.events
    for i in range(n_events):
        ev.time[i] = 0.0
        ev.kind[i] = 0
        ev.pivot[i] = 0.0
    if ev.state.shape[0] > 1:
        ev.state[:n_events] = 0.0
    buf.state[:] = 0.0
    buf.peaks[:] = 0.0
    buf.peaks[PEAK_LIFT_OFF_TIME] = -1.0
    buf.counts[:] = 0
    buf.work[:] = 0.0
    ws = buf.workspace
    ws.y[:] = 0.0
    ws.ynew[:] = 0.0
    ws.work[:] = 0.0
    ws.zero[:] = 0.0
    ws.form[:] = 0.0


@njit(cache=True, _nrt=False)      # no reference counts, as in kernel.run
def run_batch(time, accel, starts, phases, contact, inertia, step, buffers, peaks, counts, states, ends,
              outcomes, last_event, series, outputs, limits):
    """Integrate records r = 0 … R−1, samples ``starts[r]:starts[r+1]`` of ``time`` and ``accel``
    (every record of step ``step.h``), each from rest in freshly zeroed ``buffers`` (``store`` off);
    with a rest phase shared with other systems (``series``, ``outputs``, ``limits`` of
    :func:`~rockflex.engine.shared.rest_prefix` on the same records; or ``series`` of no rows: none)
    from the first step this system leaves it. Row r of ``peaks`` (R, 5), ``counts`` (R, 3),
    ``states`` (R, n), ``ends`` (R, m) (the final state in the eigenbasis of the final pivot's
    phase, from which a run can be continued), ``outcomes`` (R, OUTCOME_FIELDS) and ``last_event``
    (R,) [s] receives that run's results; a run that ran out of event slots has status EVENTS_FULL
    in its row (run it alone with more room)."""
    n_ev = buffers.events.time.size
    for r in range(starts.size - 1):
        reset_buffers(buffers, n_ev)
        a, b = starts[r], starts[r + 1]
        if series.shape[0] > 0:
            out = run_shared(time[a:b], accel[a:b], series[a:b], outputs[a:b], limits[r], phases, contact,
                             inertia, step, buffers)
        else:
            out = run(time[a:b], accel[a:b], phases, contact, inertia, step, buffers)
        n_ev = out.n_events
        copy_into(peaks[r], buffers.peaks)
        copy_into(counts[r], buffers.counts)
        copy_into(states[r], buffers.state)
        copy_into(ends[r], buffers.workspace.y)
        outcomes[r, OUTCOME_STATUS] = out.status
        outcomes[r, OUTCOME_EVENTS] = out.n_events
        outcomes[r, OUTCOME_SAMPLES] = out.n_samples
        outcomes[r, OUTCOME_OVERTURNED] = out.overturned
        outcomes[r, OUTCOME_PIVOT] = int(out.pivot)
        last_event[r] = buffers.events.time[n_ev - 1] if n_ev > 0 else 0.0
        if out.status != 0:
            n_ev = buffers.events.time.size
