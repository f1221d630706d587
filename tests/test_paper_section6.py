"""The accuracy–cost frontier of the paper report (rockflex.paper.section6): its counting on
arrays built by hand, the cheapest-right rule, the figure, and one real record end to end
against rf.simulate."""
import numpy as np
import pytest

import rockflex as rf
from rockflex.paper import section5 as s5
from rockflex.paper import section6 as s6


def _res(ratios_theta, ratios_u, overturned=None, full_theta=1e-3):
    """Arrays (record, base, model, building) with one record, both bases alike: the
    full model at θ = full_theta, u = 0.1 and the reduced models at the given ratios."""
    m = len(s6.MODELS)
    nb = len(ratios_theta[0])
    th = np.full((1, 2, m, nb), full_theta)
    u = np.full((1, 2, m, nb), 0.1)
    for im in range(m - 1):
        th[0, :, im] *= np.asarray(ratios_theta[im])
        u[0, :, im] *= np.asarray(ratios_u[im])
    ov = np.zeros_like(th) if overturned is None else overturned
    seconds = np.ones((1, 2, m))
    seconds[0, :, -1] = 4.0                       # the full model 4× slower
    return {"theta_max": th, "u_max": u, "overturned": ov, "seconds": seconds}


def test_counts_the_rocking_cases_right_and_picks_the_cheapest():
    m = len(s6.MODELS) - 1
    nb = 10
    ones = np.ones(nb)
    th = [ones.copy() for _ in range(m)]
    u = [ones.copy() for _ in range(m)]
    th[0][:5] = 1.2                               # k = 1: θ off in half the cases
    u[1][:2] = 0.85                               # k = 2: u off in 2 of 10 → 80 % right
    u[2][:1] = 1.11                               # k = 3: 1 of 10 → 90 % right: the cheapest
    th[-1] = th[0].copy()                         # k = 1 + mode acceleration: k = 1's θ
    res = _res(th, u)
    theta_ov = {b: np.full(nb, 0.1) for b in s5.BASES}        # floor 1e-4 < θ_full = 1e-3
    fr = s6.frontier(res, theta_ov)
    for base in s5.BASES:
        rows = fr[base]["models"]
        assert fr[base]["rocking_cases"] == nb
        assert rows[0]["right"] == 0.5 and rows[0]["theta_within_10pct"] == 0.5
        assert rows[0]["u_within_10pct"] == 1.0
        assert rows[1]["right"] == pytest.approx(0.8) and rows[2]["right"] == pytest.approx(0.9)
        assert fr[base]["cheapest_right"] == "k = 3"
        assert rows[-1]["label"] == "full" and rows[-1]["right"] == 1.0
        assert rows[0]["speed_ratio"]["analyses_per_second"] == 4.0
        assert rows[0]["analyses_per_second"] == 10.0      # 10 runs in 1 s


def test_runs_that_do_not_rock_or_that_overturn_are_not_cases():
    m = len(s6.MODELS) - 1
    nb = 4
    res = _res([np.ones(nb)] * m, [np.ones(nb)] * m)
    res["theta_max"][0, :, -1, 0] = 1e-9          # building 0: the full model does not rock
    res["overturned"][0, :, -1, 1] = 1            # building 1: the full model overturns
    res["overturned"][0, :, 0, 2] = 1             # building 2: k = 1 overturns, the full model does not
    fr = s6.frontier(res, {b: np.full(nb, 0.1) for b in s5.BASES})
    rows = fr["foundation"]["models"]
    assert fr["foundation"]["rocking_cases"] == 2
    assert rows[0]["right"] == 0.5                # the overturned k = 1 is a miss
    assert rows[0]["overturning_disagrees"] == 2 and rows[1]["overturning_disagrees"] == 1


def test_nothing_right_means_the_full_model():
    rows = [{"model": "surrogate", "modes": 1, "label": "k = 1", "cases": 5, "right": 0.5},
            {"model": "surrogate", "modes": 2, "label": "k = 2", "cases": 5, "right": 0.8},
            {"model": "full", "modes": None, "label": "full", "cases": 5, "right": 1.0}]
    assert s6.cheapest_right(rows) == "full"
    rows[1]["right"] = 0.95
    assert s6.cheapest_right(rows) == "k = 2"
    rows[0]["cases"] = 0                          # no case at all is no pass
    rows[0]["right"] = float("nan")
    assert s6.cheapest_right(rows) == "k = 2"


def test_one_record_end_to_end_equals_simulate(tmp_path):
    """Two buildings under one short FEMA P695 record: the study's peaks are rf.simulate's
    for every model, and the figure is drawn."""
    params = {k: v[:2] for k, v in s5.random_buildings(2).items()}
    record = rf.get_record("Northridge")
    short = rf.Record(record.time[:1500], record.acceleration[:1500], name="Northridge")
    res = s6.run_study(params, [short], workers=1)
    systems = s5.random_systems(params)
    for ib, base in enumerate(s5.BASES):
        scale = s5.FOUNDATION_SCALE if base == "foundation" else s5.PODIUM_SCALE
        for im, (model, k) in enumerate(s6.MODELS):
            for j, s in enumerate(systems[base]):
                r = rf.simulate(s, short, model=model, modes=k, scale=scale, series=False, energy=False)
                assert res["theta_max"][0, ib, im, j] == r.theta_max
                assert res["u_max"][0, ib, im, j] == r.roof_displacement_max
    fr = s6.frontier(res, s5.overturning_angles(params))
    from rockflex.plotting.frontier import plot_frontier
    path = plot_frontier(fr, tmp_path / "frontier.png", right_fraction=s6.RIGHT_FRACTION, title="test")
    assert path.stat().st_size > 10_000


def test_the_mode_acceleration_2dof_is_a_row_of_two_coordinates():
    """The 2DOF with the mode-acceleration recovery (rockflex.model.residual) is measured on
    the frontier beside k = 1 … K_MAX, before the full model."""
    assert ("surrogate-ma", 1) in s6.MODELS and s6.MODELS[-1] == ("full", None)
    m = len(s6.MODELS) - 1
    nb = 4
    res = _res([np.ones(nb)] * m, [np.ones(nb)] * m)
    fr = s6.frontier(res, {b: np.full(nb, 0.1) for b in s5.BASES})
    row = next(r for r in fr["foundation"]["models"] if r["model"] == "surrogate-ma")
    assert row["coordinates"] == 2 and row["label"] == "k = 1 + mode acceleration"
    assert "k = 1 + mode acceleration" in s6._table(fr)
