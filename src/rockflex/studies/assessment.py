"""A code assessment of a rocking system: from a site's hazard to a selected and scaled
record suite, every record run, and the ASCE 7-16 Chapter 16 (§16.4.1) acceptance check.

:func:`assessment_from_dict` / :func:`load_assessment` validate a spec and build its
target and suite (every input error is raised here, before anything runs);
:func:`run_assessment` runs the records and applies :func:`acceptance`. The files of
``rockflex assess`` are written by :mod:`rockflex.studies.assessment_report`; the user
manual is ``docs/assess.md``.
"""
from __future__ import annotations

import copy
import math
import os
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np

from .. import validate
from ..constants import G
from ..display import html_table
from ..errors import InputError
from ..io.systems import PRESETS, preset, read_document, system_from_dict
from ..model.overturning import DEFAULT_RULE
from ..model.rocking import RockingSystem
from ..simulate import LiftOffWarning, NumericalWarning, model_modes, simulate
from ..version import __version__
from .collapse_margin import collapse_and_risk_specs, run_collapse_and_risk
from .executors import get_executor, worker_count
from .hazard import TargetSpectrum, target_spectrum
from .scaling import ScaledSuite, recommended_period_range, scale_suite

__all__ = [
    "SPEC_KEYS", "QUANTITIES", "RISK_CATEGORIES", "RECORD_LIMIT_FACTOR", "MEDIAN_FACTOR",
    "MIN_RECORDS_FOR_ALLOWANCE", "AssessmentSpec", "Assessment", "load_assessment",
    "assessment_from_dict", "record_demands", "run_records", "unacceptable_reasons",
    "suite_mean", "permitted_unacceptable", "acceptance", "run_assessment",
]

SPEC_KEYS = ("title", "system", "hazard", "records", "criteria", "risk_category", "model", "modes",
             "record_limit_factor", "collapse", "risk")
"""The keys of an assessment spec (``records``, ``criteria`` and the rest optional; with a
``collapse`` study and neither ``records`` nor ``criteria``, ``hazard`` too)."""

QUANTITIES = {
    # quantity: (key of a record's demand, label, unit)
    "theta_ratio": ("theta_ratio", "θ_max / θ_ov", ""),
    "roof_drift_ratio": ("roof_drift_ratio", "roof drift ratio u_roof / H_roof", ""),
    "story_drift_ratio": ("story_drift_ratio", "peak story drift ratio", ""),
    "base_shear": ("base_shear_max", "peak base shear V_b", "N"),
    "base_shear_coefficient": ("base_shear_coefficient", "V_b,max / W", ""),
    "theta": ("theta_max", "θ_max", "rad"),
    "roof_displacement": ("roof_displacement_max", "peak roof displacement", "m"),
}
"""The demands an assessment reports for every record, by quantity. A criterion is
``<quantity>_mean`` (a limit on the suite's mean); the summary holds the same names."""

RISK_CATEGORIES = ("I", "II", "III", "IV")
"""ASCE 7-16 Table 1.5-1 risk categories."""

MIN_RECORDS_FOR_ALLOWANCE = 11
"""ASCE 7-16 §16.4.1.1: one unacceptable response is permitted (Risk Category I, II)
only where at least 11 ground motions are used."""

RECORD_LIMIT_FACTOR = 1.5
"""A record whose demand exceeds 1.5 × a criterion's (mean) limit is an unacceptable
response. ASCE 7-16 gives no such factor for global demands; 1.5 is the ratio of the
maximum to the mean transient drift limit of the PEER Tall Buildings Initiative
guidelines (0.045 / 0.03 at MCE_R). ``record_limit_factor`` in a spec changes it
(1 makes every record that exceeds a limit unacceptable)."""

MEDIAN_FACTOR = 1.2
"""Where unacceptable responses occur, a mean is taken as the larger of 1.2 × the
suite's median (the unacceptable responses ranked above every other record) and the
mean of the acceptable records (docs/assess.md §3)."""


