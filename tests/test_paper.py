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
