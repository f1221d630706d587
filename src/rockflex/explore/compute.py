"""What the explorer draws, computed from what the user picked.

The page sends a system document (the keys of a system file, DESIGN.md §3), a record
name of the FEMA P695 suites and a scale; :func:`evaluate` answers with the time
histories of θ, roof displacement and base shear for the full model and the 2DOF
surrogate, their peaks, the uplifted frequency ratios, and the uplifted-to-fixed ratio
maps of paper Figs 3 (foundation) and 4 (podium) for this building family with the
system's place on them. Bad choices raise :class:`~rockflex.errors.InputError` naming
the field.
"""
from __future__ import annotations

import copy
import math
import time
from functools import lru_cache

import numpy as np

from ..constants import G
from ..errors import InputError
from ..io.records import get_record, list_records
from ..io.systems import base_from_dict, building_from_dict, system_from_dict
from ..model.uplifted import rocking_phase_eigenvalues, uplifted_modes
from ..simulate import simulate

__all__ = ["DEFAULTS", "MAP_GRID", "MAP_RANGES", "MAX_STORIES", "MAX_SCALE", "SERIES_POINTS",
           "record_choices", "evaluate", "envelope", "ratio_map"]

DEFAULTS = {
    "system": {"building": {"kind": "shear", "stories": 10, "period": 1.0, "damping": 0.05},
               "base": {"kind": "foundation", "aspect_ratio": 5.0}},
    "record": "FF01a",
    "scale": 1.0,
}
"""The page's first state: the paper's §4 foundation building (10 stories, T₁ = 1 s,
h*₁/B = 5) under the first far-field record."""

MAX_STORIES = 30
"""Stories the explorer takes (a run of the full model stays well under 0.1 s)."""
MAX_SCALE = 20.0
SERIES_POINTS = 600
"""Buckets of the min–max envelope a series is sent as (twice as many points at most)."""

MAP_RANGES = {"foundation": (2.5, 20.0), "podium": (3.0, 15.0), "period": (0.4, 4.0)}
"""Axes of Figs 3 and 4: aspect ratio (h*₁/B, H/B) and T₁ [s]."""
MAP_GRID = (15, 13)
"""Cells of a ratio map (aspect ratio × period): coarse, so a new family draws in ~0.1 s."""


def record_choices() -> list[dict]:
    """The records the page offers: ``name``, ``suite``, ``event``, ``station``, ``pga`` [g]."""
    return [{k: r[k] for k in ("name", "suite", "event", "station", "pga")} for r in list_records()]


