"""System files: JSON (or TOML with the same keys) describing a building and its base.

::

    {"building": {"kind": "shear", "stories": 10, "period": 1.0,
                  "story_height": 3.0, "story_mass": 1.0e5, "damping": 0.05},
     "base": {"kind": "foundation", "aspect_ratio": 5.0, "mass": 1.0e5}}

``building``
    ``kind``: ``shear`` | ``flexural`` | ``frame`` (needs ``beam_column_ratio``) |
    ``custom`` (``mass``: floor masses [kg], ``stiffness``: N×N lateral stiffness
    [N/m], ``heights``: floor heights above the base [m]; ``period`` optional, rescales
    the stiffness). Uniform kinds take ``stories``, ``period`` [s] (both required),
    ``story_height`` [m] (default 3), ``story_mass`` [kg] (default 1e5), and every kind
    ``damping`` (ζ, default 0.05).
``base``, ``kind = "foundation"``
    ``half_width`` (B [m]) or ``aspect_ratio`` (``h*_1 / B``); ``mass`` (m_b [kg],
    default one floor mass — the mean floor mass for a custom building).
``base``, ``kind = "podium"``
    ``columns`` (N_c, default 4), ``column_half_height`` (H [m], default
    story_height/2, i.e. story-high columns), ``column_half_width`` (B [m]) or
    ``aspect_ratio`` (``H/B``), ``column_mass`` (m_c [kg]) or ``gamma``
    (``m_b/(N_c m_c)``, default 10), ``cap_mass`` (m_b [kg]) or ``eta``
    (``ιᵀm_sι/m_b``; default: one floor mass).

``gravity`` (optional, top level)
    ``none`` (default: the paper's equations) or ``p-delta`` (with the linear gravity
    terms: the story P-Δ and, on a foundation, the tilted floors; docs/physics.md).

Unknown keys are errors. Every error is an :class:`~rockflex.errors.InputError` naming
the field. Named presets (:data:`PRESETS`) reproduce the paper's setups.
"""
from __future__ import annotations

import copy
import functools
import json
import tomllib
from pathlib import Path

from .. import validate
from ..errors import InputError
from ..model.buildings import Building, uniform_building
from ..model.gravity import elastic_building, with_gravity
from ..model.rocking import Foundation, Podium, RockingSystem

_UNIFORM_KEYS = {"kind", "stories", "period", "story_height", "story_mass", "damping", "beam_column_ratio"}
_CUSTOM_KEYS = {"kind", "mass", "stiffness", "heights", "period", "damping"}
_FOUNDATION_KEYS = {"kind", "half_width", "aspect_ratio", "mass"}
_PODIUM_KEYS = {"kind", "columns", "column_half_height", "column_half_width", "aspect_ratio",
                "column_mass", "gamma", "cap_mass", "eta"}

PRESETS: dict[str, dict] = {
    # Paper §4, Figs 5–8 (DESIGN.md §1 note 10): 10-story shear building, T_1 = 1 s,
    # h*_1/B = 5. A massless base gives p² = −0.45 s⁻², as printed (m_t g B/I_θ = 0.11;
    # the paper prints 0.1).
    "section4-foundation": {
        "building": {"kind": "shear", "stories": 10, "period": 1.0, "story_height": 3.0,
                     "story_mass": 1.0e5, "damping": 0.05},
        "base": {"kind": "foundation", "aspect_ratio": 5.0, "mass": 0.0},
    },
    # Paper §4: the podium's columns were sized to rock like the foundation: H = 10 m,
    # H/B = 5, cap beam = one floor mass, γ = 10 → p² = −0.47 s⁻², M_θ g B/I_θ,p = 0.09 s⁻².
    "section4-podium": {
        "building": {"kind": "shear", "stories": 10, "period": 1.0, "story_height": 3.0,
                     "story_mass": 1.0e5, "damping": 0.05},
        "base": {"kind": "podium", "columns": 4, "column_half_height": 10.0, "aspect_ratio": 5.0,
                 "gamma": 10.0, "eta": 10.0},
    },
    # Paper §3 (Fig 4) and §5: story-high columns (2H = 3 m), γ = 10, η = 10.
    "section3-podium": {
        "building": {"kind": "shear", "stories": 10, "period": 1.0, "story_height": 3.0,
                     "story_mass": 1.0e5, "damping": 0.05},
        "base": {"kind": "podium", "columns": 4, "column_half_height": 1.5, "aspect_ratio": 5.0,
                 "gamma": 10.0, "eta": 10.0},
    },
    # Paper §3 (Fig 3): 10-story shear building on a foundation, base of one floor mass.
    "section3-foundation": {
        "building": {"kind": "shear", "stories": 10, "period": 1.0, "story_height": 3.0,
                     "story_mass": 1.0e5, "damping": 0.05},
        "base": {"kind": "foundation", "aspect_ratio": 5.0, "mass": 1.0e5},
    },
}


