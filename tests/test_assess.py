"""``rockflex assess``: the example end to end through the command line, its files and
numbers against independent computations (a direct ``rf.simulate`` per record, the
arithmetic of the checks, the 90 % rule by scipy.signal's own SDOF integration), the Risk Category rule of
ASCE 7-16 §16.4.1.1, and every bad input (exit 2, one line, nothing written)."""
from __future__ import annotations

import copy
import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import rockflex as rf
from rockflex.cli import main
from rockflex.errors import InputError
from rockflex.studies import assessment as A
from rockflex.studies.assessment_report import RECORD_COLUMNS

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
FOUNDATION = EXAMPLES / "assess-foundation.json"
PODIUM = EXAMPLES / "assess-podium.toml"
G = 9.81


def _spec():
    return json.loads(FOUNDATION.read_text())


def _write(folder: Path, spec: dict, name="spec.json") -> Path:
    """A spec beside the example's building file (copied), so relative paths work."""
    (folder / "shear-foundation.json").write_text((EXAMPLES / "shear-foundation.json").read_text())
    p = folder / name
    p.write_text(json.dumps(spec))
    return p


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    """The foundation example, in process, one worker: (status, stdout JSON, out dir)."""
    out = tmp_path_factory.mktemp("assess") / "out"
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = main(["assess", str(FOUNDATION), "--out", str(out), "--workers", "1", "--json"])
    return status, json.loads(buf.getvalue()), out


@pytest.fixture(scope="module")
def doc(example):
    return json.loads((example[2] / "assessment.json").read_text())


# ----------------------------------------------------------------------------- end to end
def test_files_written_and_json_keys(example, doc):
    status, printed, out = example
    assert status == 0
    names = {p.name for p in out.iterdir()}
    assert names == {"assessment.json", "report.html", "assessment.xlsx", "records.csv", "checks.csv",
                     "spectra.csv", "spectra.png", "demands.png"}
    for key in ("target", "period_range", "records", "summary", "checks", "acceptable", "model", "modes",
                "hazard", "scaling"):
        assert key in doc
    assert set(doc["target"]) >= {"periods", "sa"}
    assert len(doc["target"]["periods"]) == len(doc["target"]["sa"]) >= 100
    assert doc["period_range"] == [0.12, 1.8]
    assert len(doc["records"]) == 11
    for r in doc["records"]:
        assert set(r) >= {"name", "scale", "theta_max", "theta_ratio", "roof_displacement_max",
                          "roof_drift_ratio", "base_shear_max", "overturned"}
    assert set(doc["summary"]) >= {"theta_ratio_mean", "roof_drift_ratio_mean", "base_shear_mean",
                                   "overturned_count"}
    assert set(doc["checks"]) == {"theta_ratio_mean", "roof_drift_ratio_mean", "unacceptable_responses"}
    for c in doc["checks"].values():
        assert set(c) >= {"limit", "value", "ok"}
    assert doc["model"] == "full" and doc["modes"] == 10
    assert doc["hazard"]["spec"] == _spec()["hazard"] and doc["scaling"]["method"] == "asce7"
    # T1 is the fixed-base first period of the building file
    system = rf.load_system(EXAMPLES / "shear-foundation.json")
    assert doc["system"]["T1"] == pytest.approx(system.building.modes.periods[0], rel=1e-12)
    # --json printed the same verdict and numbers
    assert printed["acceptable"] == doc["acceptable"] and printed["summary"] == doc["summary"]
    assert [r["name"] for r in printed["records"]] == [r["name"] for r in doc["records"]]
    # names as `rockflex records` names them
    listed = {r["name"] for r in rf.list_records("far-field")}
    assert {r["name"] for r in doc["records"]} <= listed


def test_report_html(example, doc):
    text = (example[2] / "report.html").read_text()
    assert text.count("data:image/png;base64,") == 2
    verdict = "ACCEPTABLE" if doc["acceptable"] else "NOT ACCEPTABLE"
    assert verdict in text and "§16.4.1.1" in text
    for r in doc["records"]:
        assert r["name"] in text
    for name in doc["checks"]:
        assert name in text


