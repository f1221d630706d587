r"""Property-based tests over random valid systems and records (hypothesis).

Systems: both bases (foundation, podium), every building kind (shear, flexural, frame,
custom), 1–30 stories, T_1 = 0.05–5 s, aspect ratios 1.5–30, damping 0–20 %, uniform
and non-uniform floor masses. Records: sine and Ricker pulses and 3–12 s windows of
real records, scaled relative to the uplift acceleration (0.2–6×) so that no uplift,
rocking and overturning are all drawn. Every run must

- end with a finished response (every sample of the record done) or a reported
  overturning (the last event, once, at a time inside the record);
- have no NaN or inf in any output (peaks, every time series, events, energy terms);
- balance energy to a relative error below 1e-6;
- keep |θ| ≤ the overturn bound when it did not overturn (θ_ov under the threshold rule);
- give identical results (summary, energy terms, events, series) when run twice;
- (full model) agree exactly with the surrogate with k = N — for every system: modes
  without participation (Γ_n = 0 to round-off) are integrated too (q coordinates).

CI runs the ``ci`` profile (25 examples per test, derandomized; ~10 s). The dedicated
run — 10,000 examples of each test, one test per core, with hypothesis' statistics
(measured result in docs/robustness.md)::

    for t in every_run surrogate_runs; do
      ROCKFLEX_HYPOTHESIS=long NUMBA_NUM_THREADS=1 ROCKFLEX_HYPOTHESIS_PROGRESS=/tmp/prop-$t.txt \
        python -m pytest tests/test_properties.py -k $t -q -p no:cacheprovider \
        --hypothesis-show-statistics --hypothesis-seed=20261214 > /tmp/prop-$t.log 2>&1 &
    done; wait

``ROCKFLEX_HYPOTHESIS_PROGRESS`` (optional) names a file that gets one line per example
(start time, test, what was drawn), to follow a long run and find its slow examples.
``ROCKFLEX_HYPOTHESIS=medium`` runs ``ROCKFLEX_HYPOTHESIS_EXAMPLES`` examples (default 500).
"""
import os
import time
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import rockflex as rf
from rockflex.simulate import LiftOffWarning, NumericalWarning, run_hybrid