def _criterion_names() -> tuple[str, ...]:
    return tuple(f"{q}_mean" for q in QUANTITIES)


# ----------------------------------------------------------------------------- the spec
@dataclass(frozen=True, eq=False)
class AssessmentSpec:
    """A validated assessment spec, with its target and its scaled suite built.

    Attributes
    ----------
    title : str
    system : RockingSystem;  system_document : dict (the system's keys, as given)
    T1 : float [s] — the fixed-base first period (the period scaling is anchored at)
    target : TargetSpectrum;  suite : ScaledSuite
    criteria : Mapping criterion name → limit (units of the quantity)
    risk_category : "I" | "II" | "III" | "IV"
    model : "full" | "surrogate";  modes : modal coordinates kept
    record_limit_factor : float (:data:`RECORD_LIMIT_FACTOR`)
    document : dict — the spec as read (JSON-friendly), for the output
    base_dir : Path — the folder relative paths were taken from
    collapse : :class:`~rockflex.studies.collapse_margin.CollapseSpec` or None
    risk : :class:`~rockflex.studies.risk.HazardCurve` or None (needs ``collapse``)

    ``target`` and ``suite`` are None for a spec that holds a collapse study alone.
    """

    title: str
    system: RockingSystem
    system_document: dict
    T1: float
    target: TargetSpectrum
    suite: ScaledSuite
    criteria: Mapping
    risk_category: str
    model: str
    modes: int
    record_limit_factor: float
    document: dict
    base_dir: Path
    collapse: object = None
    risk: object = None


def load_assessment(path) -> AssessmentSpec:
    """Read and validate an assessment spec file (``.json`` or ``.toml``); relative paths
    inside it (the system file, record files, a spectrum table) are relative to its folder."""
    path = Path(path)
    data = read_document(path, "spec")
    return assessment_from_dict(data, base_dir=path.parent)


def _system(value, base_dir: Path) -> tuple[RockingSystem, dict]:
    if isinstance(value, str) and value in PRESETS:
        doc = preset(value)
    elif isinstance(value, (str, os.PathLike)):
        p = Path(value)
        p = p if p.is_absolute() else base_dir / p
        try:
            doc = read_document(p, "system")
        except InputError as exc:
            raise InputError("system", exc.message) from None
    elif isinstance(value, dict):
        doc = copy.deepcopy(value)
    else:
        raise InputError("system", "must be a system file, a preset name or a table (building, base)")
    try:
        system = system_from_dict(doc)
    except InputError as exc:
        fld = exc.field if exc.field.startswith("system") else f"system.{exc.field}"
        raise InputError(fld, exc.message) from None
    return system, doc


def _criteria(value) -> dict:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise InputError("criteria", f"must be a table of limits (e.g. theta_ratio_mean = 0.5), "
                                     f"got {value!r}")
    names = _criterion_names()
    out = {}
    for key, limit in value.items():
        if key not in names:
            raise InputError(f"criteria.{key}", f"unknown criterion (allowed: {', '.join(names)})")
        out[key] = validate.positive(f"criteria.{key}", limit)
    return out


def _risk_category(value) -> str:
    if value is None:
        return "II"
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and 1 <= value <= 4:
        return RISK_CATEGORIES[int(value) - 1]
    if isinstance(value, str) and value.strip().upper() in RISK_CATEGORIES:
        return value.strip().upper()
    raise InputError("risk_category", f"must be one of {', '.join(RISK_CATEGORIES)}, got {value!r}")


