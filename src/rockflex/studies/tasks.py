"""Chunk tasks: the results of one chunk of a plan, a pure function of the plan, the
records and the chunk number — so that any executor, in any order, gives the same numbers."""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..model.hybrid import HybridSystem
from ..simulate import LiftOffWarning, model_modes, run_hybrid
from .collapse import collapse_scale
from .plan import Plan
from .spec import build_system

__all__ = ["RESPONSE_FIELDS", "COLLAPSE_FIELDS", "fields", "ChunkJob", "compute_chunk", "run_chunk"]

RESPONSE_FIELDS = {"theta_max": np.float64, "roof_displacement_max": np.float64, "base_shear_max": np.float64,
                   "overturned": np.bool_, "overturning_time": np.float64, "uplifts": np.int32,
                   "impacts": np.int32, "warned": np.bool_, "lifted_off": np.bool_,
                   "pivot_reaction_min": np.float64}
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


def compute_chunk(plan: Plan, records, cid: int) -> dict:
    """The results of chunk ``cid`` of a plan: a dict of 1-D arrays over its units (the
    fields of :func:`fields`). The system is built once per run of units that share it."""
    start, stop = plan.chunk_range(cid)
    n = stop - start
    ns = len(plan.axes)
    sys_shape = plan.shape[:ns]
    idx = np.unravel_index(np.arange(start, stop), plan.shape)
    sflat = np.ravel_multi_index(idx[:ns], sys_shape) if ns else np.zeros(n, dtype=np.int64)
    load = idx[ns:]
    out = {name: np.zeros(n, dtype=dt) for name, dt in fields(plan).items()}
    current, hs = -1, None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for j in range(n):
            si = int(sflat[j])
            if si != current:
                hs, current = _hybrid(plan, sys_shape, si), si
            if plan.kind == "response":
                _response_unit(plan, records, hs, [int(a[j]) for a in load], out, j)
            else:
                _collapse_unit(plan, records, hs, int(load[0][j]), out, j)
    return out


def _hybrid(plan: Plan, sys_shape, si: int) -> HybridSystem:
    idx = np.unravel_index(si, sys_shape) if sys_shape else ()
    system = build_system(plan, tuple(int(i) for i in idx))
    return HybridSystem(system, model_modes(system, plan.model, plan.modes))


def _response_unit(plan: Plan, records, hs, load, out, j):
    """One analysis: the record of load index ``load`` (scale, pulse amplitude and period,
    record), scaled, on ``hs``; peaks into row ``j`` of ``out``."""
    factor = plan.record_scale
    li = 0
    if plan.scales is not None:
        factor = factor * plan.scales[load[li]]
        li += 1
    if plan.pulse is not None:
        factor = factor * plan.pulse["amplitudes"][load[li]]
        ri = load[li + 2] * len(plan.pulse["periods"]) + load[li + 1]
    else:
        ri = load[li]
    rec = records[ri]
    if factor != 1.0:
        rec = rec.scaled(factor)
    with warnings.catch_warnings():              # lift-off is flagged in the dataset instead
        warnings.simplefilter("ignore", LiftOffWarning)
        r = run_hybrid(hs, rec, model=plan.model, series=False, energy=False, overturning=plan.overturning)
    out["theta_max"][j] = r.theta_max
    out["roof_displacement_max"][j] = r.roof_displacement_max
    out["base_shear_max"][j] = r.base_shear_max
    out["overturned"][j] = r.overturned
    out["overturning_time"][j] = np.nan if r.overturning_time is None else r.overturning_time
    out["uplifts"][j] = r.uplifts
    out["impacts"][j] = r.impacts
    out["warned"][j] = bool(r.warnings)
    out["lifted_off"][j] = r.lifted_off
    out["pivot_reaction_min"][j] = r.pivot_reaction_min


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
