"""Sizing a rocking system: the smallest (or largest) value of one system field, within a
range, at which every criterion of an assessment holds — ``rockflex design SPEC --out DIR``.

A design spec is an assessment spec (:mod:`rockflex.studies.assessment`) plus ``vary``
{``field``, ``range``, ``seek``}; its ``criteria`` may also hold ``acmr = "pass"``,
``overturn_probability_mce`` and ``annual_frequency`` (with a ``collapse`` study, and a
``risk`` hazard curve for the last). The records and their scale factors are chosen once,
for the spec's system (they depend on the hazard and the building's T₁, not on the base).
The search: a coarse grid over the range; where the pass/fail pattern on it is monotone,
bisection on the bracket to 0.5 % of the value; where it is not, the note says so and the
answer is the safe one (every grid point beyond it passes). :mod:`rockflex.studies.design_report`
writes the files; the user manual is ``docs/design.md``.
"""
from __future__ import annotations

import copy
import math
import os
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Mapping

import numpy as np

from .. import validate
from ..errors import InputError
from ..io.systems import PRESETS, check_keys, preset, read_document, system_from_dict
from .assessment import SPEC_KEYS, AssessmentSpec, assessment_from_dict, run_assessment
from .spec import FIELD_ALTERNATIVES

__all__ = ["VARY_KEYS", "DESIGN_CRITERIA", "GRID_POINTS", "TOLERANCE", "DesignSpec", "load_design",
           "design_from_dict", "system_at", "evaluate", "pass_pattern", "run_design"]

VARY_KEYS = ("field", "range", "seek", "points", "tolerance")
DESIGN_CRITERIA = ("acmr", "overturn_probability_mce", "annual_frequency")
"""Criteria a design adds to those of assess: ``acmr = "pass"`` (the P695 ACMR at least its
acceptable value), ``overturn_probability_mce`` (a limit on P(overturn | MCE)),
``annual_frequency`` (a limit on the annual frequency of overturning [1/yr])."""
GRID_POINTS = 6
"""Points of the coarse grid (both ends of the range included)."""
TOLERANCE = 0.005
"""Bisection stops when the bracket is narrower than this fraction of the answer."""


@dataclass(frozen=True, eq=False)
class DesignSpec:
    """A validated design spec.

    assessment : the AssessmentSpec at the range's first value (its suite is the design's)
    field : "table.key";  path : (table, key);  range : (lo, hi);  seek : "min" | "max"
    points, tolerance : grid points and the bisection's relative width
    criteria : the design's own criteria {name: limit} (``acmr``: "pass")
    system_document : the system table the field is set in;  document : the spec as read
    """

    assessment: AssessmentSpec
    field: str
    path: tuple
    range: tuple
    seek: str
    points: int
    tolerance: float
    criteria: Mapping
    system_document: dict
    document: dict


def load_design(path) -> DesignSpec:
    """Read and validate a design spec file (``.json`` or ``.toml``)."""
    path = Path(path)
    return design_from_dict(read_document(path, "spec"), base_dir=path.parent)


def _system_doc(value, base_dir: Path) -> dict:
    if isinstance(value, str) and value in PRESETS:
        return preset(value)
    if isinstance(value, (str, os.PathLike)):
        p = Path(value)
        try:
            return read_document(p if p.is_absolute() else base_dir / p, "system")
        except InputError as exc:
            raise InputError("system", exc.message) from None
    if isinstance(value, dict):
        return copy.deepcopy(value)
    raise InputError("system", "must be a system file, a preset name or a table (building, base)")


