"""The tables a study writes, as CSV with an Excel workbook beside it: the spectrum
summary (statistics across records, one row per system point) and the overturning
fragility fits (one sheet per table). The values are those of ``summary.nc`` and
``fragility.nc``; these files are for reading in a spreadsheet."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.workbook import Table, write_csv, write_workbook
from .fragility import fragility_records_table, fragility_table
from .spectra import QUANTILES

__all__ = ["summary_table", "write_summary_tables", "rows_table", "write_fragility_workbook"]

QUANTILE_NAMES = {0.16: "p16", 0.5: "median", 0.84: "p84"}
"""Column suffixes of the quantiles across records."""


def _py(v):
    return v.item() if isinstance(v, np.generic) else v


def summary_table(summary) -> Table:
    """``(header, rows)`` of a spectrum summary (:func:`~rockflex.studies.spectra.summarize`):
    one row per system point (every dimension but ``quantile``), its swept values and
    system coordinates (T1, ...), then ``<variable>_p16``, ``_median``, ``_p84`` for every
    response variable, ``overturned_fraction``, ``uplifted_fraction`` and ``records``."""
    dims = [d for d in summary.dims if d != "quantile"]
    coords = [k for k, c in summary.coords.items()
              if k not in summary.dims and c.ndim >= 1 and set(c.dims) <= set(dims)]
    quantiled = [k for k, v in summary.data_vars.items() if "quantile" in v.dims]
    plain = [k for k, v in summary.data_vars.items() if "quantile" not in v.dims]
    header = list(dims) + coords
    for k in quantiled:
        header += [f"{k}_{QUANTILE_NAMES[q]}" for q in QUANTILES]
    header += plain + ["records"]
    records = int(summary.coords["records"]) if "records" in summary.coords else None
    rows = []
    for idx in np.ndindex(*[summary.sizes[d] for d in dims]):
        p = summary.isel(dict(zip(dims, idx)))
        row = [_py(summary[d].values[i]) for d, i in zip(dims, idx)]
        row += [_py(p[c].values[()]) for c in coords]
        for k in quantiled:
            row += [float(p[k].sel(quantile=q)) for q in QUANTILES]
        row += [float(p[k]) for k in plain]
        rows.append(row + [records])
    return header, rows


def write_summary_tables(summary, out_dir) -> list[Path]:
    """``summary.csv`` and ``summary.xlsx`` (sheet ``summary``) in ``out_dir``: the
    :func:`summary_table`. Returns the paths."""
    out = Path(out_dir)
    table = summary_table(summary)
    return [write_csv(out / "summary.csv", table), write_workbook(out / "summary.xlsx", {"summary": table})]


def rows_table(rows: list[dict]) -> Table:
    """``(header, rows)`` of a list of dicts with the same keys."""
    header = list(rows[0]) if rows else []
    return header, [[r[k] for k in header] for r in rows]


def write_fragility_workbook(ds, out_dir) -> Path:
    """``fragility.xlsx`` in ``out_dir``: sheet ``fits`` (one row per system point, as
    ``fragility.csv``) and sheet ``records`` (one row per system point and record, as
    ``fragility-records.csv``). Returns the path."""
    sheets = {"fits": rows_table(fragility_table(ds)), "records": rows_table(fragility_records_table(ds))}
    return write_workbook(Path(out_dir) / "fragility.xlsx", sheets)
