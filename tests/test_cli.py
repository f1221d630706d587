"""The command line end to end, through subprocesses (``python -m rockflex ...``).

Good runs: ``modes`` (table and ``--json``), presets, ``simulate`` with ``--json``,
``--out`` (.csv, .npz, .nc) and ``--plot``. Bad input: exit status 2, exactly one line
``error: <field>: <what is wrong>`` on stderr, no traceback, and no file left behind.

Every subprocess pays ~1.5 s of imports, so the independent ones run concurrently (a
thread pool of subprocesses, started once per module); only the simulations, which share
numba's on-disk cache, run one after the other.
"""
from __future__ import annotations

import concurrent.futures
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROCKFLEX = [sys.executable, "-m", "rockflex"]
TIMEOUT = 300
WORKERS = max(2, min(4, os.cpu_count() or 2))
SIMULATE_KEYS = ("theta_max", "roof_displacement_max", "base_shear_max", "overturned", "uplifts", "impacts",
                 "energy_balance_error", "model", "modes")


def run(args, cwd) -> subprocess.CompletedProcess:
    env = dict(os.environ, COLUMNS="200", NO_COLOR="1", PYTHONWARNINGS="ignore")
    return subprocess.run(ROCKFLEX + [str(a) for a in args], cwd=cwd, capture_output=True, text=True,
                          timeout=TIMEOUT, env=env)


def run_many(jobs: dict) -> dict:
    """Run ``{key: (args, cwd)}`` concurrently; ``{key: CompletedProcess}``."""
    with concurrent.futures.ThreadPoolExecutor(WORKERS) as pool:
        futures = {key: pool.submit(run, args, cwd) for key, (args, cwd) in jobs.items()}
        return {key: f.result() for key, f in futures.items()}


# ----------------------------------------------------------------------------------
# Input files
# ----------------------------------------------------------------------------------

FOUNDATION = {"building": {"kind": "shear", "stories": 10, "period": 1.0, "story_height": 3.0,
                           "story_mass": 1.0e5, "damping": 0.05},
              "base": {"kind": "foundation", "aspect_ratio": 5.0, "mass": 1.0e5}}
PODIUM_TOML = """# 10-story shear building on four story-high rocking columns
[building]
kind = "shear"
stories = 10
period = 1.0
story_height = 3.0
story_mass = 1.0e5
damping = 0.05

[base]
kind = "podium"
columns = 4
aspect_ratio = 5.0
gamma = 10.0
eta = 10.0
"""
CUSTOM = {"building": {"kind": "custom", "mass": [1.0e5, 2.0e5],
                       "stiffness": [[3.0e7, -1.0e7], [-1.0e7, 1.0e7]],
                       "heights": [3.0, 6.0]},
          "base": {"kind": "foundation", "half_width": 2.0}}


def with_change(doc, table, key, value=None, delete=False):
    d = json.loads(json.dumps(doc))
    t = d if table is None else d[table]
    if delete:
        del t[key]
    else:
        t[key] = value
    return json.dumps(d)


# (file name, text) of every system file the tests use.
SYSTEM_FILES = {
    "foundation.json": json.dumps(FOUNDATION),
    "podium.toml": PODIUM_TOML,
    "bad-story-mass.json": with_change(FOUNDATION, "building", "story_mass", -1.0e5),
    "bad-custom-mass.json": with_change(CUSTOM, "building", "mass", [0.0, 2.0e5]),
    "bad-stories.json": with_change(FOUNDATION, "building", "stories", 0),
    "bad-period.json": with_change(FOUNDATION, "building", "period", -1.0),
    "bad-damping.json": with_change(FOUNDATION, "building", "damping", 1.0),
    "bad-period-text.json": with_change(FOUNDATION, "building", "period", "ten"),
    "bad-stiffness.json": with_change(CUSTOM, "building", "stiffness", [[3.0e7, -1.0e7], [-0.5e7, 1.0e7]]),
    "bad-heights.json": with_change(CUSTOM, "building", "heights", [6.0, 3.0]),
    "bad-aspect-ratio.json": with_change(FOUNDATION, "base", "aspect_ratio", 0.0),
    "bad-columns.toml": PODIUM_TOML.replace("columns = 4", "columns = 0"),
    "bad-top-key.json": with_change(FOUNDATION, None, "extra", 1),
    "bad-base-key.toml": PODIUM_TOML.replace("eta = 10.0", "eta = 10.0\nwidth = 2.0"),
    "bad-building-kind.json": with_change(FOUNDATION, "building", "kind", "tower"),
    "bad-both.json": with_change(FOUNDATION, "base", "half_width", 2.0),
    "bad-frame.json": with_change(FOUNDATION, "building", "kind", "frame"),
    "malformed.json": '{"building": {"kind": "shear",',
    "malformed.toml": '[building]\nkind = "shear\n',
}