def _vary(value) -> tuple:
    if not isinstance(value, Mapping):
        raise InputError("vary", "must be a table {field = 'base.half_width', range = [1, 12], seek = 'min'}")
    check_keys(value, VARY_KEYS, "vary")
    for key in ("field", "range"):
        if key not in value:
            raise InputError(f"vary.{key}", "missing")
    fld = value["field"]
    parts = fld.split(".") if isinstance(fld, str) else []
    if len(parts) != 2 or parts[0] not in ("building", "base"):
        raise InputError("vary.field", f"must be a dotted system field such as base.half_width or "
                                       f"building.period, got {fld!r}")
    rng = validate.vector("vary.range", value["range"])
    if rng.size != 2 or not 0 < rng[0] < rng[1]:
        raise InputError("vary.range", f"must be [lo, hi] with 0 < lo < hi, got {value['range']!r}")
    seek = value.get("seek", "min")
    if seek not in ("min", "max"):
        raise InputError("vary.seek", f"must be 'min' or 'max', got {seek!r}")
    points = validate.integer("vary.points", value.get("points", GRID_POINTS))
    if points < 3:
        raise InputError("vary.points", f"must be at least 3, got {points}")
    tol = validate.positive("vary.tolerance", value.get("tolerance", TOLERANCE))
    if tol >= 0.5:
        raise InputError("vary.tolerance", f"must be below 0.5, got {tol:g}")
    return fld, tuple(parts), (float(rng[0]), float(rng[1])), seek, points, tol


def _design_criteria(criteria, data: Mapping) -> tuple[dict, dict]:
    """Split ``criteria`` into those of assess and the design's own (checked)."""
    if criteria is None:
        criteria = {}
    if not isinstance(criteria, Mapping):
        raise InputError("criteria", "must be a table of limits")
    own, rest = {}, {}
    for key, limit in criteria.items():
        if key not in DESIGN_CRITERIA:
            rest[key] = limit
            continue
        need = "risk" if key == "annual_frequency" else "collapse"
        if need not in data:
            raise InputError(f"criteria.{key}", f"needs a {need!r} table in the spec")
        if key == "acmr":
            if limit != "pass":
                raise InputError("criteria.acmr", f"must be \"pass\", got {limit!r}")
            own[key] = "pass"
        else:
            own[key] = validate.positive(f"criteria.{key}", limit)
            if key == "overturn_probability_mce" and own[key] >= 1:
                raise InputError(f"criteria.{key}", f"must be a probability below 1, got {limit!r}")
    if not own and not rest:
        raise InputError("criteria", "a design needs at least one criterion to meet")
    return own, rest


def system_at(doc: dict, path: tuple, value: float) -> dict:
    """The system table with ``path`` set to ``value`` (and its alternatives removed,
    e.g. ``base.aspect_ratio`` where ``base.half_width`` is set)."""
    d = copy.deepcopy(doc)
    table, key = path
    if not isinstance(d.get(table), dict):
        raise InputError(f"system.{table}", "missing")
    for alt_table, alt_key in FIELD_ALTERNATIVES.get(path, ()):
        d.get(alt_table, {}).pop(alt_key, None)
    d[table][key] = float(value)
    return d


def design_from_dict(data, base_dir=".") -> DesignSpec:
    """Validate a design spec (an assessment spec plus ``vary``) and build its assessment
    at the range's first value (its suite and collapse set are chosen here, once).
    Every error names its field."""
    if not isinstance(data, Mapping):
        raise InputError("spec", "must be a table of keys and values")
    for key in data:
        if key not in SPEC_KEYS + ("vary",):
            raise InputError(str(key), f"unknown key (allowed: {', '.join(SPEC_KEYS + ('vary',))})")
    if "vary" not in data:
        raise InputError("vary", "missing (field, range, seek)")
    if "system" not in data:
        raise InputError("system", "missing")
    base_dir = Path(base_dir)
    fld, path, rng, seek, points, tol = _vary(data["vary"])
    own, rest = _design_criteria(data.get("criteria"), data)
    doc = _system_doc(data["system"], base_dir)
    for v in rng:
        try:
            system_from_dict(system_at(doc, path, v))
        except InputError as exc:
            raise InputError("vary.range", f"at {fld} = {v:g}: {exc.field}: {exc.message}") from None
    adata = {k: v for k, v in data.items() if k != "vary"}
    adata["system"] = system_at(doc, path, rng[0])
    if rest or "records" in data:
        adata["criteria"] = rest
    else:
        adata.pop("criteria", None)
    aspec = assessment_from_dict(adata, base_dir=base_dir)
    return DesignSpec(aspec, fld, path, rng, seek, points, tol, own, doc, copy.deepcopy(dict(data)))