def _table(data, field: str) -> dict:
    if not isinstance(data, dict):
        raise InputError(field, "must be a table of keys and values")
    return data


def check_keys(data: dict, allowed, field: str):
    """Unknown keys are errors: name the first one (in sorted order) and the allowed ones."""
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        names = sorted(allowed) if isinstance(allowed, (set, frozenset)) else allowed
        raise InputError(f"{field}.{unknown[0]}", f"unknown key (allowed: {', '.join(names)})")



def building_from_dict(data: dict) -> Building:
    """A :class:`Building` from the ``building`` table of a system file."""
    data = _table(data, "building")
    kind = data.get("kind")
    if kind is None:
        raise InputError("building.kind", "missing (shear, flexural, frame or custom)")
    damping = data.get("damping", 0.05)
    if kind in ("shear", "flexural", "frame"):
        check_keys(data, _UNIFORM_KEYS, "building")
        for key in ("stories", "period"):
            if key not in data:
                raise InputError(f"building.{key}", "missing")
        if kind != "frame" and "beam_column_ratio" in data:
            raise InputError("building.beam_column_ratio", f"only for kind 'frame', not {kind!r}")
        args = (kind, data["stories"], _period(data["period"]), data.get("story_height", 3.0),
                data.get("story_mass", 1.0e5), damping, data.get("beam_column_ratio"))
        try:
            return _uniform_building(*args)
        except TypeError:                     # an unhashable value: built (and checked) uncached
            return _uniform_building.__wrapped__(*args)
    if kind == "custom":
        check_keys(data, _CUSTOM_KEYS, "building")
        for key in ("mass", "stiffness", "heights"):
            if key not in data:
                raise InputError(f"building.{key}",
                                 "missing (a custom building needs mass, stiffness and heights)")
        b = Building(data["mass"], data["stiffness"], data["heights"], damping, "custom")
        return b.with_period(_period(data["period"])) if "period" in data else b
    raise InputError("building.kind", f"unknown kind {kind!r} (shear, flexural, frame or custom)")


@functools.lru_cache(maxsize=256)
def _uniform_building(kind, stories, period, story_height, story_mass, damping, beam_column_ratio):
    """:func:`~rockflex.model.buildings.uniform_building`, once per set of values: a sweep
    over base parameters builds one building (and its modes) for all of them (a Building
    is frozen). Room for a grid of a few hundred periods, which the spectrum's coordinates
    walk again after its chunks."""
    return uniform_building(kind, stories, period, story_height=story_height, story_mass=story_mass,
                            damping=damping, beam_column_ratio=beam_column_ratio)


def _period(value) -> float:
    return validate.positive("building.period", value)


