"""``rockflex design``: the answer checked by assessing the system at it (passes) and just
beyond it (fails), each through a fresh assessment spec written by hand (not the design's
own field setting); seek min and max; a collapse criterion (ACMR); the search on a
non-monotone criterion (the safe answer, said so); its files; bad input (one line naming
the field, exit 2, nothing written). Small: the 2DOF surrogate, 4 records."""
from __future__ import annotations

import contextlib
import copy
import io
import json
from pathlib import Path

import pytest

from rockflex.cli import main
from rockflex.io.workbook import read_workbook
from rockflex.studies import design as D
from rockflex.studies.assessment import run_assessment

ROOT = Path(__file__).resolve().parents[1]
BUILDING = json.loads((ROOT / "examples" / "shear-foundation.json").read_text())
HAZARD = {"kind": "asce7", "SDS": 1.0, "SD1": 0.6, "TL": 8, "level": "MCE_R"}
RECORDS = {"suite": "far-field", "select": 4, "scaling": "sa"}


def _assess_spec(base: dict, criteria: dict, **extra) -> dict:
    """An assessment spec with the building of the example on ``base`` (written by hand)."""
    system = {"building": copy.deepcopy(BUILDING["building"]), "base": base}
    return {"system": system, "model": "surrogate", "hazard": HAZARD, "records": RECORDS,
            "criteria": criteria, "risk_category": "III", **extra}


def _design(tmp: Path, spec: dict):
    p = tmp / "spec.json"
    p.write_text(json.dumps(spec))
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = main(["design", str(p), "--out", str(tmp / "out"), "--workers", "1", "--json"])
    return status, buf.getvalue()


def _foundation(half_width):
    return {"kind": "foundation", "half_width": half_width, "mass": 1.0e5}


