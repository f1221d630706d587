"""Overturning fragility: the overturning scale of every record at every system point of a
sweep specification (chunked, resumable, on any executor, as the spectra), lognormal
fits against PGA and Sa(T_1) per system point, and the tables and files that report them.
docs/sweeps.md is the user's guide."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from ..constants import G
from ..errors import InputError
from ..io.output import atomic_path
from ..model.sdof import SA_DAMPING, pseudo_acceleration
from ..version import __version__
from .collapse import LADDER, RTOL, CollapseSearch, collapse_scale
from .lognormal import LognormalFit, fit_lognormal
from .plan import Plan, make_plan
from .runner import execute
from .spec import SweepSpec, load_spec, spec_from_dict
from .spectra import VARIABLE_ATTRS, sa_grid, set_attrs, system_coordinates
from .store import write_netcdf

__all__ = ["SA_DAMPING", "pseudo_acceleration", "CollapseSearch", "collapse_scale", "LognormalFit",
           "fit_lognormal", "FRAGILITY_ATTRS", "fragility", "fragility_sweep", "run_fragility",
           "fragility_dataset", "fragility_table", "fragility_records_table", "write_csv",
           "write_fragility_outputs"]

FRAGILITY_ATTRS = dict(VARIABLE_ATTRS, **{
    "collapse_scale": ("smallest scale factor found that overturns (censored: largest tried)", "1"),
    "lower_scale": ("largest scale factor found below collapse_scale that does not overturn", "1"),
    "censored": ("no overturning up to max_scale", "1"), "runs": ("analyses run by the search", "1"),
    "pga_collapse": ("PGA at overturning", "g"), "sa_collapse": ("Sa(T_1, 5 %) at overturning", "g"),
    "median_pga": ("lognormal fragility median, PGA", "g"), "beta_pga": ("lognormal dispersion β, PGA", "1"),
    "median_sa": ("lognormal fragility median, Sa(T_1)", "g"),
    "beta_sa": ("lognormal dispersion β, Sa(T_1)", "1"),
    "n_censored": ("records that did not overturn up to max_scale", "1"),
    "lifted_off": ("a contact lifted off in the run at collapse_scale (flagged, not excluded from the fits)",
                   "1"),
    "n_lifted_off": ("records whose run at collapse_scale lifted off (counted in the fits)", "1"),
})
"""(long name, units) of every variable and coordinate of the fragility datasets."""

_FITS = (("pga_collapse", "pga"), ("sa_collapse", "sa"))


def fragility(system, records, *, model: str = "surrogate", modes: int | None = None, method: str = "mle",
              out=None, workers=None, scheduler=None, client=None, executor=None, progress=False,
              ladder: float = LADDER, rtol: float = RTOL, start: float | None = None,
              max_scale: float | None = None, overturning: str = "free-motion"):
    """Overturning fragility of one system over a record set.

    Parameters
    ----------
    system : :class:`~rockflex.model.rocking.RockingSystem`, a system dictionary or a preset name
    records : list of :class:`~rockflex.io.records.Record`, a suite name ("far-field"), or
        a ``records`` table of a sweep specification
    model, modes, overturning : as :func:`rockflex.simulate`; method : "mle" or "moments"
    out, workers, scheduler, client, executor, progress : as
        :func:`~rockflex.studies.spectra.run_sweep`
    ladder, rtol, start, max_scale : as :func:`~rockflex.studies.collapse.collapse_scale`
        (start and max_scale are absolute factors here, applied to every record)

    Returns
    -------
    xarray.Dataset with dim ``record`` (docs/sweeps.md)
    """
    opts = {"ladder": ladder, "rtol": rtol, "method": method}
    if start is not None:
        opts["start"] = start
    if max_scale is not None:
        opts["max_scale"] = max_scale
    kind = {"kind": model} if model == "full" else {"kind": model, "modes": modes or 1}
    kind["overturning"] = overturning
    spec = spec_from_dict({"system": _system_dict(system), "records": records, "model": kind,
                           "fragility": opts})
    return fragility_sweep(spec, out=out, workers=workers, scheduler=scheduler, client=client,
                           executor=executor, progress=progress)


def _system_dict(system) -> dict | str:
    from ..io.systems import system_to_dict
    from ..model.rocking import RockingSystem
    if isinstance(system, RockingSystem):
        return system_to_dict(system)
    if isinstance(system, (dict, str)):
        return system
    raise InputError("system", "must be a RockingSystem, a system dictionary or a preset name")


def fragility_sweep(spec, *, out=None, workers=None, scheduler=None, client=None, executor=None,
                    progress=False):
    """Overturning searches at every system point of a sweep specification (its
    ``fragility`` table gives the options; the ``scale`` axis is not used), chunked into
    ``out/fragility-chunks/`` and resumable. With ``method = "moments"``, system points
    with censored records are fitted by maximum likelihood. Returns an
    :class:`xarray.Dataset` (dims: the system axes and ``record``; docs/sweeps.md)."""
    ds, _ = run_fragility(spec, out=out, workers=workers, scheduler=scheduler, client=client,
                          executor=executor, progress=progress)
    return ds


def run_fragility(spec, *, out=None, workers=None, scheduler=None, client=None, executor=None,
                  progress=False):
    """:func:`fragility_sweep`, also returning the run information of
    :func:`~rockflex.studies.runner.execute`: ``(dataset, info)``."""
    if isinstance(spec, (str, Path)):
        spec = load_spec(spec)
    elif isinstance(spec, dict):
        spec = spec_from_dict(spec)
    if not isinstance(spec, SweepSpec):
        raise InputError("spec", "must be a SweepSpec, a file path or a dictionary")
    if spec.pulse is not None:
        raise InputError("fragility", "needs recorded ground motions, not pulses")
    plan = make_plan(spec, "collapse")
    folder = None if out is None else Path(out) / "fragility-chunks"
    flat, info = execute(plan, spec.records, folder=folder, executor=executor, workers=workers,
                         scheduler=scheduler, client=client, progress=progress, description="fragility")
    return fragility_dataset(spec, plan, flat), info


def fragility_dataset(spec: SweepSpec, plan: Plan, flat: dict):
    """The fragility dataset from the flat search results of a ``collapse`` plan: per
    record the searches, ``pga_collapse`` and ``sa_collapse`` [g]; per system point the
    lognormal fits ``median_pga``, ``beta_pga``, ``median_sa``, ``beta_sa`` and ``n_censored``."""
    import xarray as xr

    method = dict(spec.fragility or {}).get("method", "mle")
    dims = tuple(a[0] for a in spec.axes) + ("record",)
    sys_dims = dims[:-1]
    coords = {a[0]: list(a[2]) for a in spec.axes}
    coords["record"] = list(spec.record_names)
    sc = system_coordinates(spec)
    for k, v in sc.items():
        coords[k] = (sys_dims, v)
    coords["pga"] = ("record", np.array([r.pga * spec.record_scale / G for r in spec.records]))
    coords["sa_t1"] = (dims, sa_grid(spec, sc["T1"]))
    ds = xr.Dataset({k: (dims, v.reshape(plan.shape)) for k, v in flat.items()}, coords=coords)
    ds["pga_collapse"] = ds["collapse_scale"] * ds["pga"]
    ds["sa_collapse"] = ds["collapse_scale"] * ds["sa_t1"]
    fits, ncens = _fit_points(ds, plan.shape[:-1], method)
    for k, v in fits.items():
        ds[k] = (sys_dims, v)
    ds["n_censored"] = (sys_dims, ncens)
    ds["n_lifted_off"] = ds["lifted_off"].sum("record").astype(np.int32)
    set_attrs(ds, FRAGILITY_ATTRS)
    ds.attrs = {"title": "rockflex overturning fragility", "sweep_id": plan.sweep_id, "model": spec.model,
                "overturning": spec.overturning,
                "modes": "all" if spec.modes is None else spec.modes, "method": method,
                "rockflex_version": __version__, "spec": json.dumps(spec.document, default=str),
                "conventions": "scale factors multiply the records as given (times records.scale); IMs in g"}
    return ds


def _fit_points(ds, sys_shape: tuple, method: str):
    """Lognormal fits at every system point: ({median_pga, beta_pga, median_sa, beta_sa}:
    arrays over the system axes, censored records per point)."""
    fits = {k: np.full(sys_shape, np.nan) for k in ("median_pga", "beta_pga", "median_sa", "beta_sa")}
    ncens = np.zeros(sys_shape, dtype=np.int32)
    for idx in np.ndindex(*sys_shape):
        cens = ds["censored"].values[idx]
        ncens[idx] = int(cens.sum())
        for im, name in _FITS:
            # the method of moments cannot take censored records: those points are fitted by MLE
            f = fit_lognormal(ds[im].values[idx], cens, method=method if not cens.any() else "mle")
            fits[f"median_{name}"][idx], fits[f"beta_{name}"][idx] = f.median, f.beta
    return fits, ncens


# ---- tables and files -------------------------------------------------------------------

def fragility_table(ds) -> list[dict]:
    """One row per system point: its swept values, T1, median_pga, beta_pga,
    median_sa, beta_sa (g), n_censored, records."""
    sys_dims = list(ds["median_pga"].dims)
    rows = []
    for idx in np.ndindex(*[ds.sizes[d] for d in sys_dims]):
        sel = dict(zip(sys_dims, idx))
        row = {d: _py(ds[d].values[i]) for d, i in sel.items()}
        p = ds.isel(sel)
        row.update(T1=float(p["T1"]), median_pga=float(p["median_pga"]), beta_pga=float(p["beta_pga"]),
                   median_sa=float(p["median_sa"]), beta_sa=float(p["beta_sa"]),
                   n_censored=int(p["n_censored"]), records=int(ds.sizes["record"]))
        rows.append(row)
    return rows


def fragility_records_table(ds) -> list[dict]:
    """One row per system point and record: its swept values and record, collapse_scale,
    censored, pga_collapse, sa_collapse (g), runs."""
    rows = []
    dims = list(ds["collapse_scale"].dims)
    for idx in np.ndindex(*[ds.sizes[d] for d in dims]):
        p = ds.isel(dict(zip(dims, idx)))
        row = {d: _py(ds[d].values[i]) for d, i in zip(dims, idx)}
        row.update(collapse_scale=float(p["collapse_scale"]), censored=bool(p["censored"]),
                   pga_collapse=float(p["pga_collapse"]), sa_collapse=float(p["sa_collapse"]),
                   runs=int(p["runs"]))
        rows.append(row)
    return rows


def _py(v):
    return v.item() if isinstance(v, np.generic) else v


def write_csv(path, rows: list[dict]) -> Path:
    """Write rows (dicts with the same keys) as CSV, atomically; floats with 8 digits."""
    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            for r in rows:
                w.writerow({k: (f"{v:.8g}" if isinstance(v, float) else v) for k, v in r.items()})
    return path


def write_fragility_outputs(ds, out_dir, figures: bool = True) -> list[Path]:
    """``fragility.nc``, ``fragility.csv`` (one row per system point),
    ``fragility-records.csv`` (one row per system point and record) and the figures
    ``fragility.png`` (the first system point) and, with a period axis,
    ``fragility-medians.png``. Returns the paths."""
    out = Path(out_dir)
    files = [write_netcdf(ds, out / "fragility.nc"), write_csv(out / "fragility.csv", fragility_table(ds)),
             write_csv(out / "fragility-records.csv", fragility_records_table(ds))]
    if figures:
        from ..plotting.fragility import write_fragility_figures
        files += write_fragility_figures(ds, out)
    return files
