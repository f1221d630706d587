"""The files of ``rockflex assess SPEC --out DIR``: ``assessment.json``, ``report.html``
(figures embedded; the PNGs beside it), ``assessment.xlsx`` and the CSV tables. Everything
is written into a temporary folder beside ``DIR`` and moved in once complete, so a run that
fails leaves nothing half-written in ``DIR``. :func:`assess` is the whole command."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.html import Report
from ..io.output import dumps, staged_folder
from ..io.workbook import write_csv, write_workbook
from .assessment import (
    MEDIAN_FACTOR,
    QUANTITIES,
    Assessment,
    AssessmentSpec,
    assessment_from_dict,
    load_assessment,
    run_assessment,
)
from .executors import worker_count
from .scaling import ASCE7_RATIO

__all__ = ["FILES", "FIGURES", "assess", "write_assessment", "tables", "command_summary"]

FILES = ("assessment.json", "report.html", "assessment.xlsx", "records.csv", "checks.csv", "spectra.csv")
"""What :func:`write_assessment` writes, besides the figures."""

FIGURES = ("spectra.png", "demands.png")

RECORD_COLUMNS = ("name", "event", "station", "scale", "fit_factor", "misfit", "theta_max", "theta_ratio",
                  "roof_displacement_max", "roof_drift_ratio", "story_drift_ratio", "base_shear_max",
                  "base_shear_coefficient", "overturned", "overturning_time", "uplifts", "impacts",
                  "energy_balance_error", "unacceptable", "reasons")
"""Columns of the records sheet and ``records.csv``, as the keys of ``assessment.json``'s
``records``."""


def assess(spec, out_dir, *, workers=None, scheduler: str | None = None, client=None,
           progress: bool = True, figures: bool = True) -> dict:
    """What ``rockflex assess SPEC --out DIR [--workers N] [--scheduler ADDRESS]`` does.

    Validates the spec and builds its target and suite (every input error is raised
    before anything runs or is written), runs every record, checks, and writes
    :data:`FILES` (and :data:`FIGURES` unless ``figures=False``) into ``out_dir``.

    Returns
    -------
    dict: the summary printed by ``--json`` — ``out``, ``acceptable``, ``summary``,
    ``checks``, ``records`` (name, scale and demands), ``files``, ``backend``, ``workers``,
    ``seconds``
    """
    t0 = time.perf_counter()
    if isinstance(spec, AssessmentSpec):
        sp = spec
    elif isinstance(spec, dict):
        sp = assessment_from_dict(spec)
    else:
        sp = load_assessment(spec)
    out = check_output(out_dir, workers)
    result = run_assessment(sp, workers=workers, scheduler=scheduler, client=client, progress=progress)
    files = write_assessment(result, out, figures=figures)
    return command_summary(result, out, files, time.perf_counter() - t0)


def check_output(out_dir, workers) -> Path:
    """The output folder of a command (an error, before anything runs, if it is a file)
    and its ``--workers`` checked."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("out", f"not a folder: {out}")
    if workers is not None:
        worker_count(workers)
    return out


def command_summary(result: Assessment, out: Path, files, seconds: float) -> dict:
    """The ``--json`` document of the command."""
    doc = result.as_dict()
    keep = ("name", "scale", "theta_max", "theta_ratio", "roof_displacement_max", "roof_drift_ratio",
            "story_drift_ratio", "base_shear_max", "overturned", "unacceptable", "reasons")
    out_doc = {"out": str(out), "acceptable": doc["acceptable"], "risk_category": doc.get("risk_category"),
               "model": doc["model"], "modes": doc["modes"], "T1": doc["system"]["T1"],
               "period_range": doc.get("period_range"), "summary": doc["summary"], "checks": doc["checks"],
               "records": [{k: r.get(k) for k in keep} for r in doc["records"]], "notes": doc["notes"],
               "files": [str(f) for f in files], "backend": doc["run"]["backend"],
               "workers": doc["run"]["workers"], "seconds": round(seconds, 3)}
    if "collapse" in doc:
        out_doc["collapse"] = {k: v for k, v in doc["collapse"].items() if k != "records"}
    if "risk" in doc:
        out_doc["risk"] = {k: v for k, v in doc["risk"].items() if k != "hazard_curve"}
    return out_doc


