"""The OpenSeesPy export, kept honest: the exported script is run in OpenSeesPy
(``python model.py ...`` in a subprocess) and compared with rockflex.

* fixed-base periods equal rockflex's to 1e-6 relative (shear, flexural, custom; on a
  foundation and on a podium);
* a record too weak to uplift: no uplift in either program, and the peak roof
  displacement agrees within 1 % (both are then linear; OpenSees steps at the record's
  samples, where rockflex takes its peaks);
* the script reads an AT2 file and a two-column text file of the same record alike;
* the script's own time step (no ``--dt``): it is the contact-spring rule, it is
  reported, it is converged (halving it changes θ_max by less than 1 %), and with it
  OpenSees agrees with rockflex's full model under a near-field record (Northridge,
  Sylmar): within 2 % on a foundation, within 10 % on a podium; ``--converge`` halves
  until converged;
* one short rocking run (a pulse) agrees with rockflex's full model (θ_max within 5 %);
* bad input is an :class:`~rockflex.InputError` naming the field, or the script's
  one-line ``error: FIELD: ...``.

Only the guard below skips: CI installs openseespy, so these tests really run there.
"""
from __future__ import annotations

import ast
import concurrent.futures
import json
import math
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


def podium(kind: str, stories: int = 3, period: float = 0.3, aspect: float = 5.0, half_height: float = 1.5):
    building = {"kind": kind, "stories": stories, "period": period, "damping": 0.05}
    base = {"kind": "podium", "columns": 4, "column_half_height": half_height, "aspect_ratio": aspect}
    return rf.system_from_dict({"building": building, "base": base})


def custom_building():
    from conftest import nonuniform_custom
    return nonuniform_custom(stories=4, period=0.4)


def custom_foundation():
    return rf.Foundation(custom_building(), half_width=2.5, mass=1.5e5)


def custom_podium():
    return rf.Podium(custom_building(), columns=3, column_half_height=2.0, column_half_width=0.5,
                     column_mass=4.0e3, cap_mass=1.2e5)


def window(record: rf.Record, seconds: float, name: str | None = None) -> rf.Record:
    """The first ``seconds`` of ``record``."""
    keep = record.time <= seconds + 1e-9
    return rf.Record(record.time[keep], record.acceleration[keep], name=name or record.name)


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


def contact_rule(model: dict, record_dt: float) -> float:
    """The script's automatic step (docs/opensees.md), from the exported numbers."""
    vertical = {"foundation": 4, "podium": 16}[model["base"]]
    return min(record_dt, 2 * math.pi / model["contact_rocking_frequency"] / 20,
               2 * math.pi / model["contact_frequency"] / vertical)


def run_script(script, *args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(script), *map(str, args)], capture_output=True, text=True,
                          timeout=TIMEOUT)


SYSTEMS = {"shear": lambda: foundation("shear"), "flexural": lambda: foundation("flexural"),
           "custom": custom_foundation,
           "podium-shear": lambda: podium("shear"), "podium-flexural": lambda: podium("flexural", stories=5),
           "podium-custom": custom_podium}


def pool(jobs: dict) -> dict:
    """Run ``{key: (function, *args)}`` two at a time (OpenSees in subprocesses)."""
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        futures = {key: ex.submit(fn, *args) for key, (fn, *args) in jobs.items()}
        return {key: f.result() for key, f in futures.items()}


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
        jobs[(name, "eigen")] = (run_model, script)
        jobs[(name, "weak")] = (lambda sc, r, k: run_model(sc, r, scale=k, dt=0.002, timeout=TIMEOUT),
                                script, text, scale)
        if name == "shear":
            jobs[(name, "weak-at2")] = (lambda sc, r, k: run_model(sc, r, scale=k, dt=0.002, timeout=TIMEOUT),
                                        script, at2, scale)
            rock_scale = 2.0 * uplift_scale(s, pulse)
            out["rocking"] = {"scale": rock_scale, "model": opensees_model(s),
                              "rockflex": rf.simulate(s, pulse, model="full", scale=rock_scale, series=False)}
            jobs[("rocking", "run")] = (run_script, script, "--record", pulse_file, "--scale", rock_scale)
            jobs[("rocking", "converge")] = (lambda sc, r, k: run_model(sc, r, scale=k, converge=0.01,
                                                                        timeout=TIMEOUT),
                                             script, pulse_file, rock_scale)
    for (name, kind), result in pool(jobs).items():
        out[name][kind] = result
    return out