def test_workbook_and_csv_equal_json(example, doc):
    from openpyxl import load_workbook

    out = example[2]
    wb = load_workbook(out / "assessment.xlsx", read_only=True)
    assert {"records", "summary", "checks"} <= set(wb.sheetnames)
    rows = list(wb["records"].iter_rows(values_only=True))
    header = list(rows[0])
    assert header == list(RECORD_COLUMNS)
    with open(out / "records.csv", newline="") as fh:
        csv_rows = list(csv.reader(fh))
    assert csv_rows[0] == header
    for r, xrow, crow in zip(doc["records"], rows[1:], csv_rows[1:]):
        x = dict(zip(header, xrow))
        c = dict(zip(header, crow))
        assert x["name"] == c["name"] == r["name"]
        for key in ("scale", "theta_max", "theta_ratio", "roof_displacement_max", "roof_drift_ratio",
                    "story_drift_ratio", "base_shear_max", "misfit"):
            # openpyxl writes 16 significant digits ("%.16g"); the CSV the float's repr
            assert x[key] == pytest.approx(r[key], rel=1e-15, abs=0), key
            assert float(c[key]) == r[key], key
        assert x["overturned"] == r["overturned"] and c["overturned"] == str(r["overturned"])
    assert len(rows) == len(doc["records"]) + 1
    summary = {k: v for k, v in list(wb["summary"].iter_rows(values_only=True))[1:]}
    for key in ("theta_ratio_mean", "roof_drift_ratio_mean", "base_shear_mean", "overturned_count"):
        assert summary[key] == pytest.approx(doc["summary"][key], rel=1e-15, abs=0)
    assert summary["acceptable"] == doc["acceptable"]
    checks = {row[0]: row[1:] for row in list(wb["checks"].iter_rows(values_only=True))[1:]}
    with open(out / "checks.csv", newline="") as fh:
        ccsv = {row[0]: row[1:] for row in list(csv.reader(fh))[1:]}
    assert set(checks) == set(ccsv) == set(doc["checks"])
    for name, c in doc["checks"].items():
        assert checks[name][0] == c["limit"] and checks[name][2] == c["ok"]
        assert checks[name][1] == pytest.approx(c["value"], rel=1e-15, abs=0)
        assert float(ccsv[name][1]) == c["value"] and ccsv[name][2] == str(c["ok"])
    wb.close()


def test_each_record_equals_a_direct_simulation(doc):
    system = rf.load_system(EXAMPLES / "shear-foundation.json")
    theta_ov = system.overturning_angle
    height = system.building.heights[-1]
    for r in doc["records"]:
        record = rf.get_record(r["name"])
        resp = rf.simulate(system, record.scaled(r["scale"]), model="full")
        assert r["theta_max"] == resp.theta_max
        assert r["roof_displacement_max"] == resp.roof_displacement_max
        assert r["base_shear_max"] == resp.base_shear_max
        assert r["overturned"] == resp.overturned
        assert r["theta_ratio"] == pytest.approx(resp.theta_max / theta_ov, rel=1e-14)
        assert r["roof_drift_ratio"] == pytest.approx(resp.roof_displacement_max / height, rel=1e-14)
        # the largest story drift over the series, from the floor displacements
        u = np.column_stack([np.zeros(len(resp.time)), resp.story_displacements])
        h = np.concatenate([[0.0], system.building.heights])
        assert r["story_drift_ratio"] == pytest.approx(np.max(np.abs(np.diff(u, axis=1)) / np.diff(h)),
                                                       rel=1e-12)


