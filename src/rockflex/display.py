"""Short HTML tables for notebooks: the ``_repr_html_`` of rockflex's results.

Jupyter shows an object by its ``_repr_html_`` when it has one; the results of rockflex
(:class:`~rockflex.simulate.Response`, :class:`~rockflex.model.uplifted.UpliftedModes`,
:class:`~rockflex.studies.assessment.Assessment`) build theirs with :func:`html_table`.
Text is escaped; numbers are shown to four significant digits.
"""
from __future__ import annotations

import html
from typing import Sequence

__all__ = ["html_table", "cell"]

STYLE = "border-collapse:collapse;font-size:90%"
CELL = "border:1px solid #ccc;padding:2px 8px"


def cell(value) -> str:
    """The text of one cell: a float to 4 significant digits, None as "—", else ``str``."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def html_table(rows: Sequence[Sequence], *, header: Sequence[str] | None = None,
               caption: str | None = None) -> str:
    """An HTML ``<table>`` of ``rows`` (each a sequence of cells, see :func:`cell`),
    with an optional header row and caption."""
    parts = [f"<table style='{STYLE}'>"]
    if caption:
        parts.append(f"<caption style='text-align:left;font-weight:bold'>{html.escape(caption)}</caption>")
    if header:
        parts.append("<tr>" + "".join(f"<th style='{CELL}'>{html.escape(str(h))}</th>" for h in header)
                     + "</tr>")
    for row in rows:
        parts.append("<tr>" + "".join(f"<td style='{CELL}'>{html.escape(cell(v))}</td>" for v in row)
                     + "</tr>")
    parts.append("</table>")
    return "".join(parts)
