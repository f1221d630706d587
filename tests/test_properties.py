"""Property-based tests over random valid systems and records (hypothesis).

CI runs a small profile. The dedicated run (10,000 examples):

    ROCKFLEX_HYPOTHESIS=long python -m pytest tests/test_properties.py -q
"""
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import rockflex as rf

settings.register_profile("ci", max_examples=25, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("long", max_examples=10_000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("medium", max_examples=int(os.environ.get("ROCKFLEX_HYPOTHESIS_EXAMPLES", "500")),
                          deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("ROCKFLEX_HYPOTHESIS", "ci"))


@st.composite
def buildings(draw):
    kind = draw(st.sampled_from(["shear", "flexural", "frame", "custom"]))
    n = draw(st.integers(1, 30))
    period = draw(st.floats(0.05, 5.0))
    damping = draw(st.floats(0.0, 0.2))
    if kind == "custom":
        seed = draw(st.integers(0, 2**31 - 1))
        rng = np.random.default_rng(seed)
        m = rng.uniform(0.3e5, 3e5, n)
        ks = rng.uniform(0.3, 3.0, n) * 1e8
        K = np.diag(ks + np.append(ks[1:], 0.0)) - np.diag(ks[1:], 1) - np.diag(ks[1:], -1)
        h = np.cumsum(rng.uniform(2.5, 5.0, n))
        return rf.Building(m, K, h, damping).with_period(period)
    rho = draw(st.floats(0.01, 100.0)) if kind == "frame" else None
    return rf.uniform_building(kind, n, period, damping=damping, beam_column_ratio=rho)


@st.composite
def systems(draw):
    b = draw(buildings())
    aspect = draw(st.floats(1.5, 30.0))
    if draw(st.booleans()):
        B = b.modes.effective_height[0] / aspect
        return rf.Foundation(b, B, draw(st.floats(0.0, 3.0)) * b.mass.mean())
    H = draw(st.floats(0.5, 5.0))
    cap = b.mass.mean() * draw(st.floats(0.2, 5.0))
    gamma = draw(st.floats(1.0, 30.0))
    return rf.Podium(b, draw(st.integers(1, 8)), H, H / aspect, cap / (4 * gamma), cap)


@st.composite
def records(draw, system):
    # amplitude relative to the uplift acceleration, so that rocking, overturning and
    # no uplift at all are all drawn
    s = system
    a_up = s.resisting_moment / s.excitation
    level = draw(st.floats(0.2, 6.0)) * a_up
    kind = draw(st.sampled_from(["sine", "ricker", "real"]))
    if kind == "real":
        rec = rf.get_record(draw(st.sampled_from(["El Centro", "Northridge", "FF01a", "NF05b"])))
        n = int(draw(st.floats(3.0, 12.0)) / rec.dt)
        start = draw(st.integers(0, rec.npts - n - 1))
        a = rec.acceleration[start:start + n]
        return rf.Record(rec.time[:n], a * level / max(np.abs(a).max(), 1e-12))
    period = draw(st.floats(0.1, 3.0))
    dt = min(0.01, period / 20)
    if kind == "sine":
        return rf.sine_pulse(period, level, dt=dt, duration=4 * period + 2.0)
    return rf.ricker(period, level, dt=dt, duration=max(6 * period, 3.0))


def _finite(resp):
    vals = [resp.theta_max, resp.roof_displacement_max, resp.base_shear_max]
    return all(np.isfinite(v) for v in vals)


@given(data=st.data())
def test_every_run_is_finite_balanced_and_reproducible(data):
    s = data.draw(systems())
    rec = data.draw(records(s))
    try:
        full = rf.simulate(s, rec, model="full", series=True)
    except rf.InputError as err:
        # a mode with no participation (effective mass ~0 to round-off) is refused by name;
        # the modes below it must still run
        assert str(err).startswith("modes: mode ")
        k_ok = int(str(err).split()[2]) - 1
        assume(k_ok >= 1)
        rf.simulate(s, rec, model="surrogate", modes=k_ok, series=False)
        return
    assert _finite(full)
    assert np.all(np.isfinite(full.theta)) and np.all(np.isfinite(full.roof_displacement))
    if not full.overturned:
        assert full.theta_max <= s.overturning_angle * (1 + 1e-12)
    else:
        assert full.events[-1].kind == "overturn"
    assert full.energy_balance_error < 1e-6, full.energy
    again = rf.simulate(s, rec, model="full", series=False)
    assert (again.theta_max, again.roof_displacement_max, again.uplifts, again.impacts) == \
        (full.theta_max, full.roof_displacement_max, full.uplifts, full.impacts)
    k = s.building.stories
    sur = rf.simulate(s, rec, model="surrogate", modes=k, series=False, energy=False)
    assert sur.theta_max == full.theta_max and sur.roof_displacement_max == full.roof_displacement_max


@given(data=st.data())
def test_surrogate_runs_are_finite(data):
    s = data.draw(systems())
    rec = data.draw(records(s))
    r = rf.simulate(s, rec, model="surrogate", series=False)
    assert _finite(r)
    assert r.energy_balance_error < 1e-6
    if not r.overturned:
        assert r.theta_max <= s.overturning_angle * (1 + 1e-12)