def test_checks_arithmetic(doc):
    recs = doc["records"]
    assert not any(r["unacceptable"] for r in recs)          # the example: no unacceptable response
    for name, c in doc["checks"].items():
        if name == "unacceptable_responses":
            assert c == {**c, "limit": 1, "value": 0, "ok": True}
            continue
        key = {"theta_ratio_mean": "theta_ratio", "roof_drift_ratio_mean": "roof_drift_ratio"}[name]
        mean = sum(r[key] for r in recs) / len(recs)
        assert c["value"] == pytest.approx(mean, rel=1e-14)
        assert c["limit"] == _spec()["criteria"][name]
        assert c["ok"] == (mean <= c["limit"])
        assert doc["summary"][name] == c["value"]
    assert doc["summary"]["overturned_count"] == sum(r["overturned"] for r in recs)
    assert doc["acceptable"] == all(c["ok"] for c in doc["checks"].values())
    # and each record is acceptable because it stays below 1.5 × every limit and did not overturn
    for r in recs:
        assert r["theta_ratio"] <= 1.5 * 0.5 and r["roof_drift_ratio"] <= 1.5 * 0.03


def _scipy_sa(record, periods, damping=0.05, per_period=40):
    """Pseudo-acceleration [g] by scipy.signal alone: the SDOF in state space, discretized
    with a first-order hold (exact for a record linear between samples;
    ``cont2discrete(method="foh")``) and run by ``lfilter`` on the record resampled so a
    period holds >= 40 samples. (``lsim`` gives the same numbers, but loops in Python.)"""
    from scipy import signal
    t, a = record.time, record.acceleration
    out = []
    for T in periods:
        w = 2 * np.pi / T
        k = max(1, int(math.ceil(per_period * np.max(np.diff(t)) / T)))
        tf = np.linspace(t[0], t[-1], (len(t) - 1) * k + 1)
        sdof = (np.array([[0.0, 1.0], [-w * w, -2 * damping * w]]), np.array([[0.0], [-1.0]]),
                np.array([[1.0, 0.0]]), np.array([[0.0]]))
        Ad, Bd, Cd, Dd, _ = signal.cont2discrete(sdof, tf[1] - tf[0], method="foh")
        b, den = signal.ss2tf(Ad, Bd, Cd, Dd)
        y = signal.lfilter(b[0], den, np.interp(tf, t, a))
        out.append(w * w * np.max(np.abs(y)) / G)
    return np.array(out)


def test_ninety_percent_rule_by_an_independent_sdof_integration(doc):
    T = np.array(doc["suite"]["periods"])
    target = np.array(doc["target"]["sa"])
    mean = np.array(doc["suite"]["mean"])
    ratio = mean / target
    assert ratio.min() >= 0.9 * (1 - 1e-12)
    j = int(np.argmin(ratio))
    pick = sorted({0, len(T) - 1, j, *range(5, len(T), 12)})
    spectra = np.array([_scipy_sa(rf.get_record(r["name"]).scaled(r["scale"]), T[pick])
                        for r in doc["records"]])
    stored = np.array(doc["suite"]["spectra"])[:, pick]
    np.testing.assert_allclose(spectra, stored, rtol=0.01)          # the output's spectra
    independent_mean = spectra.mean(axis=0)
    assert np.all(independent_mean >= 0.9 * target[pick] * (1 - 0.005))
    assert independent_mean[pick.index(j)] == pytest.approx(0.9 * target[j], rel=0.005)   # governs


# ----------------------------------------------------------------------------- the rule
def _one_overturning_spec():
    """Story-high podium columns at a design-level site: a level where exactly one of the
    11 records overturns (found by direct simulation, not by the code under test)."""
    from rockflex.studies.hazard import target_spectrum
    from rockflex.studies.scaling import scale_suite

    system = rf.system_from_dict(rf.preset("section3-podium"))
    records = {"suite": "far-field", "select": 11, "period_range": [0.12, 1.8]}
    cache = {}
    for m in (1.0, 0.9, 1.1, 0.8, 1.2, 0.7, 1.3):
        hazard = {"kind": "asce7", "SDS": m, "SD1": 0.6 * m, "TL": 8, "level": "design"}
        suite = scale_suite(target_spectrum(hazard), records, system.building.modes.periods[0], cache=cache)
        over = [rf.simulate(system, r, model="full", series=False, energy=False).overturned
                for r in suite.scaled_records()]
        if sum(over) == 1:
            return {"system": "section3-podium", "hazard": hazard, "records": records,
                    "criteria": {"theta_ratio_mean": 0.9}, "model": "full"}
    pytest.fail("no hazard level with exactly one overturned record")


