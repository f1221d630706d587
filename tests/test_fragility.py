"""Overturning fragility (rockflex.studies.fragility): Sa(T) against scipy's exact first-order
hold, the bisection on the scale factor, the lognormal fit on synthetic data (with and
without censoring), and the fragility of a system over a few records end to end."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
import xarray as xr

import rockflex as rf
from rockflex.studies import fragility as fr


def _record(seed=0, n=1500, dt=0.01):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    env = (t / 2.0) ** 2 * np.exp(-t / 2.0)
    acc = np.convolve(rng.standard_normal(n), np.ones(5) / 5, mode="same") * env * 3.0
    return rf.Record(t, acc, name=f"noise{seed}")


@pytest.mark.parametrize("period", [0.1, 0.5, 1.0, 3.0])
def test_pseudo_acceleration_matches_lsim(period):
    rec = _record()
    w, z = 2 * np.pi / period, 0.05
    sys = scipy.signal.StateSpace([[0, 1], [-w * w, -2 * z * w]], [[0], [-1]], [[1, 0]], [[0]])
    _, d, _ = scipy.signal.lsim(sys, rec.acceleration, rec.time, interp=True)
    expected = w * w * np.abs(d).max()
    assert rf.pseudo_acceleration(rec, period) == pytest.approx(expected, rel=1e-9)


def test_pseudo_acceleration_uneven_steps():
    """Dropping samples where the record is linear changes nothing (first-order hold)."""
    t = np.arange(0, 10.0001, 0.02)
    a = np.interp(t, [0, 1, 2.5, 3, 4.5, 6, 10], [0, 1.5, -2.0, 0.5, 1.0, -0.7, 0])
    full = rf.Record(t, a)
    knots = np.isin(np.round(t, 6), [0, 1, 2.5, 3, 4.5, 6, 10]) | (np.arange(t.size) % 7 == 0)
    sparse = rf.Record(t[knots], a[knots])
    T = np.array([0.3, 1.0, 2.0])
    got = rf.pseudo_acceleration(sparse, T)
    assert got.shape == (3,)
    # peaks are taken at the samples: compare with the dense response at the sparse instants
    for Ti, g in zip(T, got):
        w, z = 2 * np.pi / Ti, 0.05
        sys = scipy.signal.StateSpace([[0, 1], [-w * w, -2 * z * w]], [[0], [-1]], [[1, 0]], [[0]])
        _, d, _ = scipy.signal.lsim(sys, full.acceleration, full.time, interp=True)
        assert g == pytest.approx(w * w * np.abs(d[knots]).max(), rel=1e-8)


def test_fit_recovers_median_and_beta():
    rng = np.random.default_rng(7)
    median, beta, n = 0.8, 0.45, 4000
    x = median * np.exp(beta * rng.standard_normal(n))
    tol = 4 * beta / np.sqrt(n)
    for method in ("mle", "moments"):
        fit = fr.fit_lognormal(x, method=method)
        assert abs(np.log(fit.median / median)) < tol
        assert abs(fit.beta - beta) < tol
    assert fr.fit_lognormal(x, method="moments").beta == pytest.approx(np.log(x).std(ddof=1))
    assert fr.fit_lognormal(x).beta == pytest.approx(np.log(x).std(ddof=0))
    fit = fr.fit_lognormal(x)
    assert fit.cdf(fit.median) == pytest.approx(0.5)
    assert fit.ppf(0.84) == pytest.approx(fit.median * np.exp(fit.beta), rel=1e-2)


def test_fit_with_censoring():
    """Records that never overturn up to a cap enter the likelihood as survivors."""
    rng = np.random.default_rng(3)
    median, beta, n = 2.0, 0.6, 3000
    x = median * np.exp(beta * rng.standard_normal(n))
    cap = 3.0
    censored = x > cap
    assert 0.2 < censored.mean() < 0.35
    seen = np.where(censored, cap, x)
    fit = fr.fit_lognormal(seen, censored)
    assert fit.n_censored == censored.sum()
    tol = 5 * beta / np.sqrt(n)
    assert abs(np.log(fit.median / median)) < tol and abs(fit.beta - beta) < tol
    naive = fr.fit_lognormal(seen)                      # ignoring the censoring is biased
    assert naive.median < 0.95 * median and naive.beta < 0.85 * beta
    with pytest.raises(rf.InputError) as exc:
        fr.fit_lognormal(seen, censored, method="moments")
    assert exc.value.field == "method"
    with pytest.raises(rf.InputError):
        fr.fit_lognormal([1.0, -2.0])


def test_collapse_scale_brackets_overturning():
    system = rf.system_from_dict(rf.preset("section3-podium"))
    rec = rf.sine_pulse(1.0, 1.0, dt=0.01)
    res = fr.collapse_scale(system, rec, rtol=1e-3)
    assert not res.censored and 0 < res.lower < res.scale <= res.lower * (1 + 1e-3)
    def over(s):
        return rf.simulate(system, rec, scale=s, series=False, energy=False).overturned
    assert over(res.scale) and not over(res.lower)
    assert 5 < res.runs < 40
    hs = rf.HybridSystem(system, 1)
    assert fr.collapse_scale(hs, rec, rtol=1e-3) == res          # a prepared system gives the same
    capped = fr.collapse_scale(system, rec, max_scale=0.5 * res.lower)
    assert capped.censored and capped.scale == 0.5 * res.lower


def test_fragility_end_to_end(tmp_path):
    recs = [_record(seed, n=1200) for seed in range(5)]
    system = rf.system_from_dict(rf.preset("section3-podium"))
    ds = fr.fragility(system, recs, workers=1, rtol=1e-2)
    assert ds["collapse_scale"].dims == ("record",)
    assert not ds["censored"].any()
    assert np.allclose(ds["pga_collapse"], ds["collapse_scale"] * np.array([r.pga for r in recs]) / rf.G)
    sa = np.array([rf.pseudo_acceleration(r, system.building.modes.periods[0]) for r in recs]) / rf.G
    assert np.allclose(ds["sa_collapse"], ds["collapse_scale"] * sa)
    fit = fr.fit_lognormal(ds["sa_collapse"].values)
    assert float(ds["median_sa"]) == fit.median and float(ds["beta_sa"]) == fit.beta
    first = fr.collapse_scale(system, recs[0], rtol=1e-2)
    assert float(ds["collapse_scale"][0]) == first.scale
    # local processes: identical
    par = fr.fragility(system, recs, workers=2, rtol=1e-2)
    xr.testing.assert_identical(ds, par)
    files = fr.write_fragility_outputs(ds, tmp_path)
    assert all(p.is_file() for p in files)
    rows = fr.fragility_table(ds)
    assert len(rows) == 1 and rows[0]["records"] == 5
    # the full model runs too
    full = fr.fragility(system, recs[:2], model="full", workers=1, rtol=1e-2)
    assert full.attrs["model"] == "full" and np.isfinite(full["collapse_scale"]).all()


def test_fragility_over_a_sweep(tmp_path):
    """A spec with a ``fragility`` table: one search per system point and record, a fit
    per system point, resumable like the spectrum."""
    import json

    from rockflex.cli import spectrum_command
    for i in range(3):
        r = _record(10 + i, n=1000)
        np.savetxt(tmp_path / f"r{i}.txt", np.column_stack([r.time, r.acceleration]))
    spec = {"system": "section3-podium", "sweep": {"period": [0.5, 1.0]},
            "records": {"files": [f"r{i}.txt" for i in range(3)], "units": "m/s2"},
            "fragility": {"rtol": 0.01, "method": "moments"}}
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    doc = spectrum_command(tmp_path / "spec.json", tmp_path / "out", workers=1, progress=False)
    assert doc["fragility"]["searches"] == 6
    ds = xr.open_dataset(tmp_path / "out" / "fragility.nc")
    assert ds["collapse_scale"].dims == ("period", "record") and ds["median_sa"].dims == ("period",)
    for p in (0.5, 1.0):
        pt = ds.sel(period=p)
        fit = fr.fit_lognormal(pt["pga_collapse"].values, method="moments")
        assert float(pt["median_pga"]) == pytest.approx(fit.median)
        assert float(pt["beta_pga"]) == pytest.approx(fit.beta)
    ds.close()
    rows = (tmp_path / "out" / "fragility.csv").read_text().splitlines()
    assert rows[0].startswith("period,T1,median_pga") and len(rows) == 3
    assert (tmp_path / "out" / "fragility-medians.png").is_file()
    again = spectrum_command(tmp_path / "spec.json", tmp_path / "out", workers=1, progress=False,
                             figures=False)
    assert again["fragility"]["computed_chunks"] == 0
