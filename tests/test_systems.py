"""System files: rockflex.system_from_dict / rockflex.load_system.

Valid systems of every building kind on both bases are checked against numbers computed
here, independently of rockflex, from the paper's formulas (DESIGN.md §1, §3); every kind
of bad input must raise rockflex.InputError whose text starts with the offending field.
"""
from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

import rockflex as rf
from rockflex import InputError

G = 9.81


# ----------------------------------------------------------------------------------
# Hand computations (numpy only; nothing from rockflex)
# ----------------------------------------------------------------------------------

def eig(mass, stiffness):
    """Ascending ω² and mass-normalised mode shapes of k φ = ω² m φ (numpy.linalg.eigh)."""
    m = np.asarray(mass, float)
    s = 1.0 / np.sqrt(m)
    w2, v = np.linalg.eigh(s[:, None] * np.asarray(stiffness, float) * s[None, :])
    return w2, s[:, None] * v


def effective_height_1(mass, stiffness, heights):
    """h*_1 = L^θ_1 / L^h_1 = φ_1ᵀ m h / φ_1ᵀ m ι (Eqs 8, 9, 14)."""
    m, h = np.asarray(mass, float), np.asarray(heights, float)
    phi = eig(m, stiffness)[1][:, 0]
    return float(phi @ (m * h) / (phi @ m))


def scaled_to_period(stiffness, mass, period):
    """The stiffness times the factor that makes T_1 = period."""
    w2 = eig(mass, stiffness)[0][0]
    return np.asarray(stiffness, float) * (2 * np.pi / period) ** 2 / w2


def shear_k(n):
    """Uniform shear building, unit story stiffness: tridiagonal (2, −1), last diagonal 1."""
    k = 2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    k[-1, -1] = 1.0
    return k


def cantilever_k(n, h):
    """Uniform cantilever (flexural building, ρ = 0), EI = 1, lumped at floors:
    the inverse of the flexibility δ_ij = x_i² (3 x_j − x_i) / 6, x_i ≤ x_j."""
    x = h * np.arange(1, n + 1)
    lo, hi = np.minimum.outer(x, x), np.maximum.outer(x, x)
    return np.linalg.inv(lo**2 * (3 * hi - lo) / 6.0)


def frame_k(n, h, rho):
    """One-bay frame: column EI = 1 per story (both columns lumped), beam rotational
    spring 12 ρ EI/h at every floor, joint rotations condensed out. DOFs ordered
    (u_1 … u_n, θ_1 … θ_n); floor 0 is fixed."""
    K = np.zeros((2 * n, 2 * n))
    e = np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                  [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]) / h**3
    for story in range(n):                     # between floor `story` and `story + 1`
        dofs = [None, None, story, n + story] if story == 0 else [story - 1, n + story - 1, story, n + story]
        for a, da in enumerate(dofs):
            for b, db in enumerate(dofs):
                if da is not None and db is not None:
                    K[da, db] += e[a, b]
        K[n + story, n + story] += 12.0 * rho / h
    kuu, kur, krr = K[:n, :n], K[:n, n:], K[n:, n:]
    return kuu - kur @ np.linalg.solve(krr, kur.T)


def uniform_k(kind, n, h, rho=None):
    return {"shear": lambda: shear_k(n), "flexural": lambda: cantilever_k(n, h),
            "frame": lambda: frame_k(n, h, rho)}[kind]()


# ----------------------------------------------------------------------------------
# Valid systems
# ----------------------------------------------------------------------------------

CUSTOM_MASS = [2.0e5, 1.5e5, 1.0e5, 0.8e5]
CUSTOM_HEIGHTS = [4.0, 7.5, 11.0, 14.0]
CUSTOM_K = [[5.0e8, -2.0e8, 0.0, 0.0],
            [-2.0e8, 3.5e8, -1.5e8, 0.0],
            [0.0, -1.5e8, 2.5e8, -1.0e8],
            [0.0, 0.0, -1.0e8, 1.0e8]]

BUILDINGS = {
    "shear": {"kind": "shear", "stories": 10, "period": 1.0, "story_height": 3.0,
              "story_mass": 1.0e5, "damping": 0.05},
    "shear-defaults": {"kind": "shear", "stories": 5, "period": 0.6},
    "flexural": {"kind": "flexural", "stories": 8, "period": 1.5, "story_height": 3.5,
                 "story_mass": 2.0e5, "damping": 0.02},
    "frame": {"kind": "frame", "stories": 6, "period": 0.8, "story_height": 3.2,
              "story_mass": 1.2e5, "beam_column_ratio": 0.125, "damping": 0.0},
    "custom": {"kind": "custom", "mass": CUSTOM_MASS, "stiffness": CUSTOM_K,
               "heights": CUSTOM_HEIGHTS, "damping": 0.03},
    "custom-period": {"kind": "custom", "mass": CUSTOM_MASS, "stiffness": CUSTOM_K,
                      "heights": CUSTOM_HEIGHTS, "period": 0.7},
}