# ----------------------------------------------------------------------------- one value
def _needs_collapse(spec: DesignSpec) -> bool:
    return bool(set(spec.criteria) & set(DESIGN_CRITERIA))


def evaluate(spec: DesignSpec, value: float, *, workers=None, scheduler=None, client=None,
             full: bool = False) -> dict:
    """Assess the system with the field at ``value`` (the spec's records and factors):
    ``{"value", "ok", "criteria": {name: {limit, value, ok}}, "acceptable", "seconds"}``.
    The collapse study (and risk) runs only where a criterion needs it, or with ``full``
    (then ``collapse`` and ``risk`` summaries are added)."""
    t0 = time.perf_counter()
    doc = system_at(spec.system_document, spec.path, value)
    a = spec.assessment
    aspec = replace(a, system=system_from_dict(doc), system_document=doc)
    if not (full or _needs_collapse(spec)):
        aspec = replace(aspec, collapse=None, risk=None)
    result = run_assessment(aspec, workers=workers, scheduler=scheduler, client=client)
    crit = {name: {"limit": c["limit"], "value": c["value"], "ok": bool(c["ok"])}
            for name, c in result.checks.items()}
    if "acmr" in spec.criteria:
        c = result.collapse
        crit["acmr"] = {"limit": c["ACMR_limit"], "value": c["ACMR"], "ok": bool(c["passes"])}
    if "overturn_probability_mce" in spec.criteria:
        p, lim = result.collapse["probability_mce"], spec.criteria["overturn_probability_mce"]
        crit["overturn_probability_mce"] = {"limit": lim, "value": p, "ok": bool(p <= lim), "log": True}
    if "annual_frequency" in spec.criteria:
        f, lim = result.risk["annual_frequency"], spec.criteria["annual_frequency"]
        crit["annual_frequency"] = {"limit": lim, "value": f, "ok": bool(f <= lim), "log": True}
    out = {"value": float(value), "ok": all(c["ok"] for c in crit.values()), "criteria": crit,
           "acceptable": bool(result.acceptable), "seconds": round(time.perf_counter() - t0, 3)}
    if full and result.collapse is not None:
        out["collapse"] = {k: v for k, v in result.collapse.items() if k != "records"}
    if full and result.risk is not None:
        out["risk"] = {k: v for k, v in result.risk.items() if k != "hazard_curve"}
    return out


# ----------------------------------------------------------------------------- the search
def pass_pattern(oks, seek: str) -> tuple[bool, int | None]:
    """Whether a grid's pass/fail sequence (in increasing value) is monotone for ``seek``
    (min: fails then passes; max: passes then fails), and the index of the safe grid
    answer: for min the first point from which every point above passes, for max the last
    point up to which every point below passes (None: there is none)."""
    ok = [bool(x) for x in oks]
    seq = ok if seek == "min" else ok[::-1]
    switches = sum(1 for a, b in zip(seq, seq[1:]) if a != b)
    monotone = switches == 0 or (switches == 1 and not seq[0])
    if not seq[-1]:
        return monotone, None
    j = len(seq) - 1
    while j > 0 and seq[j - 1]:
        j -= 1
    return monotone, (j if seek == "min" else len(ok) - 1 - j)


def _bisect(spec: DesignSpec, fail: dict, good: dict, step, curve: list) -> tuple[dict, dict]:
    """Bisection between a failing and a passing point until the bracket is narrower
    than ``tolerance`` × the passing value; returns (passing, failing) points."""
    while abs(good["value"] - fail["value"]) > spec.tolerance * abs(good["value"]):
        mid = step(0.5 * (good["value"] + fail["value"]), "bisection")
        curve.append(mid)
        if mid["ok"]:
            good = mid
        else:
            fail = mid
    return good, fail


