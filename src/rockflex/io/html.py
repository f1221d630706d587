"""A small, dependency-free HTML report: a page of headings, paragraphs, tables and
figures embedded as base64 (one self-contained file, as ``rockflex paper`` writes its
``report.html``). Text is escaped; a table cell may carry a class (``ok``, ``fail``)."""
from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import Sequence

__all__ = ["STYLE", "Report"]

STYLE = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.45;padding:0 1em}"
         "table{border-collapse:collapse;margin:1em 0;font-size:90%}"
         "td,th{border:1px solid #bbb;padding:3px 8px;text-align:left}"
         "td.num{text-align:right;font-variant-numeric:tabular-nums}"
         ".ok{background:#dff0d8}.fail{background:#f2dede}"
         "img{max-width:100%}figcaption{font-style:italic;font-size:90%}"
         ".verdict{font-size:130%;font-weight:bold;padding:.4em .8em;display:inline-block}")


class Report:
    """Build a page block by block; :meth:`html` returns it."""

    def __init__(self, title: str):
        self.title = title
        self.blocks: list[str] = [f"<h1>{html.escape(title)}</h1>"]

    def heading(self, text: str, level: int = 2):
        self.blocks.append(f"<h{level}>{html.escape(text)}</h{level}>")

    def paragraph(self, text: str, cls: str | None = None):
        attr = f" class='{cls}'" if cls else ""
        self.blocks.append(f"<p{attr}>{html.escape(text)}</p>")

    def bullets(self, items: Sequence[str]):
        if items:
            self.blocks.append("<ul>" + "".join(f"<li>{html.escape(i)}</li>" for i in items) + "</ul>")

    def table(self, header: Sequence[str], rows: Sequence[Sequence], classes=None):
        """``rows`` of values (str, numbers: right-aligned); ``classes``: per row, a class
        for the whole row, or None."""
        out = ["<table><tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr>"]
        for i, row in enumerate(rows):
            cls = classes[i] if classes is not None else None
            tr = f"<tr class='{cls}'>" if cls else "<tr>"
            cells = []
            for v in row:
                num = isinstance(v, (int, float)) and not isinstance(v, bool)
                text = _fmt(v)
                cells.append(f"<td class='num'>{text}</td>" if num else f"<td>{text}</td>")
            out.append(tr + "".join(cells) + "</tr>")
        out.append("</table>")
        self.blocks.append("\n".join(out))

    def figure(self, path, caption: str = ""):
        """Embed a PNG file (base64), with its caption."""
        data = base64.b64encode(Path(path).read_bytes()).decode()
        cap = f"<figcaption>{html.escape(caption)}</figcaption>" if caption else ""
        self.blocks.append(f"<figure><img src='data:image/png;base64,{data}' "
                           f"alt='{html.escape(caption or Path(path).name)}'>{cap}</figure>")

    def html(self) -> str:
        return ("<!doctype html><html><head><meta charset='utf-8'>"
                f"<title>{html.escape(self.title)}</title><style>{STYLE}</style></head><body>\n"
                + "\n".join(self.blocks) + "\n</body></html>\n")


def _fmt(v) -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return html.escape(f"{v:.4g}")
    return html.escape(str(v))
