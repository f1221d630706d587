"""Tables to files: an Excel workbook of named sheets (openpyxl, imported where used) and
CSV files. A table is ``(header, rows)``: a list of column names and a list of rows of
str, int, float, bool or None. Numbers are written as numbers: in CSV by ``repr`` (a
float read back is the float written), in the workbook with openpyxl's 16 significant
digits ("%.16g": within 5e-16 relative). Files are written atomically (:func:`atomic_path`)."""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from ..errors import InputError
from .output import atomic_path

__all__ = ["Table", "cell", "write_workbook", "write_csv", "read_workbook"]

Table = tuple[Sequence[str], Sequence[Sequence]]
"""``(header, rows)``."""

MAX_SHEET_NAME = 31
"""Excel's limit on a sheet name."""


def cell(value):
    """A value as a cell: numpy scalars as Python numbers, non-finite floats and None as
    empty, lists joined by "; "."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (list, tuple)):
        return "; ".join(str(cell(v)) for v in value)
    if isinstance(value, dict):
        return "; ".join(f"{k}={cell(v)}" for k, v in value.items())
    return value


def write_workbook(path, sheets: Mapping[str, Table]) -> Path:
    """Write ``{sheet name: (header, rows)}`` to an ``.xlsx`` workbook, one sheet each, in
    order; the header row bold and frozen. Returns the path."""
    try:
        from openpyxl import Workbook
        from openpyxl.styles import Font
    except ImportError as exc:                 # pragma: no cover - dependency
        raise InputError("out", "writing .xlsx needs openpyxl (pip install openpyxl)") from exc
    path = Path(path)
    wb = Workbook()
    wb.remove(wb.active)
    for name, (header, rows) in sheets.items():
        if not name or len(name) > MAX_SHEET_NAME or any(c in name for c in "[]:*?/\\"):
            raise InputError("sheet", f"not a valid sheet name: {name!r}")
        ws = wb.create_sheet(name)
        ws.append([str(h) for h in header])
        for c in ws[1]:
            c.font = Font(bold=True)
        for row in rows:
            ws.append([cell(v) for v in row])
        ws.freeze_panes = "A2"
        for i, h in enumerate(header):
            width = max([len(str(h))] + [len(str(cell(r[i]))) for r in rows[:200] if i < len(r)])
            ws.column_dimensions[ws.cell(1, i + 1).column_letter].width = min(40, max(8, width + 2))
    with atomic_path(path) as tmp:
        wb.save(tmp)
    return path


def read_workbook(path) -> dict[str, Table]:
    """The sheets of a workbook as ``{name: (header, rows)}`` (the inverse of
    :func:`write_workbook`, empty cells as None)."""
    from openpyxl import load_workbook

    wb = load_workbook(path, read_only=True, data_only=True)
    out = {}
    for ws in wb.worksheets:
        rows = [list(r) for r in ws.iter_rows(values_only=True)]
        out[ws.title] = (rows[0] if rows else [], rows[1:])
    wb.close()
    return out


def _csv_value(value):
    v = cell(value)
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return v


def write_csv(path, table: Table) -> Path:
    """Write ``(header, rows)`` as CSV (floats by ``repr``: they read back exactly; None
    and non-finite as empty). Returns the path."""
    path = Path(path)
    header, rows = table
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            for row in rows:
                w.writerow([_csv_value(v) for v in row])
    return path
