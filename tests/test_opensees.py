"""The OpenSeesPy export, kept honest: the exported script is run in OpenSeesPy
(``python model.py ...`` in a subprocess) and compared with rockflex.

* fixed-base periods equal rockflex's to 1e-6 relative (shear, flexural, custom);
* a record too weak to uplift: no uplift in either program, and the peak roof
  displacement agrees within 1 % (both are then linear; OpenSees steps at the record's
  samples, where rockflex takes its peaks);
* the script reads an AT2 file and a two-column text file of the same record alike;
* one short rocking run agrees with rockflex's full model (θ_max within 5 %);
* bad input is an :class:`~rockflex.InputError` naming the field.

Only the guard below skips: CI installs openseespy, so these tests really run there.
"""
from __future__ import annotations

import ast
import concurrent.futures
import subprocess
import sys
from importlib.resources import files

import numpy as np
import pytest

import rockflex as rf
from rockflex.opensees import export_opensees, model_script, opensees_model, run_model, write_record

pytest.importorskip("openseespy.opensees")

TIMEOUT = 300


def foundation(kind: str, stories: int = 3, period: float = 0.3, aspect: float = 4.0):
    building = {"kind": kind, "stories": stories, "period": period, "damping": 0.05}
    return rf.system_from_dict({"building": building, "base": {"kind": "foundation", "aspect_ratio": aspect}})


def custom_foundation():
    from conftest import nonuniform_custom
    return rf.Foundation(nonuniform_custom(stories=4, period=0.4), half_width=2.5, mass=1.5e5)


def weak_record():
    """6 s of FEMA P695 FF01a resampled at 2 ms (linear interpolation, as both programs
    read it)."""
    rec = rf.get_record("FF01a")
    t = np.arange(0.0, 6.0 + 1e-9, 0.002)
    return rf.Record(t, np.interp(t, rec.time, rec.acceleration), name="FF01a-6s")


def uplift_scale(system, record) -> float:
    lo, hi = 0.0, 4.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        r = rf.simulate(system, record, model="full", scale=mid, series=False, energy=False)
        lo, hi = (lo, mid) if r.uplifts else (mid, hi)
    return lo


