"""Parameter sweeps: response spectra of rocking systems over a grid of systems and records.

A *sweep specification* (a JSON or TOML file, or the same keys as Python arguments)
names a system of DESIGN.md §3 whose fields may be swept, the swept axes, the record set
and the model::

    {"system": {"building": {"kind": "shear", "stories": 10, "story_mass": 1e5},
                "base": {"kind": "foundation"}},
     "sweep": {"period": [0.5, 1.0, 2.0],
               "aspect_ratio": {"start": 3, "stop": 9, "num": 4}},
     "records": {"files": ["a.txt", "b.AT2"], "scale": 1.0},
     "model": {"kind": "surrogate", "modes": 1}}

``system``
    A system table (``building`` and ``base``, DESIGN.md §3), a preset name, or the path
    of a system file (relative to the spec file). Fields that are swept may be left out.
``sweep`` (every axis optional; each is a list, a number, or a range
``{"start": a, "stop": b, "num": n}`` with ``"spacing": "linear"`` (default) or
``"log"``, both ends included)
    ``period`` → ``building.period`` (T_1 [s]); ``aspect_ratio`` → ``base.aspect_ratio``
    (h*_1/B for a foundation, H/B for a podium); ``stories`` → ``building.stories``
    (uniform buildings); ``damping`` → ``building.damping`` (ζ); any other field as a
    dotted name, e.g. ``"base.gamma"`` or ``"building.story_mass"``; ``scale`` (factor on
    every record, multiplied by ``records.scale``); ``record`` (a list of record names
    or files, added to the record set). A swept field overrides the system's value of
    that field and of its alternative (``aspect_ratio`` ↔ ``half_width`` /
    ``column_half_width``, ``eta`` ↔ ``cap_mass``, ``gamma`` ↔ ``column_mass``).
``records``
    ``files`` (paths relative to the spec file; PEER ``.AT2`` or text), ``suite``
    (``"far-field"`` / ``"near-field"``, FEMA P695), ``names`` (FEMA P695 short names,
    ``"El Centro"``, ``"Northridge"``), ``units`` (``"g"`` default, or ``"m/s2"``, for
    files and pulse amplitudes), ``dt`` (one-column files), ``scale`` (default 1) — or
    ``pulse``: ``{"kind": "sine" | "cycloidal-a" | "cycloidal-b" | "ricker" (or a list),
    "period": axis [s], "amplitude": axis [records.units], "dt": s (default
    min(0.005, T_p/20)), "cycles": 1 (sine), "duration": s (default: the generator's)}``.
``model``
    ``{"kind": "surrogate", "modes": 1}`` (default) or ``{"kind": "full"}`` (all N
    modes); the string ``"surrogate"`` / ``"full"`` also works.
``chunk_size`` (optional)
    Analyses per chunk (default: about a sixty-fourth of the grid, 32 to 512).
``fragility`` (optional; ``true`` or a table of :func:`rockflex.fragility.collapse_scale`
options ``ladder``, ``rtol``, ``start``, ``max_scale``, ``method``)
    Also search every record's overturning scale at every system point and fit
    lognormal fragilities (:mod:`rockflex.fragility`).

Unknown keys are errors; every error is an :class:`~rockflex.errors.InputError` naming
the field.

Results (:func:`run_sweep`) are an :class:`xarray.Dataset` whose dims are the swept
axes, canonical order ``stories, damping, period, aspect_ratio, <dotted fields>,
scale, pulse_amplitude, pulse_period, record`` (``record`` always; for pulses it holds
the pulse kinds). Variables: ``theta_max`` [rad], ``theta_ratio`` (θ_max/θ_ov),
``roof_displacement_max`` [m], ``roof_drift_ratio`` (roof displacement / roof height),
``base_shear_max`` [N], ``base_shear_coefficient`` (V_b,max / superstructure weight),
``overturned``, ``overturning_time`` [s] (NaN if none), ``uplifts``, ``impacts``,
``warned`` (the engine issued a numerical warning). Coordinates: per system point
``T1`` [s], ``theta_ov`` [rad], ``p`` (√−p², rad/s), ``p_over_omega1``,
``roof_height`` [m], ``weight`` [N]; per record ``pga`` [g] and ``sa_t1`` (5 %-damped
Sa(T_1) [g]); for pulses ``omega_p_over_p`` and ``amplitude_ratio`` (A / (g θ_ov)).
An overturned run reports θ_max = θ_ov and its peaks up to the overturning instant.
:func:`summarize` reduces the ``record`` dim: quantiles 0.16, 0.5, 0.84 (dim
``quantile``), ``overturned_fraction`` and ``uplifted_fraction``.

Execution: the grid (record axes innermost) is cut into chunks of ``chunk_size``
consecutive analyses. The layout depends only on the specification, never on the number
of workers, and every analysis is a pure function of its system, record and scale, so
serial, local-parallel and Dask runs agree bit for bit. With an output folder each
finished chunk is written at once by the driver to ``chunks/chunk-NNNNN.nc`` (NetCDF3;
written to a temporary name, then renamed: a killed run never leaves half a chunk), tagged with the
sweep's identity (a hash of the specification, the record data and the rockflex
version); a rerun with the same folder computes only the missing chunks.

Backends: one chunk function, three ways to call it. ``workers=1``: in process.
Default: local processes over all cores (:class:`concurrent.futures.ProcessPoolExecutor`:
no scheduler to start, no ports to open; workers are forked when the process has a
single thread, so they start in milliseconds with the records and the compiled engine
inherited, and spawned otherwise). ``scheduler=ADDRESS`` or ``client=`` (a
:class:`distributed.Client`): the same chunks as Dask tasks; the records are scattered
once to every worker, and results come back to the driver, which writes them — the
workers need no shared file system.
"""
from __future__ import annotations

import concurrent.futures
import copy
import hashlib
import json
import math
import multiprocessing
import os
import re
import threading
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.systems import check_keys
from ..model.hybrid import HybridSystem
from ..constants import G
from ..io.records import (Record, cycloidal_pulse, get_record, read_record, ricker, sine_pulse,
                      suite_records)
from ..simulate import run_hybrid
from ..io.systems import PRESETS, preset, read_system_dict, system_from_dict

__all__ = ["SweepSpec", "load_spec", "spec_from_dict", "run_sweep", "summarize", "plot_spectra",
           "spectrum_command", "SYSTEM_AXES", "RESPONSE_VARIABLES"]

SYSTEM_AXES = {"stories": ("building", "stories"), "damping": ("building", "damping"),
               "period": ("building", "period"), "aspect_ratio": ("base", "aspect_ratio")}
"""Named system axes, in their canonical order, and the system field each one sets."""

_ALTERNATIVES = {
    ("base", "aspect_ratio"): (("base", "half_width"), ("base", "column_half_width")),
    ("base", "half_width"): (("base", "aspect_ratio"),),
    ("base", "column_half_width"): (("base", "aspect_ratio"),),
    ("base", "eta"): (("base", "cap_mass"),),
    ("base", "cap_mass"): (("base", "eta"),),
    ("base", "gamma"): (("base", "column_mass"),),
    ("base", "column_mass"): (("base", "gamma"),),
}