@pytest.mark.parametrize("name", list(SYSTEMS))
def test_fixed_base_periods(runs, name):
    ours = runs[name]["system"].building.modes.periods
    theirs = np.array(runs[name]["eigen"]["periods"])
    assert theirs.shape == ours.shape
    np.testing.assert_allclose(theirs, ours, rtol=1e-6, atol=0)


@pytest.mark.parametrize("name", list(SYSTEMS))
def test_weak_record_roof_displacement(runs, name):
    r, o, s = runs[name]["rockflex"], runs[name]["weak"], runs[name]["system"]
    assert r.uplifts == 0 and not o["uplifted"]          # too weak to uplift, in both
    assert not o["failed"] and not o["overturned"]
    assert o["steps"] == 3000 and o["dt"] == pytest.approx(0.002) and o["dt_source"] == "given"
    assert o["base"] == s.kind
    assert o["roof_displacement_max"] == pytest.approx(r.roof_displacement_max, rel=0.01)
    # the base only tilts on the give of its contact springs: its lever on the roof
    # (h_N, or 2H under the cap) times θ is < 1 % of u_N
    lever = s.building.heights[-1] if s.kind == "foundation" else 2.0 * s.column_half_height
    assert o["theta_max"] * lever < 0.01 * o["roof_displacement_max"]
    assert o["seconds"] > 0.0


def test_at2_and_text_read_alike(runs):
    a, b = runs["shear"]["weak"], runs["shear"]["weak-at2"]
    assert b["steps"] == a["steps"]
    assert b["roof_displacement_max"] == pytest.approx(a["roof_displacement_max"], rel=1e-6)


def test_rocking_run_agrees_and_reports_its_step(runs):
    r, proc = runs["rocking"]["rockflex"], runs["rocking"]["run"]
    assert proc.returncode == 0, proc.stderr
    o = json.loads(proc.stdout.splitlines()[-1])
    assert r.uplifts > 0 and o["uplifted"]
    assert not o["failed"] and not o["overturned"]
    assert o["theta_max"] == pytest.approx(r.theta_max, rel=0.05)
    # no --dt: the contact-spring rule, in the JSON and on stderr
    assert o["dt_source"] == "auto"
    rule = contact_rule(runs["rocking"]["model"], 0.001)
    assert rule < 0.001 and o["dt"] == pytest.approx(rule, rel=1e-3)     # 3 s / steps, rounded up
    assert f"dt = {o['dt']:.6g} s (auto)" in proc.stderr


def test_converge_option_halves_until_converged(runs):
    o = runs["rocking"]["converge"]
    assert o["converged"] and o["dt_source"] == "converged"
    history = np.array(o["dt_history"])
    assert len(history) >= 2
    np.testing.assert_allclose(history[1:, 0], history[:-1, 0] / 2, rtol=1e-9)
    assert o["dt"] == history[-1, 0] and o["dt_converged"] == history[-2, 0]
    assert abs(history[-1, 1] - history[-2, 1]) <= 0.01 * history[-1, 1]


# ------------------------------------------------------------------------------------
# The default step under a near-field record: converged, and agreeing with rockflex

# A 7-story flexural building (T_1 = 0.7 s, h*_1/B = 5) on a foundation, Northridge as
# recorded, and a 5-story shear building (T_1 = 1 s) on a podium of 6 m columns (H/B = 5),
# Northridge x 0.465 (twice its uplift scale); the first 10 s of the record (Sylmar,
# NF10a), which hold the peak responses.
NEAR_FIELD = {
    "foundation": {"system": lambda: foundation("flexural", stories=7, period=0.7, aspect=5.0),
                   "record": "Northridge", "seconds": 10.0, "scale": 1.0, "agree": 0.02},
    "podium": {"system": lambda: podium("shear", stories=5, period=1.0, aspect=5.0, half_height=3.0),
               "record": "Northridge", "seconds": 10.0, "scale": 0.465, "agree": 0.10},
}