BASES = {
    "foundation-aspect": {"kind": "foundation", "aspect_ratio": 5.0},
    "foundation-aspect-mass": {"kind": "foundation", "aspect_ratio": 4.0, "mass": 3.0e5},
    "foundation-half-width": {"kind": "foundation", "half_width": 2.5, "mass": 0.0},
    "podium-defaults": {"kind": "podium", "aspect_ratio": 5.0},
    "podium-gamma-eta": {"kind": "podium", "columns": 6, "column_half_height": 10.0,
                         "aspect_ratio": 4.0, "gamma": 5.0, "eta": 8.0},
    "podium-physical": {"kind": "podium", "columns": 2, "column_half_height": 2.0,
                        "column_half_width": 0.5, "column_mass": 7.5e3, "cap_mass": 2.0e5},
    "podium-cap-gamma": {"kind": "podium", "column_half_width": 0.4, "cap_mass": 1.5e5,
                         "gamma": 20.0},
    "podium-mc-eta": {"kind": "podium", "columns": 1, "aspect_ratio": 3.0, "column_mass": 1.0e4,
                      "eta": 12.0},
}


def expected_building(b):
    """(mass, stiffness, heights, damping) from the building table, by hand."""
    damping = b.get("damping", 0.05)
    if b["kind"] == "custom":
        m = np.array(b["mass"], float)
        h = np.array(b["heights"], float)
        k = np.array(b["stiffness"], float)
        if "period" in b:
            k = scaled_to_period(k, m, b["period"])
        return m, k, h, damping
    n, sh, sm = b["stories"], b.get("story_height", 3.0), b.get("story_mass", 1.0e5)
    m = np.full(n, sm)
    h = sh * np.arange(1, n + 1)
    k = scaled_to_period(uniform_k(b["kind"], n, sh, b.get("beam_column_ratio")), m, b["period"])
    return m, k, h, damping


def check_foundation(s, b, base):
    m, k, h, _ = expected_building(b)
    assert isinstance(s, rf.Foundation) and s.kind == "foundation"
    if "aspect_ratio" in base:
        B = effective_height_1(m, k, h) / base["aspect_ratio"]
    else:
        B = base["half_width"]
    mb = base.get("mass", m.mean())                     # default: one (mean) floor mass
    assert s.half_width == pytest.approx(B, rel=1e-10)
    assert s.mass == pytest.approx(mb, rel=1e-12)
    mt = m.sum() + mb
    L0 = float(m @ h)
    I = float(m @ (h**2 + B**2) + mb * B**2)
    assert s.total_mass == pytest.approx(mt, rel=1e-12)
    assert s.L0 == pytest.approx(L0, rel=1e-12)
    assert s.inertia == pytest.approx(I, rel=1e-10)
    assert s.resisting_moment == pytest.approx(mt * G * B, rel=1e-10)
    assert s.p2 == pytest.approx(-L0 * G / I, rel=1e-10)
    assert s.overturning_angle == pytest.approx(mt * B / L0, rel=1e-10)
    assert s.restitution is None


def check_podium(s, b, base):
    m, k, h, _ = expected_building(b)
    ms = m.sum()
    assert isinstance(s, rf.Podium) and s.kind == "podium"
    nc = base.get("columns", 4)
    H = base.get("column_half_height", h[0] / 2)        # default: story-high columns
    B = base["column_half_width"] if "column_half_width" in base else H / base["aspect_ratio"]
    if "cap_mass" in base:
        mb = base["cap_mass"]
    elif "eta" in base:
        mb = ms / base["eta"]
    else:
        mb = m.mean()                                   # default: one floor mass
    mc = base["column_mass"] if "column_mass" in base else mb / (nc * base.get("gamma", 10.0))
    assert s.columns == nc
    assert s.column_half_height == pytest.approx(H, rel=1e-12)
    assert s.column_half_width == pytest.approx(B, rel=1e-12)
    assert s.cap_mass == pytest.approx(mb, rel=1e-12)
    assert s.column_mass == pytest.approx(mc, rel=1e-12)
    R2 = B**2 + H**2
    M_theta = nc * mc + 2 * mb + 2 * ms                 # Eq 19
    I = 4.0 / 3.0 * nc * mc * R2 + 4 * mb * R2 + 4 * ms * R2
    alpha = math.atan(B / H)
    r = 1 - 2 * math.sin(alpha) ** 2 * (nc * mc + 4 * mb + 4 * ms) / (4.0 / 3.0 * nc * mc + 4 * mb + 4 * ms)
    assert s.M_theta == pytest.approx(M_theta, rel=1e-12)
    assert s.inertia == pytest.approx(I, rel=1e-10)
    assert s.resisting_moment == pytest.approx(M_theta * G * B, rel=1e-10)
    assert s.p2 == pytest.approx(-M_theta * G * H / I, rel=1e-10)
    assert s.overturning_angle == pytest.approx(B / H, rel=1e-10)
    assert s.alpha == pytest.approx(alpha, rel=1e-12)
    assert s.restitution == pytest.approx(r, rel=1e-10)
    assert s.aspect_ratio == pytest.approx(H / B, rel=1e-12)


