"""The plan of a study: its grid of units (analyses or overturning searches) cut into
chunks of consecutive units, and its identity — a hash of everything that decides the
numbers. The layout depends on the specification alone, never on the workers."""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

from ..io.records import Record
from ..version import __version__
from .spec import SweepSpec

__all__ = ["KINDS", "Plan", "default_chunk_size", "make_plan", "record_digest"]

KINDS = ("response", "collapse")
"""``response``: one analysis per grid point; ``collapse``: one overturning search per
system point and record."""

COLLAPSE_CHUNK_DIVISOR = 8
"""A collapse chunk holds an eighth of a response chunk's units: a search is ~20 analyses."""


@dataclass(frozen=True, eq=False)
class Plan:
    """What a worker needs to compute any chunk of a job (small; records travel apart).

    kind : one of :data:`KINDS`;  system, axes, model, modes, record_scale, scales,
    pulse : as :class:`~rockflex.studies.spec.SweepSpec`;  n_records : records in the set;
    chunk_size : units per chunk;  shape : the grid of units (system axes first);
    options : of the collapse search;  sweep_id : the identity hash (20 hex digits)
    overturning : the overturning rule (:mod:`rockflex.model.overturning`)
    """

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
    overturning: str = "free-motion"

    @property
    def n_units(self) -> int:
        """Units (analyses or searches) in the grid."""
        return int(np.prod(self.shape))

    @property
    def n_chunks(self) -> int:
        return -(-self.n_units // self.chunk_size)

    def chunk_range(self, cid: int) -> tuple[int, int]:
        """First and one-past-last flat unit index of chunk ``cid``."""
        start = cid * self.chunk_size
        return start, min(start + self.chunk_size, self.n_units)

    def chunk_units(self, cid: int) -> int:
        start, stop = self.chunk_range(cid)
        return stop - start


def default_chunk_size(n: int, per_system: int = 1) -> int:
    """About a sixty-fourth of the grid, between 32 and 512 analyses, rounded up to whole
    systems when a system's ``per_system`` units are at most twice that (a chunk then builds
    each of its systems and their step coefficients once and runs all their records in one
    batch). A function of the grid alone, so that a resumed run cuts the same chunks
    whatever its workers. A 2DOF analysis of a far-field record takes ~0.5 ms and writing a
    chunk file ~15 ms."""
    size = int(min(512, max(32, -(-n // 64))))
    if 1 < per_system <= 2 * size:
        size = -(-size // per_system) * per_system
    return size


def make_plan(spec: SweepSpec, kind: str) -> Plan:
    """The plan of ``spec``'s responses (``kind="response"``) or its overturning searches
    (``"collapse"``, over the system axes and the records; options from ``spec.fragility``)."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    if kind == "response":
        shape = spec.shape
        options = {}
    else:
        shape = tuple(len(a[2]) for a in spec.axes) + (len(spec.records),)
        options = dict(spec.fragility or {})
        options.pop("method", None)
    n = int(np.prod(shape))
    chunk = spec.chunk_size or default_chunk_size(n, int(np.prod(shape[len(spec.axes):])))
    if kind == "collapse":
        chunk = max(1, -(-chunk // COLLAPSE_CHUNK_DIVISOR))
    return Plan(kind=kind, system=spec.system, axes=spec.axes, model=spec.model, modes=spec.modes,
                record_scale=spec.record_scale, scales=spec.scales, pulse=spec.pulse,
                n_records=len(spec.records), chunk_size=chunk, shape=shape, options=options,
                sweep_id=_identity(spec, kind, chunk, options), overturning=spec.overturning)


def _identity(spec: SweepSpec, kind: str, chunk: int, options: dict) -> str:
    """Hash of the rockflex version, the job, the record data and the chunk layout."""
    ident = {"rockflex": __version__, "kind": kind, "system": spec.system,
             "axes": [[a[0], list(a[1]), list(a[2])] for a in spec.axes], "model": spec.model,
             "modes": spec.modes, "record_scale": repr(spec.record_scale),
             "scales": None if spec.scales is None else [repr(s) for s in spec.scales],
             "pulse": None if spec.pulse is None else {k: [repr(v) for v in vals]
                                                        for k, vals in spec.pulse.items()},
             "records": [[n_, record_digest(r)] for n_, r in zip(_record_labels(spec), spec.records)],
             "chunk_size": chunk, "options": options, "overturning": spec.overturning}
    return hashlib.sha256(json.dumps(ident, sort_keys=True, default=repr).encode()).hexdigest()[:20]


def record_digest(rec: Record) -> str:
    """16 hex digits of the SHA-256 of a record's time and acceleration samples."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(rec.time).tobytes())
    h.update(np.ascontiguousarray(rec.acceleration).tobytes())
    return h.hexdigest()[:16]


def _record_labels(spec: SweepSpec) -> list:
    if spec.pulse is None:
        return list(spec.record_names)
    return [f"{k}:{tp!r}" for k in spec.record_names for tp in spec.pulse["periods"]]
