"""The overturning search for one system and one record: the smallest scale factor of
the record that overturns the system (a geometric ladder up from below, then bisection).
Rocking response is not monotonic in the scale factor, so the ladder finds the first
overturning rung; a pocket of overturning narrower than one rung below it can be missed
(make ``ladder`` smaller to look closer). docs/sweeps.md describes its use in fragility."""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from ..constants import G
from ..errors import InputError
from ..io.records import Record
from ..model.hybrid import HybridSystem
from ..model.overturning import DEFAULT_RULE
from ..simulate import LiftOffWarning, model_system, run_hybrid

__all__ = ["LADDER", "RTOL", "START_FRACTION", "MAX_FRACTION", "MIN_FRACTION", "CollapseSearch",
           "collapse_scale"]

LADDER = 2.0
"""Ratio of the geometric ladder of scale factors."""
RTOL = 1e-3
"""Relative width at which bisection stops."""
START_FRACTION = 0.25
"""First factor, as a fraction of the rigid-body static uplift level ``g θ_ov / PGA``."""
MAX_FRACTION = 1000.0
"""Largest factor tried (then the record is censored), in the same unit."""
MIN_FRACTION = 1e-4
"""Smallest factor the ladder goes down to when the first factor already overturns."""


@dataclass(frozen=True)
class CollapseSearch:
    """Result of :func:`collapse_scale`.

    scale : smallest factor found that overturns (censored: the largest factor tried,
        which did not overturn — a lower bound)
    lower : largest factor found below ``scale`` that does not overturn (0 if none)
    censored : no overturning up to ``max_scale``
    runs : analyses run
    lifted_off : a contact lifted off in the run at ``scale`` (flagged, not excluded: the
        scale is still the model's answer, outside its contact assumption)
    """

    scale: float
    lower: float
    censored: bool
    runs: int
    lifted_off: bool = False


def collapse_scale(system, record: Record, *, model: str = "surrogate", modes: int | None = None,
                   ladder: float = LADDER, rtol: float = RTOL, start: float | None = None,
                   max_scale: float | None = None, overturning: str = DEFAULT_RULE) -> CollapseSearch:
    """The smallest scale factor of ``record`` that overturns ``system``.

    A geometric ladder of factors (ratio ``ladder``) from ``start`` up to the first factor
    that overturns (or down, while the first one already does), then bisection at
    geometric midpoints to a relative width ``rtol``. A record that does not overturn up
    to ``max_scale`` is *censored* at it.

    Parameters
    ----------
    system : :class:`~rockflex.model.rocking.RockingSystem` or a prepared
        :class:`~rockflex.model.hybrid.HybridSystem` (then ``model``/``modes`` only label)
    record : ground motion [m/s²]
    model, modes : "surrogate" (``modes``, default 1) or "full"
    ladder : ratio of the geometric ladder (> 1)
    rtol : relative width at which bisection stops
    start : first factor (default ``0.25 g θ_ov / PGA``)
    max_scale : largest factor tried (default ``1000 g θ_ov / PGA``)
    overturning : the rule that decides each run (:mod:`rockflex.model.overturning`)

    Returns
    -------
    :class:`CollapseSearch` (a record of zero PGA: censored at infinity, no run)
    """
    if isinstance(system, HybridSystem):
        hs = system
    else:
        hs = model_system(system, model, modes)
    if not ladder > 1.0:
        raise InputError("ladder", f"must be > 1, got {ladder!r}")
    if not rtol > 0.0:
        raise InputError("rtol", f"must be > 0, got {rtol!r}")
    pga = record.pga
    if pga == 0.0:
        return CollapseSearch(math.inf, math.inf, True, 0)
    ref = G * hs.system.overturning_angle / pga
    s = START_FRACTION * ref if start is None else float(start)
    smax = MAX_FRACTION * ref if max_scale is None else float(max_scale)
    if not (s > 0 and smax > 0):
        raise InputError("start", "start and max_scale must be > 0")
    runs = 0
    lifted = {}

    def overturns(f: float) -> bool:
        nonlocal runs
        runs += 1
        with warnings.catch_warnings():          # lift-off is flagged in the result instead
            warnings.simplefilter("ignore", LiftOffWarning)
            r = run_hybrid(hs, record.scaled(f), model=model, series=False, energy=False,
                           overturning=overturning)
        lifted[f] = r.lifted_off
        return r.overturned

    if overturns(s):
        hi = s
        while True:
            lo = hi / ladder
            if lo < MIN_FRACTION * ref:
                return CollapseSearch(hi, 0.0, False, runs, lifted[hi])
            if not overturns(lo):
                break
            hi = lo
    else:
        lo = s
        while True:
            if lo >= smax:
                return CollapseSearch(lo, lo, True, runs, lifted[lo])
            hi = min(lo * ladder, smax)
            if overturns(hi):
                break
            lo = hi
    while hi / lo - 1.0 > rtol:
        mid = math.sqrt(lo * hi)
        if overturns(mid):
            hi = mid
        else:
            lo = mid
    return CollapseSearch(hi, lo, False, runs, lifted[hi])