def test_one_overturned_record_passes_risk_category_II_fails_IV():
    import dataclasses

    spec = A.assessment_from_dict({**_one_overturning_spec(), "risk_category": "II"})
    ii = A.run_assessment(spec, workers=1).as_dict()
    assert ii["summary"]["overturned_count"] == 1 == ii["summary"]["unacceptable_count"]
    assert ii["checks"]["unacceptable_responses"] == {**ii["checks"]["unacceptable_responses"],
                                                      "limit": 1, "value": 1, "ok": True}
    assert ii["acceptable"] is True
    (bad,) = [r for r in ii["records"] if r["unacceptable"]]
    assert bad["overturned"] and bad["reasons"] == ["overturned"] and bad["theta_ratio"] >= 1 - 1e-9
    # the overturned run's demands do not enter the mean: max(1.2 × median, mean of the others)
    others = [r["theta_ratio"] for r in ii["records"] if not r["unacceptable"]]
    ranked = sorted(others) + [math.inf]
    expected = max(1.2 * ranked[5], sum(others) / len(others))
    assert ii["checks"]["theta_ratio_mean"]["value"] == pytest.approx(expected, rel=1e-14)
    assert ii["checks"]["theta_ratio_mean"]["ok"]

    iv = A.run_assessment(dataclasses.replace(spec, risk_category="IV"), workers=1)
    assert iv.summary["unacceptable_count"] == 1 and iv.checks["unacceptable_responses"]["limit"] == 0
    assert iv.checks["unacceptable_responses"]["ok"] is False and iv.acceptable is False
    assert iv.checks["theta_ratio_mean"] == ii["checks"]["theta_ratio_mean"]       # the same means


def _recs(values, overturned=()):
    return [{"theta_ratio": v, "roof_drift_ratio": 0.01, "overturned": i in overturned}
            for i, v in enumerate(values)]


def test_acceptance_rules_on_constructed_suites():
    crit = {"theta_ratio_mean": 0.5}
    vals = [0.1, 0.2, 0.3, 0.4, 0.2, 0.1, 0.3, 0.2, 0.1, 0.2, 0.3]
    s, c, ok, why = A.acceptance(_recs(vals), crit, "II")
    assert ok and s["unacceptable_count"] == 0
    assert c["theta_ratio_mean"]["value"] == pytest.approx(np.mean(vals))
    # one overturned of 11: passes I and II, fails III and IV
    for rc, expect in (("I", True), ("II", True), ("III", False), ("IV", False)):
        s, c, ok, why = A.acceptance(_recs(vals[:10] + [1.0], overturned={10}), crit, rc)
        assert ok is expect and c["unacceptable_responses"]["value"] == 1
        assert c["theta_ratio_mean"]["ok"] and why[10] == ["overturned"] and not any(why[:10])
    # the allowance needs 11 ground motions: with 10, none is permitted
    s, c, ok, why = A.acceptance(_recs(vals[:9] + [1.0], overturned={9}), crit, "II")
    assert not ok and c["unacceptable_responses"]["limit"] == 0
    # two overturned: fails II
    s, c, ok, why = A.acceptance(_recs(vals[:9] + [1.0, 1.0], overturned={9, 10}), crit, "II")
    assert not ok and c["unacceptable_responses"]["value"] == 2
    # a record above 1.5 × the limit is unacceptable without overturning
    s, c, ok, why = A.acceptance(_recs(vals[:10] + [0.76]), crit, "II")
    assert why[10] == ["theta_ratio 0.76 > 1.5 × 0.5"] and ok
    s, c, ok, why = A.acceptance(_recs(vals[:10] + [0.76]), crit, "II", factor=2.0)
    assert why[10] == [] and c["theta_ratio_mean"]["value"] == pytest.approx(np.mean(vals[:10] + [0.76]))
    # more than half unacceptable: the median is one of them, the mean is unbounded
    s, c, ok, why = A.acceptance(_recs([0.1] * 5 + [1.0] * 6, overturned=set(range(5, 11))), crit, "II")
    assert c["theta_ratio_mean"]["value"] is None and not c["theta_ratio_mean"]["ok"]