@pytest.fixture(scope="module")
def near_field(tmp_path_factory):
    folder = tmp_path_factory.mktemp("near-field")
    out, jobs = {}, {}
    for name, case in NEAR_FIELD.items():
        s = case["system"]()
        rec = window(rf.get_record(case["record"]), case["seconds"])
        rec_file = write_record(rec, folder / f"{name}.txt")
        script = export_opensees(s, folder / f"{name}.py")
        model = opensees_model(s)
        dt = contact_rule(model, rec.dt)
        out[name] = {"system": s, "dt": dt, "record_dt": rec.dt,
                     "rockflex": rf.simulate(s, rec, model="full", scale=case["scale"], series=False)}
        jobs[(name, "default")] = (lambda sc, r, k: run_model(sc, r, scale=k, timeout=TIMEOUT),
                                   script, rec_file, case["scale"])
        jobs[(name, "half")] = (lambda sc, r, k, h: run_model(sc, r, scale=k, dt=h, timeout=TIMEOUT),
                                script, rec_file, case["scale"], dt / 2)
    for (name, kind), result in pool(jobs).items():
        out[name][kind] = result
    return out


@pytest.mark.parametrize("name", list(NEAR_FIELD))
def test_default_step_is_the_contact_rule(near_field, name):
    c = near_field[name]
    o = c["default"]
    assert o["dt_source"] == "auto" and o["base"] == name
    assert c["dt"] < c["record_dt"]           # the record's own step would be too coarse here
    assert o["dt"] == pytest.approx(c["dt"], rel=1e-3)


@pytest.mark.parametrize("name", list(NEAR_FIELD))
def test_default_step_is_converged(near_field, name):
    a, b = near_field[name]["default"], near_field[name]["half"]
    assert b["dt"] == pytest.approx(a["dt"] / 2, rel=1e-3)
    assert a["uplifted"] and not a["failed"] and not a["overturned"]
    assert abs(b["theta_max"] - a["theta_max"]) < 0.01 * b["theta_max"]


@pytest.mark.parametrize("name", list(NEAR_FIELD))
def test_default_step_agrees_with_rockflex(near_field, name):
    r, o = near_field[name]["rockflex"], near_field[name]["default"]
    assert r.uplifts > 0 and r.impacts > 0 and not r.overturned
    assert o["theta_max"] == pytest.approx(r.theta_max, rel=NEAR_FIELD[name]["agree"])


# ------------------------------------------------------------------------------------
# The exported numbers (no OpenSees)

def assembled(model: dict, col: int, lever: np.ndarray) -> np.ndarray:
    """The matrix on (x_1..x_N, θ) that the frame links (lever ``lever``) and the x
    links of ``model`` assemble; ``col`` 1 = stiffness, 2 = damping."""
    n = lever.size
    a = np.zeros((n + 1, n + 1))
    for link in model["frame_links"]:
        i, v = link[0] - 1, link[col]
        e = np.zeros(n + 1)
        e[i], e[n] = 1.0, lever[i]
        a += v * np.outer(e, e)
    for link in model["x_links"]:
        i, j, v = link[0], link[1], link[1 + col]
        e = np.zeros(n + 1)
        e[j - 1] = 1.0
        if i:
            e[i - 1] = -1.0
        a += v * np.outer(e, e)
    return a