_TOP_KEYS = ("system", "sweep", "records", "model", "chunk_size", "fragility")
_RECORD_KEYS = ("files", "suite", "names", "units", "dt", "scale", "pulse")
_PULSE_KEYS = ("kind", "period", "amplitude", "dt", "cycles", "duration")
_MODEL_KEYS = ("kind", "modes")
_FRAGILITY_KEYS = ("ladder", "rtol", "start", "max_scale", "method")
_PULSE_KINDS = ("sine", "cycloidal-a", "cycloidal-b", "ricker")

RESPONSE_VARIABLES = ("theta_max", "theta_ratio", "roof_displacement_max", "roof_drift_ratio",
                      "base_shear_max", "base_shear_coefficient")
"""The continuous response variables (summarised by quantiles across records)."""

QUANTILES = (0.16, 0.5, 0.84)

_ATTRS = {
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


# =========================================================================== the spec
@dataclass(frozen=True, eq=False)
class SweepSpec:
    """A validated sweep specification (see the module docstring).

    Attributes
    ----------
    system : dict, the system template (swept fields and their alternatives removed)
    axes : tuple of (name, field path (table, key), values tuple) — the system axes in
        canonical order
    scales : tuple of floats or None (the ``scale`` axis)
    records : tuple of :class:`~rockflex.records.Record` (for pulses: kind-major,
        unit amplitude [m/s²], one per kind and pulse period)
    record_names : tuple of str (the ``record`` coordinate; pulse kinds for pulses)
    record_scale : float, ``records.scale`` (times the unit factor for pulses)
    pulse : dict or None (``periods``, ``amplitudes`` tuples)
    model : "surrogate" | "full";  modes : int or None (full)
    chunk_size : int or None;  fragility : dict or None
    document : the specification as JSON-ready data (provenance)
    """

    system: dict
    axes: tuple
    scales: tuple | None
    records: tuple
    record_names: tuple
    record_scale: float
    pulse: dict | None
    model: str
    modes: int | None
    chunk_size: int | None
    fragility: dict | None
    document: dict = field(repr=False)

    @property
    def dims(self) -> tuple:
        """Dimension names of the results, in order."""
        dims = [a[0] for a in self.axes]
        if self.scales is not None:
            dims.append("scale")
        if self.pulse is not None:
            dims += ["pulse_amplitude", "pulse_period"]
        return tuple(dims + ["record"])

    @property
    def shape(self) -> tuple:
        shape = [len(a[2]) for a in self.axes]
        if self.scales is not None:
            shape.append(len(self.scales))
        if self.pulse is not None:
            shape += [len(self.pulse["amplitudes"]), len(self.pulse["periods"])]
        return tuple(shape + [len(self.record_names)])

    @property
    def size(self) -> int:
        """Number of analyses."""
        return int(np.prod(self.shape))


def load_spec(path) -> SweepSpec:
    """Read and validate a sweep specification file (``.json`` or ``.toml``); relative
    paths inside it are relative to the file."""
    from ..io.systems import read_document
    path = Path(path)
    data = read_document(path, "spec")
    return spec_from_dict(data, base_dir=path.parent)


def spec_from_dict(data: dict, base_dir=".") -> SweepSpec:
    """Validate a sweep specification given as a dictionary (keys of the file); relative
    paths are taken relative to ``base_dir``. ``records`` may also be a list of
    :class:`~rockflex.records.Record` objects or a suite name."""
    if not isinstance(data, dict):
        raise InputError("spec", "must be a table of keys and values")
    unknown = [k for k in data if k not in _TOP_KEYS]
    if unknown:
        raise InputError(str(unknown[0]), f"unknown key (allowed: {', '.join(_TOP_KEYS)})")
    base_dir = Path(base_dir)
    if "system" not in data:
        raise InputError("system", "missing")
    system = _system_template(data["system"], base_dir)
    sweep = data.get("sweep", {})
    if sweep is None:
        sweep = {}
    if not isinstance(sweep, dict):
        raise InputError("sweep", "must be a table of axes")

    axes, dotted, scales, extra_records = {}, [], None, []
    for name, value in sweep.items():
        fld = f"sweep.{name}"
        if name == "scale":
            scales = tuple(_axis(fld, value, minimum=0.0, strict=False))
        elif name == "record":
            extra_records = value if isinstance(value, list) else [value]
            if not extra_records:
                raise InputError(fld, "must not be empty")
        elif name in SYSTEM_AXES:
            axes[name] = _system_axis(name, SYSTEM_AXES[name], value)
        elif "." in name:
            table, _, key = name.partition(".")
            if table not in ("building", "base") or not key or "." in key:
                raise InputError(fld, "a dotted axis names a field of building or base, e.g. 'base.gamma'")
            if key == "kind":
                raise InputError(fld, "the kind of building or base cannot be swept")
            dotted.append((name, (table, key), _system_axis(name, (table, key), value)[2]))
        else:
            raise InputError(fld, "unknown axis (period, aspect_ratio, stories, damping, scale, record, "
                             "or a dotted field such as 'base.gamma')")
    ordered = [axes[n] for n in SYSTEM_AXES if n in axes] + dotted
    paths = [a[1] for a in ordered]
    if len(set(paths)) != len(paths):
        dup = next(p for p in paths if paths.count(p) > 1)
        raise InputError(f"sweep.{'.'.join(dup)}", "swept twice (by name and as a dotted field)")
    for (name, (table, key), values) in ordered:
        for alt_table, alt_key in _ALTERNATIVES.get((table, key), ()):
            if (alt_table, alt_key) in paths:
                raise InputError(f"sweep.{name}", f"cannot be swept together with {alt_table}.{alt_key}")
        if key == "stories" and system["building"].get("kind") == "custom":
            raise InputError(f"sweep.{name}", "only uniform buildings (shear, flexural, frame) have a number of stories to sweep")
    # the template: swept fields and their alternatives removed
    for (_, (table, key), _) in ordered:
        system[table].pop(key, None)
        for alt_table, alt_key in _ALTERNATIVES.get((table, key), ()):
            system[alt_table].pop(alt_key, None)

    model, modes = _model(data.get("model", {"kind": "surrogate"}))
    recs = _records(data.get("records"), extra_records, base_dir)
    chunk = data.get("chunk_size")
    if chunk is not None:
        chunk = _whole("chunk_size", chunk, minimum=1)
    frag = _fragility_options(data.get("fragility"))
    if frag is not None and recs["pulse"] is not None:
        raise InputError("fragility", "needs recorded ground motions (records.files, suite or names), not pulses")
    spec = SweepSpec(system=system, axes=tuple(ordered), scales=scales, records=recs["records"],
                     record_names=recs["names"], record_scale=recs["scale"], pulse=recs["pulse"],
                     model=model, modes=modes, chunk_size=chunk, fragility=frag, document={})
    _check_systems(spec)
    doc = {"system": system, "sweep": {name: list(values) for name, _, values in ordered},
           "records": recs["document"], "model": {"kind": model, "modes": modes}, "chunk_size": chunk,
           "fragility": frag}
    if scales is not None:
        doc["sweep"]["scale"] = list(scales)
    object.__setattr__(spec, "document", doc)
    return spec


def _system_template(value, base_dir: Path) -> dict:
    if isinstance(value, str):
        if value in PRESETS:
            data = preset(value)
        else:
            p = Path(value)
            p = p if p.is_absolute() else base_dir / p
            try:
                data = read_system_dict(p)
            except InputError as exc:
                raise InputError("system", exc.message) from None
    elif isinstance(value, dict):
        data = copy.deepcopy(value)
    else:
        raise InputError("system", "must be a table (building, base), a preset name or a system file")
    check_keys(data, ("base", "building"), "system")
    for key in ("building", "base"):
        if key not in data:
            raise InputError(f"system.{key}", "missing table")
        if not isinstance(data[key], dict):
            raise InputError(f"system.{key}", "must be a table of keys and values")
    return data


def _system_axis(name: str, path, value):
    table, key = path
    fld = f"sweep.{name}"
    if key == "stories":
        values = [int(v) for v in _axis(fld, value, minimum=1.0, integer=True)]
    elif key == "damping":
        values = _axis(fld, value, minimum=0.0, strict=False)
        if any(v >= 1.0 for v in values):
            raise InputError(fld, "damping ratios must be below 1")
    elif key in ("period", "aspect_ratio", "half_width", "column_half_width", "column_half_height",
                 "story_height", "story_mass", "gamma", "eta", "beam_column_ratio"):
        values = _axis(fld, value, minimum=0.0, strict=True)
    elif key == "columns":
        values = [int(v) for v in _axis(fld, value, minimum=1.0, integer=True)]
    else:
        values = _axis(fld, value)
    return (name, path, tuple(values))


def _axis(fld: str, value, *, minimum: float | None = None, strict: bool = True,
          integer: bool = False) -> list:
    """Values of an axis: a list, a number, or {start, stop, num[, spacing]}."""
    if isinstance(value, dict):
        allowed = ("start", "stop", "num", "spacing")
        check_keys(value, allowed, fld)
        for key in ("start", "stop", "num"):
            if key not in value:
                raise InputError(f"{fld}.{key}", "missing (a range needs start, stop and num)")
        a, b = _num(f"{fld}.start", value["start"]), _num(f"{fld}.stop", value["stop"])
        n = _whole(f"{fld}.num", value["num"], minimum=1)
        spacing = value.get("spacing", "linear")
        if spacing == "linear":
            vals = np.linspace(a, b, n)
        elif spacing == "log":
            if a <= 0 or b <= 0:
                raise InputError(f"{fld}.spacing", "log spacing needs positive start and stop")
            vals = np.geomspace(a, b, n)
        else:
            raise InputError(f"{fld}.spacing", f"must be 'linear' or 'log', got {spacing!r}")
        if n == 1 and a != b:
            raise InputError(f"{fld}.num", "a range of one value needs start == stop")
        vals = [float(v) for v in vals]
        if integer:
            vals = [float(round(v)) for v in vals]
    elif isinstance(value, (list, tuple)):
        if not value:
            raise InputError(fld, "must not be empty")
        vals = [_num(f"{fld}[{i}]", v) for i, v in enumerate(value)]
    elif isinstance(value, np.ndarray):
        return _axis(fld, value.tolist(), minimum=minimum, strict=strict, integer=integer)
    else:
        vals = [_num(fld, value)]
    for i, v in enumerate(vals):
        if integer and v != int(v):
            raise InputError(f"{fld}[{i}]", f"must be a whole number, got {v:g}")
        if minimum is not None and (v < minimum or (strict and v == minimum)):
            raise InputError(f"{fld}[{i}]", f"must be {'>' if strict else '>='} {minimum:g}, got {v:g}")
    if len(set(vals)) != len(vals):
        dup = next(v for v in vals if vals.count(v) > 1)
        raise InputError(fld, f"repeats the value {dup:g} (axis values must be distinct)")
    return vals


def _num(fld: str, value) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(fld, f"must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise InputError(fld, f"must be finite, got {value!r}")
    return x


def _whole(fld: str, value, minimum: int = 0) -> int:
    x = _num(fld, value)
    if x != int(x):
        raise InputError(fld, f"must be a whole number, got {value!r}")
    if x < minimum:
        raise InputError(fld, f"must be at least {minimum}, got {int(x)}")
    return int(x)


def _model(value):
    if isinstance(value, str):
        value = {"kind": value}
    if not isinstance(value, dict):
        raise InputError("model", "must be a table {kind, modes} or 'surrogate' / 'full'")
    check_keys(value, _MODEL_KEYS, "model")
    kind = value.get("kind", "surrogate")
    if kind not in ("surrogate", "full"):
        raise InputError("model.kind", f"must be 'surrogate' or 'full', got {kind!r}")
    if kind == "full":
        if value.get("modes") is not None:
            raise InputError("model.modes", "the full model keeps all modes; give modes only for the surrogate")
        return "full", None
    return "surrogate", _whole("model.modes", value.get("modes", 1), minimum=1)


def _fragility_options(value):
    if value is None or value is False:
        return None
    if value is True:
        return {}
    if not isinstance(value, dict):
        raise InputError("fragility", "must be true or a table of options")
    out = {}
    check_keys(value, _FRAGILITY_KEYS, "fragility")
    for key, v in value.items():
        if key == "method":
            if v not in ("mle", "moments"):
                raise InputError("fragility.method", f"must be 'mle' or 'moments', got {v!r}")
            out[key] = v
        elif v is not None:
            x = _num(f"fragility.{key}", v)
            if x <= 0 or (key == "ladder" and x <= 1.0):
                raise InputError(f"fragility.{key}", f"must be {'> 1' if key == 'ladder' else '> 0'}, got {x:g}")
            out[key] = x
    return out


def _records(value, extra: list, base_dir: Path) -> dict:
    """The record set: records (tuple), names, scale, pulse, document."""
    if value is None:
        value = {}
    if isinstance(value, str):
        value = {"suite": value}
    elif isinstance(value, Record):
        value = [value]
    if isinstance(value, (list, tuple)):
        return _record_objects(list(value), extra, base_dir)
    if not isinstance(value, dict):
        raise InputError("records", "must be a table (files, suite, names, pulse, ...), a suite name or "
                         "a list of records")
    check_keys(value, _RECORD_KEYS, "records")
    units = value.get("units", "g")
    key = str(units).strip().lower().replace(" ", "")
    if key == "g":
        unit = G
    elif key in ("m/s2", "m/s^2", "m/s**2"):
        unit = 1.0
    else:
        raise InputError("records.units", f"must be 'g' or 'm/s2', got {units!r}")
    scale = _num("records.scale", value.get("scale", 1.0))
    if scale < 0:
        raise InputError("records.scale", f"must be >= 0, got {scale:g}")
    dt = value.get("dt")
    if dt is not None:
        dt = _num("records.dt", dt)
        if dt <= 0:
            raise InputError("records.dt", f"must be > 0, got {dt:g}")
    doc = {"units": units, "scale": scale}
    if "pulse" in value:
        for k in ("files", "suite", "names"):
            if k in value:
                raise InputError(f"records.{k}", "give recorded motions or a pulse, not both")
        if extra:
            raise InputError("sweep.record", "give recorded motions or a pulse, not both")
        if dt is not None:
            raise InputError("records.dt", "for pulses give pulse.dt")
        return _pulses(value["pulse"], unit, scale, doc)
    records, names, sources = [], [], []

    def add(rec, source):
        records.append(rec)
        names.append(rec.name)
        sources.append(source)

    files = value.get("files", [])
    if isinstance(files, str):
        files = [files]
    if not isinstance(files, list):
        raise InputError("records.files", "must be a list of file paths")
    for i, f in enumerate(files):
        add(_read_file(f"records.files[{i}]", f, base_dir, units, dt), str(f))
    suites = value.get("suite", [])
    for s in [suites] if isinstance(suites, str) else suites:
        try:
            recs = suite_records(s)
        except InputError as exc:
            raise InputError("records.suite", exc.message) from None
        for r in recs:
            add(r, f"{s}:{r.name}")
    name_list = value.get("names", [])
    if isinstance(name_list, str):
        name_list = [name_list]
    if not isinstance(name_list, list):
        raise InputError("records.names", "must be a list of record names")
    for i, n in enumerate(name_list):
        try:
            add(get_record(str(n)), str(n))
        except InputError as exc:
            raise InputError(f"records.names[{i}]", exc.message) from None
    for i, item in enumerate(extra):
        fld = f"sweep.record[{i}]"
        if isinstance(item, Record):
            add(item, item.name)
            continue
        if not isinstance(item, str):
            raise InputError(fld, "must be a record name or a file path")
        p = Path(item)
        p = p if p.is_absolute() else base_dir / p
        if p.is_file():
            add(_read_file(fld, item, base_dir, units, dt), item)
        else:
            try:
                add(get_record(item), item)
            except InputError as exc:
                raise InputError(fld, f"neither a file nor a record name ({exc.message})") from None
    if not records:
        raise InputError("records", "no records (give records.files, records.suite, records.names, "
                         "records.pulse or sweep.record)")
    names = _unique_names(names, sources)
    doc.update(sources=sources, dt=dt)
    return {"records": tuple(records), "names": tuple(names), "scale": scale, "pulse": None, "document": doc}


def _record_objects(items: list, extra: list, base_dir: Path) -> dict:
    records = []
    for i, r in enumerate(items + extra):
        if not isinstance(r, Record):
            raise InputError(f"records[{i}]", "must be a rockflex Record (a list of records), or give a table")
        records.append(r)
    if not records:
        raise InputError("records", "no records")
    names = [r.name or f"record-{i}" for i, r in enumerate(records)]
    names = _unique_names(names, [f"record-{i}" for i in range(len(names))])
    return {"records": tuple(records), "names": tuple(names), "scale": 1.0, "pulse": None,
            "document": {"units": "m/s2", "scale": 1.0, "sources": list(names)}}


def _unique_names(names: list, sources: list) -> list:
    if len(set(names)) == len(names):
        return names
    if len(set(sources)) != len(sources):
        dup = next(s for s in sources if sources.count(s) > 1)
        raise InputError("records", f"record {dup!r} appears twice")
    return sources


def _read_file(fld: str, value, base_dir: Path, units, dt) -> Record:
    if not isinstance(value, (str, os.PathLike)):
        raise InputError(fld, "must be a file path")
    p = Path(value)
    p = p if p.is_absolute() else base_dir / p
    try:
        return read_record(p, units=units, dt=dt)
    except InputError as exc:
        raise InputError(fld, f"{exc.field}: {exc.message}" if exc.field != "record" else exc.message) from None


def _pulses(value, unit: float, scale: float, doc: dict) -> dict:
    if not isinstance(value, dict):
        raise InputError("records.pulse", "must be a table (kind, period, amplitude, ...)")
    check_keys(value, _PULSE_KEYS, "records.pulse")
    kinds = value.get("kind", "sine")
    kinds = [kinds] if isinstance(kinds, str) else kinds
    if not isinstance(kinds, list) or not kinds:
        raise InputError("records.pulse.kind", f"must be one of {', '.join(_PULSE_KINDS)} or a list of them")
    for k in kinds:
        if k not in _PULSE_KINDS:
            raise InputError("records.pulse.kind", f"unknown pulse {k!r} ({', '.join(_PULSE_KINDS)})")
    if len(set(kinds)) != len(kinds):
        raise InputError("records.pulse.kind", "repeats a kind")
    for key in ("period", "amplitude"):
        if key not in value:
            raise InputError(f"records.pulse.{key}", "missing")
    periods = tuple(_axis("records.pulse.period", value["period"], minimum=0.0))
    amplitudes = tuple(_axis("records.pulse.amplitude", value["amplitude"], minimum=0.0))
    dt = value.get("dt")
    if dt is not None:
        dt = _num("records.pulse.dt", dt)
    cycles = _num("records.pulse.cycles", value.get("cycles", 1.0))
    if "cycles" in value and kinds != ["sine"]:
        raise InputError("records.pulse.cycles", "only for sine pulses")
    duration = value.get("duration")
    if duration is not None:
        duration = _num("records.pulse.duration", duration)
    records = []
    for k in kinds:
        for tp in periods:
            step = dt if dt is not None else min(0.005, tp / 20.0)
            try:
                if k == "sine":
                    r = sine_pulse(tp, 1.0, cycles=cycles, dt=step, duration=duration)
                elif k == "ricker":
                    r = ricker(tp, 1.0, dt=step, duration=duration)
                else:
                    r = cycloidal_pulse(tp, 1.0, kind=k.replace("cycloidal-", "type-"), dt=step, duration=duration)
            except InputError as exc:
                raise InputError(f"records.pulse.{exc.field}", f"{exc.message} (pulse {k}, period {tp:g} s)") from None
            records.append(r)
    doc.update(pulse={"kind": kinds, "period": list(periods), "amplitude": list(amplitudes), "dt": dt,
                      "cycles": cycles, "duration": duration})
    return {"records": tuple(records), "names": tuple(kinds), "scale": scale * unit,
            "pulse": {"periods": periods, "amplitudes": amplitudes}, "document": doc}


def _check_systems(spec: SweepSpec):
    """Build the corner systems of the grid so that bad values fail before any work."""
    if not spec.axes:
        _build_system(spec, ())
        return
    sizes = [len(a[2]) for a in spec.axes]
    corners = {tuple(0 if (c >> i) & 1 == 0 else s - 1 for i, s in enumerate(sizes))
               for c in range(2 ** min(len(sizes), 6))}
    for idx in sorted(corners):
        _build_system(spec, idx)


def _system_dict(spec_system: dict, axes, idx) -> dict:
    d = copy.deepcopy(spec_system)
    for (name, (table, key), values), i in zip(axes, idx):
        d[table][key] = values[i]
    return d


def _build_system(spec_or_plan, idx):
    d = _system_dict(spec_or_plan.system, spec_or_plan.axes, idx)
    try:
        system = system_from_dict(d)
    except InputError as exc:
        where = ", ".join(f"{a[0]} = {a[2][i]:g}" for a, i in zip(spec_or_plan.axes, idx))
        raise InputError(f"system.{exc.field}", exc.message + (f" (at {where})" if where else "")) from None
    if spec_or_plan.model == "surrogate":
        try:
            system.check_modes(spec_or_plan.modes)
        except InputError as exc:
            raise InputError("model.modes", exc.message) from None
    return system


def _version() -> str:
    from ..version import __version__
    return __version__


def _record_digest(rec: Record) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(rec.time).tobytes())
    h.update(np.ascontiguousarray(rec.acceleration).tobytes())
    return h.hexdigest()[:16]


# =========================================================================== the plan
@dataclass(frozen=True, eq=False)
class _Plan:
    """What a worker needs to compute any chunk of a job (small; records travel apart).

    kind: "response" (one analysis per grid point) or "collapse" (one overturning search
    per system point and record)."""

    kind: str
    system: dict
    axes: tuple
    model: str
    modes: int | None
    record_scale: float
    scales: tuple | None
    pulse: dict | None
    n_records: int
    chunk_size: int
    shape: tuple
    options: dict
    sweep_id: str

    @property
    def n_units(self) -> int:
        return int(np.prod(self.shape))

    @property
    def n_chunks(self) -> int:
        return -(-self.n_units // self.chunk_size)

    def chunk_range(self, cid: int):
        start = cid * self.chunk_size
        return start, min(start + self.chunk_size, self.n_units)


def default_chunk_size(n: int) -> int:
    """About a sixty-fourth of the grid, between 16 and 512 analyses (a function of the
    grid alone, so that a resumed run cuts the same chunks whatever its workers). A
    2DOF analysis of a far-field record takes ~1.5 ms and writing a chunk file ~15 ms."""
    return int(min(512, max(32, -(-n // 64))))


def _make_plan(spec: SweepSpec, kind: str) -> _Plan:
    if kind == "response":
        shape = spec.shape
        options = {}
    else:
        shape = tuple(len(a[2]) for a in spec.axes) + (len(spec.records),)
        options = dict(spec.fragility or {})
        options.pop("method", None)
    n = int(np.prod(shape))
    chunk = spec.chunk_size or default_chunk_size(n)
    if kind == "collapse":
        chunk = max(1, -(-chunk // 8))        # a search is ~20 analyses
    ident = {"rockflex": _version(), "kind": kind, "system": spec.system,
             "axes": [[a[0], list(a[1]), list(a[2])] for a in spec.axes], "model": spec.model,
             "modes": spec.modes, "record_scale": repr(spec.record_scale),
             "scales": None if spec.scales is None else [repr(s) for s in spec.scales],
             "pulse": None if spec.pulse is None else {k: [repr(v) for v in vals] for k, vals in spec.pulse.items()},
             "records": [[n_, _record_digest(r)] for n_, r in zip(_all_record_labels(spec), spec.records)],
             "chunk_size": chunk, "options": options}
    sweep_id = hashlib.sha256(json.dumps(ident, sort_keys=True, default=repr).encode()).hexdigest()[:20]
    return _Plan(kind=kind, system=spec.system, axes=spec.axes, model=spec.model, modes=spec.modes,
                 record_scale=spec.record_scale, scales=spec.scales, pulse=spec.pulse,
                 n_records=len(spec.records), chunk_size=chunk, shape=shape, options=options,
                 sweep_id=sweep_id)


def _all_record_labels(spec: SweepSpec):
    if spec.pulse is None:
        return list(spec.record_names)
    return [f"{k}:{tp!r}" for k in spec.record_names for tp in spec.pulse["periods"]]


# =========================================================================== chunks
RESPONSE_FIELDS = {"theta_max": np.float64, "roof_displacement_max": np.float64, "base_shear_max": np.float64,
                   "overturned": np.bool_, "overturning_time": np.float64, "uplifts": np.int32,
                   "impacts": np.int32, "warned": np.bool_}
COLLAPSE_FIELDS = {"collapse_scale": np.float64, "lower_scale": np.float64, "censored": np.bool_,
                   "runs": np.int32}


def _hybrid(plan: _Plan, sys_shape, si: int) -> HybridSystem:
    idx = np.unravel_index(si, sys_shape) if sys_shape else ()
    system = _build_system(plan, tuple(int(i) for i in idx))
    k = system.building.stories if plan.model == "full" else plan.modes
    return HybridSystem(system, k)


def compute_chunk(plan: _Plan, records, cid: int) -> dict:
    """The results of chunk ``cid`` of a plan: a dict of 1-D arrays over its units."""
    start, stop = plan.chunk_range(cid)
    n = stop - start
    ns = len(plan.axes)
    sys_shape = plan.shape[:ns]
    idx = np.unravel_index(np.arange(start, stop), plan.shape)
    sflat = np.ravel_multi_index(idx[:ns], sys_shape) if ns else np.zeros(n, dtype=np.int64)
    load = idx[ns:]
    fields = RESPONSE_FIELDS if plan.kind == "response" else COLLAPSE_FIELDS
    out = {name: np.zeros(n, dtype=dt) for name, dt in fields.items()}
    current, hs = -1, None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for j in range(n):
            si = int(sflat[j])
            if si != current:
                hs, current = _hybrid(plan, sys_shape, si), si
            if plan.kind == "response":
                _response_unit(plan, records, hs, [int(a[j]) for a in load], out, j)
            else:
                _collapse_unit(plan, records, hs, int(load[0][j]), out, j)
    return out


def _response_unit(plan: _Plan, records, hs, load, out, j):
    factor = plan.record_scale
    li = 0
    if plan.scales is not None:
        factor = factor * plan.scales[load[li]]
        li += 1
    if plan.pulse is not None:
        factor = factor * plan.pulse["amplitudes"][load[li]]
        ri = load[li + 2] * len(plan.pulse["periods"]) + load[li + 1]
    else:
        ri = load[li]
    rec = records[ri]
    if factor != 1.0:
        rec = rec.scaled(factor)
    r = run_hybrid(hs, rec, model=plan.model, series=False, energy=False)
    out["theta_max"][j] = r.theta_max
    out["roof_displacement_max"][j] = r.roof_displacement_max
    out["base_shear_max"][j] = r.base_shear_max
    out["overturned"][j] = r.overturned
    out["overturning_time"][j] = np.nan if r.overturning_time is None else r.overturning_time
    out["uplifts"][j] = r.uplifts
    out["impacts"][j] = r.impacts
    out["warned"][j] = bool(r.warnings)


def _collapse_unit(plan: _Plan, records, hs, ri, out, j):
    from .fragility import collapse_scale
    rec = records[ri]
    if plan.record_scale != 1.0:
        rec = rec.scaled(plan.record_scale)
    res = collapse_scale(hs, rec, model=plan.model, **plan.options)
    out["collapse_scale"][j] = res.scale
    out["lower_scale"][j] = res.lower
    out["censored"][j] = res.censored
    out["runs"][j] = res.runs


# ---- chunk files ---------------------------------------------------------------------

def _chunk_path(folder: Path, cid: int) -> Path:
    return folder / f"chunk-{cid:05d}.nc"


def _write_chunk(folder: Path, plan: _Plan, cid: int, data: dict):
    import xarray as xr
    from ..io.output import atomic_path
    start, stop = plan.chunk_range(cid)
    ds = xr.Dataset({k: ("index", v) for k, v in data.items()},
                    coords={"index": np.arange(start, stop)},
                    attrs={"sweep_id": plan.sweep_id, "kind": plan.kind, "chunk": cid, "start": start,
                           "stop": stop, "rockflex_version": _version()})
    with atomic_path(_chunk_path(folder, cid)) as tmp:
        ds.to_netcdf(tmp, engine="scipy")       # NetCDF3: 2.5 ms a chunk, netCDF4/HDF5 ~14 ms


def _read_chunk(path: Path, plan: _Plan, cid: int):
    """A finished chunk's data, None if the file is unreadable or incomplete (it will be
    computed again); InputError if it belongs to another sweep."""
    import xarray as xr
    try:
        with xr.open_dataset(path, engine="scipy") as ds:
            ds.load()
    except Exception:                       # unreadable: compute it again
        return None
    if ds.attrs.get("sweep_id") != plan.sweep_id:
        raise InputError("out", f"{path.parent} holds chunks of another sweep ({path.name}: sweep "
                         f"{ds.attrs.get('sweep_id')}, this one is {plan.sweep_id}); remove them or "
                         f"choose another folder")
    start, stop = plan.chunk_range(cid)
    fields = RESPONSE_FIELDS if plan.kind == "response" else COLLAPSE_FIELDS
    if ds.sizes.get("index") != stop - start or any(k not in ds for k in fields):
        return None
    return {k: ds[k].values.astype(dt) for k, dt in fields.items()}


# =========================================================================== execution
_WORKER = {}


def _init_worker(plan, records):
    _WORKER["plan"], _WORKER["records"] = plan, records


def _worker_chunk(cid):
    return cid, compute_chunk(_WORKER["plan"], _WORKER["records"], cid)


class _Payload:
    """The plan and the records as one object (one Dask future, scattered once)."""

    def __init__(self, plan, records):
        self.plan, self.records = plan, records


def _dask_chunk(payload, cid):
    return cid, compute_chunk(payload.plan, payload.records, cid)


def _mp_context():
    """``fork`` when this process has one thread (workers start at once, the records
    and the compiled engine inherited); otherwise — forking a threaded process is
    unsafe — ``forkserver`` with rockflex preloaded (no re-import of ``__main__``), and
    ``spawn`` where neither exists."""
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["rockflex.sweep"])
        return ctx
    return multiprocessing.get_context("spawn")


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _progress(enabled: bool, unit: str):
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TextColumn,
                               TimeElapsedColumn, TimeRemainingColumn)
    from rich.text import Text

    class Rate(ProgressColumn):
        def render(self, task):
            speed = task.finished_speed or task.speed
            return Text("" if speed is None else f"{speed:,.0f} {unit}/s", style="progress.data.speed")

    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), Rate(),
                    TimeElapsedColumn(), TimeRemainingColumn(), console=Console(stderr=True),
                    disable=not enabled, transient=False)


def execute(plan: _Plan, records, *, folder=None, workers=None, scheduler=None, client=None,
            progress=False, description="sweep", _stop_after=None) -> tuple[dict, dict]:
    """Run every chunk of ``plan`` not already in ``folder``; returns (the concatenated
    flat results, run information)."""
    t_start = time.perf_counter()
    results = {}
    if folder is not None:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        for stale in folder.glob(".chunk-*"):
            stale.unlink(missing_ok=True)
        for cid in range(plan.n_chunks):
            path = _chunk_path(folder, cid)
            if path.exists():
                data = _read_chunk(path, plan, cid)
                if data is not None:
                    results[cid] = data
        for path in folder.glob("chunk-*.nc"):       # chunks beyond this plan
            m = re.fullmatch(r"chunk-(\d+)\.nc", path.name)
            if m and int(m.group(1)) >= plan.n_chunks:
                _read_chunk(path, plan, int(m.group(1)))
    reused = len(results)
    missing = [cid for cid in range(plan.n_chunks) if cid not in results]
    done_units = sum(plan.chunk_range(c)[1] - plan.chunk_range(c)[0] for c in results)
    unit = "analyses" if plan.kind == "response" else "searches"
    n_workers = default_workers() if workers is None else int(workers)
    if n_workers < 1:
        raise InputError("workers", f"must be at least 1, got {workers}")
    backend = "none" if not missing else "dask" if (client is not None or scheduler is not None) else (
        "serial" if n_workers == 1 or len(missing) <= 1 else "processes")
    computed = 0

    def finish(cid, data, bar, task):
        nonlocal computed
        if folder is not None:
            _write_chunk(folder, plan, cid, data)
        results[cid] = data
        computed += 1
        start, stop = plan.chunk_range(cid)
        bar.advance(task, stop - start)
        if _stop_after is not None and computed >= _stop_after:
            raise _Interrupted(computed)

    if missing:
        if backend == "serial":
            with _progress(progress, unit) as bar:
                task = bar.add_task(description, total=plan.n_units, completed=done_units)
                for cid in missing:
                    finish(cid, compute_chunk(plan, records, cid), bar, task)
        elif backend == "processes":
            n_workers = min(n_workers, len(missing))
            pool = concurrent.futures.ProcessPoolExecutor(
                max_workers=n_workers, mp_context=_mp_context(),
                initializer=_init_worker, initargs=(plan, records))
            try:
                futures = [pool.submit(_worker_chunk, cid) for cid in missing]
                with _progress(progress, unit) as bar:
                    task = bar.add_task(description, total=plan.n_units, completed=done_units)
                    for fut in concurrent.futures.as_completed(futures):
                        cid, data = fut.result()
                        finish(cid, data, bar, task)
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)
                raise
            pool.shutdown(wait=True)
        else:
            n_workers = _run_dask(plan, records, missing, client, scheduler, progress, unit, description,
                                  done_units, finish)
    flat = {}
    if plan.n_chunks:
        for name in results[0]:
            flat[name] = np.concatenate([results[c][name] for c in range(plan.n_chunks)])
    seconds = time.perf_counter() - t_start
    new_units = plan.n_units - done_units
    info = {"sweep_id": plan.sweep_id, "units": plan.n_units, "chunks": plan.n_chunks,
            "computed_chunks": computed, "reused_chunks": reused, "backend": backend,
            "workers": {"none": 0, "serial": 1}.get(backend, n_workers), "seconds": seconds,
            "rate": new_units / seconds if new_units and seconds > 0 else None}
    return flat, info


class _Interrupted(Exception):
    """Raised by the ``_stop_after`` test hook after that many chunks were written."""


def _run_dask(plan, records, missing, client, scheduler, progress, unit, description, done_units, finish):
    try:
        from distributed import Client, as_completed
    except ImportError as exc:                # pragma: no cover - dependency
        raise InputError("scheduler", "running on a Dask cluster needs dask[distributed]") from exc
    own = client is None
    if own:
        try:
            client = Client(scheduler, timeout="30s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError("scheduler", f"cannot connect to {scheduler}: {exc}") from None
    futures = []
    try:
        n_workers = max(1, sum(client.nthreads().values()))
        payload = client.scatter(_Payload(plan, records), broadcast=True, hash=False)
        futures = [client.submit(_dask_chunk, payload, cid, pure=False) for cid in missing]
        with _progress(progress, unit) as bar:
            task = bar.add_task(description, total=plan.n_units, completed=done_units)
            for fut, (cid, data) in as_completed(futures, with_results=True):
                finish(cid, data, bar, task)
        return n_workers
    finally:
        if futures:
            client.cancel(futures)
        if own:
            client.close()


# =========================================================================== sweeps
def _as_spec(spec, fields: dict, base_dir=None) -> SweepSpec:
    if spec is not None and fields:
        raise InputError("spec", f"give a specification or its fields ({', '.join(fields)}), not both")
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, (str, os.PathLike)):
        return load_spec(spec)
    if isinstance(spec, dict):
        return spec_from_dict(spec, base_dir=base_dir or ".")
    if spec is None:
        return spec_from_dict({k: v for k, v in fields.items() if v is not None}, base_dir=base_dir or ".")
    raise InputError("spec", "must be a SweepSpec, a file path or a dictionary")


def run_sweep(spec=None, *, out=None, workers=None, scheduler=None, client=None, progress=False,
              base_dir=None, **fields):
    """Run a sweep; returns its results as an :class:`xarray.Dataset` (module docstring).

    Parameters
    ----------
    spec : :class:`SweepSpec`, a spec file path, or a dictionary — or give its keys as
        keyword arguments instead: ``system``, ``sweep``, ``records``, ``model``,
        ``chunk_size``, ``fragility``
    out : folder for the chunk files (``out/chunks/``): a rerun resumes; None keeps
        everything in memory
    workers : local processes (default: all cores; 1 runs in this process)
    scheduler : address of a Dask scheduler (``"tcp://host:8786"``), or
    client : a :class:`distributed.Client` — the same chunks run on that cluster
    progress : show a progress bar (rich, on stderr) with the analyses per second
    base_dir : folder that relative record paths are taken from (dictionary specs)
    """
    spec = _as_spec(spec, fields, base_dir)
    ds, _ = _sweep(spec, out=out, workers=workers, scheduler=scheduler, client=client, progress=progress)
    return ds


def _sweep(spec: SweepSpec, *, out=None, workers=None, scheduler=None, client=None, progress=False,
           _stop_after=None):
    plan = _make_plan(spec, "response")
    folder = None if out is None else Path(out) / "chunks"
    flat, info = execute(plan, spec.records, folder=folder, workers=workers, scheduler=scheduler,
                         client=client, progress=progress, description="spectrum", _stop_after=_stop_after)
    return _assemble(spec, plan, flat), info


def system_coordinates(spec: SweepSpec) -> dict:
    """Per system point: T1, theta_ov, p, p_over_omega1, roof_height, weight (arrays over
    the system axes)."""
    sys_shape = tuple(len(a[2]) for a in spec.axes)
    names = ("T1", "theta_ov", "p", "p_over_omega1", "roof_height", "weight")
    coords = {k: np.zeros(sys_shape) for k in names}
    for idx in np.ndindex(*sys_shape):
        s = _build_system(spec, idx)
        b = s.building
        T1 = float(b.modes.periods[0])
        p = math.sqrt(-s.p2)
        vals = (T1, s.overturning_angle, p, p * T1 / (2 * math.pi), float(b.heights[-1]), b.total_mass * G)
        for k, v in zip(names, vals):
            coords[k][idx] = v
    return coords


def _assemble(spec: SweepSpec, plan: _Plan, flat: dict):
    import xarray as xr
    from .fragility import pseudo_acceleration, SA_DAMPING

    dims, shape = spec.dims, spec.shape
    ns = len(spec.axes)
    sys_dims = dims[:ns]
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
        coords["sa_t1"] = (sys_dims + ("record",), _sa_grid(spec, sc["T1"], SA_DAMPING, pseudo_acceleration))
    else:
        tp = np.array(spec.pulse["periods"])
        amp = np.array(spec.pulse["amplitudes"])
        coords["omega_p_over_p"] = (("pulse_period",) + sys_dims,
                                    (2 * np.pi / tp).reshape((-1,) + (1,) * ns) / sc["p"][None])
        coords["amplitude_ratio"] = (("pulse_amplitude",) + sys_dims,
                                     (amp * spec.record_scale).reshape((-1,) + (1,) * ns)
                                     / (G * sc["theta_ov"][None]))
    data = {k: (dims, v.reshape(shape)) for k, v in flat.items()}
    ds = xr.Dataset(data, coords=coords)
    ds["theta_ratio"] = ds["theta_max"] / ds["theta_ov"]
    ds["roof_drift_ratio"] = ds["roof_displacement_max"] / ds["roof_height"]
    ds["base_shear_coefficient"] = ds["base_shear_max"] / ds["weight"]
    ds = ds[[*RESPONSE_VARIABLES, "overturned", "overturning_time", "uplifts", "impacts", "warned"]]
    ds = ds.transpose(*dims)
    for k in list(ds.variables):
        if k in _ATTRS:
            ds[k].attrs = {"long_name": _ATTRS[k][0], "units": _ATTRS[k][1]}
    ds.attrs = {"title": "rockflex response spectrum", "sweep_id": plan.sweep_id, "model": spec.model,
                "modes": "all" if spec.modes is None else spec.modes, "rockflex_version": _version(),
                "spec": json.dumps(spec.document, default=str),
                "conventions": "SI units (m, s, kg, N, rad); pga and sa_t1 in g; θ_max = θ_ov for overturned runs"}
    return ds


def _sa_grid(spec: SweepSpec, T1, damping, pseudo_acceleration):
    """Sa(T_1) [g] over (system axes, record)."""
    unique = np.unique(T1)
    table = np.array([pseudo_acceleration(r, unique, damping) for r in spec.records]).T   # (T, rec)
    pos = np.searchsorted(unique, T1)
    return table[pos] * spec.record_scale / G


def summarize(ds):
    """Statistics across records: quantiles 0.16, 0.5, 0.84 of the response variables
    (dim ``quantile``), ``overturned_fraction``, ``uplifted_fraction`` and ``records``
    (their number). Every record counts (an overturned run with θ_max = θ_ov)."""
    resp = [v for v in RESPONSE_VARIABLES if v in ds]
    out = ds[resp].quantile(list(QUANTILES), dim="record")
    out["overturned_fraction"] = ds["overturned"].astype(float).mean("record")
    out["uplifted_fraction"] = (ds["uplifts"] > 0).astype(float).mean("record")
    out["overturned_fraction"].attrs = {"long_name": "fraction of records that overturn", "units": "1"}
    out["uplifted_fraction"].attrs = {"long_name": "fraction of records that uplift", "units": "1"}
    out = out.assign_coords(records=ds.sizes["record"])
    keep = {k: v for k, v in ds.coords.items() if "record" not in v.dims and k not in out.coords}
    out = out.assign_coords(keep)
    for k in resp:
        out[k].attrs = dict(ds[k].attrs)
    out.attrs = dict(ds.attrs, title="rockflex response spectrum: statistics across records")
    return out


# =========================================================================== figures
_PLOT_VARIABLES = (("theta_ratio", "θ_max / θ_ov"), ("roof_drift_ratio", "roof drift ratio"),
                   ("base_shear_coefficient", "V_b,max / W"), ("overturned_fraction", "fraction overturned"),
                   ("overturned", "overturned"))


def plot_spectra(summary, path, *, x=None, dimensionless=False, select=None, title=""):
    """Spectra from a :func:`summarize` dataset: one panel per response variable, the
    response against T_1 (or the pulse period), one curve per aspect ratio, the median
    with a 16–84 % band. ``dimensionless``: against p/ω_1 (records) or ω_p/p (pulses).
    ``select``: {dim: value} for the other dims (default: their first values). A
    :func:`run_sweep` dataset works too (one curve per aspect ratio, no band; select
    the record)."""
    import matplotlib
    from matplotlib.figure import Figure
    from ..io.output import atomic_path, check_plot_path

    path = check_plot_path(path)
    s = summary
    if x is None:
        x = "pulse_period" if "pulse_period" in s.dims else "period"
    if x not in s.dims:
        raise InputError("plot", f"the spectrum has no {x} axis to plot against")
    hue = "aspect_ratio" if "aspect_ratio" in s.dims and x != "aspect_ratio" else None
    sel = {d: s[d].values[0] for d in s.dims if d not in (x, hue, "quantile")}
    sel.update(select or {})
    s = s.sel({k: v for k, v in sel.items() if k in s.dims})
    if dimensionless:
        xcoord, xlabel = ("omega_p_over_p", "ω_p / p") if x == "pulse_period" else ("p_over_omega1", "p / ω₁")
    else:
        xcoord, xlabel = x, {"period": "T₁ [s]", "pulse_period": "T_p [s]"}.get(x, x)
    hues = list(s[hue].values) if hue else [None]
    variables = [(v, lab) for v, lab in _PLOT_VARIABLES if v in s]
    height = 2.4 * len(variables) + 0.6
    fig = Figure(figsize=(7.5, height))
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.45 / height, top=1 - 0.3 / height, hspace=0.1)
    axes = fig.subplots(len(variables), 1, sharex=True, squeeze=False)[:, 0]
    cmap = matplotlib.colormaps["viridis"]
    for ax, (var, label) in zip(axes, variables):
        for i, h in enumerate(hues):
            c = cmap(i / max(1, len(hues) - 1) * 0.9)
            sub = s if h is None else s.sel({hue: h})
            xs = np.asarray(sub[xcoord].values, dtype=float)
            order = np.argsort(xs)
            xs = xs[order]
            name = None if h is None else f"{hue.replace('_', ' ')} {h:g}"
            if "quantile" in sub[var].dims:
                med = sub[var].sel(quantile=0.5).values[order]
                lo, hi = sub[var].sel(quantile=QUANTILES[0]).values[order], sub[var].sel(quantile=QUANTILES[-1]).values[order]
                ax.fill_between(xs, lo, hi, color=c, alpha=0.18, lw=0)
                ax.plot(xs, med, color=c, lw=1.4, label=name)
            else:
                ax.plot(xs, sub[var].values.astype(float)[order], color=c, lw=1.4, label=name)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if var in ("overturned_fraction", "overturned"):
            ax.set_ylim(-0.03, 1.03)
    if hue:
        axes[0].legend(fontsize=7, ncol=min(4, len(hues)))
    axes[-1].set_xlabel(xlabel)
    where = ", ".join(f"{k} = {_fmt(v)}" for k, v in sel.items() if k in summary.dims)
    n_rec = int(summary.coords["records"]) if "records" in summary.coords else 0
    band = (f"median and 16–84 % of {n_rec} records" if n_rec > 1 else "") if "quantile" in s.dims else ""
    parts = [f"{summary.attrs.get('model', '')} model", band, where]
    axes[0].set_title(title or "; ".join(p for p in parts if p), fontsize=9)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format=path.suffix[1:].lower())
    return path


def _fmt(v):
    if isinstance(v, (float, np.floating)):
        return f"{float(v):g}"
    return str(v)


def _combinations(summary, x, hue, limit=48):
    others = [d for d in summary[RESPONSE_VARIABLES[0]].dims if d not in (x, hue, "quantile")]
    if not others:
        return [{}]
    grids = [list(summary[d].values) for d in others]
    combos = []
    for vals in np.ndindex(*[len(g) for g in grids]):
        combos.append({d: grids[i][j] for i, (d, j) in enumerate(zip(others, vals))})
        if len(combos) >= limit:
            break
    return combos


def write_spectra_figures(summary, out_dir, ds=None) -> list[Path]:
    """``spectra[-<dims>].png`` (against T_1 or T_p) and ``spectra-dimensionless[-<dims>].png``
    (against p/ω_1 or ω_p/p), one pair per combination of the other swept dims (at most
    48). Pulse sweeps plot ``ds`` (the :func:`run_sweep` results) with one figure per
    pulse kind rather than statistics across kinds. Returns the paths."""
    out_dir = Path(out_dir)
    x = "pulse_period" if "pulse_period" in summary.dims else "period"
    if x == "pulse_period" and ds is not None:
        summary = ds
    if x not in summary.dims or summary.sizes[x] < 2:
        return []
    hue = "aspect_ratio" if "aspect_ratio" in summary.dims else None
    paths = []
    for combo in _combinations(summary, x, hue):
        tag = "".join(f"-{'' if d == 'record' else d}{_fmt(v)}" for d, v in combo.items() if summary.sizes[d] > 1)
        tag = re.sub(r"[^A-Za-z0-9_.+-]", "_", tag)
        for dimless, stem in ((False, "spectra"), (True, "spectra-dimensionless")):
            paths.append(plot_spectra(summary, out_dir / f"{stem}{tag}.png", x=x, dimensionless=dimless,
                                      select=combo))
    return paths


# =========================================================================== the command
def _write_netcdf(ds, path: Path):
    from ..io.output import atomic_path
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp)


