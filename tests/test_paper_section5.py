"""Paper §5's accuracy metrics on constructed inputs: the peak ratio reduced/full (known
ratios → known median, band and fraction), the R² figure's off-scale count, and the
podium's governing γ against the masses it is made of."""
import numpy as np
import pytest

import rockflex as rf
from rockflex.io.systems import preset
from rockflex.paper import section5 as s5
from rockflex.plotting import surrogate as sp


def test_ratio_summary_of_known_ratios():
    # 0.5, 0.6, …, 1.5: median 1, 10th/90th percentiles (linear) 0.6 / 1.4; within ±10 %
    # are 0.9, 1.0 and 1.1 — both edges count although 1.1 − 1 rounds above 0.1
    r = 1.0 + np.linspace(-0.5, 0.5, 11)
    st = s5.ratio_summary(np.concatenate([r, [np.nan]]))
    assert st["n"] == 11
    assert st["median"] == pytest.approx(1.0)
    assert st["p10"] == pytest.approx(0.6)
    assert st["p90"] == pytest.approx(1.4)
    assert st["within_10pct"] == pytest.approx(3 / 11)


def test_ratio_summary_of_nothing_is_nan():
    st = s5.ratio_summary([])
    assert st["n"] == 0 and all(np.isnan(st[k]) for k in ("median", "p10", "p90", "within_10pct"))


def _res(theta_full, theta_red, u_full, u_red, ov_red):
    """One record, both bases alike: arrays (record, base, model, building)."""
    def arr(full, red):
        a = np.array([full, red], float)
        return np.stack([a, a])[None]
    return {"theta_max": arr(theta_full, theta_red), "u_max": arr(u_full, u_red),
            "overturned": arr(np.zeros(len(ov_red)), ov_red)}