T = np.round(np.arange(0.0, 4.0 + 1e-9, 0.01), 10)
SINE_G = 0.3 * np.sin(2 * np.pi * T / 1.0)          # 0.3 g, 1 s period, 4 s, dt 0.01 s

RECORD_FILES = {
    "sine.txt": "# time [s]   acceleration [g]\n" + "".join(f"{t:.2f} {a:.8f}\n" for t, a in zip(T, SINE_G)),
    "sine-one-column.txt": "# acceleration [g], dt = 0.01 s\n" + "".join(f"{a:.8f}\n" for a in SINE_G),
    "nan.txt": "0.00 0.0\n0.01 0.1\n0.02 nan\n0.03 0.0\n",
    "non-increasing.txt": "0.00 0.0\n0.01 0.1\n0.01 0.2\n0.03 0.0\n",
    "one-sample.txt": "0.00 0.1\n",
    "bad-header.AT2": ("PEER NGA STRONG MOTION DATABASE RECORD\n"
                       "Imperial Valley-06, 10/15/1979, El Centro Array #6, 140\n"
                       "VELOCITY TIME SERIES IN UNITS OF CM/S\n"
                       "NPTS=     3, DT=   .0100 SEC\n"
                       "  .1000000E+00  .2000000E+00  .3000000E+00\n"),
}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("inputs")
    for name, text in {**SYSTEM_FILES, **RECORD_FILES}.items():
        (d / name).write_text(text)
    return d


# ----------------------------------------------------------------------------------
# modes
# ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def modes_runs(inputs):
    jobs = {
        "table": (["modes", inputs / "foundation.json"], inputs),
        "foundation": (["modes", inputs / "foundation.json", "--json"], inputs),
        "podium": (["modes", inputs / "podium.toml", "--json"], inputs),
        "preset-foundation": (["modes", "section4-foundation", "--json"], inputs),
        "preset-podium": (["modes", "section4-podium", "--json"], inputs),
    }
    return run_many(jobs)


def ok(proc):
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    return proc


def test_modes_table(modes_runs):
    out = ok(modes_runs["table"]).stdout
    assert "ω" in out and "ω*/ω" in out
    rows = [line for line in out.splitlines() if line.strip().startswith("│")]
    assert len(rows) == 10
    assert [int(r.strip("│ ").split("│")[0]) for r in rows] == list(range(1, 11))
    assert "p²" in out and "θ_ov" in out


def test_modes_table_header_has_units(modes_runs):
    """The column headers are "ω [rad/s]", "T [s]", "ω* [rad/s]", "T* [s]"."""
    out = ok(modes_runs["table"]).stdout
    for header in ("ω [rad/s]", "T [s]", "ω* [rad/s]", "T* [s]"):
        assert header in out, header


@pytest.mark.parametrize("name, base", [("foundation", "foundation"), ("podium", "podium"),
                                        ("preset-foundation", "foundation"), ("preset-podium", "podium")])
