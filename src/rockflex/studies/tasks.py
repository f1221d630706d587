"""Chunk tasks: the results of one chunk of a plan, a pure function of the plan, the
records and the chunk number — so that any executor, in any order, gives the same numbers."""
from __future__ import annotations

import threading
import warnings
from dataclasses import dataclass

import numpy as np

from ..model.hybrid import HybridSystem
from ..simulate import (
    PEAK_FIELDS,
    LiftOffWarning,
    Peaks,
    RecordBatch,
    SharedRest,
    model_system,
    rest_key,
    run_hybrid,
    run_records,
    set_up_steps,
)
from .collapse import collapse_scale
from .plan import Plan
from .spec import build_system

__all__ = ["RESPONSE_FIELDS", "COLLAPSE_FIELDS", "fields", "ChunkJob", "compute_chunk", "run_chunk"]

RESPONSE_FIELDS = PEAK_FIELDS
"""Per analysis of a ``response`` plan: name → dtype."""
COLLAPSE_FIELDS = {"collapse_scale": np.float64, "lower_scale": np.float64, "censored": np.bool_,
                   "runs": np.int32, "lifted_off": np.bool_}
"""Per search of a ``collapse`` plan: name → dtype."""


def fields(plan: Plan) -> dict:
    """The result fields (name → dtype) of a plan's units."""
    return RESPONSE_FIELDS if plan.kind == "response" else COLLAPSE_FIELDS


@dataclass(frozen=True, eq=False)
class ChunkJob:
    """The plan and the records as one object: what every worker receives once."""

    plan: Plan
    records: tuple


def run_chunk(job: ChunkJob, cid: int) -> dict:
    """:func:`compute_chunk` of a :class:`ChunkJob` (the task an executor runs)."""
    return compute_chunk(job.plan, job.records, cid)


def compute_chunk(plan: Plan, records, cid: int, *, batched: bool = True) -> dict:
    """The results of chunk ``cid`` of a plan: a dict of 1-D arrays over its units (the
    fields of :func:`fields`). The system is built once per run of units that share it,
    and a response plan's analyses on it run as one batch
    (:func:`~rockflex.simulate.run_records`, on records laid end to end once for every
    system that runs the same ones; the motion from rest of systems that share their rest
    phase, :class:`~rockflex.simulate.SharedRest`, computed once for all of them;
    ``batched=False``: one :func:`~rockflex.simulate.run_hybrid` call each, the same numbers
    bit for bit)."""
    start, stop = plan.chunk_range(cid)
    n = stop - start
    ns = len(plan.axes)
    sys_shape = plan.shape[:ns]
    idx = np.unravel_index(np.arange(start, stop), plan.shape)
    sflat = np.ravel_multi_index(idx[:ns], sys_shape) if ns else np.zeros(n, dtype=np.int64)
    load = idx[ns:]
    out = {name: np.zeros(n, dtype=dt) for name, dt in fields(plan).items()}
    runs = []                                       # (first unit, stop, system): units on one system
    j = 0
    while j < n:
        stop_j = j + 1
        while stop_j < n and sflat[stop_j] == sflat[j]:
            stop_j += 1
        runs.append((j, stop_j, _hybrid(plan, sys_shape, int(sflat[j]))))
        j = stop_j
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if plan.kind == "response" and batched:
            _response_batches(plan, records, runs, load, out)
        elif plan.kind == "response":
            for j, stop_j, hs in runs:
                for u in range(j, stop_j):
                    ri, f = _response_load(plan, [int(a[u]) for a in load])
                    _store_peaks(_response_unit(plan, records, hs, ri, f), out, u)
        else:
            for j, stop_j, hs in runs:
                for u in range(j, stop_j):
                    _collapse_unit(plan, records, hs, int(load[0][u]), out, u)
    return out


