"""Annual frequency of overturning (``rockflex.studies.risk``): the integral
λ = ∫ P(overturn | sa) |dλ(sa)| against the closed form for a power-law hazard,
λ = k₀ θ̂^−k exp(k²β²/2) (Cornell, Jalayer, Hamburger & Foutch 2002, J. Struct. Eng.
128(4), eq. 11; Jalayer & Cornell 2009), against scipy's adaptive quadrature of the other
form of the same integral, ∫ λ(sa) dP(sa) (integration by parts), on a curve that is not a
power law, and the reading of bad curves (one line naming the field, exit 2)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import integrate, stats

from rockflex.cli import main
from rockflex.errors import InputError
from rockflex.studies.risk import (
    annual_frequency,
    hazard_curve,
    power_law_frequency,
    probability_in_years,
    risk_spec,
    risk_summary,
)


def _power_curve(k0, k, lo=0.02, hi=5.0, n=9):
    sa = np.geomspace(lo, hi, n)
    return hazard_curve({"sa": sa.tolist(), "annual_frequency": (k0 * sa ** -k).tolist()})


@pytest.mark.parametrize("k0, k, median, beta", [(1e-4, 2.5, 1.0, 0.5), (4e-4, 1.8, 0.3, 0.8),
                                                 (2e-5, 3.2, 2.0, 0.3), (1e-3, 1.0, 0.6, 0.6)])
def test_power_law_hazard_matches_the_closed_form(k0, k, median, beta):
    r = annual_frequency(_power_curve(k0, k), median, beta)
    assert r["annual_frequency"] == pytest.approx(power_law_frequency(k0, k, median, beta), rel=1e-8)


def test_closed_form_itself():
    # λ = k0 θ^-k exp(k²β²/2): at β → 0 it is the hazard at the median
    assert power_law_frequency(1e-4, 2.0, 0.5, 1e-9) == pytest.approx(1e-4 * 0.5 ** -2.0, rel=1e-12)
    assert power_law_frequency(1e-4, 2.0, 0.5, 0.5) == pytest.approx(4e-4 * math.exp(0.5), rel=1e-12)


def test_tails_are_power_law_extrapolation():
    # a curve given only near the median still integrates the power law everywhere, and says
    # how much of λ came from beyond its ends
    k0, k, median, beta = 1e-4, 2.5, 1.0, 0.6
    narrow = _power_curve(k0, k, lo=0.8, hi=1.25, n=3)
    r = annual_frequency(narrow, median, beta)
    assert r["annual_frequency"] == pytest.approx(power_law_frequency(k0, k, median, beta), rel=1e-8)
    assert 0.2 < r["tail_low"] < 1 and 0.05 < r["tail_high"] < 1
    assert r["tail_low"] + r["tail_high"] < 1
    wide = annual_frequency(_power_curve(k0, k, lo=1e-3, hi=100.0), median, beta)
    # above sa = 100 g, P(overturn) = Φ(7.7) = 1: the upper tail is λ(100) itself
    assert wide["tail_low"] < 1e-12
    assert wide["tail_high"] * wide["annual_frequency"] == pytest.approx(k0 * 100.0 ** -k, rel=1e-6)


def test_bent_curve_against_adaptive_quadrature_of_the_other_form():
    # λ(sa) with three segments of different slopes; the reference integrates ∫ λ(s) f(s) ds
    # (f the lognormal density) with scipy.integrate.quad and its own log-log interpolation
    sa = np.array([0.05, 0.2, 0.6, 1.5, 4.0])
    lam = np.array([3e-2, 4e-3, 5e-4, 3e-5, 1e-6])
    curve = hazard_curve({"sa": sa.tolist(), "annual_frequency": lam.tolist()})
    median, beta = 0.9, 0.55
    ls, ll = np.log(sa), np.log(lam)

    def lam_of(s):
        x = math.log(s)
        j = min(max(int(np.searchsorted(ls, x, side="right")) - 1, 0), len(ls) - 2)
        slope = (ll[j + 1] - ll[j]) / (ls[j + 1] - ls[j])
        return math.exp(ll[j] + slope * (x - ls[j]))

    pdf = stats.lognorm(s=beta, scale=median).pdf
    edges = [1e-4, *sa.tolist(), 1e3]
    ref = sum(integrate.quad(lambda s: lam_of(s) * pdf(s), a, b, epsabs=0, epsrel=1e-12, limit=200)[0]
              for a, b in zip(edges, edges[1:]))
    got = annual_frequency(curve, median, beta)["annual_frequency"]
    assert got == pytest.approx(ref, rel=1e-7)
    # and the curve's own interpolation is exact at its points
    assert curve.frequency(sa) == pytest.approx(lam, rel=1e-12)


def test_fifty_year_probability_and_summary():
    assert probability_in_years(2e-4) == pytest.approx(1 - math.exp(-0.01), rel=1e-12)
    assert probability_in_years(1e-7) == pytest.approx(50e-7, rel=1e-5)
    curve = _power_curve(1e-4, 2.5)
    s = risk_summary(curve, 1.0, 0.5, basis="test")
    assert s["fragility_median"] == 1.0 and s["fragility_beta"] == 0.5
    assert s["probability_50_years"] == pytest.approx(1 - math.exp(-50 * s["annual_frequency"]))
    assert s["return_period"] == pytest.approx(1 / s["annual_frequency"])


def test_curve_from_file(tmp_path):
    (tmp_path / "h.txt").write_text("# sa [g], annual frequency\n0.1, 1e-2\n0.5 1e-3\n\n2.0 1e-5  # end\n")
    c = risk_spec({"file": "h.txt"}, base_dir=tmp_path)
    assert c.sa.tolist() == [0.1, 0.5, 2.0] and c.annual_frequency.tolist() == [1e-2, 1e-3, 1e-5]
    c2 = risk_spec({"hazard_curve": {"file": str(tmp_path / "h.txt")}})
    assert c2.sa.tolist() == c.sa.tolist()


@pytest.mark.parametrize("value, fld", [
    ({"hazard_curve": {"sa": [0.1, 0.5], "annual_frequency": [1e-3, 1e-2]}},
     "risk.hazard_curve.annual_frequency"),
    ({"hazard_curve": {"sa": [0.5, 0.1], "annual_frequency": [1e-2, 1e-3]}}, "risk.hazard_curve.sa"),
    ({"hazard_curve": {"sa": [-0.1, 0.5], "annual_frequency": [1e-2, 1e-3]}}, "risk.hazard_curve.sa"),
    ({"hazard_curve": {"sa": [0.1], "annual_frequency": [1e-2]}}, "risk.hazard_curve.sa"),
    ({"hazard_curve": {"sa": [0.1, 0.2, 0.3], "annual_frequency": [1e-2, 1e-3]}},
     "risk.hazard_curve.annual_frequency"),
    ({"hazard_curve": {"sa": [0.1, 0.2]}}, "risk.hazard_curve.annual_frequency"),
    ({"curve": {}}, "risk.curve"),
    ({}, "risk.hazard_curve"),
    ({"file": "missing.txt"}, "risk.file"),
    ("curve.txt", "risk"),
])
def test_bad_curves_name_the_field(value, fld, tmp_path):
    with pytest.raises(InputError) as exc:
        risk_spec(value, base_dir=tmp_path)
    assert exc.value.field == fld


def test_bad_risk_on_the_command_line(tmp_path, capsys):
    spec = {"system": "section4-foundation", "model": "surrogate",
            "risk": {"hazard_curve": {"sa": [0.1, 0.5], "annual_frequency": [1e-2, 1e-3]}},
            "collapse": {"method": "fema-p695", "beta_total": 0.5, "records": ["FF01a", "FF01b"]}}
    for risk, fld in (({"hazard_curve": {"sa": [0.1, 0.5], "annual_frequency": [1e-2, 2e-2]}},
                       "risk.hazard_curve.annual_frequency"), (None, "risk")):
        s = dict(spec)
        if risk is None:
            s.pop("collapse")         # risk needs a collapse study
        else:
            s["risk"] = risk
        p = tmp_path / "spec.json"
        p.write_text(json.dumps(s))
        out = tmp_path / "out"
        assert main(["assess", str(p), "--out", str(out)]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"error: {fld}:"), lines
        assert not out.exists()