def assessment_from_dict(data, base_dir=".") -> AssessmentSpec:
    """Validate an assessment spec given as a dictionary and build its target and suite.

    Parameters
    ----------
    data : dict
        ``system`` (a system file relative to ``base_dir``, a preset name, or the system
        table itself), ``hazard`` (:func:`~rockflex.studies.hazard.target_spectrum`),
        ``records`` (:func:`~rockflex.studies.scaling.scale_suite`, default ``{}``),
        ``criteria`` ({``<quantity>_mean``: limit}, see :data:`QUANTITIES`), and
        optionally ``risk_category`` (``"II"``), ``model`` (``"full"``), ``modes`` (the
        surrogate's, default 1), ``record_limit_factor`` (:data:`RECORD_LIMIT_FACTOR`),
        ``title``.
    base_dir : path
        The folder relative paths are taken from.

    Returns
    -------
    AssessmentSpec

    Raises
    ------
    InputError
        naming the field: an unknown key, a bad system, hazard, records table,
        criterion, risk category or model, and every error of target and suite
        (too few records within the scale limits, a period range outside the records'
        usable periods, …).
    """
    if not isinstance(data, Mapping):
        raise InputError("spec", "must be a table of keys and values")
    for key in data:
        if key not in SPEC_KEYS:
            raise InputError(str(key), f"unknown key (allowed: {', '.join(SPEC_KEYS)})")
    base_dir = Path(base_dir)
    collapse_only = "collapse" in data and "records" not in data and "criteria" not in data
    if "risk" in data and "collapse" not in data:
        raise InputError("risk", "needs a collapse study (a 'collapse' table): its fragility is "
                                 "integrated over the hazard curve")
    for key in ("system",) if collapse_only else ("system", "hazard"):
        if key not in data:
            raise InputError(key, "missing")
    title = data.get("title", "")
    if not isinstance(title, str):
        raise InputError("title", f"must be a string, got {title!r}")
    system, system_doc = _system(data["system"], base_dir)
    model = data.get("model", "full")
    if not isinstance(model, str):
        raise InputError("model", f"unknown model {model!r} (full, surrogate or surrogate-ma)")
    modes = data.get("modes")
    if modes is not None:
        modes = validate.integer("modes", modes)
    modes = model_modes(system, model, modes)
    criteria = _criteria(data.get("criteria"))
    risk = _risk_category(data.get("risk_category"))
    factor = validate.number("record_limit_factor", data.get("record_limit_factor", RECORD_LIMIT_FACTOR))
    if factor < 1:
        raise InputError("record_limit_factor", f"must be at least 1, got {factor:g}")
    T1 = float(system.building.modes.periods[0])
    target = suite = None
    if not collapse_only:
        target = target_spectrum(data["hazard"], field="hazard", base_dir=base_dir)
        suite = scale_suite(target, data.get("records", {}), T1, field="records", base_dir=base_dir)
    collapse, curve = collapse_and_risk_specs(data, T1, base_dir)
    document = {k: copy.deepcopy(v) for k, v in data.items() if k != "system"}
    document["system"] = data["system"] if isinstance(data["system"], str) else "inline"
    return AssessmentSpec(title, system, system_doc, T1, target, suite, criteria, risk, model, modes,
                          factor, document, base_dir, collapse, curve)


# ----------------------------------------------------------------------------- one record
def record_demands(system: RockingSystem, response) -> dict:
    """The demands of one run (JSON-friendly): ``theta_max`` [rad], ``theta_ratio``
    (θ_max / θ_ov), ``roof_displacement_max`` [m], ``roof_drift_ratio`` (the roof
    displacement relative to the base over the roof height above the base),
    ``story_drift_ratio`` (the largest |u_i − u_(i−1)| / h_i over stories and the series'
    instants), ``base_shear_max`` [N], ``base_shear_coefficient`` (V_b,max over the
    superstructure's weight), ``overturned``, ``overturning_time`` [s] or None,
    ``uplifts``, ``impacts``, ``energy_balance_error``, ``warnings``.

    ``response`` must keep its series (``simulate(..., series=True)``)."""
    b = system.building
    heights = np.asarray(b.heights, dtype=float)
    u = response.story_displacements
    drift = np.diff(np.concatenate([np.zeros((u.shape[0], 1)), u], axis=1), axis=1)
    story_heights = np.diff(np.concatenate([[0.0], heights]))
    story_drift = float(np.max(np.abs(drift) / story_heights)) if u.size else 0.0
    weight = float(b.total_mass) * G
    out = {
        "theta_max": float(response.theta_max),
        "theta_ratio": float(response.theta_max) / float(system.overturning_angle),
        "roof_displacement_max": float(response.roof_displacement_max),
        "roof_drift_ratio": float(response.roof_displacement_max) / float(heights[-1]),
        "story_drift_ratio": story_drift,
        "base_shear_max": float(response.base_shear_max),
        "base_shear_coefficient": float(response.base_shear_max) / weight,
        "overturned": bool(response.overturned),
        "overturning_time": response.overturning_time,
        "overturning": response.overturning,
        "uplifts": int(response.uplifts), "impacts": int(response.impacts),
        "energy_balance_error": response.energy_balance_error,
        "warnings": list(response.warnings),
    }
    lifted = getattr(response, "lifted_off", None)
    if lifted is not None:
        out["lifted_off"] = bool(lifted)
    return out


