"""Overturning fragility: the smallest scale factor of each record that overturns a
rocking system, and lognormal fragility curves of overturning against PGA and Sa(T_1).

Pieces (each usable alone):

:func:`pseudo_acceleration`
    The 5 %-damped elastic pseudo-acceleration ``Sa(T) = ω² max|u|`` of a record: the
    SDOF ``ü + 2ζωu̇ + ω²u = −ü_g`` advanced exactly for a ground acceleration linear
    between samples (first-order hold, the same discretization as
    ``scipy.signal.lsim``), peaks over the record's samples, the record's duration only.
:func:`collapse_scale`
    For one record: a geometric ladder of scale factors (ratio ``ladder``, default 2)
    from a quarter of the rigid-body static uplift level ``g θ_ov / PGA`` up to the first
    factor that overturns, then bisection (geometric midpoints) to a relative width
    ``rtol`` (default 1e-3). It returns the smallest factor found that overturns. Rocking
    response is not monotonic in the scale factor (a record may overturn at s and not at
    s' > s); the ladder from below finds the first overturning rung, so a pocket of
    overturning narrower than one rung below it can be missed — make ``ladder`` smaller
    to look closer. A record that does not overturn up to ``max_scale`` (default 1000
    times the static uplift level) is *censored* at it.
:func:`fit_lognormal`
    ``P(overturn | IM = x) = Φ(ln(x/θ)/β)`` from the collapse intensities of the records:
    ``method="mle"`` (default; maximum likelihood, with right-censored records entering
    through the survival function) or ``"moments"`` (mean and sample standard deviation
    of ln IM, ``n − 1`` in the denominator; needs every record to overturn).
:func:`fragility` (one system) and :func:`fragility_sweep` (every system point of a sweep
specification with a ``fragility`` table) run the searches — chunked, resumable,
serial / local processes / Dask exactly as :func:`rockflex.sweep.run_sweep` — and return
an :class:`xarray.Dataset`: per record ``collapse_scale``, ``lower_scale`` (largest
factor found not to overturn), ``censored``, ``runs``, ``pga_collapse`` and
``sa_collapse`` [g]; per system point ``median_pga``, ``beta_pga``, ``median_sa``,
``beta_sa`` [g, 1] and ``n_censored``. Scale factors multiply the record *as given in the
record set* (times ``records.scale``).
"""
from __future__ import annotations

import csv
import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg
from numba import njit

from ..errors import InputError
from ..model.hybrid import HybridSystem
from ..constants import G
from ..io.records import Record
from ..model.sdof import SA_DAMPING, pseudo_acceleration
from ..simulate import run_hybrid

__all__ = ["SA_DAMPING", "pseudo_acceleration", "CollapseSearch", "collapse_scale", "LognormalFit",
           "fit_lognormal", "fragility", "fragility_sweep", "fragility_table", "plot_fragility",
           "plot_fragility_medians", "write_fragility_outputs"]


LADDER = 2.0
RTOL = 1e-3
START_FRACTION = 0.25
MAX_FRACTION = 1000.0
MIN_FRACTION = 1e-4


# =========================================================================== Sa(T)
# =========================================================================== collapse
@dataclass(frozen=True)
class CollapseSearch:
    """Result of :func:`collapse_scale`.

    scale : smallest factor found that overturns (censored: the largest factor tried,
        which did not overturn — a lower bound)
    lower : largest factor found below ``scale`` that does not overturn (0 if none)
    censored : no overturning up to ``max_scale``
    runs : analyses run
    """

    scale: float
    lower: float
    censored: bool
    runs: int


