"""The record set of a sweep specification (its ``records`` table and ``sweep.record``):
recorded motions from files, FEMA P695 suites and names, or families of pulses."""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from .. import validate
from ..constants import G
from ..errors import InputError
from ..io.records import Record, cycloidal_pulse, get_record, read_record, ricker, sine_pulse, suite_records
from ..io.systems import check_keys
from .axes import axis_values

__all__ = ["PULSE_KINDS", "RecordSet", "record_set"]

PULSE_KINDS = ("sine", "cycloidal-a", "cycloidal-b", "ricker")
_RECORD_KEYS = ("files", "suite", "names", "units", "dt", "scale", "pulse")
_PULSE_KEYS = ("kind", "period", "amplitude", "dt", "cycles", "duration")


@dataclass(frozen=True)
class RecordSet:
    """records : tuple of Record (pulses: kind-major, unit amplitude [m/s²], one per kind
    and period);  names : the ``record`` coordinate (pulse kinds for pulses);  scale :
    ``records.scale`` (times the unit factor for pulses);  pulse : None or {``periods``,
    ``amplitudes``};  document : the table as JSON-ready data."""

    records: tuple
    names: tuple
    scale: float
    pulse: dict | None
    document: dict


def record_set(value, extra: list, base_dir: Path) -> RecordSet:
    """Validate a ``records`` table (or a suite name, a Record, a list of Records) plus the
    ``sweep.record`` entries ``extra``; relative paths are taken from ``base_dir``."""
    if value is None:
        value = {}
    if isinstance(value, str):
        value = {"suite": value}
    elif isinstance(value, Record):
        value = [value]
    if isinstance(value, (list, tuple)):
        return _record_objects(list(value), extra)
    if not isinstance(value, dict):
        raise InputError("records", "must be a table (files, suite, names, pulse, ...), a suite name or "
                         "a list of records")
    check_keys(value, _RECORD_KEYS, "records")
    units = value.get("units", "g")
    unit = _unit_factor(units)
    scale = validate.non_negative("records.scale", value.get("scale", 1.0))
    dt = value.get("dt")
    if dt is not None:
        dt = validate.number("records.dt", dt)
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
    records, sources = _recorded(value, extra, base_dir, units, dt)
    names = _unique_names([r.name for r in records], sources)
    doc.update(sources=sources, dt=dt)
    return RecordSet(tuple(records), tuple(names), scale, None, doc)


def _unit_factor(units) -> float:
    key = str(units).strip().lower().replace(" ", "")
    if key == "g":
        return G
    if key in ("m/s2", "m/s^2", "m/s**2"):
        return 1.0
    raise InputError("records.units", f"must be 'g' or 'm/s2', got {units!r}")


def _recorded(value: dict, extra: list, base_dir: Path, units, dt) -> tuple[list, list]:
    """The recorded motions in order — files, suites, names, ``sweep.record`` — and the
    source of each (what names them when their own names repeat)."""
    records, sources = [], []

    def add(rec, source):
        records.append(rec)
        sources.append(source)

    for i, f in enumerate(_listed(value, "files", "must be a list of file paths")):
        add(_read_file(f"records.files[{i}]", f, base_dir, units, dt), str(f))
    suites = value.get("suite", [])
    for s in [suites] if isinstance(suites, str) else suites:
        try:
            recs = suite_records(s)
        except InputError as exc:
            raise InputError("records.suite", exc.message) from None
        for r in recs:
            add(r, f"{s}:{r.name}")
    for i, n in enumerate(_listed(value, "names", "must be a list of record names")):
        try:
            add(get_record(str(n)), str(n))
        except InputError as exc:
            raise InputError(f"records.names[{i}]", exc.message) from None
    for i, item in enumerate(extra):
        rec = _extra_record(f"sweep.record[{i}]", item, base_dir, units, dt)
        add(rec, rec.name if isinstance(item, Record) else item)
    if not records:
        raise InputError("records", "no records (give records.files, records.suite, records.names, "
                         "records.pulse or sweep.record)")
    return records, sources


def _listed(value: dict, key: str, message: str) -> list:
    items = value.get(key, [])
    if isinstance(items, str):
        items = [items]
    if not isinstance(items, list):
        raise InputError(f"records.{key}", message)
    return items


