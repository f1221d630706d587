"""``rockflex paper``: rerun the studies of paper §3–§5 and write figures, ``report.md``,
``report.html`` (figures embedded) and ``results.json`` (every number of the report).
"""
from __future__ import annotations

import base64
import html
import json
import platform
import re
import shutil
import time
from pathlib import Path

import numpy as np

from ..errors import InputError

SECTIONS = (
    ("§3 — influence of uplift on higher modes (Figs 3, 4)", "section3"),
    ("§4 — influence of higher modes on the total response (Figs 5–8, Yim–Chopra)", "section4"),
    ("§5 — 2DOF surrogate accuracy (Figs 9, 10) and beyond the paper: the FEMA P695 suites", "section5"),
    ("Beyond the paper — the accuracy–cost frontier of the reduced models", "section6"),
)


def _load_section(name):
    import importlib
    return importlib.import_module(f"rockflex.paper.{name}")


def _json_safe(o):
    if isinstance(o, dict):
        return {str(k): _json_safe(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_json_safe(v) for v in o]
    if isinstance(o, (np.floating, float)):
        x = float(o)
        return x if np.isfinite(x) else None
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.bool_,)):
        return bool(o)
    if isinstance(o, np.ndarray):
        return _json_safe(o.tolist())
    if isinstance(o, Path):
        return str(o)
    return o


def run_paper(out_dir, *, quick: bool = False, el_centro=None, northridge=None, suites: bool = True,
              workers: int | None = None, show_progress: bool = True) -> dict:
    """Run every study and write the report into ``out_dir``.

    Parameters
    ----------
    out_dir : folder (created if missing)
    quick : reduced grids and building counts (about a minute in all)
    el_centro, northridge : record files or names replacing the defaults
    suites : run the FEMA P695 study beyond the paper (quick: a few records of each set)
    """
    from ..io import records as rec

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("out", f"not a folder: {out}")
    records = {"el_centro": rec.load(el_centro or "El Centro"),
               "northridge": rec.load(northridge or "Northridge")}
    records["el_centro"] = _named(records["el_centro"], "El Centro" if el_centro is None else None)
    records["northridge"] = _named(records["northridge"], "Northridge" if northridge is None else None)
    suite = None
    if suites:
        ff, nf = rec.suite_records("far-field"), rec.suite_records("near-field")
        suite = (ff[::11] + nf[::14]) if quick else ff + nf
    out.mkdir(parents=True, exist_ok=True)
    work = Path(str(out) + ".partial")
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)

    t_start = time.perf_counter()
    sections = []
    total_units = None                     # §3 and §4 report a few steps each; §5 one per record
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
    with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed} steps"),
                  TimeElapsedColumn(), disable=not show_progress, transient=False) as progress:
        task = progress.add_task("paper studies", total=total_units)

        def tick(advance=1):
            progress.advance(task, advance)

        for title, name in SECTIONS:
            progress.update(task, description=f"paper: {name}")
            t0 = time.perf_counter()
            mod = _load_section(name)
            kwargs = {"suite": suite, "workers": workers} if name in ("section5", "section6") else {}
            res = mod.run(work, quick=quick, records=records, progress=tick, **kwargs)
            res["seconds"] = time.perf_counter() - t0
            res["title"] = title
            res["name"] = name
            sections.append(res)
    wall = time.perf_counter() - t_start
    doc = _write_report(work, sections, records, quick=quick, wall=wall, suite=suite)
    # publish: move the finished files into place (nothing half-written is left in out)
    for f in work.iterdir():
        shutil.move(str(f), out / f.name)
    work.rmdir()
    doc["out"] = str(out)
    return doc


def _named(record, name):
    if name and not record.name:
        from dataclasses import replace
        return replace(record, name=name)
    return record