@pytest.mark.parametrize("kind", ["foundation", "podium"])
def test_model_numbers_reproduce_stiffness(kind):
    """The link networks assemble back to k_s and c_s on u = x + lθ (l = h on a
    foundation, 2H on a podium), and a rigid rotation x = −lθ strains nothing."""
    s = foundation("flexural", stories=5, period=0.5) if kind == "foundation" else custom_podium()
    m = opensees_model(s)
    n = s.building.stories
    lever = s.building.heights if kind == "foundation" else np.full(n, 2.0 * s.column_half_height)
    for col, target in ((1, s.building.stiffness), (2, s.building.damping_matrix)):
        a = assembled(m, col, lever)
        np.testing.assert_allclose(a[:n, :n], target, rtol=1e-9, atol=1e-9 * np.abs(target).max())
        rigid = np.concatenate([-lever, [1.0]])
        assert np.abs(a @ rigid).max() <= 1e-9 * np.abs(target).max() * lever.max()


def test_p_delta_option_adds_geometric_stiffness():
    """gravity="p-delta" adds −N_j/Δh_j on each story drift x_j − x_(j−1) (N_j = g Σ_{i≥j} m_i);
    on a podium the drifts are relative to the cap, and the columns keep −M_θ g H."""
    s = foundation("shear", stories=3)
    lin, pd = opensees_model(s), opensees_model(s, gravity="p-delta")
    assert (lin["gravity"], pd["gravity"]) == ("linearized", "p-delta")
    # the same stiffness links; the damping c_s is rockflex's under gravity (modal damping on
    # the modes of k_s − k_G, as rockflex's gravity="p-delta")
    assert [link[:2] for link in lin["frame_links"]] == [link[:2] for link in pd["frame_links"]]
    from rockflex.model.gravity import with_gravity
    c_pd = assembled(pd, 2, s.building.heights)
    np.testing.assert_allclose(c_pd[:3, :3], with_gravity(s, "p-delta").building.damping_matrix, rtol=1e-9,
                               atol=1e-9 * np.abs(c_pd).max())
    k_lin = {(i, j): k for i, j, k, c in lin["x_links"]}
    k_pd = {(i, j): k for i, j, k, c in pd["x_links"]}
    m, h = s.building.mass, s.building.heights
    dh = np.diff(np.concatenate([[0.0], h]))
    expected = {(j, j + 1): -rf.G * m[j:].sum() / dh[j] for j in range(3)}
    for key in set(k_lin) | set(k_pd) | set(expected):
        added = k_pd.get(key, 0.0) - k_lin.get(key, 0.0)
        assert added == pytest.approx(expected.get(key, 0.0), rel=1e-9, abs=1e-6 * abs(expected[(0, 1)]))
    p = custom_podium()
    b = p.building
    n = b.stories
    dh = np.diff(np.concatenate([[0.0], b.heights]))
    geometric = np.zeros((n, n))
    for j in range(n):
        k = -rf.G * b.mass[j:].sum() / dh[j]
        e = np.zeros(n)
        e[j] = 1.0
        if j:
            e[j - 1] = -1.0
        geometric += k * np.outer(e, e)
    a = assembled(opensees_model(p, gravity="p-delta"), 1, np.full(n, 2.0 * p.column_half_height))
    np.testing.assert_allclose(a[:n, :n], b.stiffness + geometric, rtol=1e-9, atol=1e-9 * b.stiffness.max())
    assert opensees_model(p, gravity="p-delta")["rocking_stiffness"] == pytest.approx(p.M_theta * rf.G
                                                                                      * p.column_half_height)


def test_podium_numbers():
    """The podium's contact springs make the columns rock on them at R ω_1 and stand
    vertically at the frequency of the ground–columns–cap chain; masses and levers are
    rockflex's."""
    p = custom_podium()
    m = opensees_model(p)
    H, B, nc, mc, mb = p.column_half_height, p.column_half_width, p.columns, p.column_mass, p.cap_mass
    ms = p.building.total_mass
    assert (m["base"], m["columns"], m["column_half_height"], m["half_width"]) == ("podium", nc, H, B)
    assert m["overturning_angle"] == pytest.approx(B / H)
    assert m["resisting_moment"] == pytest.approx(p.M_theta * rf.G * B)
    assert m["restitution"] == pytest.approx(p.restitution)
    assert m["contact_rocking_frequency"] == pytest.approx(20.0 * p.building.modes.frequencies[0], rel=1e-12)
    k = m["contact_stiffness"]
    K = np.array([[4 * k, -2 * k], [-2 * k, 2 * k]])
    lowest = np.sqrt(np.linalg.eigvals(np.linalg.solve(np.diag([nc * mc, mb + ms]), K)).real.min())
    assert m["contact_frequency"] == pytest.approx(lowest, rel=1e-9)
    assert m["contact_damping"] == rf.opensees.PODIUM_CONTACT_DAMPING
    # the frame links carry d = k_s ι (u = x + 2Hθ ι for every floor), the x links the rest
    d = np.zeros(p.building.stories)
    for i, k_link, _ in m["frame_links"]:
        d[i - 1] = k_link
    np.testing.assert_allclose(d, p.building.stiffness.sum(axis=1), rtol=1e-12, atol=1e-6)


