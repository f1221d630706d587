"""`rockflex paper --quick`: every figure, the report and results.json."""
import json
import subprocess
import sys

import pytest


@pytest.fixture(scope="module")
def paper_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "out"
    proc = subprocess.run([sys.executable, "-m", "rockflex", "paper", "--quick", "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return out


def test_figures_and_report_exist(paper_out):
    for n in range(3, 11):
        figs = list(paper_out.glob(f"fig{n}_*.png"))
        assert len(figs) == 1 and figs[0].stat().st_size > 20_000, n
    assert (paper_out / "suite_r2.png").exists()
    md = (paper_out / "report.md").read_text()
    html = (paper_out / "report.html").read_text()
    assert "Wall time" in md and "data:image/png;base64," in html
    assert not (paper_out.parent / "out.partial").exists()


def test_results_hold_the_r2_of_both_systems(paper_out):
    res = json.loads((paper_out / "results.json").read_text())
    agr = res["sections"]["section5"]["results"]["northridge"]["agreement"]
    for base in ("foundation", "podium"):
        for q in ("u_max", "theta_max"):
            assert agr[base][q]["r2"] >= 0.8, (base, q, agr[base][q])
    assert res["wall_time_seconds"] > 0
    assert res["sections"]["section3"]["results"]


def test_bad_record_option_is_one_line():
    proc = subprocess.run([sys.executable, "-m", "rockflex", "paper", "--quick", "--el-centro", "nope.AT2"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error: record")


def test_results_carry_the_ratio_metric_and_the_governing_gamma(paper_out):
    import numpy as np

    from rockflex.paper import section5 as s5
    s5_res = json.loads((paper_out / "results.json").read_text())["sections"]["section5"]["results"]
    assert s5_res["ratio_definition"] == {"theta_floor_over_theta_ov": s5.THETA_FLOOR, "within": s5.WITHIN,
                                          "trust_fraction": s5.TRUST_FRACTION}
    # Northridge's ratios, recomputed from the peaks results.json stores beside them
    nr = s5_res["northridge"]
    theta_ov = s5.overturning_angles({k: np.array(v) for k, v in s5_res["buildings"].items()})
    for ib, base in enumerate(s5.BASES):
        ok = ~np.array(nr["overturned"][ib]).any(axis=0)
        full, red = (np.array(nr["theta_max"][ib][m]) for m in (0, 1))
        rocks = ok & (full > 1e-3 * theta_ov[base])
        r = red[rocks] / full[rocks]
        got = nr["ratios"][base]["theta_max"]
        assert got["n"] == rocks.sum()
        if rocks.any():
            assert got["median"] == np.median(r)
            assert got["within_10pct"] == np.mean(np.abs(r - 1) <= 0.1 + 1e-12)
        u = np.array(nr["u_max"][ib][1])[ok] / np.array(nr["u_max"][ib][0])[ok]
        assert nr["ratios"][base]["u_max"]["median"] == np.median(u)
    # per record and pooled over the suites; the pooled counts are the records' counts summed
    suite = s5_res["suite"]
    per, pooled = suite["ratios"]["per_record"], suite["ratios"]["pooled"]
    assert len(per) == len(suite["records"])
    for base in s5.BASES:
        for q in s5.QUANTITIES:
            for key in ("n", "runs", "overturned"):
                assert pooled[base][q][key] == sum(r[base][q][key] for r in per), (base, q, key)
            assert set(pooled[base][q]) >= {"median", "p10", "p90", "within_10pct"}
    # the R² figure's cut: what it counts below the axis is what per_record holds
    cut = suite["r2_figure"]
    for base in s5.BASES:
        for q in s5.QUANTITIES:
            r2 = [a[base][q]["r2"] for a in suite["per_record"]]
            assert cut[base][q]["below"] == sum(v is not None and v < cut["lower_limit"] for v in r2)
            assert cut[base][q]["no_r2"] == sum(v is None for v in r2)
    assert cut["podium"]["theta_max"]["below"] >= 1        # --quick's NF08a, R² ≈ −44 635
    gam = s5_res["podium_gamma"]
    assert gam["section4_podium"]["gamma_governing"] == 110.0
    n = np.array(s5_res["buildings"]["stories"])
    assert gam["random_buildings"]["gamma_governing"]["min"] == 10.0 * (n.min() + 1)
    assert (paper_out / "surrogate_ratios.png").stat().st_size > 20_000
    md = (paper_out / "report.md").read_text()
    assert "the peak ratio 2DOF / full model per (building, record) run" in md
    assert "governing γ" in md


def test_the_frontier_section(paper_out):
    """The accuracy–cost frontier: every model measured on both bases, the full model right
    on all its own cases, the cheapest right model one of them, its figure and table."""
    from rockflex.paper import section6 as s6
    res = json.loads((paper_out / "results.json").read_text())["sections"]["section6"]["results"]
    labels = [s6.model_label(m, k) for m, k in s6.MODELS]
    for base in ("foundation", "podium"):
        fr = res["frontier"][base]
        assert [r["label"] for r in fr["models"]] == labels
        assert fr["models"][-1]["right"] == 1.0 and fr["rocking_cases"] > 0
        assert fr["cheapest_right"] in labels
        for r in fr["models"]:
            assert 0.0 <= r["right"] <= min(r["theta_within_10pct"], r["u_within_10pct"])
    assert (paper_out / "frontier.png").stat().st_size > 20_000
    assert "accuracy–cost frontier" in (paper_out / "report.md").read_text()