def spectrum_command(spec_path, out_dir, scheduler=None, workers=None, *, client=None,
                     progress=True, figures=True) -> dict:
    """``rockflex spectrum SPEC --out DIR [--scheduler ADDRESS] [--workers N]``.

    Runs the sweep of ``spec_path`` (resuming from ``out_dir/chunks``), writes
    ``spectrum.nc`` (all analyses), ``summary.nc`` (statistics across records), the
    spectra figures, and — when the spec asks for it — ``fragility.nc``,
    ``fragility.csv`` and the fragility figures. Returns a JSON-ready dict: ``out``,
    ``analyses``, ``chunks``, ``computed_chunks``, ``reused_chunks``, ``backend``,
    ``workers``, ``seconds``, ``analyses_per_second``, ``files`` (and ``fragility``).
    ``figures=False`` skips the figures (about a second each).
    """
    spec = load_spec(spec_path)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("out", f"not a folder: {out}")
    out.mkdir(parents=True, exist_ok=True)
    if workers is not None:
        _whole("workers", workers, minimum=1)
    ds, info = _sweep(spec, out=out, workers=workers, scheduler=scheduler, client=client, progress=progress)
    summary = summarize(ds)
    files = [out / "spectrum.nc", out / "summary.nc"]
    _write_netcdf(ds, files[0])
    _write_netcdf(summary, files[1])
    if figures:
        files += write_spectra_figures(summary, out, ds)
    doc = {"out": str(out), "analyses": info["units"], "chunks": info["chunks"],
           "computed_chunks": info["computed_chunks"], "reused_chunks": info["reused_chunks"],
           "backend": info["backend"], "workers": info["workers"], "seconds": round(info["seconds"], 3),
           "analyses_per_second": None if info["rate"] is None else round(info["rate"], 1),
           "overturned_fraction": float(ds["overturned"].mean())}
    if spec.fragility is not None:
        from .fragility import fragility_sweep, write_fragility_outputs
        fr, finfo = fragility_sweep(spec, out=out, workers=workers, scheduler=scheduler, client=client,
                                    progress=progress, _info=True)
        files += write_fragility_outputs(fr, out, figures=figures)
        doc["fragility"] = {"searches": finfo["units"], "computed_chunks": finfo["computed_chunks"],
                            "reused_chunks": finfo["reused_chunks"], "seconds": round(finfo["seconds"], 3)}
        if fr["median_pga"].size == 1:
            doc["fragility"].update(median_pga=float(fr["median_pga"]), beta_pga=float(fr["beta_pga"]),
                                    median_sa=float(fr["median_sa"]), beta_sa=float(fr["beta_sa"]))
    doc["files"] = [str(f) for f in files]
    return doc