@pytest.mark.parametrize("bname", list(BUILDINGS))
@pytest.mark.parametrize("basename", list(BASES))
def test_valid_system(bname, basename):
    b, base = BUILDINGS[bname], BASES[basename]
    s = rf.system_from_dict({"building": copy.deepcopy(b), "base": copy.deepcopy(base)})
    m, k, h, damping = expected_building(b)
    bld = s.building
    assert bld.kind == b["kind"]
    assert bld.stories == m.size
    np.testing.assert_allclose(bld.mass, m, rtol=1e-12)
    np.testing.assert_allclose(bld.heights, h, rtol=1e-12)
    np.testing.assert_allclose(bld.stiffness, k, rtol=1e-8, atol=1e-9 * np.abs(k).max())
    assert bld.damping == damping
    w2 = eig(m, k)[0]
    np.testing.assert_allclose(bld.modes.frequencies, np.sqrt(w2), rtol=1e-8)
    assert np.all(np.diff(bld.modes.frequencies) > 0)
    if "period" in b:
        assert bld.modes.periods[0] == pytest.approx(b["period"], rel=1e-10)
    assert bld.modes.effective_height[0] == pytest.approx(effective_height_1(m, k, h), rel=1e-10)
    if base["kind"] == "foundation":
        check_foundation(s, b, base)
    else:
        check_podium(s, b, base)


def test_custom_without_period_keeps_stiffness():
    s = rf.system_from_dict({"building": copy.deepcopy(BUILDINGS["custom"]),
                             "base": {"kind": "foundation", "half_width": 3.0}})
    np.testing.assert_allclose(s.building.stiffness, CUSTOM_K, rtol=1e-14)


def test_custom_period_rescales_stiffness_uniformly():
    plain = rf.system_from_dict({"building": copy.deepcopy(BUILDINGS["custom"]),
                                 "base": {"kind": "foundation", "half_width": 3.0}})
    scaled = rf.system_from_dict({"building": copy.deepcopy(BUILDINGS["custom-period"]),
                                  "base": {"kind": "foundation", "half_width": 3.0}})
    T0 = plain.building.modes.periods[0]
    np.testing.assert_allclose(scaled.building.stiffness, np.array(CUSTOM_K) * (T0 / 0.7) ** 2, rtol=1e-10)
    # rescaling K leaves the mode shapes and hence h*_n unchanged
    np.testing.assert_allclose(scaled.building.modes.effective_height, plain.building.modes.effective_height,
                               rtol=1e-8)


def test_frame_limits_are_shear_and_flexural():
    """ρ → ∞ is the shear building, ρ → 0 the flexural one (DESIGN.md §1 note 11)."""
    def periods(b):
        return (rf.system_from_dict({"building": b, "base": {"kind": "foundation", "aspect_ratio": 5}})
                .building.modes.periods)
    common = {"stories": 6, "period": 1.0}
    shear = periods({"kind": "shear", **common})
    flex = periods({"kind": "flexural", **common})
    stiff = periods({"kind": "frame", "beam_column_ratio": 1e8, **common})
    soft = periods({"kind": "frame", "beam_column_ratio": 1e-8, **common})
    np.testing.assert_allclose(stiff, shear, rtol=1e-5)
    np.testing.assert_allclose(soft, flex, rtol=1e-5)
    mid = periods({"kind": "frame", "beam_column_ratio": 0.5, **common})
    assert flex[1] < mid[1] < shear[1]


def test_defaults_are_documented_ones():
    """Foundation mass = one floor mass; podium N_c = 4, H = story_height/2, γ = 10,
    cap beam = one floor mass; damping 0.05, story height 3 m, story mass 1e5 kg."""
    f = rf.system_from_dict({"building": {"kind": "shear", "stories": 3, "period": 0.5},
                             "base": {"kind": "foundation", "aspect_ratio": 5}})
    assert f.mass == 1.0e5 and f.building.damping == 0.05
    np.testing.assert_allclose(f.building.heights, [3.0, 6.0, 9.0])
    p = rf.system_from_dict({"building": {"kind": "shear", "stories": 3, "period": 0.5, "story_height": 4.0,
                                          "story_mass": 2.0e5},
                             "base": {"kind": "podium", "aspect_ratio": 5}})
    assert p.columns == 4
    assert p.column_half_height == 2.0
    assert p.column_half_width == pytest.approx(0.4)
    assert p.cap_mass == 2.0e5
    assert p.column_mass == pytest.approx(2.0e5 / (4 * 10))
    assert p.gamma == pytest.approx(10.0)


def test_custom_default_base_mass_is_mean_floor_mass():
    s = rf.system_from_dict({"building": copy.deepcopy(BUILDINGS["custom"]),
                             "base": {"kind": "foundation", "half_width": 3.0}})
    assert s.mass == pytest.approx(np.mean(CUSTOM_MASS))
    p = rf.system_from_dict({"building": copy.deepcopy(BUILDINGS["custom"]),
                             "base": {"kind": "podium", "aspect_ratio": 5.0}})
    assert p.cap_mass == pytest.approx(np.mean(CUSTOM_MASS))
    assert p.column_half_height == pytest.approx(CUSTOM_HEIGHTS[0] / 2)


def test_massless_columns_restitution_limit():
    """r → 1 − 2 sin²α with massless columns (DESIGN.md §1 note 5)."""
    p = rf.system_from_dict({"building": {"kind": "shear", "stories": 4, "period": 0.5},
                             "base": {"kind": "podium", "aspect_ratio": 4.0, "column_mass": 0.0}})
    assert p.restitution == pytest.approx(1 - 2 * math.sin(math.atan(0.25)) ** 2, rel=1e-12)