def test_suite_mean():
    assert A.suite_mean([1, 2, 3], [False] * 3) == 2
    assert A.suite_mean([1, 2, 3, 9], [False, False, False, True]) == max(1.2 * 2.5, 2.0)
    assert A.suite_mean([1, 2, 100], [False, True, True]) == math.inf
    assert A.suite_mean([1, 1, 1, 5], [True, False, False, False]) == pytest.approx(1.2 * (1 + 5) / 2)
    assert A.suite_mean([3, 3, 3, 1], [True, False, False, False]) == pytest.approx(max(1.2 * 3, 7 / 3))


# ----------------------------------------------------------------------------- bad input
def _with(**changes):
    spec = _spec()
    for key, value in changes.items():
        if "." in key:
            table, sub = key.split(".")
            spec[table] = {**spec[table], sub: value}
        elif value is None:
            spec.pop(key, None)
        else:
            spec[key] = value
    return spec


FF_A = ["FF%02da" % i for i in range(1, 23)]
BAD = {
    "hazard-kind": (_with(**{"hazard.kind": "usgs"}), "hazard.kind"),
    "SDS-zero": (_with(**{"hazard.SDS": 0}), "hazard.SDS"),
    "SD1-negative": (_with(**{"hazard.SD1": -0.6}), "hazard.SD1"),
    "TL-zero": (_with(**{"hazard.TL": 0}), "hazard.TL"),
    "hazard-missing": (_with(hazard=None), "hazard"),
    "hazard-unknown-key": (_with(**{"hazard.Ss": 1.5}), "hazard.Ss"),
    "range-outside-band": (_with(records={"records": FF_A, "period_range": [0.12, 9.0]}),
                           "records.period_range"),
    "range-outside-band-select": (_with(**{"records.period_range": [0.12, 9.0]}), "records.select"),
    "too-few-records": (_with(**{"records.select": 30}), "records.select"),
    "select-below-11": (_with(**{"records.select": 7}), "records.select"),
    "scale-cap": (_with(records={"records": FF_A, "scale_limits": [0.25, 2]}), "records.scale_limits"),
    "scale-cap-select": (_with(**{"records.scale_limits": [0.25, 1.5]}), "records.select"),
    "records-unknown-key": (_with(**{"records.count": 11}), "records.count"),
    "top-unknown-key": (_with(colour="red"), "colour"),
    "criterion-name": (_with(criteria={"drift_mean": 0.02}), "criteria.drift_mean"),
    "criterion-value": (_with(criteria={"theta_ratio_mean": -0.5}), "criteria.theta_ratio_mean"),
    "criteria-not-table": (_with(criteria=[0.5]), "criteria"),
    "risk-category": (_with(risk_category="V"), "risk_category"),
    "risk-category-type": (_with(risk_category=True), "risk_category"),
    "model": (_with(model="exact"), "model"),
    "modes-full": (_with(modes=2), "modes"),
    "record-limit-factor": (_with(record_limit_factor=0.5), "record_limit_factor"),
    "system-missing-file": (_with(system="no-such-building.json"), "system"),
    "system-bad-field": (_with(system={"building": {"kind": "shear", "stories": 10, "period": -1},
                                       "base": {"kind": "foundation", "aspect_ratio": 5}}),
                         "system.building.period"),
    "system-unknown-key": (_with(system={**rf.preset("section3-foundation"), "roof": 1}), "system.roof"),
}