# ----------------------------------------------------------------------------- tables
def tables(doc: dict) -> dict:
    """The sheets of the workbook (and the CSV files) from ``assessment.json``'s document:
    ``records``, ``summary``, ``checks``, ``spectra`` — ``{name: (header, rows)}``."""
    records = [[r.get(c) for c in RECORD_COLUMNS] for r in doc["records"]]
    summary = [["acceptable", doc["acceptable"]], ["risk_category", doc["risk_category"]],
               ["model", doc["model"]], ["modes", doc["modes"]], ["T1", doc["system"]["T1"]],
               ["overturning_angle", doc["system"]["overturning_angle"]],
               ["roof_height", doc["system"]["roof_height"]],
               ["period_range_lo", doc["period_range"][0]], ["period_range_hi", doc["period_range"][1]],
               ["scaling", doc["scaling"]["method"]], ["min_ratio", doc["scaling"]["min_ratio"]],
               ["hazard", doc["hazard"]["description"]],
               ["record_limit_factor", doc["record_limit_factor"]], ["median_factor", doc["median_factor"]]]
    for k in ("common_factor", "SF", "S_MT", "period"):
        if k in doc["scaling"]["details"]:
            summary.append([k, doc["scaling"]["details"][k]])
    for k, v in doc["summary"].items():
        if isinstance(v, dict):
            summary += [[f"{k}.{kk}", vv] for kk, vv in v.items()]
        else:
            summary.append([k, v])
    checks = [[name, c["limit"], c["value"], c["ok"], c["clause"]] for name, c in doc["checks"].items()]
    suite = doc["suite"]
    names = [r["name"] for r in doc["records"]]
    sa = doc["target"]["sa"]
    spectra = [[T, sa[j], ASCE7_RATIO * sa[j], suite["mean"][j]] + [s[j] for s in suite["spectra"]]
               for j, T in enumerate(suite["periods"])]
    return {"records": (list(RECORD_COLUMNS), records),
            "summary": (["key", "value"], summary),
            "checks": (["check", "limit", "value", "ok", "clause"], checks),
            "spectra": (["period", "target", "target_90", "mean"] + names, spectra)}


# ----------------------------------------------------------------------------- figures
def _wide_target(result: Assessment):
    lo, hi = result.spec.target.period_limits
    a, b = max(lo, 0.01), min(hi, 10.0)
    T = np.unique(np.concatenate([np.geomspace(a, b, 300), result.spec.suite.period_range,
                                  [t for t in result.spec.target.corners if a < t < b]]))
    return T, result.spec.target.sa(T)


def _panels(result: Assessment) -> list[dict]:
    quantities = ["theta_ratio", "roof_drift_ratio", "story_drift_ratio"]
    quantities += [name[:-len("_mean")] for name in result.spec.criteria
                   if name[:-len("_mean")] not in quantities]
    panels = []
    for q in quantities:
        key, label, unit = QUANTITIES[q]
        limit = result.spec.criteria.get(f"{q}_mean")
        panels.append({"label": label + (f" [{unit}]" if unit else ""),
                       "values": [r[key] for r in result.records], "limit": limit,
                       "record_limit": None if limit is None else limit * result.spec.record_limit_factor,
                       "mean": result.summary.get(f"{q}_mean")})
    return panels


def _figures(result: Assessment, folder: Path) -> list[Path]:
    from ..plotting.assessment import plot_demands, plot_suite_spectra

    suite = result.spec.suite
    tp, ts = _wide_target(result)
    a = plot_suite_spectra(folder / "spectra.png", target_periods=tp, target_sa=ts, periods=suite.periods,
                           spectra=suite.spectra, names=suite.names, mean=suite.mean,
                           period_range=suite.period_range, ratio=ASCE7_RATIO, T1=result.spec.T1,
                           title=f"{result.spec.target.description}")
    b = plot_demands(folder / "demands.png", names=suite.names, panels=_panels(result),
                     unacceptable=[r["unacceptable"] for r in result.records],
                     overturned=[r["overturned"] for r in result.records],
                     title=f"per-record demands, {result.spec.model} model "
                           f"(red: unacceptable response; OT: overturned)")
    return [a, b]


# ----------------------------------------------------------------------------- report
def _report(result: Assessment, doc: dict, folder: Path, figures: bool) -> str:
    sp = result.spec
    s = doc["system"]
    title = sp.title or f"rockflex assess — {s['stories']}-story {s['building']} building on a {s['base']}"
    rep = Report(title)
    if sp.suite is not None:
        _suite_sections(rep, doc, folder, figures)
    else:
        rep.paragraph(f"{s['stories']}-story {s['building']} building on a rocking {s['base']}: fixed-base "
                      f"T1 = {s['T1']:.4g} s, θ_ov = {s['overturning_angle']:.4g} rad. Model: {doc['model']} "
                      f"({doc['modes']} modes). A collapse study alone (no ASCE 7 suite).")
    if "collapse" in doc:
        from .collapse_report import collapse_sections
        collapse_sections(rep, doc, folder, figures)
    return rep.html()