def collapse_scale(system, record: Record, *, model: str = "surrogate", modes: int | None = None,
                   ladder: float = LADDER, rtol: float = RTOL, start: float | None = None,
                   max_scale: float | None = None) -> CollapseSearch:
    """The smallest scale factor of ``record`` that overturns ``system`` (module docstring).

    Parameters
    ----------
    system : :class:`~rockflex.rocking.RockingSystem` or a prepared
        :class:`~rockflex.hybrid.HybridSystem` (then ``model``/``modes`` only label)
    record : ground motion [m/s²]
    model, modes : "surrogate" (``modes``, default 1) or "full"
    ladder : ratio of the geometric ladder (> 1)
    rtol : relative width at which bisection stops
    start : first factor (default ``0.25 g θ_ov / PGA``)
    max_scale : largest factor tried (default ``1000 g θ_ov / PGA``)
    """
    if isinstance(system, HybridSystem):
        hs = system
    else:
        from ..simulate import model_modes
        hs = HybridSystem(system, model_modes(system, model, modes))
    if not ladder > 1.0:
        raise InputError("ladder", f"must be > 1, got {ladder!r}")
    if not rtol > 0.0:
        raise InputError("rtol", f"must be > 0, got {rtol!r}")
    pga = record.pga
    if pga == 0.0:
        return CollapseSearch(math.inf, math.inf, True, 0)
    ref = G * hs.system.overturning_angle / pga
    s = START_FRACTION * ref if start is None else float(start)
    smax = MAX_FRACTION * ref if max_scale is None else float(max_scale)
    if not (s > 0 and smax > 0):
        raise InputError("start", "start and max_scale must be > 0")
    runs = 0

    def overturns(f: float) -> bool:
        nonlocal runs
        runs += 1
        return run_hybrid(hs, record.scaled(f), model=model, series=False, energy=False).overturned

    if overturns(s):
        hi = s
        while True:
            lo = hi / ladder
            if lo < MIN_FRACTION * ref:
                return CollapseSearch(hi, 0.0, False, runs)
            if not overturns(lo):
                break
            hi = lo
    else:
        lo = s
        while True:
            if lo >= smax:
                return CollapseSearch(lo, lo, True, runs)
            hi = min(lo * ladder, smax)
            if overturns(hi):
                break
            lo = hi
    while hi / lo - 1.0 > rtol:
        mid = math.sqrt(lo * hi)
        if overturns(mid):
            hi = mid
        else:
            lo = mid
    return CollapseSearch(hi, lo, False, runs)


# =========================================================================== fitting
@dataclass(frozen=True)
class LognormalFit:
    """``P(overturn | IM = x) = Φ(ln(x / median) / beta)``.

    median : θ [units of the IM];  beta : β (dispersion of ln IM);  n : records;
    n_censored : records that did not overturn;  method : "mle" | "moments"
    """

    median: float
    beta: float
    n: int
    n_censored: int
    method: str

    def cdf(self, x):
        """Probability of overturning at intensity ``x``."""
        from scipy.stats import norm
        x = np.asarray(x, dtype=float)
        with np.errstate(divide="ignore"):
            return norm.cdf(np.log(x / self.median) / self.beta)

    def ppf(self, p):
        """Intensity at which the probability of overturning is ``p``."""
        from scipy.stats import norm
        return self.median * np.exp(self.beta * norm.ppf(p))


def fit_lognormal(im, censored=None, method: str = "mle") -> LognormalFit:
    """Fit a lognormal fragility to collapse intensities.

    Parameters
    ----------
    im : (n,) intensity at which each record overturns (> 0); for a censored record the
        largest intensity it was run at without overturning
    censored : (n,) bool, or None (none censored)
    method : "mle" (maximum likelihood; censored records through the survival function)
        or "moments" (ln θ = mean ln IM, β = sample std of ln IM with n − 1; no censoring)

    Returns
    -------
    :class:`LognormalFit` (NaN median and β when fewer than two records overturn)
    """
    x = np.asarray(im, dtype=float).ravel()
    c = np.zeros(x.size, dtype=bool) if censored is None else np.asarray(censored, dtype=bool).ravel()
    if c.size != x.size:
        raise InputError("censored", f"has {c.size} entries for {x.size} intensities")
    if method not in ("mle", "moments"):
        raise InputError("method", f"must be 'mle' or 'moments', got {method!r}")
    if np.any(~np.isfinite(x[~c])) or np.any(x <= 0):
        raise InputError("im", "collapse intensities must be positive and finite")
    obs, cens = np.log(x[~c]), np.log(x[c])
    n, nc = int(x.size), int(c.sum())
    if obs.size < 2:
        return LognormalFit(math.nan, math.nan, n, nc, method)
    if method == "moments":
        if nc:
            raise InputError("method", "the method of moments needs every record to overturn "
                             f"({nc} did not); use method='mle'")
        return LognormalFit(float(np.exp(obs.mean())), float(obs.std(ddof=1)), n, nc, method)
    mu, beta = float(obs.mean()), float(obs.std(ddof=0))
    if nc and np.isfinite(cens).all():
        from scipy.optimize import minimize
        from scipy.stats import norm

        def nll(p):
            m, lb = p
            b = math.exp(lb)
            return -(norm.logpdf(obs, m, b).sum() + norm.logsf(cens, m, b).sum())

        res = minimize(nll, [mu, math.log(max(beta, 1e-3))], method="Nelder-Mead",
                       options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 4000})
        mu, beta = float(res.x[0]), float(math.exp(res.x[1]))
    return LognormalFit(float(math.exp(mu)), beta, n, nc, method)