settings.register_profile("ci", max_examples=25, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("long", max_examples=10_000, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("medium", max_examples=int(os.environ.get("ROCKFLEX_HYPOTHESIS_EXAMPLES", "500")),
                          deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("ROCKFLEX_HYPOTHESIS", "ci"))

RECORDS = ["El Centro", "Northridge", "FF01a", "NF05b"]
PROGRESS = os.environ.get("ROCKFLEX_HYPOTHESIS_PROGRESS")


def _progress(test, s, rec):
    """One line per example: start time, test, and what was drawn (to find slow ones)."""
    if PROGRESS:
        b = s.building
        with open(PROGRESS, "a") as f:
            f.write(f"{time.time():.3f} {test} {s.kind} {b.kind} N={b.stories} T1={b.modes.periods[0]:.4g} "
                    f"zeta={b.damping:.3g} aspect={s.aspect_ratio:.4g} record={rec.time.size}x{rec.dt:.4g}s "
                    f"peak={np.abs(rec.acceleration).max():.4g}\n")


@st.composite
def buildings(draw):
    kind = draw(st.sampled_from(["shear", "flexural", "frame", "custom"]))
    n = draw(st.integers(1, 30))
    period = draw(st.floats(0.05, 5.0))
    damping = draw(st.floats(0.0, 0.2))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    if kind == "custom":
        # uneven masses, story stiffnesses and heights
        m = rng.uniform(0.3e5, 3e5, n)
        ks = rng.uniform(0.3, 3.0, n) * 1e8
        K = np.diag(ks + np.append(ks[1:], 0.0)) - np.diag(ks[1:], 1) - np.diag(ks[1:], -1)
        h = np.cumsum(rng.uniform(2.5, 5.0, n))
        return rf.Building(m, K, h, damping).with_period(period)
    rho = draw(st.floats(0.01, 100.0)) if kind == "frame" else None
    b = rf.uniform_building(kind, n, period, damping=damping, beam_column_ratio=rho)
    if draw(st.booleans()):
        # the same stiffness with uneven floor masses (0.3–3 × the story mass)
        m = b.mass * rng.uniform(0.3, 3.0, n)
        b = rf.Building(m, b.stiffness, b.heights, damping, kind).with_period(period)
    return b


@st.composite
def systems(draw):
    b = draw(buildings())
    aspect = draw(st.floats(1.5, 30.0))
    if draw(st.booleans()):
        B = b.modes.effective_height[0] / aspect
        return rf.Foundation(b, B, draw(st.floats(0.0, 3.0)) * b.mass.mean())
    H = draw(st.floats(0.5, 5.0))
    cap = b.mass.mean() * draw(st.floats(0.2, 5.0))
    gamma = draw(st.floats(1.0, 30.0))              # γ = m_b / (N_c m_c)
    nc = draw(st.integers(1, 8))
    return rf.Podium(b, nc, H, H / aspect, cap / (nc * gamma), cap)


@st.composite
def records(draw, system):
    # amplitude relative to the uplift acceleration, so that rocking, overturning and
    # no uplift at all are all drawn
    s = system
    a_up = s.resisting_moment / s.excitation
    level = draw(st.floats(0.2, 6.0)) * a_up
    kind = draw(st.sampled_from(["sine", "ricker", "real"]))
    if kind == "real":
        rec = rf.get_record(draw(st.sampled_from(RECORDS)))
        n = int(draw(st.floats(3.0, 12.0)) / rec.dt)
        start = draw(st.integers(0, rec.npts - n - 1))
        a = rec.acceleration[start:start + n]
        return rf.Record(rec.time[:n], a * level / max(np.abs(a).max(), 1e-12))
    period = draw(st.floats(0.1, 3.0))
    dt = min(0.01, period / 20)
    if kind == "sine":
        return rf.sine_pulse(period, level, dt=dt, duration=4 * period + 2.0)
    return rf.ricker(period, level, dt=dt, duration=max(6 * period, 3.0))


SERIES = ("time", "theta", "theta_dot", "D", "story_displacements", "roof_displacement",
          "base_shear", "overturning_moment", "ground_acceleration")


def _simulate(*args, **kw):
    """rf.simulate, with an ill-conditioned eigenbasis (a documented NumericalWarning,
    also kept in Response.warnings) and lift-off (a LiftOffWarning, kept in
    Response.lifted_off) allowed; any other warning still fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumericalWarning)
        warnings.simplefilter("ignore", LiftOffWarning)
        return rf.simulate(*args, **kw)


def _check_run(s, rec, r):
    """The properties every run must have (under the rule it ran with: ``r.overturning``)."""
    bound = r.overturning_bound                  # θ_ov under "threshold", 3 θ_ov under "free-motion"
    assert bound == s.overturning_angle * (1.0 if r.overturning == "threshold" else 3.0)
    assert np.all(np.isfinite([r.theta_max, r.roof_displacement_max, r.base_shear_max]))
    times = np.array([e.time for e in r.events])
    assert np.all(np.isfinite(times)) and np.all(np.diff(times) >= 0.0)
    kinds = [e.kind for e in r.events]
    t_end = rec.time[-1] + r.tail_duration + rec.dt       # the record and the tail of zero input after it
    assert r.tail_duration == 0.0 or r.overturning == "free-motion"
    if r.overturned and r.overturning_decided_by != "free motion":
        # |θ| reached the bound: the last event, once, inside the record (and its tail)
        assert kinds[-1] == "overturn" and kinds.count("overturn") == 1
        assert r.overturning_time == r.events[-1].time
        assert rec.time[0] <= r.overturning_time <= t_end
        assert r.theta_max == pytest.approx(bound, rel=1e-12)
    elif r.overturned:
        # decided by the free motion at the end of the run: it diverges, nothing stopped it
        assert "overturn" not in kinds and r.overturning_time == r.record.time[-1]
    else:
        assert r.overturning_time is None and "overturn" not in kinds
        assert r.theta_max <= bound * (1 + 1e-12)
    if r.has_series:
        for name in SERIES:
            assert np.all(np.isfinite(getattr(r, name))), name
        samples = len(r.time) - len(r.events)
        if r.overturned:
            assert samples <= r.record.time.size
        else:
            # a finished response: every sample of the record (and its tail) was done
            assert samples == r.record.time.size
            assert np.abs(r.theta).max(initial=0.0) <= bound * (1 + 1e-12)
    if r.energy is not None:
        assert all(np.isfinite(v) for v in r.energy.values()), r.energy
        assert r.energy_balance_error < 1e-6, r.energy
    event(f"outcome: {'overturned' if r.overturned else 'rocked' if r.uplifts else 'no uplift'}")
    if r.warnings:
        event("ill-conditioned eigenbasis (NumericalWarning)")


def _events(r):
    return [(e.time, e.kind, e.pivot) for e in r.events]


def _label(s):
    event(f"{s.kind} / {s.building.kind}")


@given(data=st.data())
def test_every_run_is_finite_balanced_and_reproducible(data):
    s = data.draw(systems())
    rec = data.draw(records(s))
    _progress("full", s, rec)
    _label(s)
    n = s.building.stories
    # every system runs, modes without participation (Γ_n = 0) included
    first = _simulate(s, rec, model="full")
    _check_run(s, rec, first)

    # run twice: the same call on the same HybridSystem gives the same numbers, all of them
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumericalWarning)
        again = run_hybrid(first.hybrid, rec, model=first.model)
    assert again.summary() == first.summary()
    assert again.energy == first.energy
    assert _events(again) == _events(first)
    for name in SERIES:
        assert np.array_equal(getattr(again, name), getattr(first, name)), name

    # the surrogate with k = N is the full model (a HybridSystem of its own, no energy)
    sur = _simulate(s, rec, model="surrogate", modes=n, series=False, energy=False)
    assert (sur.theta_max, sur.roof_displacement_max, sur.base_shear_max, sur.overturned,
            sur.overturning_time, sur.uplifts, sur.impacts) == \
        (first.theta_max, first.roof_displacement_max, first.base_shear_max, first.overturned,
         first.overturning_time, first.uplifts, first.impacts)
    assert _events(sur) == _events(first)


@given(data=st.data())
def test_surrogate_runs_are_finite_and_balanced(data):
    s = data.draw(systems())
    rec = data.draw(records(s))
    _progress("surrogate", s, rec)
    _label(s)
    k = min(s.building.stories, data.draw(st.sampled_from([1, 1, 2, 3])))   # the 2DOF mostly
    r = _simulate(s, rec, model="surrogate", modes=k)
    _check_run(s, rec, r)