@pytest.mark.parametrize("name, p2, ratio", [
    ("section4-foundation", -0.45, 0.11),      # massless base
    ("section3-foundation", -0.44, 0.12),      # base of one floor mass
    ("section4-podium", -0.47, 0.09),
])
def test_presets_reproduce_design_numbers(name, p2, ratio):
    s = rf.load_system(name)
    assert s.p2 == pytest.approx(p2, abs=0.006)
    assert s.resisting_moment / s.inertia == pytest.approx(ratio, abs=0.006)


def test_section3_podium_frequency_ratio_span():
    """Story-high columns: p/ω_1 spans about 0.11–1.15 for T_1 = 0.4–4 s (note 10)."""
    d = rf.preset("section3-podium")
    ratios = []
    for T in (0.4, 4.0):
        d["building"]["period"] = T
        s = rf.system_from_dict(d)
        ratios.append(math.sqrt(-s.p2) / s.building.modes.frequencies[0])
    assert ratios[0] == pytest.approx(0.11, abs=0.01)
    assert ratios[1] == pytest.approx(1.15, abs=0.03)


def test_preset_returns_a_copy():
    d = rf.preset("section4-foundation")
    d["building"]["stories"] = 3
    assert rf.preset("section4-foundation")["building"]["stories"] == 10


def test_system_to_dict_round_trip():
    for basename in ("foundation-aspect", "podium-gamma-eta"):
        s = rf.system_from_dict({"building": copy.deepcopy(BUILDINGS["frame"]),
                                 "base": copy.deepcopy(BASES[basename])})
        t = rf.system_from_dict(rf.system_to_dict(s))
        assert t.p2 == pytest.approx(s.p2, rel=1e-12)
        assert t.overturning_angle == pytest.approx(s.overturning_angle, rel=1e-12)
        np.testing.assert_allclose(t.building.stiffness, s.building.stiffness, rtol=1e-12)


# ----------------------------------------------------------------------------------
# Files: JSON and TOML
# ----------------------------------------------------------------------------------

def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(v)


def to_toml(doc):
    out = []
    for table, body in doc.items():
        out.append(f"[{table}]")
        out.extend(f"{k} = {toml_value(v)}" for k, v in body.items())
        out.append("")
    return "\n".join(out)


@pytest.mark.parametrize("bname, basename", [
    ("shear", "foundation-aspect"), ("flexural", "podium-gamma-eta"), ("frame", "podium-physical"),
    ("custom", "foundation-half-width"), ("custom-period", "podium-mc-eta"),
])
@pytest.mark.parametrize("fmt", ["json", "toml"])
def test_load_system_files(tmp_path, bname, basename, fmt):
    doc = {"building": BUILDINGS[bname], "base": BASES[basename]}
    path = tmp_path / f"system.{fmt}"
    path.write_text(json.dumps(doc, indent=1) if fmt == "json" else to_toml(doc))
    from_file = rf.load_system(path)
    from_str = rf.load_system(str(path))
    direct = rf.system_from_dict(copy.deepcopy(doc))
    for s in (from_file, from_str):
        assert type(s) is type(direct)
        assert s.p2 == pytest.approx(direct.p2, rel=1e-12)
        assert s.overturning_angle == pytest.approx(direct.overturning_angle, rel=1e-12)
        np.testing.assert_allclose(s.building.stiffness, direct.building.stiffness, rtol=1e-12)


def test_example_files_load():
    from pathlib import Path
    root = Path(__file__).resolve().parents[1] / "examples"
    f = rf.load_system(root / "shear-foundation.json")
    p = rf.load_system(root / "flexural-podium.toml")
    assert f.kind == "foundation" and f.aspect_ratio == pytest.approx(5.0)
    assert p.kind == "podium" and p.column_half_height == 1.5 and p.aspect_ratio == pytest.approx(5.0)


# ----------------------------------------------------------------------------------
# Bad input
# ----------------------------------------------------------------------------------

SHEAR = {"building": {"kind": "shear", "stories": 4, "period": 0.5, "story_height": 3.0,
                      "story_mass": 1.0e5, "damping": 0.05},
         "base": {"kind": "foundation", "aspect_ratio": 5.0, "mass": 1.0e5}}
FRAME = {"building": {"kind": "frame", "stories": 4, "period": 0.5, "beam_column_ratio": 0.5},
         "base": {"kind": "foundation", "half_width": 2.0}}
CUSTOM = {"building": {"kind": "custom", "mass": [1.0e5, 2.0e5],
                       "stiffness": [[3.0e7, -1.0e7], [-1.0e7, 1.0e7]],
                       "heights": [3.0, 6.0], "period": 0.4, "damping": 0.05},
          "base": {"kind": "foundation", "half_width": 2.0}}
PODIUM = {"building": {"kind": "shear", "stories": 4, "period": 0.5},
          "base": {"kind": "podium", "columns": 4, "column_half_height": 1.5, "aspect_ratio": 5.0,
                   "gamma": 10.0, "eta": 10.0}}
PODIUM_PHYS = {"building": {"kind": "shear", "stories": 4, "period": 0.5},
               "base": {"kind": "podium", "column_half_width": 0.3, "column_mass": 1.0e3, "cap_mass": 1.0e5}}

DELETE = object()