@dataclass(frozen=True, eq=False)
class _RunJob:
    """What every task needs: the system, the model, the records as stored and their factors."""

    system: RockingSystem
    model: str
    modes: int | None
    records: tuple
    scales: tuple


def _run_one(job: _RunJob, i: int) -> dict:
    record = job.records[i].scaled(job.scales[i])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumericalWarning)
        warnings.simplefilter("ignore", LiftOffWarning)      # flagged per record (lifted_off)
        resp = simulate(job.system, record, model=job.model, modes=job.modes)
    return record_demands(job.system, resp)


def run_records(system: RockingSystem, records, scales, *, model: str = "full", modes: int | None = None,
                workers=None, scheduler: str | None = None, client=None, progress: bool = False,
                description: str = "assess") -> tuple[list[dict], dict]:
    """Run every record (``records[i].scaled(scales[i])``, exactly as
    ``rockflex.simulate(system, record.scaled(scale), model=model, modes=modes)`` does).

    Parameters
    ----------
    records : sequence of Record (as stored);  scales : their factors
    workers : local processes (default all cores);  scheduler, client : Dask
    progress : a progress bar on stderr

    Returns
    -------
    (a list of :func:`record_demands` in the order of ``records``, run information:
    ``backend``, ``workers``, ``seconds``)
    """
    from .runner import progress_bar

    t0 = time.perf_counter()
    n = len(records)
    job = _RunJob(system, model, None if model == "full" else modes,
                  tuple(records), tuple(float(f) for f in scales))
    backend = get_executor(workers=worker_count(workers), scheduler=scheduler, client=client, tasks=n)
    results: list = [None] * n
    with backend.open(job, n) as session:
        arriving = session.results(_run_one, range(n))       # pools start their workers here
        with progress_bar(progress, "records") as bar:
            task = bar.add_task(description, total=n)
            for i, demands in arriving:
                results[i] = demands
                bar.advance(task, 1)
        n_workers = session.workers
    return results, {"backend": backend.name, "workers": n_workers, "seconds": time.perf_counter() - t0}


# ----------------------------------------------------------------------------- acceptance
def unacceptable_reasons(demands: Mapping, criteria: Mapping,
                         factor: float = RECORD_LIMIT_FACTOR) -> list[str]:
    """Why one record's response is unacceptable (an empty list: it is acceptable).

    Overturning is an unacceptable response (the structure does not come back: ASCE 7-16
    §16.4.1.1 counts a collapse as one; the reason is then ``"overturned"`` alone); so is
    a demand above ``factor`` × the limit of a criterion on its mean."""
    if demands["overturned"]:          # the run stopped at θ_ov: nothing else to judge
        return ["overturned"]
    reasons = []
    for name, limit in criteria.items():
        q = name[:-len("_mean")]
        key = QUANTITIES[q][0]
        value = float(demands[key])
        if value > factor * limit:
            reasons.append(f"{key} {value:.4g} > {factor:g} × {limit:g}")
    return reasons


