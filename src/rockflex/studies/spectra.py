"""Response spectra of rocking systems over a grid of systems and records: run a sweep
specification, assemble the labeled results (an :class:`xarray.Dataset`), and summarize
them across records. docs/sweeps.md is the user's guide."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..constants import G
from ..model.sdof import SA_DAMPING, pseudo_acceleration
from ..version import __version__
from .plan import Plan, make_plan
from .runner import execute
from .spec import SweepSpec, as_spec, build_system

__all__ = ["RESPONSE_VARIABLES", "QUANTILES", "VARIABLE_ATTRS", "run_sweep", "run_spectrum", "assemble",
           "system_coordinates", "sa_grid", "summarize", "set_attrs"]

RESPONSE_VARIABLES = ("theta_max", "theta_ratio", "roof_displacement_max", "roof_drift_ratio",
                      "base_shear_max", "base_shear_coefficient")
"""The continuous response variables (summarised by quantiles across records)."""

QUANTILES = (0.16, 0.5, 0.84)
"""Quantiles of :func:`summarize` (dim ``quantile``)."""

VARIABLE_ATTRS = {
    "theta_max": ("peak rocking angle |θ|", "rad"),
    "theta_ratio": ("θ_max / θ_ov", "1"),
    "roof_displacement_max": ("peak roof displacement |u_N| relative to the base", "m"),
    "roof_drift_ratio": ("peak roof displacement / roof height", "1"),
    "base_shear_max": ("peak elastic base shear |V_b|", "N"),
    "base_shear_coefficient": ("peak base shear / superstructure weight", "1"),
    "overturned": ("the run overturned (|θ| reached θ_ov)", "1"),
    "overturning_time": ("time of overturning (NaN: none)", "s"),
    "uplifts": ("number of uplifts", "1"),
    "impacts": ("number of impacts", "1"),
    "warned": ("the engine issued a numerical warning (ill-conditioned eigenbasis)", "1"),
    "lifted_off": ("a contact reaction turned negative (outside the model; flagged, not excluded)", "1"),
    "pivot_reaction_min": ("least contact reaction over the weight it carries", "1"),
    "T1": ("fixed-base fundamental period", "s"),
    "theta_ov": ("overturning angle θ_ov", "rad"),
    "p": ("rocking frequency √(−p²)", "rad/s"),
    "p_over_omega1": ("rocking-to-flexure frequency ratio p/ω_1", "1"),
    "roof_height": ("roof height above the base", "m"),
    "weight": ("superstructure weight ιᵀm_sι g", "N"),
    "pga": ("peak ground acceleration of the record (times records.scale)", "g"),
    "sa_t1": ("5 %-damped elastic pseudo-acceleration Sa(T_1) of the record (times records.scale)", "g"),
    "omega_p_over_p": ("pulse-to-rocking frequency ratio ω_p/p", "1"),
    "amplitude_ratio": ("pulse amplitude / (g θ_ov) (static uplift level of a rigid structure)", "1"),
}
"""(long name, units) of every variable and coordinate of the spectrum datasets."""


def run_sweep(spec=None, *, out=None, workers=None, scheduler=None, client=None, executor=None,
              progress=False, base_dir=None, **fields):
    """Run a sweep; returns its results as an :class:`xarray.Dataset` (docs/sweeps.md).

    Parameters
    ----------
    spec : :class:`~rockflex.studies.spec.SweepSpec`, a spec file path, or a dictionary —
        or give its keys as keyword arguments instead: ``system``, ``sweep``, ``records``,
        ``model``, ``chunk_size``, ``fragility``
    out : folder for the chunk files (``out/chunks/``): a rerun resumes; None keeps
        everything in memory
    workers : local processes (default: all cores; 1 runs in this process)
    scheduler : address of a Dask scheduler (``"tcp://host:8786"``), or
    client : a :class:`distributed.Client` — the same chunks run on that cluster
    executor : a :class:`~rockflex.studies.executors.Backend` (from
        :func:`~rockflex.studies.executors.get_executor`) instead of the three above
    progress : show a progress bar (rich, on stderr) with the analyses per second
    base_dir : folder that relative record paths are taken from (dictionary specs)

    Returns
    -------
    xarray.Dataset with the dims of ``spec.dims`` (response variables, system and record
    coordinates in SI units; pga and sa_t1 in g)
    """
    spec = as_spec(spec, fields, base_dir)
    ds, _ = run_spectrum(spec, out=out, workers=workers, scheduler=scheduler, client=client,
                         executor=executor, progress=progress)
    return ds


def run_spectrum(spec, *, out=None, workers=None, scheduler=None, client=None, executor=None,
                 progress=False):
    """:func:`run_sweep` of a specification (a SweepSpec, a file or a dictionary), also
    returning the run information of :func:`~rockflex.studies.runner.execute`:
    ``(dataset, info)``."""
    spec = as_spec(spec, {})
    plan = make_plan(spec, "response")
    folder = None if out is None else Path(out) / "chunks"
    flat, info = execute(plan, spec.records, folder=folder, executor=executor, workers=workers,
                         scheduler=scheduler, client=client, progress=progress, description="spectrum")
    return assemble(spec, plan, flat), info


def system_coordinates(spec: SweepSpec) -> dict:
    """Per system point: ``T1`` [s], ``theta_ov`` [rad], ``p`` [rad/s], ``p_over_omega1``,
    ``roof_height`` [m], ``weight`` [N] (arrays over the system axes)."""
    sys_shape = tuple(len(a[2]) for a in spec.axes)
    names = ("T1", "theta_ov", "p", "p_over_omega1", "roof_height", "weight")
    coords = {k: np.zeros(sys_shape) for k in names}
    for idx in np.ndindex(*sys_shape):
        s = build_system(spec, idx)
        b = s.building
        T1 = float(b.modes.periods[0])
        p = math.sqrt(-s.p2)
        vals = (T1, s.overturning_angle, p, p * T1 / (2 * math.pi), float(b.heights[-1]), b.total_mass * G)
        for k, v in zip(names, vals):
            coords[k][idx] = v
    return coords


def sa_grid(spec: SweepSpec, T1) -> np.ndarray:
    """Sa(T_1) [g], 5 %-damped, of every record (times ``records.scale``) at every system
    point: shape (system axes..., record); ``T1`` [s] over the system axes."""
    unique = np.unique(T1)
    table = np.array([pseudo_acceleration(r, unique, SA_DAMPING) for r in spec.records]).T   # (T, rec)
    pos = np.searchsorted(unique, T1)
    return table[pos] * spec.record_scale / G


def assemble(spec: SweepSpec, plan: Plan, flat: dict):
    """The spectrum dataset from the flat results of ``plan`` (docs/sweeps.md, Results)."""
    import xarray as xr

    dims, shape = spec.dims, spec.shape
    ds = xr.Dataset({k: (dims, v.reshape(shape)) for k, v in flat.items()}, coords=_coordinates(spec))
    ds["theta_ratio"] = ds["theta_max"] / ds["theta_ov"]
    ds["roof_drift_ratio"] = ds["roof_displacement_max"] / ds["roof_height"]
    ds["base_shear_coefficient"] = ds["base_shear_max"] / ds["weight"]
    ds = ds[[*RESPONSE_VARIABLES, "overturned", "overturning_time", "uplifts", "impacts", "warned",
             "lifted_off", "pivot_reaction_min"]]
    ds = ds.transpose(*dims)
    set_attrs(ds, VARIABLE_ATTRS)
    ds.attrs = {"title": "rockflex response spectrum", "sweep_id": plan.sweep_id, "model": spec.model,
                "overturning": spec.overturning,
                "modes": "all" if spec.modes is None else spec.modes, "rockflex_version": __version__,
                "spec": json.dumps(spec.document, default=str),
                "conventions": ("SI units (m, s, kg, N, rad); pga and sa_t1 in g; "
                                "overturned runs: θ_max where the run stopped (θ_ov under the threshold "
                                "rule, at most 3 θ_ov under free-motion)")}
    return ds


def _coordinates(spec: SweepSpec) -> dict:
    """The axes, the per-system-point coordinates, and per record pga and sa_t1 (records)
    or omega_p_over_p and amplitude_ratio (pulses)."""
    ns = len(spec.axes)
    sys_dims = spec.dims[:ns]
    coords = {a[0]: list(a[2]) for a in spec.axes}
    if spec.scales is not None:
        coords["scale"] = list(spec.scales)
    if spec.pulse is not None:
        coords["pulse_amplitude"] = list(spec.pulse["amplitudes"])
        coords["pulse_period"] = list(spec.pulse["periods"])
    coords["record"] = list(spec.record_names)
    sc = system_coordinates(spec)
    for k, v in sc.items():
        coords[k] = (sys_dims, v)
    if spec.pulse is None:
        coords["pga"] = ("record", np.array([r.pga * spec.record_scale / G for r in spec.records]))
        coords["sa_t1"] = (sys_dims + ("record",), sa_grid(spec, sc["T1"]))
    else:
        tp = np.array(spec.pulse["periods"])
        amp = np.array(spec.pulse["amplitudes"])
        coords["omega_p_over_p"] = (("pulse_period",) + sys_dims,
                                    (2 * np.pi / tp).reshape((-1,) + (1,) * ns) / sc["p"][None])
        coords["amplitude_ratio"] = (("pulse_amplitude",) + sys_dims,
                                     (amp * spec.record_scale).reshape((-1,) + (1,) * ns)
                                     / (G * sc["theta_ov"][None]))
    return coords


def set_attrs(ds, attrs: dict):
    """Give every variable and coordinate of ``ds`` named in ``attrs`` its
    ``long_name`` and ``units`` (``attrs``: name → (long name, units))."""
    for k in list(ds.variables):
        if k in attrs:
            ds[k].attrs = {"long_name": attrs[k][0], "units": attrs[k][1]}


def summarize(ds):
    """Statistics across records: quantiles 0.16, 0.5, 0.84 of the response variables
    (dim ``quantile``), ``overturned_fraction``, ``uplifted_fraction``, ``lifted_off_fraction``
    and ``records`` (their number). Every record counts (an overturned run with the θ_max at
    which it stopped, a lifted-off run as computed: flagged by lifted_off_fraction, not
    excluded)."""
    resp = [v for v in RESPONSE_VARIABLES if v in ds]
    out = ds[resp].quantile(list(QUANTILES), dim="record")
    out["overturned_fraction"] = ds["overturned"].astype(float).mean("record")
    out["uplifted_fraction"] = (ds["uplifts"] > 0).astype(float).mean("record")
    out["lifted_off_fraction"] = ds["lifted_off"].astype(float).mean("record")
    out["lifted_off_fraction"].attrs = {
        "long_name": "fraction of records in which a contact lifted off (counted in every statistic, not "
                     "excluded)", "units": "1"}
    out["overturned_fraction"].attrs = {"long_name": "fraction of records that overturn", "units": "1"}
    out["uplifted_fraction"].attrs = {"long_name": "fraction of records that uplift", "units": "1"}
    out = out.assign_coords(records=ds.sizes["record"])
    keep = {k: v for k, v in ds.coords.items() if "record" not in v.dims and k not in out.coords}
    out = out.assign_coords(keep)
    for k in resp:
        out[k].attrs = dict(ds[k].attrs)
    out.attrs = dict(ds.attrs, title="rockflex response spectrum: statistics across records")
    return out