def edit(doc, *changes):
    """A deep copy of ``doc`` with ``(("table", "key"), value)`` changes; DELETE removes."""
    d = copy.deepcopy(doc)
    for path, value in changes:
        t = d
        for k in path[:-1]:
            t = t[k]
        if value is DELETE:
            del t[path[-1]]
        else:
            t[path[-1]] = value
    return d


B, BA = "building", "base"

BAD = [
    # masses
    ("story_mass-negative", edit(SHEAR, ((B, "story_mass"), -1.0e5)), "building.story_mass"),
    ("story_mass-zero", edit(SHEAR, ((B, "story_mass"), 0)), "building.story_mass"),
    ("custom-mass-negative", edit(CUSTOM, ((B, "mass"), [1.0e5, -2.0e5])), "building.mass"),
    ("custom-mass-zero", edit(CUSTOM, ((B, "mass"), [0.0, 2.0e5])), "building.mass"),
    ("custom-mass-empty", edit(CUSTOM, ((B, "mass"), []), ((B, "heights"), []), ((B, "stiffness"), [])),
     ("building.mass", "building.stories")),
    ("custom-mass-nested", edit(CUSTOM, ((B, "mass"), [[1.0e5], [2.0e5]])), "building.mass"),
    ("foundation-mass-negative", edit(SHEAR, ((BA, "mass"), -1.0)), "base.mass"),
    # stories
    ("stories-zero", edit(SHEAR, ((B, "stories"), 0)), "building.stories"),
    ("stories-negative", edit(SHEAR, ((B, "stories"), -2)), "building.stories"),
    ("stories-fraction", edit(SHEAR, ((B, "stories"), 2.5)), "building.stories"),
    # period
    ("period-zero", edit(SHEAR, ((B, "period"), 0)), "building.period"),
    ("period-negative", edit(SHEAR, ((B, "period"), -1.0)), "building.period"),
    ("frame-period-zero", edit(FRAME, ((B, "period"), 0.0)), "building.period"),
    ("custom-period-zero", edit(CUSTOM, ((B, "period"), 0.0)), "building.period"),
    ("custom-period-negative", edit(CUSTOM, ((B, "period"), -0.4)), "building.period"),
    ("period-inf", edit(SHEAR, ((B, "period"), float("inf"))), "building.period"),
    ("period-nan", edit(SHEAR, ((B, "period"), float("nan"))), "building.period"),
    # damping
    ("damping-one", edit(SHEAR, ((B, "damping"), 1.0)), "building.damping"),
    ("damping-negative", edit(SHEAR, ((B, "damping"), -0.1)), "building.damping"),
    ("damping-large", edit(SHEAR, ((B, "damping"), 5)), "building.damping"),
    ("custom-damping-one", edit(CUSTOM, ((B, "damping"), 1.0)), "building.damping"),
    ("podium-damping-negative", edit(PODIUM, ((B, "damping"), -0.1)), "building.damping"),
    # stiffness
    ("stiffness-not-symmetric", edit(CUSTOM, ((B, "stiffness"), [[3.0e7, -1.0e7], [-0.5e7, 1.0e7]])),
     "building.stiffness"),
    ("stiffness-indefinite", edit(CUSTOM, ((B, "stiffness"), [[1.0e7, 2.0e7], [2.0e7, 1.0e7]])),
     "building.stiffness"),
    ("stiffness-singular", edit(CUSTOM, ((B, "stiffness"), [[1.0e7, -1.0e7], [-1.0e7, 1.0e7]])),
     "building.stiffness"),
    ("stiffness-negative-definite", edit(CUSTOM, ((B, "stiffness"), [[-3.0e7, 1.0e7], [1.0e7, -1.0e7]])),
     "building.stiffness"),
    ("stiffness-zero", edit(CUSTOM, ((B, "stiffness"), [[0, 0], [0, 0]])), "building.stiffness"),
    ("stiffness-1x1", edit(CUSTOM, ((B, "stiffness"), [[1.0e7]])), "building.stiffness"),
    ("stiffness-2x3", edit(CUSTOM, ((B, "stiffness"), [[3.0e7, -1.0e7, 0], [-1.0e7, 1.0e7, 0]])),
     "building.stiffness"),
    ("stiffness-3x2", edit(CUSTOM, ((B, "stiffness"), [[3.0e7, -1.0e7], [-1.0e7, 1.0e7], [0, 0]])),
     "building.stiffness"),
    ("stiffness-ragged", edit(CUSTOM, ((B, "stiffness"), [[3.0e7, -1.0e7], [-1.0e7]])), "building.stiffness"),
    ("stiffness-flat", edit(CUSTOM, ((B, "stiffness"), [3.0e7, -1.0e7, -1.0e7, 1.0e7])),
     "building.stiffness"),
    ("stiffness-scalar", edit(CUSTOM, ((B, "stiffness"), 1.0e7)), "building.stiffness"),
    ("stiffness-text", edit(CUSTOM, ((B, "stiffness"), [["a", 0], [0, 1]])), "building.stiffness"),
    # heights
    ("heights-decreasing", edit(CUSTOM, ((B, "heights"), [6.0, 3.0])), "building.heights"),
    ("heights-equal", edit(CUSTOM, ((B, "heights"), [3.0, 3.0])), "building.heights"),
    ("heights-zero-first", edit(CUSTOM, ((B, "heights"), [0.0, 3.0])), "building.heights"),
    ("heights-negative-first", edit(CUSTOM, ((B, "heights"), [-3.0, 3.0])), "building.heights"),
    ("heights-too-few", edit(CUSTOM, ((B, "heights"), [3.0])), "building.heights"),
    ("heights-too-many", edit(CUSTOM, ((B, "heights"), [3.0, 6.0, 9.0])), "building.heights"),
    ("story_height-zero", edit(SHEAR, ((B, "story_height"), 0)), "building.story_height"),
    # B and aspect ratios
    ("half_width-zero", edit(CUSTOM, ((BA, "half_width"), 0.0)), "base.half_width"),
    ("half_width-negative", edit(CUSTOM, ((BA, "half_width"), -2.0)), "base.half_width"),
    ("aspect_ratio-zero", edit(SHEAR, ((BA, "aspect_ratio"), 0)), "base.aspect_ratio"),
    ("aspect_ratio-negative", edit(SHEAR, ((BA, "aspect_ratio"), -5.0)), "base.aspect_ratio"),
    ("podium-aspect_ratio-zero", edit(PODIUM, ((BA, "aspect_ratio"), 0.0)), "base.aspect_ratio"),
    ("podium-aspect_ratio-negative", edit(PODIUM, ((BA, "aspect_ratio"), -1.0)), "base.aspect_ratio"),
    ("column_half_width-zero", edit(PODIUM_PHYS, ((BA, "column_half_width"), 0.0)), "base.column_half_width"),
    ("column_half_width-negative", edit(PODIUM_PHYS, ((BA, "column_half_width"), -0.3)),
     "base.column_half_width"),
    ("column_half_height-zero", edit(PODIUM, ((BA, "column_half_height"), 0.0)), "base.column_half_height"),
    ("column_half_height-negative", edit(PODIUM, ((BA, "column_half_height"), -1.5)),
     "base.column_half_height"),
    # podium numbers
    ("columns-zero", edit(PODIUM, ((BA, "columns"), 0)), "base.columns"),
    ("columns-negative", edit(PODIUM, ((BA, "columns"), -4)), "base.columns"),
    ("columns-fraction", edit(PODIUM, ((BA, "columns"), 2.5)), "base.columns"),
    ("gamma-zero", edit(PODIUM, ((BA, "gamma"), 0.0)), "base.gamma"),
    ("gamma-negative", edit(PODIUM, ((BA, "gamma"), -10.0)), "base.gamma"),
    ("eta-zero", edit(PODIUM, ((BA, "eta"), 0.0)), "base.eta"),
    ("eta-negative", edit(PODIUM, ((BA, "eta"), -10.0)), "base.eta"),
    ("column_mass-negative", edit(PODIUM_PHYS, ((BA, "column_mass"), -1.0)), "base.column_mass"),
    ("cap_mass-negative", edit(PODIUM_PHYS, ((BA, "cap_mass"), -1.0)), "base.cap_mass"),
    ("cap_mass-negative-default-gamma",
     edit(PODIUM_PHYS, ((BA, "column_mass"), DELETE), ((BA, "cap_mass"), -1.0)), "base.cap_mass"),
    # frame
    ("frame-without-ratio", edit(FRAME, ((B, "beam_column_ratio"), DELETE)), "building.beam_column_ratio"),
    ("frame-ratio-zero", edit(FRAME, ((B, "beam_column_ratio"), 0.0)), "building.beam_column_ratio"),
    ("frame-ratio-negative", edit(FRAME, ((B, "beam_column_ratio"), -0.5)), "building.beam_column_ratio"),
    ("frame-ratio-inf", edit(FRAME, ((B, "beam_column_ratio"), float("inf"))), "building.beam_column_ratio"),
    ("shear-with-ratio", edit(SHEAR, ((B, "beam_column_ratio"), 0.5)), "building.beam_column_ratio"),
    # unknown keys at every level
    ("unknown-top-key", edit(SHEAR, (("extra",), 1)), "system.extra"),
    ("unknown-building-key", edit(SHEAR, ((B, "floors"), 4)), "building.floors"),
    ("unknown-custom-key", edit(CUSTOM, ((B, "stories"), 2)), "building.stories"),
    ("unknown-foundation-key", edit(SHEAR, ((BA, "width"), 4.0)), "base.width"),
    ("unknown-podium-key", edit(PODIUM, ((BA, "half_width"), 0.3)), "base.half_width"),
    ("foundation-podium-key", edit(SHEAR, ((BA, "columns"), 4)), "base.columns"),
    # kinds
    ("building-kind-unknown", edit(SHEAR, ((B, "kind"), "tower")), "building.kind"),
    ("building-kind-case", edit(SHEAR, ((B, "kind"), "Shear")), "building.kind"),
    ("building-kind-number", edit(SHEAR, ((B, "kind"), 1)), "building.kind"),
    ("base-kind-unknown", edit(SHEAR, ((BA, "kind"), "raft")), "base.kind"),
    ("base-kind-null", edit(SHEAR, ((BA, "kind"), None)), "base.kind"),
    # missing keys
    ("missing-building", edit(SHEAR, ((B,), DELETE)), "building"),
    ("missing-base", edit(SHEAR, ((BA,), DELETE)), "base"),
    ("missing-building-kind", edit(SHEAR, ((B, "kind"), DELETE)), "building.kind"),
    ("missing-base-kind", edit(SHEAR, ((BA, "kind"), DELETE)), "base.kind"),
    ("missing-stories", edit(SHEAR, ((B, "stories"), DELETE)), "building.stories"),
    ("missing-period", edit(SHEAR, ((B, "period"), DELETE)), "building.period"),
    ("missing-custom-mass", edit(CUSTOM, ((B, "mass"), DELETE)), "building.mass"),
    ("missing-custom-stiffness", edit(CUSTOM, ((B, "stiffness"), DELETE)), "building.stiffness"),
    ("missing-custom-heights", edit(CUSTOM, ((B, "heights"), DELETE)), "building.heights"),
    ("missing-half_width", edit(SHEAR, ((BA, "aspect_ratio"), DELETE)),
     ("base.half_width", "base.aspect_ratio")),
    ("missing-column_half_width", edit(PODIUM, ((BA, "aspect_ratio"), DELETE)),
     ("base.column_half_width", "base.aspect_ratio")),
    # both of a pair
    ("both-half_width-aspect_ratio", edit(SHEAR, ((BA, "half_width"), 2.0)),
     ("base.half_width", "base.aspect_ratio")),
    ("both-column_half_width-aspect_ratio", edit(PODIUM, ((BA, "column_half_width"), 0.3)),
     ("base.column_half_width", "base.aspect_ratio")),
    ("both-column_mass-gamma", edit(PODIUM, ((BA, "column_mass"), 1.0e3)),
     ("base.column_mass", "base.gamma")),
    ("both-cap_mass-eta", edit(PODIUM, ((BA, "cap_mass"), 1.0e5)), ("base.cap_mass", "base.eta")),
    # tables that are not tables
    ("building-not-table", edit(SHEAR, ((B,), [1, 2])), "building"),
    ("base-not-table", edit(SHEAR, ((BA,), "foundation")), "base"),
]