def test_peak_ratios_count_the_runs_that_rock():
    theta_ov = {b: np.full(6, 0.1) for b in s5.BASES}        # floor 1e-4 rad
    res = _res(theta_full=[0.0, 5e-5, 0.01, 0.02, 0.03, 0.04],
               theta_red=[1e-3, 0.0, 0.011, 0.0, 0.06, 0.036],
               u_full=[1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
               u_red=[1.05, 2.4, 2.7, 4.0, 50.0, 6.0],
               ov_red=[0, 0, 0, 0, 1, 0])
    m = s5.ratio_metrics(res, [0], theta_ov)
    for base in s5.BASES:
        th, u = m[base]["theta_max"], m[base]["u_max"]
        # building 0 rocks in the 2DOF only, 1 grazes below the floor in the full model,
        # 3 rocks in the full model only (ratio 0), 4 overturned in the 2DOF: counted are
        # 2 (1.1), 3 (0.0) and 5 (0.9)
        assert th["n"] == 3 and th["runs"] == 6 and th["overturned"] == 1
        assert (th["rocks_reduced_only"], th["rocks_full_only"], th["rocks_neither"]) == (1, 1, 1)
        assert th["median"] == pytest.approx(0.9)
        assert th["within_10pct"] == pytest.approx(2 / 3)
        # u_max over every run but the overturned one: sorted 0.9, 1.0, 1.0, 1.05, 1.2
        assert u["n"] == 5
        assert u["median"] == pytest.approx(1.0)
        assert u["within_10pct"] == pytest.approx(4 / 5)
        assert u["p10"] == pytest.approx(0.9 + 0.4 * 0.1)           # position 0.4 of 4
        assert u["p90"] == pytest.approx(1.05 + 0.6 * 0.15)         # position 3.6


def test_pooled_ratios_are_every_run_of_every_record():
    rng = np.random.default_rng(3)
    shape = (4, 2, 2, 7)
    res = {"theta_max": rng.uniform(0, 0.01, shape), "u_max": rng.uniform(0.01, 0.1, shape),
           "overturned": np.zeros(shape)}
    theta_ov = {b: np.full(7, 0.1) for b in s5.BASES}
    pooled = s5.peak_ratios(res, range(4), theta_ov)
    per = [s5.peak_ratios(res, [i], theta_ov) for i in range(4)]
    for base in s5.BASES:
        for q in s5.QUANTITIES:
            each = np.concatenate([p[base][q]["ratios"] for p in per])
            assert np.array_equal(pooled[base][q]["ratios"], each)


def test_off_scale_counts_and_clips():
    c = sp.off_scale([-44635.1, -0.8, 0.5, np.nan, 0.97, 1.3], lower=-1.0, upper=1.0)
    assert (c["below"], c["above"], c["missing"]) == (1, 1, 1)
    assert c["min"] == -44635.1 and c["max"] == 1.3
    assert np.array_equal(c["shown"], [-1.0, -0.8, 0.5, 0.97, 1.0])


def test_suite_r2_figure_keeps_its_axis_and_names_the_off_scale_record():
    r2 = {"foundation": {"u_max": [0.95, 0.99], "theta_max": [0.97, 0.98]},
          "podium": {"u_max": [0.9, 0.99], "theta_max": [-44635.1, -0.8, 0.97, np.nan]}}
    paper = {b: {"u_max": 0.9, "theta_max": 0.9} for b in r2}
    fig = sp.suite_r2_figure(r2, paper, {"foundation": 1.0, "podium": 0.2})
    try:
        for ax in fig.axes:
            lo, hi = ax.get_ylim()
            assert sp.R2_LOWER - 0.1 < lo < sp.R2_LOWER and hi < 1.2
        texts = " ".join(t.get_text() for t in fig.axes[1].texts)
        assert "1 below -1" in texts and "-44,635" in texts and "1 without R²" in texts
        assert "below" not in " ".join(t.get_text() for t in fig.axes[0].texts)
    finally:
        import matplotlib.pyplot as plt
        plt.close(fig)


def test_suite_figure_reports_what_the_axis_hides(tmp_path):
    values = (0.9, -3.0, -44635.0, np.nan)
    per = [{b: {q: {"r2": v} for q in s5.QUANTITIES} for b in s5.BASES} for v in values]
    cut = s5.suite_figure(per, tmp_path / "r2.png")
    assert (tmp_path / "r2.png").stat().st_size > 10_000
    assert cut["lower_limit"] == sp.R2_LOWER
    assert cut["podium"]["theta_max"] == {"below": 2, "min": -44635.0, "no_r2": 1}


def test_ratio_figure_draws_off_scale_and_empty_panels(tmp_path):
    ratios = {"foundation": {"u_max": np.array([0.0, 0.95, 1.0, 7.0]), "theta_max": np.array([1.0, 1.02])},
              "podium": {"u_max": np.array([1.0]), "theta_max": np.array([])}}
    summaries = {b: {q: s5.ratio_summary(ratios[b][q]) for q in s5.QUANTITIES} for b in ratios}
    path = sp.plot_peak_ratios(ratios, summaries, tmp_path / "ratios.png", title="t")
    assert path.stat().st_size > 10_000 and path.with_suffix(".pdf").exists()


def _podium(gamma_or_mass: dict):
    return rf.system_from_dict({
        "building": {"kind": "custom", "mass": [1.0e5, 2.0e5, 1.5e5],
                     "stiffness": [[3e8, -1e8, 0], [-1e8, 2e8, -1e8], [0, -1e8, 1e8]],
                     "heights": [3.0, 6.5, 9.5], "damping": 0.05},
        "base": {"kind": "podium", "columns": 3, "column_half_height": 2.0, "aspect_ratio": 6.0,
                 **gamma_or_mass}})


def test_governing_gamma_is_everything_the_columns_carry():
    # by hand: (cap 3e5 + floors 1e5 + 2e5 + 1.5e5) / (3 columns × 2e4) = 12.5; the input
    # γ (cap over columns) is 5
    sys_ = _podium({"column_mass": 2.0e4, "cap_mass": 3.0e5})
    assert sys_.gamma == pytest.approx(5.0)
    assert s5.governing_gamma(sys_) == pytest.approx(12.5, rel=1e-14)


def test_makris_vassiliou_with_the_governing_gamma_is_rockflex_podium():
    for sys_ in (_podium({"column_mass": 2.0e4, "cap_mass": 3.0e5}), _podium({"gamma": 1.0, "eta": 20.0}),
                 rf.system_from_dict(preset("section4-podium"))):
        g = s5.governing_gamma(sys_)
        assert s5.frame_p2(sys_, g) == pytest.approx(sys_.p2, rel=1e-12)
        assert s5.frame_restitution(sys_, g) == pytest.approx(sys_.restitution, rel=1e-12)
        # the input γ leaves the superstructure out, and misses
        assert abs(s5.frame_p2(sys_, sys_.gamma) / sys_.p2 - 1) > 1e-3


def test_section4_preset_gamma():
    # cap = one floor (1e5, η = 10 on ten floors), columns 1e5/10: (1e5 + 1e6) / 1e4
    d = s5.podium_gamma(rf.system_from_dict(preset("section4-podium")))
    assert d["gamma_input"] == pytest.approx(10.0)
    assert d["gamma_governing"] == pytest.approx(110.0)


def test_gamma_study_of_the_random_buildings():
    params = s5.random_buildings(12)
    g = s5.gamma_study(params)["random_buildings"]
    # story-mass cap over γ = 10 columns: governing γ = 10 (N + 1) for N stories
    expect = 10.0 * (params["stories"] + 1)
    assert g["gamma_governing"]["min"] == pytest.approx(expect.min())
    assert g["gamma_governing"]["max"] == pytest.approx(expect.max())
    assert g["gamma_governing"]["median"] == pytest.approx(np.median(expect))
    assert g["max_rel_diff_p2_frame_governing"] < 1e-12