@pytest.fixture(scope="module")
def half_width(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("design")
    spec = _assess_spec({"kind": "foundation", "aspect_ratio": 5.0, "mass": 1.0e5}, {"theta_ratio_mean": 0.3})
    spec["vary"] = {"field": "base.half_width", "range": [1, 8], "seek": "min", "points": 5}
    status, out = _design(tmp, spec)
    assert status == 0
    return json.loads((tmp / "out" / "design.json").read_text()), tmp / "out", json.loads(out)


def test_min_half_width_passes_at_the_answer_and_fails_just_below(half_width):
    doc = half_width[0]
    v, below = doc["value"], doc["failing"]["value"]
    assert 1 < v < 8 and doc["monotone"]
    assert below < v and (v - below) <= 0.005 * v
    at = run_assessment(_assess_spec(_foundation(v), {"theta_ratio_mean": 0.3}))
    assert at.acceptable
    assert at.checks["theta_ratio_mean"]["value"] == pytest.approx(
        doc["criteria"]["theta_ratio_mean"]["value"], rel=1e-12)
    assert not run_assessment(_assess_spec(_foundation(below), {"theta_ratio_mean": 0.3})).acceptable


def test_design_files_and_curve(half_width):
    doc, out, printed = half_width
    for name in ("design.json", "design-curve.png", "report.html", "design.xlsx", "design-curve.csv"):
        assert (out / name).stat().st_size > 0
    assert printed["value"] == doc["value"]
    assert set(doc) >= {"field", "value", "seek", "criteria", "curve"}
    assert doc["field"] == "base.half_width" and doc["seek"] == "min"
    grid = [p for p in doc["curve"] if p["stage"] == "grid"]
    assert [p["value"] for p in grid] == pytest.approx([1, 2.75, 4.5, 6.25, 8])
    for p in doc["curve"]:
        assert p["ok"] == all(c["ok"] for c in p["criteria"].values())
    assert len(doc["records"]) == 4                  # chosen once, listed
    sheets = read_workbook(out / "design.xlsx")
    assert len(sheets["curve"][1]) == len(doc["curve"])


def test_max_aspect_ratio_passes_at_it_and_fails_just_above(tmp_path):
    spec = _assess_spec({"kind": "foundation", "aspect_ratio": 5.0, "mass": 1.0e5}, {"theta_ratio_mean": 0.3})
    spec["vary"] = {"field": "base.aspect_ratio", "range": [1, 12], "seek": "max", "points": 4}
    status, _ = _design(tmp_path, spec)
    assert status == 0
    doc = json.loads((tmp_path / "out" / "design.json").read_text())
    v, above = doc["value"], doc["failing"]["value"]
    assert above > v and (above - v) <= 0.005 * v
    base = {"kind": "foundation", "mass": 1.0e5}
    assert run_assessment(_assess_spec(dict(base, aspect_ratio=v), {"theta_ratio_mean": 0.3})).acceptable
    assert not run_assessment(_assess_spec(dict(base, aspect_ratio=above),
                                           {"theta_ratio_mean": 0.3})).acceptable


def test_acmr_criterion(tmp_path):
    collapse = {"method": "fema-p695", "sdc": "Dmax", "beta_total": 0.5, "records": ["FF01a", "FF02a"]}
    system = {"building": BUILDING["building"],
              "base": {"kind": "foundation", "aspect_ratio": 5.0, "mass": 1e5}}
    spec = {"system": system, "model": "surrogate", "collapse": collapse, "criteria": {"acmr": "pass"},
            "vary": {"field": "base.half_width", "range": [0.1, 4], "seek": "min", "points": 4}}
    status, _ = _design(tmp_path, spec)
    assert status == 0
    doc = json.loads((tmp_path / "out" / "design.json").read_text())
    assert list(doc["criteria"]) == ["acmr"]
    v, below = doc["value"], doc["failing"]["value"]
    assert (v - below) <= 0.005 * v
    for value, ok in ((v, True), (below, False)):
        s = {"system": {"building": BUILDING["building"], "base": _foundation(value)}, "model": "surrogate",
             "collapse": collapse}
        c = run_assessment(s).collapse
        assert (c["ACMR"] >= c["ACMR_acceptable"]["10%"]) is ok


def test_non_monotone_criterion_gives_the_safe_answer(monkeypatch):
    spec = D.design_from_dict({"system": {"building": BUILDING["building"], "base": _foundation(2.0)},
                               "model": "surrogate", "hazard": HAZARD, "records": RECORDS,
                               "criteria": {"theta_ratio_mean": 0.3},
                               "vary": {"field": "base.half_width", "range": [1, 11], "seek": "min",
                                        "points": 6}})

    def fake(spec, value, **kw):          # passes on [3, 4] and above 6.5 only
        ok = 3 <= value <= 4 or value >= 6.5
        return {"value": value, "ok": ok, "criteria": {"x": {"limit": 1.0, "value": value, "ok": ok}},
                "acceptable": ok, "seconds": 0.0}

    monkeypatch.setattr(D, "evaluate", fake)
    doc = D.run_design(spec)
    assert not doc["monotone"] and "not monotone" in doc["notes"][0]
    assert 6.5 <= doc["value"] <= 6.5 * 1.005        # not 3: the safe answer, above which the grid passes
    assert D.pass_pattern([False, True, False, True], "min") == (False, 3)
    assert D.pass_pattern([False, False, True, True], "min") == (True, 2)
    assert D.pass_pattern([True, True, False], "max") == (True, 1)
    assert D.pass_pattern([True, False, True, False], "max") == (False, 0)
    assert D.pass_pattern([False, False], "min") == (True, None)


@pytest.mark.parametrize("change, fld", [
    ({"vary": None}, "vary"),
    ({"vary": {"range": [1, 8]}}, "vary.field"),
    ({"vary": {"field": "half_width", "range": [1, 8]}}, "vary.field"),
    ({"vary": {"field": "base.width", "range": [1, 8]}}, "vary.range"),
    ({"vary": {"field": "base.half_width", "range": [8, 1]}}, "vary.range"),
    ({"vary": {"field": "base.half_width", "range": [1, 8], "seek": "mid"}}, "vary.seek"),
    ({"vary": {"field": "base.half_width", "range": [1, 8], "points": 2}}, "vary.points"),
    ({"vary": {"field": "base.half_width", "range": [1, 8], "step": 1}}, "vary.step"),
    ({"criteria": {"acmr": "pass"}}, "criteria.acmr"),
    ({"criteria": {"annual_frequency": 2e-4}}, "criteria.annual_frequency"),
    ({"criteria": {}}, "criteria"),
    ({"criteria": {"theta_ratio_mean": -1}}, "criteria.theta_ratio_mean"),
    ({"bisect": True}, "bisect"),
])
def test_bad_design_one_line_exit_2(change, fld, tmp_path, capsys):
    spec = _assess_spec({"kind": "foundation", "aspect_ratio": 5.0, "mass": 1.0e5}, {"theta_ratio_mean": 0.3})
    spec["vary"] = {"field": "base.half_width", "range": [1, 8]}
    for k, v in change.items():
        if v is None:
            spec.pop(k)
        else:
            spec[k] = v
    status, _ = _design(tmp_path, spec)
    lines = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(lines) == 1 and lines[0].startswith(f"error: {fld}:"), lines
    assert not (tmp_path / "out").exists()


def test_design_quiet_prints_nothing_and_writes_its_files(tmp_path, capfd):
    """``rockflex design --quiet``: no progress bar, no lines; design.json still written and
    the same answer as the ``--json`` run (issue 16's command-line habits)."""
    spec = _assess_spec({"kind": "foundation", "aspect_ratio": 5.0, "mass": 1.0e5}, {"theta_ratio_mean": 0.3})
    spec["vary"] = {"field": "base.half_width", "range": [1, 8], "seek": "min", "points": 3}
    p = tmp_path / "spec.json"
    p.write_text(json.dumps(spec))
    capfd.readouterr()
    assert main(["design", str(p), "--out", str(tmp_path / "q"), "--workers", "1", "--quiet"]) == 0
    out, err = capfd.readouterr()
    assert (out, err) == ("", "")
    quiet = json.loads((tmp_path / "q" / "design.json").read_text())
    status, loud = _design(tmp_path, spec)
    assert status == 0 and quiet["value"] == json.loads(loud)["value"]