def _extra_record(fld: str, item, base_dir: Path, units, dt) -> Record:
    """A ``sweep.record`` entry: a Record, a file, or a record name."""
    if isinstance(item, Record):
        return item
    if not isinstance(item, str):
        raise InputError(fld, "must be a record name or a file path")
    p = Path(item)
    p = p if p.is_absolute() else base_dir / p
    if p.is_file():
        return _read_file(fld, item, base_dir, units, dt)
    try:
        return get_record(item)
    except InputError as exc:
        raise InputError(fld, f"neither a file nor a record name ({exc.message})") from None


def _record_objects(items: list, extra: list) -> RecordSet:
    records = []
    for i, r in enumerate(items + extra):
        if not isinstance(r, Record):
            raise InputError(f"records[{i}]",
                             "must be a rockflex Record (a list of records), or give a table")
        records.append(r)
    if not records:
        raise InputError("records", "no records")
    names = [r.name or f"record-{i}" for i, r in enumerate(records)]
    names = _unique_names(names, [f"record-{i}" for i in range(len(names))])
    return RecordSet(tuple(records), tuple(names), 1.0, None,
                     {"units": "m/s2", "scale": 1.0, "sources": list(names)})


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
        message = f"{exc.field}: {exc.message}" if exc.field != "record" else exc.message
        raise InputError(fld, message) from None


# ---- pulses ---------------------------------------------------------------------------

def _pulses(value, unit: float, scale: float, doc: dict) -> RecordSet:
    if not isinstance(value, dict):
        raise InputError("records.pulse", "must be a table (kind, period, amplitude, ...)")
    check_keys(value, _PULSE_KEYS, "records.pulse")
    kinds = _pulse_kinds(value.get("kind", "sine"))
    for key in ("period", "amplitude"):
        if key not in value:
            raise InputError(f"records.pulse.{key}", "missing")
    periods = tuple(axis_values("records.pulse.period", value["period"], minimum=0.0))
    amplitudes = tuple(axis_values("records.pulse.amplitude", value["amplitude"], minimum=0.0))
    dt = value.get("dt")
    if dt is not None:
        dt = validate.number("records.pulse.dt", dt)
    cycles = validate.number("records.pulse.cycles", value.get("cycles", 1.0))
    if "cycles" in value and kinds != ["sine"]:
        raise InputError("records.pulse.cycles", "only for sine pulses")
    duration = value.get("duration")
    if duration is not None:
        duration = validate.number("records.pulse.duration", duration)
    records = [_pulse(k, tp, dt, cycles, duration) for k in kinds for tp in periods]
    doc.update(pulse={"kind": kinds, "period": list(periods), "amplitude": list(amplitudes), "dt": dt,
                      "cycles": cycles, "duration": duration})
    return RecordSet(tuple(records), tuple(kinds), scale * unit,
                     {"periods": periods, "amplitudes": amplitudes}, doc)


def _pulse_kinds(kinds) -> list:
    kinds = [kinds] if isinstance(kinds, str) else kinds
    if not isinstance(kinds, list) or not kinds:
        raise InputError("records.pulse.kind", f"must be one of {', '.join(PULSE_KINDS)} or a list of them")
    for k in kinds:
        if k not in PULSE_KINDS:
            raise InputError("records.pulse.kind", f"unknown pulse {k!r} ({', '.join(PULSE_KINDS)})")
    if len(set(kinds)) != len(kinds):
        raise InputError("records.pulse.kind", "repeats a kind")
    return kinds


def _pulse(kind: str, tp: float, dt, cycles: float, duration) -> Record:
    """One pulse of unit amplitude [m/s²]; ``dt`` default min(0.005, T_p/20)."""
    step = dt if dt is not None else min(0.005, tp / 20.0)
    try:
        if kind == "sine":
            return sine_pulse(tp, 1.0, cycles=cycles, dt=step, duration=duration)
        if kind == "ricker":
            return ricker(tp, 1.0, dt=step, duration=duration)
        return cycloidal_pulse(tp, 1.0, kind=kind.replace("cycloidal-", "type-"), dt=step, duration=duration)
    except InputError as exc:
        raise InputError(f"records.pulse.{exc.field}",
                         f"{exc.message} (pulse {kind}, period {tp:g} s)") from None