def _write_report(folder: Path, sections, records, *, quick, wall, suite):
    results = {"quick": quick, "wall_time_seconds": wall,
               "records": {k: {"name": r.name, "event": r.event, "station": r.station, "pga_g": r.pga / 9.81,
                               "dt": r.dt, "npts": r.npts} for k, r in records.items()},
               "sections": {s["name"]: {"results": s["results"], "seconds": s["seconds"], "notes": s["notes"]}
                            for s in sections}}
    (folder / "results.json").write_text(json.dumps(_json_safe(results), indent=1, allow_nan=False))

    md = ["# rockflex — the paper's studies rerun", ""]
    md.append(f"Wall time {wall:.1f} s{' (--quick: reduced grids and building counts)' if quick else ''} on "
              f"{platform.machine()} / Python {platform.python_version()}. Records: "
              + "; ".join(f"{k.replace('_', ' ')} = {r.name} ({r.event}, {r.station}, "
                          f"PGA {r.pga / 9.81:.3f} g, dt {r.dt:g} s)" for k, r in records.items()) + ".")
    md.append("")
    md.append("The paper does not name its El Centro and Northridge records; ours are the fault-normal "
              "components of Imperial Valley-06 / El Centro Array #6 and Northridge-01 / Sylmar – Olive View "
              "from the FEMA P695 near-field set (`rockflex records`). Where our numbers differ from the "
              "paper's, the cause is most likely the records, then the podium column geometry of §5 "
              "(story-high columns, DESIGN.md §1 note 10).")
    md.append("")
    for s in sections:
        md.append(f"## {s['title']}")
        md.append("")
        md.append(f"*{s['seconds']:.1f} s.*")
        md.append("")
        for note in s["notes"]:
            md.append(note)
            md.append("")
        for t in s["tables"]:
            md.append(f"**{t['title']}**")
            md.append("")
            if t.get("text"):                  # a table's own explanation, above it
                md.append(t["text"])
                md.append("")
            md.append(t["markdown"])
            md.append("")
        for f in s["figures"]:
            p = Path(f["path"])
            md.append(f"![{f['caption']}]({p.name})")
            md.append("")
            md.append(f"*{f['caption']}*")
            md.append("")
    text = "\n".join(md)
    (folder / "report.md").write_text(text)
    (folder / "report.html").write_text(_html(text, folder))
    return {"results": results, "report": str(folder / "report.md")}


def _html(markdown: str, folder: Path) -> str:
    """A small Markdown-to-HTML rendering of the report (headings, paragraphs, tables,
    images embedded as base64, emphasis)."""
    out = ["<!doctype html><html><head><meta charset='utf-8'><title>rockflex — paper studies</title>",
           "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.45}"
           "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;"
           "text-align:left}img{max-width:100%}figcaption{font-style:italic}</style></head><body>"]
    lines = markdown.split("\n")
    i = 0

    def inline(s):
        s = html.escape(s)
        s = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)
        s = re.sub(r"\*(.+?)\*", r"<i>\1</i>", s)
        s = re.sub(r"`(.+?)`", r"<code>\1</code>", s)
        return s

    while i < len(lines):
        line = lines[i]
        if line.startswith("# "):
            out.append(f"<h1>{inline(line[2:])}</h1>")
        elif line.startswith("## "):
            out.append(f"<h2>{inline(line[3:])}</h2>")
        elif line.startswith("!["):
            m = re.match(r"!\[(.*)\]\((.*)\)", line)
            if m:
                data = base64.b64encode((folder / m.group(2)).read_bytes()).decode()
                out.append(f"<figure><img src='data:image/png;base64,{data}' alt='{html.escape(m.group(1))}'>"
                           f"</figure>")
        elif line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append([c.strip() for c in lines[i].strip("|").split("|")])
                i += 1
            out.append("<table>")
            for r_i, r in enumerate(rows):
                if r_i == 1 and all(set(c) <= set("-:") for c in r):
                    continue
                tag = "th" if r_i == 0 else "td"
                out.append("<tr>" + "".join(f"<{tag}>{inline(c)}</{tag}>" for c in r) + "</tr>")
            out.append("</table>")
            continue
        elif line.strip():
            out.append(f"<p>{inline(line)}</p>")
        i += 1
    out.append("</body></html>")
    return "\n".join(out)