def _suite_sections(rep: Report, doc: dict, folder: Path, figures: bool) -> None:
    s = doc["system"]
    failed = [name for name, c in doc["checks"].items() if not c["ok"]]
    ok = not failed
    verdict = "ACCEPTABLE" if ok else "NOT ACCEPTABLE"
    rep.paragraph(f"{verdict} under ASCE 7-16 §16.4.1 (Risk Category {doc['risk_category']})"
                  + ("" if ok else f": fails {', '.join(failed)}"), cls="verdict " + ("ok" if ok else "fail"))
    rep.heading("System and model")
    rep.paragraph(f"{s['stories']}-story {s['building']} building on a rocking {s['base']}: fixed-base "
                  f"T1 = {s['T1']:.4g} s, roof height {s['roof_height']:.4g} m, weight {s['weight']:.4g} N, "
                  f"θ_ov = {s['overturning_angle']:.4g} rad, p² = {s['p2']:.4g} s⁻², aspect ratio "
                  f"{s['aspect_ratio']:.4g}. Model: {doc['model']} ({doc['modes']} modes). "
                  f"System: {s['file']}.")
    rep.heading("Hazard and record suite")
    sc = doc["scaling"]
    lo, hi = doc["period_range"]
    extra = ""
    if "common_factor" in sc["details"]:
        extra = f" Common factor {sc['details']['common_factor']:.4g}."
    rep.paragraph(f"Target: {doc['hazard']['description']}. Scaling: {sc['method']} over "
                  f"[{lo:.4g}, {hi:.4g}] s; the suite mean is at least {sc['min_ratio']:.4f} × target "
                  f"on the grid ({len(doc['suite']['periods'])} periods).{extra}")
    if figures:
        rep.figure(folder / "spectra.png", "Target, each scaled record's spectrum and the suite mean; "
                                           "dashed: 90 % of the target over the period range (shaded).")
    rep.table(["record", "event", "station", "scale", "misfit"],
              [[r["name"], r["event"], r["station"], r["scale"], r["misfit"]] for r in doc["records"]])
    rep.heading("Demands")
    if figures:
        rep.figure(folder / "demands.png", "Each record's demands; solid: the limit on the mean, dashed: "
                                           f"{doc['record_limit_factor']:g} × it (a record above is an "
                                           "unacceptable response), dotted: the suite mean as checked.")
    rep.table(["record", "scale", "θ_max [rad]", "θ/θ_ov", "roof disp. [m]", "roof drift", "story drift",
               "V_b [N]", "V_b/W", "overturned", "unacceptable"],
              [[r["name"], r["scale"], r["theta_max"], r["theta_ratio"], r["roof_displacement_max"],
                r["roof_drift_ratio"], r["story_drift_ratio"], r["base_shear_max"],
                r["base_shear_coefficient"], r["overturned"], "; ".join(r["reasons"]) or "no"]
               for r in doc["records"]],
              classes=["fail" if r["unacceptable"] else None for r in doc["records"]])
    rep.heading("Checks")
    rep.table(["check", "clause", "limit", "value", "ok"],
              [[name, c["clause"], c["limit"], c["value"], "pass" if c["ok"] else "FAIL"]
               for name, c in doc["checks"].items()],
              classes=["ok" if c["ok"] else "fail" for c in doc["checks"].values()])
    summ = doc["summary"]
    rep.paragraph(f"{summ['records']} records, {summ['overturned_count']} overturned, "
                  f"{summ['unacceptable_count']} unacceptable responses ({summ['permitted_unacceptable']} "
                  f"permitted). " + ("Means are arithmetic means over every record." if not
                                     summ["unacceptable_count"] else
                                     f"With unacceptable responses each mean is the larger of "
                                     f"{MEDIAN_FACTOR:g} × the median (unacceptable responses ranked "
                                     f"highest) and the mean of the acceptable records; '—' where the "
                                     f"median is itself an unacceptable response."))
    if doc["notes"]:
        rep.heading("Notes")
        rep.bullets(doc["notes"])
    rep.paragraph(f"rockflex {doc['rockflex_version']}; {summ['records']} analyses on "
                  f"{doc['run']['backend']} "
                  f"({doc['run']['workers']} worker(s)) in {doc['run']['seconds']:.2f} s. "
                  "See docs/assess.md for the clauses implemented and left out.")


def write_assessment(result: Assessment, out_dir, *, figures: bool = True) -> list[Path]:
    """Write :data:`FILES` (and :data:`FIGURES`) of ``result`` into ``out_dir`` (created
    if missing; files of an earlier run there are replaced). Returns the paths."""
    out = Path(out_dir)
    with staged_folder(out) as (work, names):
        doc = result.as_dict()
        (work / "assessment.json").write_text(dumps(doc) + "\n")
        suite = result.spec.suite is not None
        names += list(FILES) if suite else list(FILES[:3])
        if figures and suite:
            _figures(result, work)
            names += list(FIGURES)
        sheets = tables(doc) if suite else {}
        if "collapse" in doc:
            from .collapse_report import COLLAPSE_FIGURES, collapse_figures, collapse_tables
            if figures:
                collapse_figures(doc, work)
                names += list(COLLAPSE_FIGURES)
            sheets.update(collapse_tables(doc))
        (work / "report.html").write_text(_report(result, doc, work, figures))
        write_workbook(work / "assessment.xlsx", sheets)
        for name in ("records", "checks", "spectra") if suite else ():
            write_csv(work / f"{name}.csv", sheets[name])
    return [out / n for n in names]