# =========================================================================== drivers
def _system_dict(system) -> dict | str:
    from ..model.rocking import RockingSystem
    from ..io.systems import system_to_dict
    if isinstance(system, RockingSystem):
        return system_to_dict(system)
    if isinstance(system, (dict, str)):
        return system
    raise InputError("system", "must be a RockingSystem, a system dictionary or a preset name")


def fragility(system, records, *, model: str = "surrogate", modes: int | None = None, method: str = "mle",
              out=None, workers=None, scheduler=None, client=None, progress=False, ladder: float = LADDER,
              rtol: float = RTOL, start: float | None = None, max_scale: float | None = None):
    """Overturning fragility of one system over a record set.

    Parameters
    ----------
    system : :class:`~rockflex.rocking.RockingSystem`, a system dictionary or a preset name
    records : list of :class:`~rockflex.records.Record`, a suite name ("far-field"), or a
        ``records`` table of a sweep specification
    model, modes : as :func:`rockflex.simulate`; method : "mle" or "moments"
    out, workers, scheduler, client, progress : as :func:`rockflex.sweep.run_sweep`
    ladder, rtol, start, max_scale : as :func:`collapse_scale` (start and max_scale are
        absolute factors here, applied to every record)

    Returns
    -------
    xarray.Dataset with dim ``record`` (module docstring)
    """
    from .sweep import spec_from_dict
    opts = {"ladder": ladder, "rtol": rtol, "method": method}
    if start is not None:
        opts["start"] = start
    if max_scale is not None:
        opts["max_scale"] = max_scale
    spec = spec_from_dict({"system": _system_dict(system), "records": records,
                           "model": {"kind": model} if model == "full" else {"kind": model, "modes": modes or 1},
                           "fragility": opts})
    return fragility_sweep(spec, out=out, workers=workers, scheduler=scheduler, client=client, progress=progress)


def fragility_sweep(spec, *, out=None, workers=None, scheduler=None, client=None, progress=False, _info=False):
    """Overturning searches at every system point of a sweep specification (its
    ``fragility`` table gives the options; the ``scale`` axis is not used), chunked into
    ``out/fragility-chunks/`` and resumable. With ``method = "moments"``, system points
    with censored records are fitted by maximum likelihood. Returns an :class:`xarray.Dataset` (module
    docstring), and the run information too when ``_info``."""
    import xarray as xr
    from .sweep import (_ATTRS, _make_plan, _sa_grid, _version, execute, load_spec, spec_from_dict,
                        system_coordinates, SweepSpec)

    if isinstance(spec, (str, Path)):
        spec = load_spec(spec)
    elif isinstance(spec, dict):
        spec = spec_from_dict(spec)
    if not isinstance(spec, SweepSpec):
        raise InputError("spec", "must be a SweepSpec, a file path or a dictionary")
    if spec.pulse is not None:
        raise InputError("fragility", "needs recorded ground motions, not pulses")
    opts = dict(spec.fragility or {})
    method = opts.get("method", "mle")
    plan = _make_plan(spec, "collapse")
    folder = None if out is None else Path(out) / "fragility-chunks"
    flat, info = execute(plan, spec.records, folder=folder, workers=workers, scheduler=scheduler, client=client,
                         progress=progress, description="fragility")
    dims = tuple(a[0] for a in spec.axes) + ("record",)
    shape = plan.shape
    coords = {a[0]: list(a[2]) for a in spec.axes}
    coords["record"] = list(spec.record_names)
    sc = system_coordinates(spec)
    sys_dims = dims[:-1]
    for k, v in sc.items():
        coords[k] = (sys_dims, v)
    pga = np.array([r.pga * spec.record_scale / G for r in spec.records])
    sa = _sa_grid(spec, sc["T1"], SA_DAMPING, pseudo_acceleration)
    coords["pga"] = ("record", pga)
    coords["sa_t1"] = (dims, sa)
    data = {k: (dims, v.reshape(shape)) for k, v in flat.items()}
    ds = xr.Dataset(data, coords=coords)
    ds["pga_collapse"] = ds["collapse_scale"] * ds["pga"]
    ds["sa_collapse"] = ds["collapse_scale"] * ds["sa_t1"]
    sys_shape = shape[:-1]
    fits = {k: np.full(sys_shape, np.nan) for k in ("median_pga", "beta_pga", "median_sa", "beta_sa")}
    ncens = np.zeros(sys_shape, dtype=np.int32)
    for idx in np.ndindex(*sys_shape):
        cens = ds["censored"].values[idx]
        ncens[idx] = int(cens.sum())
        for im, name in (("pga_collapse", "pga"), ("sa_collapse", "sa")):
            # the method of moments cannot take censored records: those points are fitted by MLE
            f = fit_lognormal(ds[im].values[idx], cens, method=method if not cens.any() else "mle")
            fits[f"median_{name}"][idx], fits[f"beta_{name}"][idx] = f.median, f.beta
    for k, v in fits.items():
        ds[k] = (sys_dims, v)
    ds["n_censored"] = (sys_dims, ncens)
    attrs = dict(_ATTRS)
    attrs.update({
        "collapse_scale": ("smallest scale factor found that overturns (censored: largest tried)", "1"),
        "lower_scale": ("largest scale factor found below collapse_scale that does not overturn", "1"),
        "censored": ("no overturning up to max_scale", "1"), "runs": ("analyses run by the search", "1"),
        "pga_collapse": ("PGA at overturning", "g"), "sa_collapse": ("Sa(T_1, 5 %) at overturning", "g"),
        "median_pga": ("lognormal fragility median, PGA", "g"), "beta_pga": ("lognormal dispersion β, PGA", "1"),
        "median_sa": ("lognormal fragility median, Sa(T_1)", "g"), "beta_sa": ("lognormal dispersion β, Sa(T_1)", "1"),
        "n_censored": ("records that did not overturn up to max_scale", "1"),
    })
    for k in ds.variables:
        if k in attrs:
            ds[k].attrs = {"long_name": attrs[k][0], "units": attrs[k][1]}
    import json
    ds.attrs = {"title": "rockflex overturning fragility", "sweep_id": plan.sweep_id, "model": spec.model,
                "modes": "all" if spec.modes is None else spec.modes, "method": method,
                "rockflex_version": _version(), "spec": json.dumps(spec.document, default=str),
                "conventions": "scale factors multiply the records as given (times records.scale); IMs in g"}
    return (ds, info) if _info else ds