SYSTEMS = {"shear": lambda: foundation("shear"), "flexural": lambda: foundation("flexural"),
           "custom": custom_foundation}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Export every system, run every OpenSees job concurrently (subprocesses)."""
    folder = tmp_path_factory.mktemp("opensees")
    rec = weak_record()
    text = write_record(rec, folder / "weak.txt")
    at2 = folder / "weak.AT2"
    values = "\n".join(" ".join(f"{v:.9E}" for v in rec.acceleration[i:i + 5] / rf.G)
                       for i in range(0, rec.npts, 5))
    at2.write_text("PEER NGA STRONG MOTION DATABASE RECORD\nNorthridge-01, 1/17/1994, Beverly Hills, 009\n"
                   f"ACCELERATION TIME SERIES IN UNITS OF G\nNPTS=  {rec.npts}, DT=   .0020 SEC\n{values}\n")
    pulse = rf.sine_pulse(0.5, 1.0, dt=0.001, duration=3.0)
    pulse_file = write_record(pulse, folder / "pulse.txt")
    out, jobs = {}, {}
    for name, make in SYSTEMS.items():
        s = make()
        script = export_opensees(s, folder / f"{name}.py")
        scale = 0.9 * uplift_scale(s, rec)
        out[name] = {"system": s, "scale": scale,
                     "rockflex": rf.simulate(s, rec, model="full", scale=scale, series=False)}
        jobs[(name, "eigen")] = (script, None, 1.0)
        jobs[(name, "weak")] = (script, text, scale)
        if name == "shear":
            jobs[(name, "weak-at2")] = (script, at2, scale)
            rock_scale = 2.0 * uplift_scale(s, pulse)
            out["rocking"] = {"scale": rock_scale,
                              "rockflex": rf.simulate(s, pulse, model="full", scale=rock_scale, series=False)}
            jobs[("rocking", "run")] = (script, pulse_file, rock_scale)
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        futures = {key: pool.submit(run_model, script, record, scale=scale, timeout=TIMEOUT)
                   for key, (script, record, scale) in jobs.items()}
        for (name, kind), f in futures.items():
            out[name][kind] = f.result()
    return out


@pytest.mark.parametrize("name", list(SYSTEMS))
def test_fixed_base_periods(runs, name):
    ours = runs[name]["system"].building.modes.periods
    theirs = np.array(runs[name]["eigen"]["periods"])
    assert theirs.shape == ours.shape
    np.testing.assert_allclose(theirs, ours, rtol=1e-6, atol=0)


@pytest.mark.parametrize("name", list(SYSTEMS))
def test_weak_record_roof_displacement(runs, name):
    r, o = runs[name]["rockflex"], runs[name]["weak"]
    assert r.uplifts == 0 and not o["uplifted"]          # too weak to uplift, in both
    assert not o["failed"] and not o["overturned"]
    assert o["steps"] == 3000 and o["dt"] == pytest.approx(0.002)
    assert o["roof_displacement_max"] == pytest.approx(r.roof_displacement_max, rel=0.01)
    # the base only tilts on the give of its contact springs: θ h_N is < 1 % of u_N
    assert o["theta_max"] * runs[name]["system"].building.heights[-1] < 0.01 * o["roof_displacement_max"]
    assert o["seconds"] > 0.0


def test_at2_and_text_read_alike(runs):
    a, b = runs["shear"]["weak"], runs["shear"]["weak-at2"]
    assert b["steps"] == a["steps"]
    assert b["roof_displacement_max"] == pytest.approx(a["roof_displacement_max"], rel=1e-6)


def test_rocking_run_agrees(runs):
    r, o = runs["rocking"]["rockflex"], runs["rocking"]["run"]
    assert r.uplifts > 0 and o["uplifted"]
    assert not o["failed"] and not o["overturned"]
    assert o["theta_max"] == pytest.approx(r.theta_max, rel=0.05)


def test_model_numbers_reproduce_stiffness():
    """The link networks assemble back to k_s and c_s on u = x + hθ (no OpenSees)."""
    s = foundation("flexural", stories=5, period=0.5)
    m = opensees_model(s)
    n = s.building.stories
    h = s.building.heights
    for col, target in ((1, s.building.stiffness), (2, s.building.damping_matrix)):
        # build the matrix on (x_1..x_N, θ)
        a = np.zeros((n + 1, n + 1))
        for link in m["frame_links"]:
            i, v = link[0] - 1, link[col]
            e = np.zeros(n + 1)
            e[i], e[n] = 1.0, h[i]
            a += v * np.outer(e, e)
        for link in m["x_links"]:
            i, j, v = link[0], link[1], link[1 + col]
            e = np.zeros(n + 1)
            e[j - 1] = 1.0
            if i:
                e[i - 1] = -1.0
            a += v * np.outer(e, e)
        # on u (θ = 0) it is the target; a rigid rotation x = −hθ strains nothing
        np.testing.assert_allclose(a[:n, :n], target, rtol=1e-9, atol=1e-9 * np.abs(target).max())
        rigid = np.concatenate([-h, [1.0]])
        assert np.abs(a @ rigid).max() <= 1e-9 * np.abs(target).max() * h[-1]


def test_p_delta_option_adds_geometric_stiffness():
    """gravity="p-delta" adds −N_j/Δh_j on each story drift x_j − x_(j−1) (N_j = g Σ_{i≥j} m_i)."""
    s = foundation("shear", stories=3)
    lin, pd = opensees_model(s), opensees_model(s, gravity="p-delta")
    assert (lin["gravity"], pd["gravity"]) == ("linearized", "p-delta")
    assert lin["frame_links"] == pd["frame_links"]
    k_lin = {(i, j): k for i, j, k, c in lin["x_links"]}
    k_pd = {(i, j): k for i, j, k, c in pd["x_links"]}
    m, h = s.building.mass, s.building.heights
    dh = np.diff(np.concatenate([[0.0], h]))
    expected = {(j, j + 1): -rf.G * m[j:].sum() / dh[j] for j in range(3)}
    for key in set(k_lin) | set(k_pd) | set(expected):
        added = k_pd.get(key, 0.0) - k_lin.get(key, 0.0)
        assert added == pytest.approx(expected.get(key, 0.0), rel=1e-9, abs=1e-6 * abs(expected[(0, 1)]))


def test_bad_input():
    podium = rf.load_system("section4-podium")
    with pytest.raises(rf.InputError, match="^base.kind: "):
        model_script(podium)
    s = foundation("shear")
    with pytest.raises(rf.InputError, match="^gravity: "):
        model_script(s, gravity="exact")
    with pytest.raises(rf.InputError, match="^damping: "):
        model_script(s, damping="rayleigh")
    with pytest.raises(rf.InputError, match="^contact_damping: "):
        model_script(s, contact_damping=-1.0)
    with pytest.raises(rf.InputError, match="^contact_stiffness: .*too soft"):
        model_script(s, contact_stiffness=1.0)
    with pytest.raises(rf.InputError, match="^system: "):
        model_script("section4-foundation")


def test_export_writes_a_script(tmp_path):
    path = export_opensees(rf.load_system("section4-foundation"), tmp_path / "model.py")
    text = path.read_text()
    assert text.startswith("#!/usr/bin/env python3") and "import openseespy.opensees as ops" in text
    compile(text, str(path), "exec")
    assert "rockflex" not in [line.split()[1] for line in text.splitlines() if line.startswith("import ")]


BEGIN = "# --- MODEL: begin (export_opensees replaces the lines down to the end marker) ---\n"
END = "# --- MODEL: end ---\n"


def shipped_script() -> str:
    """rockflex/opensees/script.py, read as package data the way the exporter reads it."""
    return files("rockflex.opensees").joinpath("script.py").read_text(encoding="utf-8")


def model_block(text: str) -> str:
    """The lines between the MODEL markers."""
    assert text.count(BEGIN) == 1 and text.count(END) == 1
    return text.split(BEGIN)[1].split(END)[0]


def model_literal(text: str) -> dict:
    """The value of ``MODEL = {...}`` in a script's MODEL block."""
    (assign,) = [n for n in ast.parse(model_block(text)).body if isinstance(n, ast.Assign)]
    assert [t.id for t in assign.targets] == ["MODEL"]
    return ast.literal_eval(assign.value)