def test_modes_json(modes_runs, name, base):
    doc = json.loads(ok(modes_runs[name]).stdout)
    fixed = np.array(doc["fixed"]["frequencies"])
    up = np.array(doc["uplifted"]["frequencies"])
    ratios = np.array(doc["uplifted"]["ratios"])
    rock = doc["rocking"]
    assert fixed.shape == up.shape == ratios.shape == (10,)
    assert np.all(np.diff(fixed) > 0) and np.all(np.diff(up) > 0)
    assert np.all(ratios > 1)
    np.testing.assert_allclose(ratios, up / fixed, rtol=1e-12)
    # one uplifted frequency in each interval between consecutive fixed-base ones (note 7)
    assert np.all(up[:-1] < fixed[1:])
    assert fixed[0] == pytest.approx(2 * np.pi, rel=1e-9)           # T_1 = 1 s
    assert rock["p2"] < 0 and rock["overturning_angle"] > 0
    if base == "podium":
        assert 0 < rock["restitution"] < 1
    else:
        assert "restitution" not in rock


def test_modes_json_matches_python(modes_runs, inputs):
    import rockflex as rf
    for name, path in (("foundation", "foundation.json"), ("podium", "podium.toml")):
        doc = json.loads(ok(modes_runs[name]).stdout)
        s = rf.load_system(inputs / path)
        assert doc["rocking"]["p2"] == pytest.approx(s.p2, rel=1e-12)
        assert doc["rocking"]["overturning_angle"] == pytest.approx(s.overturning_angle, rel=1e-12)
        np.testing.assert_allclose(doc["fixed"]["frequencies"], s.building.modes.frequencies, rtol=1e-12)


def test_presets(modes_runs):
    f = json.loads(ok(modes_runs["preset-foundation"]).stdout)
    assert f["rocking"]["p2"] == pytest.approx(-0.446, rel=0.01)
    p = json.loads(ok(modes_runs["preset-podium"]).stdout)
    assert p["rocking"]["p2"] == pytest.approx(-0.47, rel=0.01)
    assert p["rocking"]["overturning_angle"] == pytest.approx(0.2, rel=1e-12)      # B/H = 1/5


# ----------------------------------------------------------------------------------
# simulate
# ----------------------------------------------------------------------------------

SIM_RUNS = {
    "foundation": ("foundation.json",
                   ["--record", "sine.txt", "--json", "--out", "series.csv", "--plot", "fig.png"],
                   "surrogate", 1),
    "podium": ("podium.toml", ["--record", "sine.txt", "--json", "--model", "full", "--out", "series.npz"],
               "full", 10),
    "podium-netcdf": ("section4-podium", ["--record", "sine-one-column.txt", "--dt", "0.01", "--modes", "2",
                                          "--scale", "2", "--json", "--out", "series.nc",
                                          "--plot", "fig.svg"],
                      "surrogate", 2),
}


@pytest.fixture(scope="module")
def sim_runs(inputs, tmp_path_factory):
    results = {}
    for key, (system, args, _, _) in SIM_RUNS.items():       # one after the other (numba cache)
        cwd = tmp_path_factory.mktemp(f"sim-{key}")
        sysarg = inputs / system if (inputs / system).exists() else system
        args = [inputs / a if (inputs / str(a)).is_file() and a.endswith(".txt") else a for a in args]
        results[key] = (run(["simulate", sysarg, *args], cwd), cwd)
    return results


@pytest.mark.parametrize("key", list(SIM_RUNS))
def test_simulate_json(sim_runs, key):
    proc, _ = sim_runs[key]
    doc = json.loads(ok(proc).stdout)
    for k in SIMULATE_KEYS:
        assert k in doc, k
    _, _, model, modes = SIM_RUNS[key]
    assert doc["model"] == model and doc["modes"] == modes
    assert isinstance(doc["overturned"], bool)
    assert isinstance(doc["uplifts"], int) and isinstance(doc["impacts"], int)
    assert doc["uplifts"] >= 1                       # 0.3 g is enough to uplift every system here
    assert doc["theta_max"] > 0 and doc["roof_displacement_max"] > 0 and doc["base_shear_max"] > 0
    assert 0 <= doc["energy_balance_error"] < 1e-6