# =========================================================================== outputs
def fragility_table(ds) -> list[dict]:
    """One row per system point: its swept values, T1, median_pga, beta_pga,
    median_sa, beta_sa (g), n_censored, records."""
    sys_dims = [d for d in ds["median_pga"].dims]
    rows = []
    for idx in np.ndindex(*[ds.sizes[d] for d in sys_dims]):
        sel = {d: i for d, i in zip(sys_dims, idx)}
        row = {d: _py(ds[d].values[i]) for d, i in sel.items()}
        p = ds.isel(sel)
        row.update(T1=float(p["T1"]), median_pga=float(p["median_pga"]), beta_pga=float(p["beta_pga"]),
                   median_sa=float(p["median_sa"]), beta_sa=float(p["beta_sa"]),
                   n_censored=int(p["n_censored"]), records=int(ds.sizes["record"]))
        rows.append(row)
    return rows


def _py(v):
    return v.item() if isinstance(v, np.generic) else v


def _write_csv(path: Path, rows: list[dict]):
    from ..io.output import atomic_path
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            for r in rows:
                w.writerow({k: (f"{v:.8g}" if isinstance(v, float) else v) for k, v in r.items()})


def plot_fragility(ds, path, select=None):
    """Empirical fraction of records overturned against PGA and Sa(T_1) at overturning
    (one dot per record; censored records count in the denominator only) and the fitted
    lognormal curves, at one system point (``select``: {dim: value}; default the first)."""
    from matplotlib.figure import Figure
    from ..io.output import atomic_path, check_plot_path

    path = check_plot_path(path)
    sys_dims = list(ds["median_pga"].dims)
    sel = {d: ds[d].values[0] for d in sys_dims}
    sel.update(select or {})
    p = ds.sel(sel) if sel else ds
    fig = Figure(figsize=(9, 3.6), constrained_layout=True)
    axes = fig.subplots(1, 2)
    cens = p["censored"].values
    n = cens.size
    for ax, im, name, label in ((axes[0], "pga_collapse", "pga", "PGA [g]"),
                                (axes[1], "sa_collapse", "sa", "Sa(T₁, 5 %) [g]")):
        x = np.sort(p[im].values[~cens])
        frac = np.arange(1, x.size + 1) / n
        ax.plot(x, frac, "o", ms=3.5, color="C0", label="records (collapse intensity)")
        med, beta = float(p[f"median_{name}"]), float(p[f"beta_{name}"])
        if np.isfinite(med) and np.isfinite(beta) and beta > 0:
            fit = LognormalFit(med, beta, n, int(cens.sum()), ds.attrs.get("method", "mle"))
            grid = np.geomspace(max(x.min() / 3, 1e-6), x.max() * 3, 300) if x.size else np.geomspace(0.01, 10, 300)
            ax.plot(grid, fit.cdf(grid), color="C3", lw=1.5, label=f"lognormal θ = {med:.3g} g, β = {beta:.3f}")
        ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="upper left")
    axes[0].set_ylabel("P(overturning)")
    where = ", ".join(f"{k} = {_py(v):g}" for k, v in sel.items())
    fig.suptitle(f"overturning fragility, {ds.attrs.get('model', '')} model, {n} records"
                 + (f" ({int(cens.sum())} censored)" if cens.any() else "") + (f"; {where}" if where else ""),
                 fontsize=9)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format=path.suffix[1:].lower())
    return path