def base_from_dict(data: dict, building: Building) -> RockingSystem:
    """A :class:`Foundation` or :class:`Podium` from the ``base`` table."""
    data = _table(data, "base")
    kind = data.get("kind")
    floor_mass = float(building.mass.mean())
    if kind == "foundation":
        check_keys(data, _FOUNDATION_KEYS, "base")
        B = _one_of(data, "half_width", "aspect_ratio", "base")
        if "aspect_ratio" in data:
            B = (float(building.modes.effective_height[0])
                 / validate.positive("base.aspect_ratio", data["aspect_ratio"]))
        return Foundation(building, B, data.get("mass", floor_mass))
    if kind == "podium":
        check_keys(data, _PODIUM_KEYS, "base")
        nc = validate.integer("base.columns", data.get("columns", 4))
        if nc < 1:
            raise InputError("base.columns", f"a podium needs at least one column, got {nc}")
        if "column_half_height" in data:
            H = validate.positive("base.column_half_height", data["column_half_height"])
        else:
            H = 0.5 * float(building.heights[0])       # story-high columns
        B = _one_of(data, "column_half_width", "aspect_ratio", "base")
        if "aspect_ratio" in data:
            B = H / validate.positive("base.aspect_ratio", data["aspect_ratio"])
        if "cap_mass" in data and "eta" in data:
            raise InputError("base.eta", "give cap_mass or eta, not both")
        if "eta" in data:
            cap = building.total_mass / validate.positive("base.eta", data["eta"])
        else:
            cap = validate.number("base.cap_mass", data.get("cap_mass", floor_mass))
            if cap < 0.0:
                raise InputError("base.cap_mass", f"must not be negative, got {data['cap_mass']!r}")
        if "column_mass" in data and "gamma" in data:
            raise InputError("base.gamma", "give column_mass or gamma, not both")
        if "column_mass" in data:
            mc = data["column_mass"]
        else:
            mc = cap / (nc * validate.positive("base.gamma", data.get("gamma", 10.0)))
        return Podium(building, nc, H, B, mc, cap)
    if kind is None:
        raise InputError("base.kind", "missing (foundation or podium)")
    raise InputError("base.kind", f"unknown kind {kind!r} (foundation or podium)")


def _one_of(data: dict, a: str, b: str, table: str):
    if a in data and b in data:
        raise InputError(f"{table}.{b}", f"give {a} or {b}, not both")
    if a not in data and b not in data:
        raise InputError(f"{table}.{a}", f"missing (give {a} or {b})")
    return validate.positive(f"{table}.{a}", data[a]) if a in data else None


def system_from_dict(data: dict) -> RockingSystem:
    """A rocking system from a dictionary with the keys of a system file."""
    data = _table(data, "system")
    check_keys(data, {"building", "base", "gravity"}, "system")
    for key in ("building", "base"):
        if key not in data:
            raise InputError(key, "missing table")
    building = building_from_dict(data["building"])
    system = base_from_dict(data["base"], building)
    return with_gravity(system, data["gravity"]) if "gravity" in data else system


def preset(name: str) -> dict:
    """The system dictionary of a named preset (see :data:`PRESETS`)."""
    if name not in PRESETS:
        raise InputError("system", f"unknown preset {name!r} (presets: {', '.join(PRESETS)})")
    return copy.deepcopy(PRESETS[name])


def read_document(path, field: str) -> dict:
    """Parse a ``.json`` or ``.toml`` file into a dictionary; errors name ``field``."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise InputError(field, f"no such file: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(field, f"cannot read {path}: {exc.__class__.__name__}") from None
    if path.suffix.lower() == ".toml":
        try:
            return tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise InputError(field, f"malformed TOML in {path}: {exc}") from None

    def reject(name):
        raise InputError(field, f"{name} is not a number rockflex accepts")

    try:
        return json.loads(text, parse_constant=reject)
    except json.JSONDecodeError as exc:
        raise InputError(field, f"malformed JSON in {path}: {exc.msg} at line {exc.lineno} "
                                f"column {exc.colno}") from None


def read_system_dict(path) -> dict:
    """Parse a system file (``.json`` or ``.toml``) into a dictionary."""
    return read_document(path, "system")


def load_system(path_or_preset) -> RockingSystem:
    """A rocking system from a system file (JSON or TOML), or from a preset name."""
    if isinstance(path_or_preset, str) and path_or_preset in PRESETS:
        return system_from_dict(preset(path_or_preset))
    return system_from_dict(read_system_dict(path_or_preset))


def system_to_dict(system: RockingSystem) -> dict:
    """An explicit system dictionary (custom building, physical base fields) that
    :func:`system_from_dict` turns back into the same system."""
    b = elastic_building(system.building)
    building = {"kind": "custom", "mass": b.mass.tolist(), "stiffness": b.stiffness.tolist(),
                "heights": b.heights.tolist(), "damping": b.damping}
    if isinstance(system, Foundation):
        base = {"kind": "foundation", "half_width": system.half_width, "mass": system.mass}
    else:
        base = {"kind": "podium", "columns": system.columns, "column_half_height": system.column_half_height,
                "column_half_width": system.column_half_width, "column_mass": system.column_mass,
                "cap_mass": system.cap_mass}
    out = {"building": building, "base": base}
    if system.gravity != "none":
        out["gravity"] = system.gravity
    return out