def test_simulate_csv_and_png(sim_runs):
    proc, cwd = sim_runs["foundation"]
    ok(proc)
    csv, png = cwd / "series.csv", cwd / "fig.png"
    assert csv.stat().st_size > 0 and png.stat().st_size > 0
    header = csv.read_text().splitlines()[0].split(",")
    assert header[0] == "time" and "theta" in header
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape[1] == len(header) and data.shape[0] >= T.size
    assert np.all(np.diff(data[:, 0]) >= 0)
    theta = data[:, header.index("theta")]
    assert np.max(np.abs(theta)) == pytest.approx(json.loads(proc.stdout)["theta_max"], rel=1e-6)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in cwd.iterdir()) == ["fig.png", "series.csv"]       # no temporary files


def test_simulate_npz(sim_runs):
    proc, cwd = sim_runs["podium"]
    ok(proc)
    npz = cwd / "series.npz"
    assert npz.stat().st_size > 0
    with np.load(npz) as z:
        assert {"time", "theta", "roof_displacement", "base_shear"} <= set(z.files)
        assert np.max(np.abs(z["theta"])) == pytest.approx(json.loads(proc.stdout)["theta_max"], rel=1e-6)
    assert [p.name for p in cwd.iterdir()] == ["series.npz"]


def test_simulate_netcdf_and_svg(sim_runs):
    proc, cwd = sim_runs["podium-netcdf"]
    ok(proc)
    nc, svg = cwd / "series.nc", cwd / "fig.svg"
    assert nc.stat().st_size > 0 and svg.stat().st_size > 0
    assert nc.read_bytes()[:8] in (b"\x89HDF\r\n\x1a\n",) or nc.read_bytes()[:3] == b"CDF"
    assert b"<svg" in svg.read_bytes()[:2000]
    assert sorted(p.name for p in cwd.iterdir()) == ["fig.svg", "series.nc"]
    assert json.loads(proc.stdout)["scale"] == 2.0


def test_simulate_matches_python(sim_runs, inputs):
    import rockflex as rf
    proc, _ = sim_runs["foundation"]
    doc = json.loads(ok(proc).stdout)
    resp = rf.simulate(rf.load_system(inputs / "foundation.json"), rf.read_record(inputs / "sine.txt"),
                       model="surrogate", modes=1, series=False)
    assert doc["theta_max"] == pytest.approx(resp.theta_max, rel=1e-9)
    assert doc["uplifts"] == resp.uplifts and doc["impacts"] == resp.impacts


# ----------------------------------------------------------------------------------
# Bad input: exit 2, one line "error: <field>: ...", no traceback, no file left behind
# ----------------------------------------------------------------------------------

