"""Paper §3 and §4 reruns (rockflex.paper.section3 / section4) in quick mode."""
import json
import time
from pathlib import Path

import numpy as np
import pytest

import rockflex as rf
from rockflex.paper import section3, section4


@pytest.fixture(scope="module")
def records():
    return {"el_centro": rf.get_record("El Centro"), "northridge": rf.get_record("Northridge")}


@pytest.fixture(scope="module")
def runs(tmp_path_factory, records):
    out = tmp_path_factory.mktemp("paper34")
    calls = []
    t0 = time.perf_counter()
    s3 = section3.run(out, quick=True, records=records, progress=lambda advance=1: calls.append(advance))
    t3 = time.perf_counter() - t0
    t0 = time.perf_counter()
    s4 = section4.run(out, quick=True, records=records, progress=lambda advance=1: calls.append(advance))
    t4 = time.perf_counter() - t0
    return {"s3": s3, "s4": s4, "seconds": (t3, t4), "out": out, "progress_calls": len(calls)}


def test_quick_runs_report_progress(runs):
    # (speed is measured by the report's wall time, not asserted in a test)
    assert runs["progress_calls"] > 0


@pytest.mark.parametrize("sec, n_figures", [("s3", 2), ("s4", 4)])
def test_structure_and_figures(runs, sec, n_figures):
    res = runs[sec]
    assert set(res) >= {"results", "figures", "tables", "notes"}
    assert len(res["figures"]) == n_figures
    for fig in res["figures"]:
        path = Path(fig["path"])
        assert path.parent == runs["out"]
        assert path.suffix == ".png" and path.stat().st_size > 20_000
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert fig["caption"]
    for t in res["tables"]:
        assert t["title"] and t["markdown"].startswith("|")
    assert all(isinstance(n, str) and n for n in res["notes"])
    json.dumps(res["results"])                      # JSON-serialisable numbers


# ---- §3 ------------------------------------------------------------------------------

def test_section3_foundation_ranges_hold_the_papers_findings(runs):
    r = runs["s3"]["results"]["ranges"]["foundation"]["N10"]
    assert 3.5 <= r["flexural"]["omega1_ratio"][1] <= 4.6           # "up to about 4x"
    assert 1.5 <= r["shear"]["omega2_ratio"][1] <= 1.7               # "+60 %"
    assert r["flexural"]["omega2_ratio"][1] > 2.0                    # "more than doubled"
    for kind in ("shear", "flexural"):
        lo, hi = r[kind]["p_over_omega1"]
        assert 0.03 < lo < 0.06 and 0.38 < hi < 0.46                 # paper: 0.05–0.4
        assert r[kind]["omega1_ratio"][0] > 1.0 and r[kind]["omega2_ratio"][0] > 1.0


def test_section3_podium_ranges_hold_the_papers_findings(runs):
    r = runs["s3"]["results"]["ranges"]["podium"]["N10"]
    for kind in ("shear", "flexural"):
        assert 1.1 <= r[kind]["omega2_ratio"][0] and r[kind]["omega2_ratio"][1] <= 1.35   # "+10–30 %"
        lo, hi = r[kind]["p_over_omega1"]
        assert 0.10 < lo < 0.13 and 1.1 < hi < 1.25                  # paper: 0.12–1.2
    assert 1.1 <= r["flexural"]["omega1_ratio"][0] and r["flexural"]["omega1_ratio"][1] <= 1.6
    # what we find beyond the paper: the shear building's ω1* goes past +60 %
    assert r["shear"]["omega1_ratio"][1] > 1.7


def test_section3_variants_keep_the_conclusions(runs):
    ranges = runs["s3"]["results"]["ranges"]
    assert set(ranges["foundation"]) == {"N10", "N5", "N15"}
    assert set(ranges["podium"]) == {"N10", "N5", "N15", "gamma1", "gamma20", "eta5", "eta20"}
    for vid, v in ranges["podium"].items():
        for kind in ("shear", "flexural"):
            assert 1.05 <= v[kind]["omega2_ratio"][0] and v[kind]["omega2_ratio"][1] <= 1.4, vid
    for vid, v in ranges["foundation"].items():
        assert v["flexural"]["omega1_ratio"][1] > 3.5, vid
        assert v["shear"]["omega2_ratio"][1] > 1.45, vid