def envelope(t: np.ndarray, y: np.ndarray, buckets: int = SERIES_POINTS) -> tuple[list, list]:
    """A series thinned for drawing: in each of ``buckets`` equal runs of samples its
    minimum and maximum, in time order (the drawn envelope and the peaks are kept)."""
    n = y.size
    if n <= 2 * buckets:
        return t.tolist(), y.tolist()
    run = -(-n // buckets)
    padded = np.concatenate([y, np.full(run * buckets - n, y[-1])]).reshape(buckets, run)
    start = np.arange(buckets) * run
    idx = np.unique(np.minimum(np.concatenate([start + padded.argmin(axis=1), start + padded.argmax(axis=1)]),
                               n - 1))
    return t[idx].tolist(), y[idx].tolist()


@lru_cache(maxsize=32)
def ratio_map(kind: str, stories: int, base: str, gamma: float, eta: float | None) -> dict:
    """ω*₁/ω₁, ω*₂/ω₂ and p/ω₁ over the Fig 3/4 axes for one building family (cached).

    The uplifted frequencies come from the rocking-phase eigenproblem (LAPACK, ~20× faster
    here than the secular equation of :func:`~rockflex.studies.frequency_study.frequency_ratios`,
    which builds the same maps for the paper; the two agree to ~1e-12, tests/test_explore.py),
    on the systems of Figs 3/4: story height 3 m, floors of 1e5 kg, a foundation of one
    floor mass; story-high podium columns, ``γ``, and a cap of one floor (or ``η``)."""
    ar = np.linspace(*MAP_RANGES[base], MAP_GRID[0])
    T = np.linspace(*MAP_RANGES["period"], MAP_GRID[1])
    modes = min(2, stories)
    ratio = np.empty((modes, ar.size, T.size))
    p_over = np.empty((ar.size, T.size))
    doc = {"building": {"kind": kind, "stories": stories, "period": 1.0},
           "base": {"kind": base, "aspect_ratio": 1.0}}
    if base == "podium":
        doc["base"].update(gamma=gamma, **({} if eta is None else {"eta": eta}))
    template = building_from_dict(doc["building"])
    for j, period in enumerate(T):
        b = template.with_period(period)
        w = b.modes.frequencies
        for i, a in enumerate(ar):
            doc["base"]["aspect_ratio"] = a
            s = base_from_dict(doc["base"], b)
            ratio[:, i, j] = np.sqrt(rocking_phase_eigenvalues(s)[1:modes + 1]) / w[:modes]
            p_over[i, j] = np.sqrt(-s.p2) / w[0]
    return {"aspect_ratio": ar.tolist(), "period": T.tolist(), "ratio": ratio.tolist(),
            "p_over_omega1": p_over.tolist()}


def _choices(doc) -> tuple[dict, str, float]:
    if not isinstance(doc, dict):
        raise InputError("request", "must be a JSON object with system, record and scale")
    unknown = set(doc) - set(DEFAULTS)
    if unknown:
        raise InputError(sorted(unknown)[0], "unknown field (system, record, scale)")
    system = doc.get("system", DEFAULTS["system"])
    record = doc.get("record", DEFAULTS["record"])
    scale = doc.get("scale", DEFAULTS["scale"])
    if not isinstance(record, str):
        raise InputError("record", "must be a record name of the suites (e.g. FF01a)")
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not math.isfinite(scale) \
            or not 0.0 <= scale <= MAX_SCALE:
        raise InputError("scale", f"must be a number from 0 to {MAX_SCALE:g}, got {scale!r}")
    return system, record, float(scale)


def _building_family(system_doc: dict, system) -> tuple:
    """The arguments of :func:`ratio_map` for this system, or None when the maps do not
    apply (a frame or custom building, other story heights or masses than Figs 3/4)."""
    b, base = system_doc.get("building", {}), system_doc.get("base", {})
    uniform = all(k not in b for k in ("story_height", "story_mass", "beam_column_ratio"))
    plain = all(k not in base for k in ("mass", "columns", "column_half_height", "column_half_width",
                                        "column_mass", "cap_mass", "half_width"))
    if b.get("kind") not in ("shear", "flexural") or not uniform or not plain:
        return None
    gamma = float(base.get("gamma", 10.0))
    eta = float(base["eta"]) if "eta" in base else None
    return (b["kind"], int(b["stories"]), system.kind, gamma, eta)


def _model(system, record, model: str, scale: float) -> dict:
    r = simulate(system, record, model=model, scale=scale, energy=False)
    out = {"theta_max": r.theta_max, "roof_displacement_max": r.roof_displacement_max,
           "base_shear_max": r.base_shear_max, "overturned": r.overturned,
           "overturning_time": r.overturning_time, "uplifts": r.uplifts, "impacts": r.impacts,
           "modes": r.modes}
    for name, y in (("theta", r.theta), ("roof_displacement", r.roof_displacement),
                    ("base_shear", r.base_shear)):
        out[name] = dict(zip(("t", "y"), envelope(r.time, y)))
    return out


def evaluate(doc: dict) -> dict:
    """The explorer's answer to one choice of system, record and scale.

    Parameters
    ----------
    doc : ``{"system": <system document>, "record": "FF01a", "scale": 1.0}``; missing keys
        take :data:`DEFAULTS`

    Returns
    -------
    dict (JSON-ready): ``system`` (T₁ [s], θ_ov [rad], p² [s⁻²], aspect ratio, kind),
    ``record`` (name, event, station, pga [g] after scaling, duration [s]), ``full`` and
    ``surrogate`` (peaks, counts and the envelopes of ``theta`` [rad],
    ``roof_displacement`` [m], ``base_shear`` [N]), ``modes`` (fixed and uplifted
    frequencies [rad/s] and ratios), ``map`` (None, or the ratio maps of :func:`ratio_map`
    with ``point``: the system's aspect ratio and T₁), ``seconds`` (compute time)
    """
    start = time.perf_counter()
    system_doc, name, scale = _choices(doc)
    system_doc = copy.deepcopy(system_doc)
    if isinstance(system_doc, dict) and isinstance(system_doc.get("building"), dict):
        n = system_doc["building"].get("stories")
        if isinstance(n, int) and not isinstance(n, bool) and n > MAX_STORIES:
            raise InputError("building.stories", f"the explorer takes 1 to {MAX_STORIES} stories, got {n}")
    system = system_from_dict(system_doc)
    record = get_record(name)
    up = uplifted_modes(system)
    md = system.building.modes
    result = {
        "system": {"kind": system.kind, "T1": float(md.periods[0]), "theta_ov": system.overturning_angle,
                   "p2": system.p2, "aspect_ratio": system.aspect_ratio,
                   "restitution": system.restitution},
        "record": {"name": record.name, "event": record.event, "station": record.station,
                   "pga": record.pga * scale / G, "duration": record.duration, "scale": scale},
        "full": _model(system, record, "full", scale),
        "surrogate": _model(system, record, "surrogate", scale),
        "modes": {"fixed": md.frequencies.tolist(), "uplifted": up.frequencies.tolist(),
                  "ratios": up.ratios.tolist()},
        "map": None,
    }
    family = _building_family(system_doc, system)
    if family is not None:
        result["map"] = dict(ratio_map(*family), point=[system.aspect_ratio, float(md.periods[0])],
                             base=system.kind)
    result["seconds"] = time.perf_counter() - start
    return result