# (id, system, extra arguments, expected field, prefix): the command is
#   rockflex simulate SYSTEM --record sine.txt --json --out out.csv --plot fig.png
# with the extra arguments appended (later options override earlier ones), run in an
# empty folder. prefix=True: the line must start with "error: <field>: "; False (usage
# errors of the option parser): the line must contain the field.
BAD = [
    # system files
    ("story-mass-negative", "bad-story-mass.json", [], "building.story_mass", True),
    ("custom-mass-zero", "bad-custom-mass.json", [], "building.mass", True),
    ("stories-zero", "bad-stories.json", [], "building.stories", True),
    ("period-negative", "bad-period.json", [], "building.period", True),
    ("damping-one", "bad-damping.json", [], "building.damping", True),
    ("period-text", "bad-period-text.json", [], "building.period", True),
    ("stiffness-not-symmetric", "bad-stiffness.json", [], "building.stiffness", True),
    ("heights-decreasing", "bad-heights.json", [], "building.heights", True),
    ("aspect-ratio-zero", "bad-aspect-ratio.json", [], "base.aspect_ratio", True),
    ("columns-zero", "bad-columns.toml", [], "base.columns", True),
    ("unknown-top-key", "bad-top-key.json", [], "extra", False),
    ("unknown-base-key", "bad-base-key.toml", [], "base.width", True),
    ("unknown-building-kind", "bad-building-kind.json", [], "building.kind", True),
    ("half-width-and-aspect-ratio", "bad-both.json", [], "aspect_ratio", False),
    ("frame-without-ratio", "bad-frame.json", [], "building.beam_column_ratio", True),
    ("missing-system-file", "no-such-system.json", [], "system", True),
    ("malformed-json", "malformed.json", [], "system", True),
    ("malformed-toml", "malformed.toml", [], "system", True),
    # records
    ("record-nan", "foundation.json", ["--record", "nan.txt"], "acceleration", True),
    ("record-time-not-increasing", "foundation.json", ["--record", "non-increasing.txt"], "time", True),
    ("record-one-sample", "foundation.json", ["--record", "one-sample.txt"], "acceleration", True),
    ("record-bad-at2-header", "foundation.json", ["--record", "bad-header.AT2"], "record", True),
    ("record-unknown-name", "foundation.json", ["--record", "NoSuchRecord"], "record", True),
    ("record-one-column-without-dt", "foundation.json", ["--record", "sine-one-column.txt"], "dt", True),
    # options
    ("modes-zero", "foundation.json", ["--modes", "0"], "modes", True),
    ("modes-99", "foundation.json", ["--modes", "99"], "modes", True),
    ("model-nonsense", "foundation.json", ["--model", "nonsense"], "model", True),
    ("scale-negative", "foundation.json", ["--scale", "-1"], "scale", True),
    ("units-furlongs", "foundation.json", ["--units", "furlongs"], "units", True),
    ("out-unknown-format", "foundation.json", ["--out", "out.xyz"], "out", True),
    ("plot-missing-folder", "foundation.json", ["--plot", "missing/fig.png"], "plot", True),
    ("unknown-option", "foundation.json", ["--frobnicate"], "--frobnicate", False),
    ("modes-not-a-number", "foundation.json", ["--modes", "abc"], "--modes", False),
]
MISSING_RECORD_OPTION = ("missing-record-option",
                         ["simulate", "foundation.json", "--json", "--out", "out.csv"],
                         "--record", False)


def bad_command(inputs, system, extra):
    sysarg = inputs / system if (inputs / system).exists() or system.endswith((".json", ".toml")) else system
    extra = [inputs / a if (inputs / a).is_file() else a for a in extra]
    return ["simulate", sysarg, "--record", inputs / "sine.txt", "--json", "--out", "out.csv",
            "--plot", "fig.png", *extra]


@pytest.fixture(scope="module")
def bad_runs(inputs, tmp_path_factory):
    jobs = {}
    for case_id, system, extra, _, _ in BAD:
        jobs[case_id] = (bad_command(inputs, system, extra), tmp_path_factory.mktemp(case_id))
    for case_id, args, _, _ in (MISSING_RECORD_OPTION,):
        args = [inputs / a if (inputs / a).is_file() else a for a in args]
        jobs[case_id] = (args, tmp_path_factory.mktemp(case_id))
    procs = run_many(jobs)
    return {key: (procs[key], jobs[key][1]) for key in jobs}


def check_bad(proc, cwd: Path, field: str, prefix: bool):
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    line = lines[0]
    assert line.startswith("error: "), line
    if prefix:
        assert line.startswith(f"error: {field}: "), line
    else:
        assert field in line, line
    assert proc.returncode == 2, (proc.returncode, line)
    left = sorted(p.name for p in cwd.rglob("*"))
    assert left == [], f"files left behind: {left}"


@pytest.mark.parametrize("case_id, field, prefix", [(c[0], c[3], c[4]) for c in BAD],
                         ids=[c[0] for c in BAD])
def test_bad_input(bad_runs, case_id, field, prefix):
    proc, cwd = bad_runs[case_id]
    check_bad(proc, cwd, field, prefix)


@pytest.mark.parametrize("case", [MISSING_RECORD_OPTION], ids=lambda c: c[0])
def test_bad_usage(bad_runs, case):
    case_id, _, field, prefix = case
    proc, cwd = bad_runs[case_id]
    check_bad(proc, cwd, field, prefix)