# Non-numeric values where a number is expected: "ten", true, null, a list.
NUMERIC_FIELDS = [
    (SHEAR, (B, "stories")), (SHEAR, (B, "period")), (SHEAR, (B, "story_height")),
    (SHEAR, (B, "story_mass")), (SHEAR, (B, "damping")), (FRAME, (B, "beam_column_ratio")),
    (CUSTOM, (B, "period")), (CUSTOM, (B, "damping")),
    (SHEAR, (BA, "aspect_ratio")), (SHEAR, (BA, "mass")), (CUSTOM, (BA, "half_width")),
    (PODIUM, (BA, "columns")), (PODIUM, (BA, "column_half_height")), (PODIUM, (BA, "aspect_ratio")),
    (PODIUM, (BA, "gamma")), (PODIUM, (BA, "eta")),
    (PODIUM_PHYS, (BA, "column_half_width")), (PODIUM_PHYS, (BA, "column_mass")),
    (PODIUM_PHYS, (BA, "cap_mass")),
]
for _doc, _path in NUMERIC_FIELDS:
    for _label, _value in (("text", "ten"), ("true", True), ("false", False), ("null", None), ("list", [1.0]),
                           ("table", {"value": 1.0})):
        BAD.append((f"{'.'.join(_path)}-{_label}", edit(_doc, (_path, _value)), ".".join(_path)))

