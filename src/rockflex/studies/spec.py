"""Sweep specifications: read a spec file or dictionary, validate every key (errors name the
field), and build the system at any grid point. The keys are described in docs/sweeps.md."""
from __future__ import annotations

import copy
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import validate
from ..errors import InputError
from ..io.systems import PRESETS, check_keys, preset, read_system_dict, system_from_dict
from ..model.overturning import DEFAULT_RULE, check_rule
from ..simulate import model_modes
from .axes import axis_values, whole
from .record_set import record_set

__all__ = ["SYSTEM_AXES", "FIELD_ALTERNATIVES", "SweepSpec", "load_spec", "spec_from_dict", "as_spec",
           "build_system"]

SYSTEM_AXES = {"stories": ("building", "stories"), "damping": ("building", "damping"),
               "period": ("building", "period"), "aspect_ratio": ("base", "aspect_ratio")}
"""Named system axes, in their canonical order, and the system field each one sets."""

# a swept field overrides the system's value of that field and of its alternatives
_ALTERNATIVES = {
    ("base", "aspect_ratio"): (("base", "half_width"), ("base", "column_half_width")),
    ("base", "half_width"): (("base", "aspect_ratio"),),
    ("base", "column_half_width"): (("base", "aspect_ratio"),),
    ("base", "eta"): (("base", "cap_mass"),),
    ("base", "cap_mass"): (("base", "eta"),),
    ("base", "gamma"): (("base", "column_mass"),),
    ("base", "column_mass"): (("base", "gamma"),),
}

FIELD_ALTERNATIVES = _ALTERNATIVES
"""Setting a system field overrides its alternatives: {(table, key): ((table, key), …)}."""

_TOP_KEYS = ("system", "sweep", "records", "model", "chunk_size", "fragility")
_MODEL_KEYS = ("kind", "modes", "overturning")
_FRAGILITY_KEYS = ("ladder", "rtol", "start", "max_scale", "method")
_POSITIVE_FIELDS = ("period", "aspect_ratio", "half_width", "column_half_width", "column_half_height",
                    "story_height", "story_mass", "gamma", "eta", "beam_column_ratio")


@dataclass(frozen=True, eq=False)
class SweepSpec:
    """A validated sweep specification (docs/sweeps.md).

    Attributes
    ----------
    system : dict, the system template (swept fields and their alternatives removed)
    axes : tuple of (name, field path (table, key), values tuple) — the system axes in
        canonical order
    scales : tuple of floats or None (the ``scale`` axis)
    records : tuple of :class:`~rockflex.io.records.Record` (for pulses: kind-major,
        unit amplitude [m/s²], one per kind and pulse period)
    record_names : tuple of str (the ``record`` coordinate; pulse kinds for pulses)
    record_scale : float, ``records.scale`` (times the unit factor for pulses)
    pulse : dict or None (``periods``, ``amplitudes`` tuples)
    model : "surrogate" | "full";  modes : int or None (full)
    overturning : the overturning rule (``model.overturning``; :mod:`rockflex.model.overturning`)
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
    overturning: str = DEFAULT_RULE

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
        """Length of each of :attr:`dims`."""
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
    :class:`~rockflex.io.records.Record` objects or a suite name."""
    if not isinstance(data, dict):
        raise InputError("spec", "must be a table of keys and values")
    unknown = [k for k in data if k not in _TOP_KEYS]
    if unknown:
        raise InputError(str(unknown[0]), f"unknown key (allowed: {', '.join(_TOP_KEYS)})")
    base_dir = Path(base_dir)
    if "system" not in data:
        raise InputError("system", "missing")
    system = _system_template(data["system"], base_dir)
    ordered, scales, extra_records = _sweep_axes(data.get("sweep", {}))
    _check_axes(ordered, system)
    for (_, (table, key), _) in ordered:          # the template: swept fields and alternatives removed
        system[table].pop(key, None)
        for alt_table, alt_key in _ALTERNATIVES.get((table, key), ()):
            system[alt_table].pop(alt_key, None)

    model, modes = _model(data.get("model", {"kind": "surrogate"}))
    overturning = _overturning(data.get("model", {}))
    recs = record_set(data.get("records"), extra_records, base_dir)
    chunk = data.get("chunk_size")
    if chunk is not None:
        chunk = whole("chunk_size", chunk, minimum=1)
    frag = _fragility_options(data.get("fragility"))
    if frag is not None and recs.pulse is not None:
        raise InputError("fragility",
                         "needs recorded ground motions (records.files, suite or names), not pulses")
    spec = SweepSpec(system=system, axes=tuple(ordered), scales=scales, records=recs.records,
                     record_names=recs.names, record_scale=recs.scale, pulse=recs.pulse,
                     model=model, modes=modes, chunk_size=chunk, fragility=frag, document={},
                     overturning=overturning)
    _check_systems(spec)
    doc = {"system": system, "sweep": {name: list(values) for name, _, values in ordered},
           "records": recs.document, "model": {"kind": model, "modes": modes, "overturning": overturning},
           "chunk_size": chunk,
           "fragility": frag}
    if scales is not None:
        doc["sweep"]["scale"] = list(scales)
    object.__setattr__(spec, "document", doc)
    return spec