def run_design(spec: DesignSpec, *, workers=None, scheduler=None, client=None,
               progress: bool = False) -> dict:
    """Search the range for the answer (module docstring); returns the ``design.json``
    document: ``field``, ``value`` (None where no value in the range passes), ``seek``,
    ``criteria`` at the answer, ``failing`` (the nearest failing point found), ``curve``
    (every point evaluated, with ``stage`` "grid" or "bisection"), ``monotone``,
    ``notes``, ``records`` and ``collapse_records`` (the suites, chosen once), ``run``."""
    from .runner import progress_bar

    t0 = time.perf_counter()
    lo, hi = spec.range
    grid = np.linspace(lo, hi, spec.points)
    n_bisect = math.ceil(math.log2(max((hi - lo) / (spec.points - 1) / (spec.tolerance * lo), 1.0)))
    curve: list = []
    with progress_bar(progress, "analyses") as bar:
        task = bar.add_task("design", total=spec.points + n_bisect)

        def step(v, stage):
            p = evaluate(spec, v, workers=workers, scheduler=scheduler, client=client)
            p["stage"] = stage
            bar.advance(task, 1)
            return p

        for v in grid:
            curve.append(step(float(v), "grid"))
        monotone, j = pass_pattern([p["ok"] for p in curve], spec.seek)
        notes = _notes(spec, monotone, j, curve)
        good = fail = None
        if j is not None:
            good = curve[j]
            k = j - 1 if spec.seek == "min" else j + 1
            if 0 <= k < len(grid):
                good, fail = _bisect(spec, curve[k], good, step, curve)
        bar.update(task, completed=spec.points + n_bisect)
    at_answer = None
    if good is not None and spec.assessment.collapse is not None and not _needs_collapse(spec):
        at_answer = evaluate(spec, good["value"], workers=workers, scheduler=scheduler, client=client,
                             full=True)              # the collapse margin and risk of the answer
    doc = _document(spec, good, fail, curve, monotone, notes, time.perf_counter() - t0)
    if at_answer is not None:
        doc["at_answer"] = {k: at_answer[k] for k in ("collapse", "risk") if k in at_answer}
    return doc


def _notes(spec: DesignSpec, monotone: bool, j, curve: list) -> list[str]:
    a = spec.assessment
    notes = []
    if not monotone:
        pattern = ", ".join(f"{p['value']:.4g}: {'pass' if p['ok'] else 'fail'}" for p in curve)
        notes.append(f"the criteria are not monotone in {spec.field} on the grid ({pattern}); the answer is "
                     f"the safe one: every grid value {'above' if spec.seek == 'min' else 'below'} it passes")
    if j is None:
        notes.append(f"no value of {spec.field} in [{spec.range[0]:g}, {spec.range[1]:g}] meets every "
                     f"criterion "
                     f"at the {'upper' if spec.seek == 'min' else 'lower'} end of the range")
    elif (spec.seek == "min" and j == 0) or (spec.seek == "max" and j == len(curve) - 1):
        end = "lower" if spec.seek == "min" else "upper"
        notes.append(f"the whole grid passes: the answer is the range's {end}"
                     f" end, {curve[j]['value']:g} (widen the range to look further)")
    if spec.path[0] == "building":
        notes.append(f"{spec.field} changes the building: its records and scale factors are those chosen for "
                     f"T1 = {a.T1:.4g} s at the range's first value, kept fixed")
    return notes


def _document(spec: DesignSpec, good, fail, curve, monotone, notes, seconds: float) -> dict:
    a = spec.assessment
    recs = ([{"name": r.name, "scale": float(f)} for r, f in zip(a.suite.records, a.suite.scale_factors)]
            if a.suite is not None else [])
    crecs = ([{"name": r.name, "scale": float(f)}
              for r, f in zip(a.collapse.suite.records, a.collapse.suite.scale_factors)]
             if a.collapse is not None else [])
    return {"field": spec.field, "value": None if good is None else good["value"], "seek": spec.seek,
            "range": list(spec.range), "tolerance": spec.tolerance,
            "criteria": (curve[spec.points - 1 if spec.seek == "min" else 0] if good is None
                         else good)["criteria"],
            "failing": fail, "monotone": monotone, "curve": curve, "notes": notes,
            "records": recs, "collapse_records": crecs, "model": a.model, "modes": a.modes,
            "run": {"evaluations": len(curve), "seconds": round(seconds, 3)}}