# Non-numeric entries inside the custom building's lists.
for _key, _good in (("mass", [1.0e5, 2.0e5]), ("heights", [3.0, 6.0])):
    for _label, _entry in (("text", "ten"), ("true", True), ("null", None), ("list", [1.0])):
        BAD.append((f"building.{_key}-entry-{_label}", edit(CUSTOM, ((B, _key), [_entry, _good[1]])),
                    f"building.{_key}"))
    BAD.append((f"building.{_key}-text", edit(CUSTOM, ((B, _key), "ten")), f"building.{_key}"))
    BAD.append((f"building.{_key}-null", edit(CUSTOM, ((B, _key), None)), f"building.{_key}"))
for _label, _entry in (("text", "ten"), ("true", True), ("null", None), ("list", [1.0])):
    BAD.append((f"building.stiffness-entry-{_label}",
                edit(CUSTOM, ((B, "stiffness"), [[_entry, -1.0e7], [-1.0e7, 1.0e7]])), "building.stiffness"))
BAD.append(("building.stiffness-null", edit(CUSTOM, ((B, "stiffness"), None)), "building.stiffness"))
BAD.append(("building.stiffness-true-diagonal", edit(CUSTOM, ((B, "stiffness"), [[True, 0], [0, True]])),
            "building.stiffness"))


def assert_names(err: InputError, fields):
    fields = (fields,) if isinstance(fields, str) else fields
    text = str(err)
    assert isinstance(err, ValueError)
    assert "\n" not in text
    assert any(text.startswith(f + ": ") for f in fields), f"{text!r} does not start with one of {fields}"
    assert err.field in fields
    assert text == f"{err.field}: {err.message}"