def test_section3_shear_exceeds_flexural_at_small_aspect_ratios(runs):
    """Not what the paper says (flexural higher): on a foundation the shear building's
    ratios are the larger below h*/B ≈ 4 (mode 1) and ≈ 9.5 (mode 2)."""
    c = runs["s3"]["results"]["comparison"]["foundation"]
    lo1, hi1 = c["mode1"]["crossing_aspect_ratio"]
    lo2, hi2 = c["mode2"]["crossing_aspect_ratio"]
    assert 3.0 < lo1 <= hi1 < 5.5
    assert 7.5 < lo2 <= hi2 < 11.5
    # on the podium, ω1* of the shear building is above the flexural one everywhere, ω2* below
    p = runs["s3"]["results"]["comparison"]["podium"]
    assert p["mode1"]["shear_higher_everywhere"] and p["mode2"]["flexural_higher_everywhere"]


# ---- §4 ------------------------------------------------------------------------------

def test_section4_setups_match_the_paper(runs):
    s = runs["s4"]["results"]["setup"]
    for base in ("foundation", "podium"):
        paper = section4.PAPER_SETUP[base]
        assert abs(s[base]["p2_per_s2"] - paper["p2"]) < 0.01
        assert s[base]["aspect_ratio"] == pytest.approx(paper["aspect_ratio"])
        assert abs(s[base]["resisting_over_inertia_per_s2"] - paper["resisting_over_inertia"]) < 0.015
        assert s[base]["T1_s"] == pytest.approx(1.0)


def test_section4_surrogate_tracks_theta(runs):
    resp = runs["s4"]["results"]["response"]
    for key in ("el_centro", "northridge"):
        for base in ("foundation", "podium"):
            r = resp[key][base]
            assert not r["overturned_full"] and not r["overturned_2dof"]
            assert r["uplifts_full"] >= 1
            assert abs(r["theta_max_error"]) < 0.1, (key, base)
            # q2 keeps the SDOF's order of magnitude
            assert 0.5 < r["q2_max_full_m"] / r["q2_max_sdof_m"] < 1.5


def test_section4_yim_chopra(runs):
    yc = runs["s4"]["results"]["yim_chopra"]
    fdn = [yc[k]["foundation"] for k in ("el_centro", "northridge")]
    # the brief: SRSS closer than the 2DOF alone under at least one record (we find: both)
    assert any(f["srss_closer_than_2dof"] for f in fdn)
    assert all(f["srss_closer_than_2dof"] for f in fdn)
    for f in fdn:                                   # the 2DOF underestimates the foundation's base shear
        assert f["two_dof_N"] < f["full_N"]
        assert f["srss_modes2toN_N"] >= f["srss_mode2_N"] >= f["two_dof_N"]
    for k in ("el_centro", "northridge"):           # ...and is conservative on the podium
        p = yc[k]["podium"]
        assert p["two_dof_N"] > p["full_N"]
        # rocking isolates: both below the fixed-base peak
        assert (p["full_N"] < p["fixed_base_N"]
                and yc[k]["foundation"]["full_N"] < yc[k]["foundation"]["fixed_base_N"])


def test_section4_base_shear_sums(runs):
    nr = runs["s4"]["results"]["response"]["northridge"]
    for base in ("foundation", "podium"):
        r = nr[base]
        assert r["base_shear_max_full_N"] > 0.9 * r["critical_base_shear_N"]
        assert r["base_shear_sum1_max_N"] > 0
    # the podium's total stays within the at-rest bound of Eq 19 (plus a margin for rocking)
    assert nr["podium"]["base_shear_max_full_N"] < 1.1 * nr["podium"]["at_rest_bound_N"]


def test_sdof_matches_the_full_model_before_uplift(records):
    """Before the first uplift the full model is the fixed-base building: its modal
    coordinates are the SDOF responses (both exact for a piecewise-linear record)."""
    s = rf.load_system("section4-foundation")
    rec = records["northridge"]
    resp = rf.simulate(s, rec, model="full", energy=False)
    D = section4.sdof_displacements(rec, s.building.modes.frequencies, s.building.damping)
    before = rec.time < resp.events[0].time
    for n in range(s.building.stories):
        Df = np.interp(rec.time[before], resp.time, resp.D[:, n])
        assert np.max(np.abs(Df - D[before, n])) <= 1e-9 * np.max(np.abs(D[:, n])) + 1e-15


def test_sdof_uneven_steps_agree_with_lsim():
    t = np.linspace(0.0, 4.0, 801)
    a = np.sin(3.0 * t) * np.exp(-0.3 * t)
    uniform = section4.sdof_displacements(rf.Record(t, a), [6.0, 20.0], 0.05)
    # the same samples with an extra (collinear-input) sample inserted: the uneven path
    t2 = np.insert(t, 100, 0.5 * (t[99] + t[100]))
    a2 = np.insert(a, 100, 0.5 * (a[99] + a[100]))
    uneven = section4.sdof_displacements(rf.Record(t2, a2), [6.0, 20.0], 0.05)
    assert np.allclose(np.delete(uneven, 100, axis=0), uniform, rtol=0, atol=1e-12 * np.abs(uniform).max())
