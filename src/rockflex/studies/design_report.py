"""The files of ``rockflex design SPEC --out DIR``: ``design.json``, ``design-curve.png``,
``report.html`` and ``design.xlsx`` (and ``design-curve.csv``), written into a temporary
folder beside ``DIR`` and moved in once complete. :func:`design` is the whole command."""
from __future__ import annotations

import time
from pathlib import Path

from ..io.html import Report
from ..io.output import dumps, staged_folder
from ..io.workbook import write_csv, write_workbook
from ..version import __version__
from .assessment_report import check_output
from .design import DesignSpec, design_from_dict, load_design, run_design

__all__ = ["FILES", "FIGURES", "design", "write_design", "design_tables"]

FILES = ("design.json", "report.html", "design.xlsx", "design-curve.csv")
FIGURES = ("design-curve.png",)


def design(spec, out_dir, *, workers=None, scheduler: str | None = None, client=None,
           progress: bool = True, figures: bool = True) -> dict:
    """What ``rockflex design SPEC --out DIR [--workers N] [--scheduler ADDRESS]`` does:
    validate (every input error before anything runs or is written), search, write.
    Returns the ``design.json`` document with ``files`` and ``seconds``."""
    t0 = time.perf_counter()
    if isinstance(spec, DesignSpec):
        sp = spec
    elif isinstance(spec, dict):
        sp = design_from_dict(spec)
    else:
        sp = load_design(spec)
    out = check_output(out_dir, workers)
    doc = run_design(sp, workers=workers, scheduler=scheduler, client=client, progress=progress)
    doc["rockflex_version"] = __version__
    doc["title"] = sp.assessment.title
    files = write_design(doc, out, figures=figures)
    doc["files"] = [str(f) for f in files]
    doc["seconds"] = round(time.perf_counter() - t0, 3)
    return doc


def design_tables(doc: dict) -> dict:
    """Sheets ``design`` (the answer and its criteria), ``curve`` (every point: value,
    stage, ok, each criterion's value) and ``records`` (the suites, chosen once)."""
    names = list(doc["criteria"])
    head = [["field", doc["field"]], ["seek", doc["seek"]], ["value", doc["value"]],
            ["range_lo", doc["range"][0]], ["range_hi", doc["range"][1]], ["tolerance", doc["tolerance"]],
            ["monotone", doc["monotone"]], ["failing_value", (doc["failing"] or {}).get("value")]]
    head += [[f"{n}.{k}", c[k]] for n, c in doc["criteria"].items() for k in ("limit", "value", "ok")]
    head += [["note", n] for n in doc["notes"]]
    curve = [[p["value"], p["stage"], p["ok"]] + [p["criteria"][n]["value"] for n in names]
             for p in doc["curve"]]
    recs = ([["assess", r["name"], r["scale"]] for r in doc["records"]]
            + [["collapse", r["name"], r["scale"]] for r in doc["collapse_records"]])
    return {"design": (["key", "value"], head),
            "curve": ([doc["field"], "stage", "ok"] + names, curve),
            "records": (["suite", "name", "scale"], recs)}


def _report(doc: dict, folder: Path, figures: bool) -> str:
    rep = Report(doc.get("title") or f"rockflex design — {doc['seek']} {doc['field']}")
    if doc["value"] is None:
        rep.paragraph(f"NO ANSWER: no value of {doc['field']} in [{doc['range'][0]:g}, {doc['range'][1]:g}] "
                      "meets every criterion.", cls="verdict fail")
    else:
        rep.paragraph(f"{doc['field']} = {doc['value']:.5g} ({doc['seek']} meeting every criterion, to "
                      f"{doc['tolerance']:.1%}); failing neighbour "
                      f"{(doc['failing'] or {}).get('value', float('nan')):.5g}.", cls="verdict ok")
    if figures:
        rep.figure(folder / FIGURES[0], "Each criterion against the varied field: grid (dots), bisection "
                                        "(crosses), limit (dashed), the answer (vertical line).")
    rep.heading("Criteria at the answer")
    rep.table(["criterion", "limit", "value", "ok"],
              [[n, c["limit"], c["value"], "pass" if c["ok"] else "FAIL"]
               for n, c in doc["criteria"].items()],
              classes=["ok" if c["ok"] else "fail" for c in doc["criteria"].values()])
    rep.heading("Search")
    rep.paragraph(f"Grid then bisection; the pass/fail pattern on the grid is "
                  f"{'monotone' if doc['monotone'] else 'NOT monotone'}. {doc['run']['evaluations']} "
                  f"assessments in {doc['run']['seconds']:.1f} s ({doc['model']} model).")
    names = list(doc["criteria"])
    rep.table([doc["field"], "stage", "ok"] + names,
              [[p["value"], p["stage"], "pass" if p["ok"] else "fail"]
               + [p["criteria"][n]["value"] for n in names]
               for p in sorted(doc["curve"], key=lambda p: p["value"])])
    if doc["notes"]:
        rep.heading("Notes")
        rep.bullets(doc["notes"])
    rep.heading("Records (chosen once, for every value)")
    rep.table(["suite", "name", "scale"], design_tables(doc)["records"][1])
    return rep.html()


def write_design(doc: dict, out_dir, *, figures: bool = True) -> list[Path]:
    """Write :data:`FILES` (and :data:`FIGURES`) into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    with staged_folder(out) as (work, names):
        (work / "design.json").write_text(dumps(doc) + "\n")
        names += list(FILES)
        if figures:
            from ..plotting.collapse import plot_design_curve
            plot_design_curve(work / FIGURES[0], doc)
            names += list(FIGURES)
        (work / "report.html").write_text(_report(doc, work, figures))
        sheets = design_tables(doc)
        write_workbook(work / "design.xlsx", sheets)
        write_csv(work / "design-curve.csv", sheets["curve"])
    return [out / n for n in names]