def _response_batches(plan: Plan, records, runs, load, out: dict):
    """The analyses of a response plan's runs of units, one batch per system
    (:func:`~rockflex.simulate.run_records`): the records laid end to end once for every
    system that runs the same ones, and the motion from rest once for every two or more of
    those systems that share their rest phase — or for the first of them, if the chunk
    run before it in this thread ended on the same (:data:`_CARRIED`)."""
    carried = _CARRIED.__dict__                     # this thread's
    batches: dict = {}                              # loads → RecordBatch
    chosen, steps = [], {}                          # the loads of each run; h0 → the systems with it
    for j, stop_j, hs in runs:
        pairs = [_response_load(plan, [int(a[u]) for a in load]) for u in range(j, stop_j)]
        loads = tuple((id(records[ri]), f) for ri, f in pairs)
        if loads not in batches:
            batches[loads] = carried["batch"] if carried.get("loads") == loads else \
                RecordBatch([records[ri] for ri, _ in pairs], [f for _, f in pairs])
        chosen.append(loads)
        for g in batches[loads].groups:
            steps.setdefault(g[0], []).append(hs)
    for h0, systems in steps.items():               # the chunk's systems set up together
        set_up_steps(systems, h0, False)
    work = [(j, stop_j, hs, batches[loads], tuple(rest_key(hs, g[0]) for g in batches[loads].groups))
            for (j, stop_j, hs), loads in zip(runs, chosen)]
    sharing: dict = {}                              # (batch, keys) → the systems with them, in order
    for item in work:
        sharing.setdefault((id(item[3]), item[4]), []).append(item)
    shared = carried.get("shared")                  # the SharedRest of the systems being run
    for (_, keys), items in sharing.items():
        batch = items[0][3]
        reused = shared is not None and shared.batch is batch and shared.keys == list(keys)
        share = reused or (len(items) > 1 and any(k is not None for k in keys))
        if share and not reused:
            shared = SharedRest(items[0][2], batch, reuse=shared)
        for j, stop_j, hs, batch, _ in items:
            peaks = run_records(hs, batch, overturning=plan.overturning, shared=shared if share else None)
            for name in RESPONSE_FIELDS:
                out[name][j:stop_j] = peaks[name]
    last = chosen[-1] if chosen else None
    carried.clear()
    carried.update(loads=last, batch=batches.get(last),
                   shared=shared if shared is not None and shared.batch is batches.get(last) else None)


_CARRIED = threading.local()
"""The records laid out by the last chunk run in this thread (``loads``: record ids and
factors, ``batch``: its RecordBatch, which holds the records, so that the ids stay theirs)
and its last SharedRest: a sweep's next chunk mostly starts on the same records and the
same building. The same numbers as computed again (they are the same computation); one
per thread, as a worker's threads run chunks side by side."""


def _hybrid(plan: Plan, sys_shape, si: int) -> HybridSystem:
    idx = np.unravel_index(si, sys_shape) if sys_shape else ()
    system = build_system(plan, tuple(int(i) for i in idx))
    return model_system(system, plan.model, plan.modes)


def _response_load(plan: Plan, load) -> tuple[int, float]:
    """The record index and the factor on it of load index ``load`` (scale, pulse
    amplitude and period, record)."""
    factor = plan.record_scale
    li = 0
    if plan.scales is not None:
        factor = factor * plan.scales[load[li]]
        li += 1
    if plan.pulse is not None:
        factor = factor * plan.pulse["amplitudes"][load[li]]
        return load[li + 2] * len(plan.pulse["periods"]) + load[li + 1], factor
    return load[li], factor


def _response_unit(plan: Plan, records, hs, ri: int, factor: float) -> Peaks:
    """One analysis alone: record ``ri`` times ``factor`` on ``hs``."""
    rec = records[ri]
    if factor != 1.0:
        rec = rec.scaled(factor)
    with warnings.catch_warnings():              # lift-off is flagged in the dataset instead
        warnings.simplefilter("ignore", LiftOffWarning)
        return Peaks.of(run_hybrid(hs, rec, model=plan.model, series=False, energy=False,
                                   overturning=plan.overturning))


def _store_peaks(pk: Peaks, out: dict, j: int):
    """One analysis's peaks into row ``j`` of ``out``."""
    for name in RESPONSE_FIELDS:
        value = getattr(pk, name)
        out[name][j] = np.nan if value is None else value


def _collapse_unit(plan: Plan, records, hs, ri, out, j):
    """One overturning search: record ``ri`` (times ``records.scale``) on ``hs``."""
    rec = records[ri]
    if plan.record_scale != 1.0:
        rec = rec.scaled(plan.record_scale)
    res = collapse_scale(hs, rec, model=plan.model, overturning=plan.overturning, **plan.options)
    out["collapse_scale"][j] = res.scale
    out["lower_scale"][j] = res.lower
    out["censored"][j] = res.censored
    out["runs"][j] = res.runs
    out["lifted_off"][j] = res.lifted_off