@pytest.mark.parametrize("name", list(BAD))
def test_bad_input_one_line_exit_2_nothing_written(name, tmp_path, capsys):
    spec, field = BAD[name]
    out = tmp_path / "out"
    status = main(["assess", str(_write(tmp_path, spec)), "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {field}: "), err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["shear-foundation.json", "spec.json"]


@pytest.mark.parametrize("case", ["malformed", "workers", "out-is-file", "no-spec"])
def test_bad_command_line(case, tmp_path, capsys):
    spec = _write(tmp_path, _spec())
    out = tmp_path / "out"
    args = ["assess", str(spec), "--out", str(out)]
    field = {"malformed": "spec", "workers": "workers", "out-is-file": "out", "no-spec": "spec"}[case]
    if case == "malformed":
        spec.write_text('{"system": "shear-foundation.json",')
    elif case == "workers":
        args += ["--workers", "0"]
    elif case == "out-is-file":
        out.write_text("x")
    else:
        args[1] = str(tmp_path / "missing.toml")
    assert main(args) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {field}: ")
    assert (out.is_file() and out.read_text() == "x") if case == "out-is-file" else not out.exists()


def test_a_failure_while_writing_leaves_nothing(tmp_path, monkeypatch):
    from rockflex.studies import assessment_report

    spec = A.assessment_from_dict({**_spec(), "model": "surrogate", "system": "section3-foundation"})
    result = A.run_assessment(spec, workers=1)

    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(assessment_report, "write_workbook", boom)
    with pytest.raises(RuntimeError):
        assessment_report.write_assessment(result, tmp_path / "out", figures=False)
    assert list(tmp_path.iterdir()) == []


def test_spec_errors_from_python():
    with pytest.raises(InputError, match=r"^criteria\.theta_mean_max: unknown criterion"):
        A.assessment_from_dict({**_spec(), "criteria": {"theta_mean_max": 1}}, EXAMPLES)
    spec = A.assessment_from_dict({**_spec(), "model": "surrogate", "modes": 2}, EXAMPLES)
    assert spec.modes == 2 and spec.risk_category == "II" and spec.T1 == pytest.approx(1.0)
    assert A.assessment_from_dict({**_spec(), "risk_category": 4}, EXAMPLES).risk_category == "IV"


# ----------------------------------------------------------------------------- subprocess
def test_podium_example_in_a_subprocess(tmp_path):
    """The TOML example with an inline system, through the console entry point, on
    local processes (two workers): the numbers of a direct simulation."""
    import tomllib

    out = tmp_path / "podium"
    proc = subprocess.run([sys.executable, "-m", "rockflex", "assess", str(PODIUM), "--out", str(out),
                           "--workers", "2", "--json"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    printed = json.loads(proc.stdout)
    doc = json.loads((out / "assessment.json").read_text())
    assert printed["acceptable"] == doc["acceptable"] and doc["system"]["base"] == "podium"
    assert doc["run"]["backend"] == "processes" and doc["run"]["workers"] == 2
    system = rf.system_from_dict(tomllib.loads(PODIUM.read_text())["system"])
    for r in doc["records"]:
        resp = rf.simulate(system, rf.get_record(r["name"]).scaled(r["scale"]), model="full",
                           series=False, energy=False)
        assert r["theta_max"] == resp.theta_max and r["overturned"] == resp.overturned
        assert r["base_shear_max"] == resp.base_shear_max
    n_over = sum(r["overturned"] for r in doc["records"])
    assert doc["summary"]["overturned_count"] == n_over
    assert doc["checks"]["unacceptable_responses"]["value"] >= n_over
    assert doc["acceptable"] == all(c["ok"] for c in doc["checks"].values())


def test_spec_copy_is_not_mutated():
    spec = _spec()
    before = copy.deepcopy(spec)
    A.assessment_from_dict(spec, EXAMPLES)
    assert spec == before