def suite_mean(values, unacceptable, median_factor: float = MEDIAN_FACTOR) -> float:
    """The mean of a demand over the suite, as the acceptance check uses it.

    Without unacceptable responses, the arithmetic mean. With some, the demands of those
    runs do not enter: the mean is ``max(median_factor × median, mean of the acceptable
    records)``, the median taken over every record with the unacceptable ones ranked
    above all others. Returns ``inf`` when a median falls on an unacceptable response
    (at least half of them are) or no record is acceptable.

    Parameters
    ----------
    values : array_like, shape (n,);  unacceptable : array_like of bool, shape (n,)
    """
    v = np.asarray(values, dtype=float)
    bad = np.asarray(unacceptable, dtype=bool)
    if not bad.any():
        return float(np.mean(v))
    if bad.all():
        return math.inf
    ranked = np.where(bad, np.inf, v)
    median = float(np.median(ranked)) if 2 * bad.sum() < v.size else math.inf
    return max(median_factor * median, float(np.mean(v[~bad])))


def permitted_unacceptable(risk_category: str, n_records: int) -> int:
    """ASCE 7-16 §16.4.1.1: unacceptable responses permitted in a suite — one for Risk
    Category I and II where at least 11 ground motions are used, none otherwise."""
    return 1 if risk_category in ("I", "II") and n_records >= MIN_RECORDS_FOR_ALLOWANCE else 0


def _finite(x: float):
    return float(x) if math.isfinite(x) else None


def acceptance(records, criteria: Mapping, risk_category: str = "II",
               factor: float = RECORD_LIMIT_FACTOR) -> tuple[dict, dict, bool, list]:
    """The ASCE 7-16 §16.4.1 checks of a suite's demands.

    Parameters
    ----------
    records : sequence of dict — each with the demand keys of :func:`record_demands`
        (at least ``overturned`` and the keys the criteria use)
    criteria : {``<quantity>_mean``: limit}
    risk_category : "I" | "II" | "III" | "IV"
    factor : a record above ``factor`` × a limit is an unacceptable response

    Returns
    -------
    (summary, checks, acceptable, reasons)
        summary : ``<quantity>_mean`` for every quantity of :data:`QUANTITIES` (the mean
        of :func:`suite_mean`; None when unbounded), ``overturned_count``,
        ``lifted_off_count`` (runs whose contact lifted off: counted, not excluded),
        ``unacceptable_count``, ``permitted_unacceptable``, ``records``, and
        ``arithmetic`` (the plain means over every record, for information);
        checks : {criterion: {``limit``, ``value``, ``ok``, ``clause``}} and
        ``unacceptable_responses`` {``limit`` (permitted), ``value`` (count), ``ok``};
        acceptable : every check ok;  reasons : per record, why it is unacceptable.
    """
    n = len(records)
    reasons = [unacceptable_reasons(r, criteria, factor) for r in records]
    bad = np.array([bool(r) for r in reasons], dtype=bool)
    summary: dict = {}
    arithmetic = {}
    for q, (key, _, _) in QUANTITIES.items():
        values = np.array([float(r[key]) for r in records]) if key in (records[0] if n else {}) else None
        if values is None:
            continue
        summary[f"{q}_mean"] = _finite(suite_mean(values, bad))
        arithmetic[f"{q}_mean"] = float(np.mean(values))
    allowed = permitted_unacceptable(risk_category, n)
    summary.update(overturned_count=int(sum(bool(r["overturned"]) for r in records)),
                   unacceptable_count=int(bad.sum()), permitted_unacceptable=allowed, records=n,
                   arithmetic=arithmetic,
                   # flagged, not excluded: a lifted-off run counts in every mean as computed
                   lifted_off_count=int(sum(bool(r.get("lifted_off", False)) for r in records)))
    checks = {}
    for name, limit in criteria.items():
        value = summary.get(name)
        clause = ("ASCE 7-16 §16.4.1.2 (mean story drift)" if name == "story_drift_ratio_mean"
                  else "ASCE 7-16 §16.4.1 (mean demand of the suite)")
        checks[name] = {"limit": float(limit), "value": value,
                        "ok": bool(value is not None and value <= limit), "clause": clause}
    checks["unacceptable_responses"] = {
        "limit": allowed, "value": int(bad.sum()), "ok": bool(bad.sum() <= allowed),
        "clause": f"ASCE 7-16 §16.4.1.1 (Risk Category {risk_category}, {n} ground motions)"}
    acceptable = all(c["ok"] for c in checks.values())
    return summary, checks, acceptable, reasons