def plot_fragility_medians(ds, path, select=None):
    """Fragility medians (PGA and Sa(T_1)) and β against T_1, one curve per aspect
    ratio (a sweep with a ``period`` axis)."""
    import matplotlib
    from matplotlib.figure import Figure
    from ..io.output import atomic_path, check_plot_path

    path = check_plot_path(path)
    if "period" not in ds.dims:
        raise InputError("plot", "the fragility sweep has no period axis")
    hue = "aspect_ratio" if "aspect_ratio" in ds.dims else None
    sel = {d: ds[d].values[0] for d in ds["median_pga"].dims if d not in ("period", hue)}
    sel.update(select or {})
    p = ds.sel(sel) if sel else ds
    fig = Figure(figsize=(9, 6), constrained_layout=True)
    axes = fig.subplots(2, 2, sharex=True)
    hues = list(p[hue].values) if hue else [None]
    cmap = matplotlib.colormaps["viridis"]
    for i, h in enumerate(hues):
        q = p if h is None else p.sel({hue: h})
        c = cmap(i / max(1, len(hues) - 1) * 0.9)
        lab = None if h is None else f"aspect ratio {h:g}"
        for col, name in enumerate(("pga", "sa")):
            axes[0, col].plot(q["T1"], q[f"median_{name}"], color=c, lw=1.4, label=lab)
            axes[1, col].plot(q["T1"], q[f"beta_{name}"], color=c, lw=1.4)
    axes[0, 0].set_ylabel("median PGA at overturning [g]")
    axes[0, 1].set_ylabel("median Sa(T₁) at overturning [g]")
    for ax in axes[1]:
        ax.set_ylabel("β")
        ax.set_xlabel("T₁ [s]")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    if hue:
        axes[0, 0].legend(fontsize=7)
    where = ", ".join(f"{k} = {_py(v):g}" for k, v in sel.items())
    fig.suptitle(f"overturning fragility, {ds.attrs.get('model', '')} model" + (f"; {where}" if where else ""),
                 fontsize=9)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format=path.suffix[1:].lower())
    return path


def write_fragility_outputs(ds, out_dir, figures: bool = True) -> list[Path]:
    """``fragility.nc``, ``fragility.csv`` (one row per system point),
    ``fragility-records.csv`` (one row per system point and record) and the figures
    ``fragility.png`` (the first system point) and, with a period axis,
    ``fragility-medians.png``."""
    from ..io.output import atomic_path
    out = Path(out_dir)
    files = [out / "fragility.nc", out / "fragility.csv", out / "fragility-records.csv"]
    with atomic_path(files[0]) as tmp:
        ds.to_netcdf(tmp)
    _write_csv(files[1], fragility_table(ds))
    rows = []
    dims = list(ds["collapse_scale"].dims)
    for idx in np.ndindex(*[ds.sizes[d] for d in dims]):
        p = ds.isel(dict(zip(dims, idx)))
        row = {d: _py(ds[d].values[i]) for d, i in zip(dims, idx)}
        row.update(collapse_scale=float(p["collapse_scale"]), censored=bool(p["censored"]),
                   pga_collapse=float(p["pga_collapse"]), sa_collapse=float(p["sa_collapse"]), runs=int(p["runs"]))
        rows.append(row)
    _write_csv(files[2], rows)
    if not figures:
        return files
    files.append(plot_fragility(ds, out / "fragility.png"))
    if "period" in ds.dims and ds.sizes["period"] > 1:
        files.append(plot_fragility_medians(ds, out / "fragility-medians.png"))
    return files