def test_exported_script_is_the_shipped_script_with_its_model_block_filled():
    """model_script changes script.py between the markers only; the block it writes holds
    the version and the numbers of opensees_model, exactly (the literal parses back)."""
    from rockflex.version import __version__
    shipped = shipped_script()
    for s, options in ((foundation("flexural", stories=5), {}), (custom_foundation(), {"gravity": "p-delta"}),
                       (foundation("shear"), {"contact_stiffness": 5e9, "damping": "modal"})):
        text = model_script(s, **options)
        assert text.split(BEGIN)[0] == shipped.split(BEGIN)[0]
        assert text.split(END)[1] == shipped.split(END)[1]
        assert f"# Written by rockflex {__version__} " in model_block(text)
        assert model_literal(text) == opensees_model(s, **options)


def test_shipped_script_holds_the_example_it_says():
    """The example block of script.py is the export of the 3-story shear building
    ``foundation("shear")`` (to rounding: eigenvectors may differ in the last bits between
    LAPACK builds). Regenerate it with rockflex.opensees.export._literal when the
    exporter's numbers change."""
    ours, theirs = model_literal(shipped_script()), opensees_model(foundation("shear"))
    assert ours.keys() == theirs.keys()
    for key, value in theirs.items():
        if isinstance(value, (str, type(None))):
            assert ours[key] == value, key
        else:
            np.testing.assert_allclose(np.array(ours[key], dtype=float), np.array(value, dtype=float),
                                       rtol=1e-9, atol=1e-6, err_msg=key)


def test_shipped_script_runs_and_rockflex_never_imports_it(tmp_path):
    """script.py is read as text only (it imports openseespy at top level) and runs as it
    is in OpenSeesPy: the fixed-base periods of its example system."""
    code = ("import sys, rockflex, rockflex.opensees as o\n"
            "o.export_opensees(rockflex.load_system('section4-foundation'), sys.argv[1])\n"
            "print('rockflex.opensees.script' in sys.modules, 'openseespy' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "model.py")],
                         capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]
    script = files("rockflex.opensees").joinpath("script.py")
    periods = run_model(script, timeout=TIMEOUT)["periods"]
    np.testing.assert_allclose(periods, foundation("shear").building.modes.periods, rtol=1e-6, atol=0)