# ----------------------------------------------------------------------------- the study
@dataclass(frozen=True, eq=False)
class Assessment:
    """The result of :func:`run_assessment`: the spec, each record's demands, the
    summary, the checks and the verdict; :meth:`as_dict` is ``assessment.json``."""

    spec: AssessmentSpec
    records: list
    summary: dict
    checks: dict
    acceptable: bool
    run: dict
    notes: tuple = field(default=())
    collapse: dict | None = None
    risk: dict | None = None

    def _repr_html_(self) -> str:
        """The checks and the verdict as a short table (Jupyter shows it)."""
        rows = [(name, c["limit"], "unbounded" if c["value"] is None else c["value"],
                 "pass" if c["ok"] else "FAIL") for name, c in self.checks.items()]
        verdict = "ACCEPTABLE" if self.acceptable else "NOT ACCEPTABLE"
        return html_table(rows, header=("check", "limit", "value", "ok"),
                          caption=f"Assessment {self.spec.title!r}: {verdict} ({len(self.records)} records, "
                                  f"{self.summary.get('overturned_count', 0)} overturned)")

    def as_dict(self) -> dict:
        """The ``assessment.json`` document (DESIGN.md §3 keys, and more): with a collapse
        study ``collapse``, with a hazard curve ``risk``."""
        doc = self._suite_dict() if self.spec.suite is not None else self._system_dict()
        if self.collapse is not None:
            doc["collapse"] = self.collapse
        if self.risk is not None:
            doc["risk"] = self.risk
        return doc

    def _system_block(self) -> dict:
        sp, system = self.spec, self.spec.system
        b = system.building
        return {"file": sp.document["system"], "base": system.kind, "building": b.kind,
                "stories": b.stories, "T1": sp.T1, "periods": b.modes.periods.tolist(),
                "roof_height": float(b.heights[-1]), "weight": float(b.total_mass) * G,
                "overturning_angle": float(system.overturning_angle), "p2": float(system.p2),
                "aspect_ratio": float(system.aspect_ratio), "definition": sp.system_document}

    def _system_dict(self) -> dict:
        """The document of a spec that holds a collapse study alone."""
        return {"rockflex_version": __version__, "title": self.spec.title, "system": self._system_block(),
                "model": self.spec.model, "modes": self.spec.modes, "records": [], "summary": {},
                "checks": {}, "acceptable": self.acceptable, "notes": list(self.notes), "run": self.run}

    def _suite_dict(self) -> dict:
        sp, suite = self.spec, self.spec.suite
        details = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in suite.details.items()}
        recs = []
        for i, (r, d) in enumerate(zip(suite.records, self.records)):
            row = {"name": r.name, "event": r.event, "station": r.station,
                   "scale": float(suite.scale_factors[i]), "misfit": float(suite.misfits[i])}
            if "fit_factors" in details:
                row["fit_factor"] = float(details["fit_factors"][i])
            row.update(d)
            recs.append(row)
        lo, hi = suite.period_range
        return {
            "rockflex_version": __version__,
            "title": sp.title,
            "system": self._system_block(),
            "model": sp.model, "modes": sp.modes, "overturning": DEFAULT_RULE,
            "hazard": {"spec": sp.document["hazard"], "kind": sp.target.kind,
                       "description": sp.target.description,
                       "parameters": dict(sp.target.parameters)},
            "scaling": {"method": suite.scaling, "spec": sp.document.get("records", {}),
                        "details": details, "min_ratio": suite.min_ratio, "notes": list(suite.notes)},
            "target": sp.target.as_dict(suite.periods),
            "period_range": [float(lo), float(hi)],
            "suite": {"periods": suite.periods.tolist(), "mean": suite.mean.tolist(),
                      "spectra": suite.spectra.tolist()},
            "records": recs,
            "summary": self.summary,
            "criteria": dict(sp.criteria),
            "risk_category": sp.risk_category,
            "record_limit_factor": sp.record_limit_factor,
            "median_factor": MEDIAN_FACTOR,
            "checks": self.checks,
            "acceptable": self.acceptable,
            "notes": list(self.notes),
            "run": self.run,
        }