def as_spec(spec, fields: dict, base_dir=None) -> SweepSpec:
    """A :class:`SweepSpec` from a spec, a file path, a dictionary — or, with ``spec``
    None, from the spec's keys given as ``fields``."""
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


# ---- the system and the axes ---------------------------------------------------------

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


def _sweep_axes(sweep):
    """The ``sweep`` table: (system axes in canonical order, scales or None, extra records)."""
    if sweep is None:
        sweep = {}
    if not isinstance(sweep, dict):
        raise InputError("sweep", "must be a table of axes")
    axes, dotted, scales, extra_records = {}, [], None, []
    for name, value in sweep.items():
        fld = f"sweep.{name}"
        if name == "scale":
            scales = tuple(axis_values(fld, value, minimum=0.0, strict=False))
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
    return [axes[n] for n in SYSTEM_AXES if n in axes] + dotted, scales, extra_records


def _check_axes(ordered, system: dict):
    """No field swept twice, nor together with its alternative; stories only of uniform buildings."""
    paths = [a[1] for a in ordered]
    if len(set(paths)) != len(paths):
        dup = next(p for p in paths if paths.count(p) > 1)
        raise InputError(f"sweep.{'.'.join(dup)}", "swept twice (by name and as a dotted field)")
    for (name, (table, key), _values) in ordered:
        for alt_table, alt_key in _ALTERNATIVES.get((table, key), ()):
            if (alt_table, alt_key) in paths:
                raise InputError(f"sweep.{name}", f"cannot be swept together with {alt_table}.{alt_key}")
        if key == "stories" and system["building"].get("kind") == "custom":
            raise InputError(f"sweep.{name}", "only uniform buildings (shear, flexural, frame) have a number "
                             "of stories to sweep")


def _system_axis(name: str, path, value):
    table, key = path
    fld = f"sweep.{name}"
    if key == "stories":
        values = [int(v) for v in axis_values(fld, value, minimum=1.0, integer=True)]
    elif key == "damping":
        values = axis_values(fld, value, minimum=0.0, strict=False)
        if any(v >= 1.0 for v in values):
            raise InputError(fld, "damping ratios must be below 1")
    elif key in _POSITIVE_FIELDS:
        values = axis_values(fld, value, minimum=0.0, strict=True)
    elif key == "columns":
        values = [int(v) for v in axis_values(fld, value, minimum=1.0, integer=True)]
    else:
        values = axis_values(fld, value)
    return (name, path, tuple(values))


# ---- model and fragility options ------------------------------------------------------

def _model(value):
    if isinstance(value, str):
        value = {"kind": value}
    if not isinstance(value, dict):
        raise InputError("model", "must be a table {kind, modes} or 'surrogate' / 'surrogate-ma' / 'full'")
    check_keys(value, _MODEL_KEYS, "model")
    kind = value.get("kind", "surrogate")
    if kind not in ("surrogate", "surrogate-ma", "full"):
        raise InputError("model.kind", f"must be 'surrogate', 'surrogate-ma' or 'full', got {kind!r}")
    if kind == "full":
        if value.get("modes") is not None:
            raise InputError("model.modes",
                             "the full model keeps all modes; give modes only for the surrogate")
        return "full", None
    return kind, whole("model.modes", value.get("modes", 1), minimum=1)


def _overturning(value) -> str:
    """``model.overturning`` (default the free-motion rule), checked."""
    rule = value.get("overturning", DEFAULT_RULE) if isinstance(value, dict) else DEFAULT_RULE
    try:
        return check_rule(rule)
    except InputError as exc:
        raise InputError("model.overturning", exc.message) from None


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
            x = validate.number(f"fragility.{key}", v)
            if x <= 0 or (key == "ladder" and x <= 1.0):
                bound = "> 1" if key == "ladder" else "> 0"
                raise InputError(f"fragility.{key}", f"must be {bound}, got {x:g}")
            out[key] = x
    return out


# ---- systems at grid points -----------------------------------------------------------

def _check_systems(spec: SweepSpec):
    """Build the corner systems of the grid so that bad values fail before any work."""
    if not spec.axes:
        build_system(spec, ())
        return
    sizes = [len(a[2]) for a in spec.axes]
    corners = {tuple(0 if (c >> i) & 1 == 0 else s - 1 for i, s in enumerate(sizes))
               for c in range(2 ** min(len(sizes), 6))}
    for idx in sorted(corners):
        build_system(spec, idx)


def build_system(spec, idx):
    """The :class:`~rockflex.model.rocking.RockingSystem` at grid point ``idx`` (one index
    per system axis) of a :class:`SweepSpec` or a :class:`~rockflex.studies.plan.Plan`
    (anything with ``system``, ``axes``, ``model``, ``modes``); errors name the point."""
    d = copy.deepcopy(spec.system)
    for (_name, (table, key), values), i in zip(spec.axes, idx):
        d[table][key] = values[i]
    try:
        system = system_from_dict(d)
    except InputError as exc:
        where = ", ".join(f"{a[0]} = {a[2][i]:g}" for a, i in zip(spec.axes, idx))
        raise InputError(f"system.{exc.field}", exc.message + (f" (at {where})" if where else "")) from None
    try:
        model_modes(system, spec.model, spec.modes)
    except InputError as exc:
        raise InputError("model.modes", exc.message) from None
    return system