@pytest.mark.parametrize("doc, fields", [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_system(doc, fields):
    with pytest.raises(InputError) as info:
        rf.system_from_dict(doc)
    assert_names(info.value, fields)


# Numbers written as strings are strings, not numbers, in both JSON and TOML.
NUMERIC_STRINGS = [
    ("stories", edit(SHEAR, ((B, "stories"), "4")), "building.stories"),
    ("period", edit(SHEAR, ((B, "period"), "0.5")), "building.period"),
    ("story_mass", edit(SHEAR, ((B, "story_mass"), "1e5")), "building.story_mass"),
    ("columns", edit(PODIUM, ((BA, "columns"), "4")), "base.columns"),
    ("aspect_ratio", edit(SHEAR, ((BA, "aspect_ratio"), "5")), "base.aspect_ratio"),
    ("custom-mass", edit(CUSTOM, ((B, "mass"), ["1e5", "2e5"])), "building.mass"),
]


@pytest.mark.parametrize("doc, field", [c[1:] for c in NUMERIC_STRINGS], ids=[c[0] for c in NUMERIC_STRINGS])
def test_numeric_strings_are_rejected(doc, field):
    with pytest.raises(InputError) as info:
        rf.system_from_dict(doc)
    assert_names(info.value, field)


@pytest.mark.parametrize("doc", [None, [], "system", 3.0], ids=["null", "list", "text", "number"])
def test_system_not_a_table(doc):
    with pytest.raises(InputError) as info:
        rf.system_from_dict(doc)
    assert_names(info.value, "system")


# ---------------------------------------------------------------------- bad files

FILE_CASES = [
    ("malformed-json", "s.json", '{"building": {"kind": "shear",', "system"),
    ("json-trailing-comma", "s.json", '{"building": {"kind": "shear"},}', "system"),
    ("json-empty", "s.json", "", "system"),
    ("json-nan", "s.json", '{"building": {"kind": "shear", "stories": 4, "period": NaN},'
                           ' "base": {"kind": "foundation", "aspect_ratio": 5}}', "system"),
    ("json-infinity", "s.json", '{"building": {"kind": "shear", "stories": 4, "period": Infinity},'
                                ' "base": {"kind": "foundation", "aspect_ratio": 5}}', "system"),
    ("json-overflow", "s.json", '{"building": {"kind": "shear", "stories": 4, "period": 1e999},'
                                ' "base": {"kind": "foundation", "aspect_ratio": 5}}',
     ("system", "building.period")),
    ("json-top-level-list", "s.json", "[1, 2]", "system"),
    ("malformed-toml", "s.toml", '[building]\nkind = "shear\n', "system"),
    ("toml-missing-equals", "s.toml", "[building]\nkind shear\n", "system"),
    ("toml-duplicate-key", "s.toml", '[building]\nkind = "shear"\nkind = "flexural"\n', "system"),
    ("toml-json-text", "s.toml", '{"building": {}}', "system"),
    ("toml-nan", "s.toml", '[building]\nkind = "shear"\nstories = 4\nperiod = nan\n'
                           '[base]\nkind = "foundation"\naspect_ratio = 5\n', ("system", "building.period")),
    ("toml-stories-fraction", "s.toml", '[building]\nkind = "shear"\nstories = 2.5\nperiod = 1.0\n'
                                        '[base]\nkind = "foundation"\naspect_ratio = 5\n',
     "building.stories"),
    ("toml-damping-one", "s.toml", '[building]\nkind = "shear"\nstories = 4\nperiod = 1.0\ndamping = 1.0\n'
                                   '[base]\nkind = "foundation"\naspect_ratio = 5\n', "building.damping"),
    ("toml-unknown-base-key", "s.toml", '[building]\nkind = "shear"\nstories = 4\nperiod = 1.0\n'
                                        '[base]\nkind = "foundation"\naspect_ratio = 5\nwidth = 2\n',
     "base.width"),
    ("toml-missing-base", "s.toml", '[building]\nkind = "shear"\nstories = 4\nperiod = 1.0\n', "base"),
    ("toml-bool-period", "s.toml", '[building]\nkind = "shear"\nstories = 4\nperiod = true\n'
                                   '[base]\nkind = "foundation"\naspect_ratio = 5\n', "building.period"),
    ("json-not-utf8", "s.json", b'\xff\xfe{\x00}\x00', "system"),
]


@pytest.mark.parametrize("name, text, fields", [c[1:] for c in FILE_CASES], ids=[c[0] for c in FILE_CASES])
def test_bad_system_file(tmp_path, name, text, fields):
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    with pytest.raises(InputError) as info:
        rf.load_system(path)
    assert_names(info.value, fields)


@pytest.mark.parametrize("name", ["missing.json", "missing.toml", "no/such/folder/system.json"])
def test_missing_system_file(tmp_path, name):
    with pytest.raises(InputError) as info:
        rf.load_system(tmp_path / name)
    assert_names(info.value, "system")
    with pytest.raises(InputError) as info:
        rf.load_system(str(tmp_path / name))
    assert_names(info.value, "system")


def test_system_path_is_a_folder(tmp_path):
    with pytest.raises(InputError) as info:
        rf.load_system(tmp_path)
    assert_names(info.value, "system")


def test_unknown_preset_name_is_a_missing_file():
    with pytest.raises(InputError) as info:
        rf.load_system("section9-foundation")
    assert_names(info.value, "system")
    with pytest.raises(InputError) as info:
        rf.preset("section9-foundation")
    assert_names(info.value, "system")