def _notes(spec: AssessmentSpec) -> list[str]:
    if spec.suite is None:
        return list(spec.collapse.notes) if spec.collapse is not None else []
    notes = list(spec.suite.notes)
    if spec.suite.scaling != "asce7":
        notes.append(f"the suite is scaled by {spec.suite.scaling!r}, not by ASCE 7-16 §16.2.3.2 "
                     "amplitude scaling")
    if spec.model != "full":
        notes.append(f"{spec.model} model with {spec.modes} mode(s): Chapter 16 asks for a model of the "
                     "whole structure (model 'full')")
    rocking = {"theta_ratio_mean", "theta_mean"} & set(spec.criteria)
    if rocking:
        lo, hi = recommended_period_range(spec.T1, spec.system.p2, 0.5)
        if spec.suite.period_range[1] < hi * (1 - 1e-9):
            notes.append(f"the checks include rocking ({', '.join(sorted(rocking))}); docs/hazard.md §4 "
                         f"recommends a period range reaching the free-rocking period at half the "
                         f"overturning angle, [{lo:.3g}, {hi:.3g}] s, here "
                         f"[{spec.suite.period_range[0]:g}, {spec.suite.period_range[1]:g}] s")
    return notes


def run_assessment(spec, *, workers=None, scheduler: str | None = None, client=None,
                   progress: bool = False) -> Assessment:
    """Run every record of the spec's suite and check the ASCE 7-16 §16.4.1 criteria.

    Parameters
    ----------
    spec : AssessmentSpec, a spec file path, or a dict (relative paths from the current folder)
    workers, scheduler, client, progress : as :func:`run_records`

    Returns
    -------
    Assessment
    """
    if isinstance(spec, (str, os.PathLike)):
        spec = load_assessment(spec)
    elif isinstance(spec, Mapping):
        spec = assessment_from_dict(spec)
    elif not isinstance(spec, AssessmentSpec):
        raise InputError("spec", "must be an AssessmentSpec, a file path or a dictionary")
    suite = spec.suite
    demands, summary, checks, acceptable, info = [], {}, {}, True, {}
    if suite is not None:
        demands, info = run_records(spec.system, suite.records, suite.scale_factors, model=spec.model,
                                    modes=spec.modes, workers=workers, scheduler=scheduler, client=client,
                                    progress=progress)
        summary, checks, acceptable, reasons = acceptance(demands, spec.criteria, spec.risk_category,
                                                          spec.record_limit_factor)
        for d, why in zip(demands, reasons):
            d["unacceptable"] = bool(why)
            d["reasons"] = why
        info = {k: (round(v, 3) if isinstance(v, float) else v) for k, v in info.items()}
    collapse, risk = (None, None) if spec.collapse is None else run_collapse_and_risk(
        spec.system, spec.collapse, spec.risk, model=spec.model, modes=spec.modes, workers=workers,
        scheduler=scheduler, client=client, progress=progress)
    if collapse is not None:
        acceptable = acceptable and collapse["passes"]
        info = info or dict(collapse["run"])
    return Assessment(spec, demands, summary, checks, acceptable, info, tuple(_notes(spec)), collapse, risk)