# ------------------------------------------------------------------------------------
# Bad input

def test_bad_input():
    s = foundation("shear")
    with pytest.raises(rf.InputError, match="^gravity: "):
        model_script(s, gravity="exact")
    with pytest.raises(rf.InputError, match="^damping: "):
        model_script(s, damping="rayleigh")
    with pytest.raises(rf.InputError, match="^contact_damping: "):
        model_script(s, contact_damping=-1.0)
    with pytest.raises(rf.InputError, match="^contact_ratio: "):
        model_script(s, contact_ratio=0.0)
    with pytest.raises(rf.InputError, match="^contact_stiffness: .*too soft"):
        model_script(s, contact_stiffness=1.0)
    with pytest.raises(rf.InputError, match="^contact_stiffness: .*too soft.*M_θ g H"):
        model_script(podium("shear"), contact_stiffness=1.0)
    with pytest.raises(rf.InputError, match="^contact_damping: "):
        model_script(podium("shear"), contact_damping=float("nan"))
    with pytest.raises(rf.InputError, match="^system: "):
        model_script("section4-foundation")


def test_bad_script_arguments(tmp_path):
    """The script's errors are one line naming the argument, exit status nonzero."""
    script = export_opensees(podium("shear"), tmp_path / "model.py")
    record = write_record(rf.sine_pulse(0.5, 1.0, dt=0.01, duration=0.5), tmp_path / "pulse.txt")
    for args, field in ((["--record", record, "--dt", "-0.01"], "dt"),
                        (["--record", record, "--converge", "0"], "converge"),
                        (["--record", record, "--duration", "0"], "duration"),
                        (["--record", tmp_path / "missing.txt"], "record")):
        proc = run_script(script, *args)
        assert proc.returncode != 0
        errors = [line for line in proc.stderr.splitlines() if line.startswith("error: ")]
        assert len(errors) == 1 and errors[0].startswith(f"error: {field}: "), proc.stderr
        assert "Traceback" not in proc.stderr


def test_cli_exports_a_podium(tmp_path):
    """``rockflex opensees`` takes a podium too; bad options name their field (exit 2)."""
    ok = subprocess.run([sys.executable, "-m", "rockflex", "opensees", "section4-podium", "--out",
                         str(tmp_path / "podium.py")], capture_output=True, text=True, timeout=TIMEOUT)
    assert ok.returncode == 0, ok.stderr
    assert model_literal((tmp_path / "podium.py").read_text())["base"] == "podium"
    bad = subprocess.run([sys.executable, "-m", "rockflex", "opensees", "section4-podium", "--out",
                          str(tmp_path / "bad.py"), "--contact-damping", "-1"],
                         capture_output=True, text=True, timeout=TIMEOUT)
    assert bad.returncode == 2 and "contact_damping" in bad.stderr and not (tmp_path / "bad.py").exists()


# ------------------------------------------------------------------------------------
# The script itself

def test_export_writes_a_script(tmp_path):
    for name in ("section4-foundation", "section4-podium"):
        path = export_opensees(rf.load_system(name), tmp_path / "model.py")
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
                       (foundation("shear"), {"contact_stiffness": 5e9, "damping": "modal"}),
                       (custom_podium(), {}),
                       (podium("flexural"), {"gravity": "p-delta", "contact_damping": 0.5})):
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
