"""Hard cases (issue: robustness): grazing uplift, impact then uplift on the other side,
long zero tails, extreme time steps, very long records, a superstructure too flexible to
rock."""
import numpy as np
import pytest

import rockflex as rf


def one_story_foundation(T=0.05, aspect=4.0):
    b = rf.Building([1e5], [[1.0]], [3.0], damping=0.05).with_period(T)
    return rf.Foundation(b, 3.0 / aspect, 0.0)


def quasi_static_pulse(peak, rise=2.0, dt=0.002):
    t = np.arange(0.0, 2 * rise + 2.0 + dt / 2, dt)
    a = np.interp(t, [0.0, rise, 2 * rise, t[-1]], [0.0, peak, 0.0, 0.0])
    return rf.Record(t, a)


@pytest.mark.parametrize("factor, lifts", [(1 - 1e-4, False), (1 + 1e-4, True)])
def test_grazing_uplift(factor, lifts):
    """|M_o| peaking just below or just above M_r: no spurious rocking, and a run that ends."""
    f = one_story_foundation()
    a_up = f.resisting_moment / f.excitation          # quasi-static uplift acceleration
    probe = quasi_static_pulse(0.5 * a_up)
    weak = rf.simulate(f, probe, model="full")        # linear: M_o scales with the record
    assert weak.uplifts == 0
    peak = np.abs(weak.overturning_moment).max()
    r = rf.simulate(f, probe, model="full", scale=factor * f.resisting_moment / peak)
    assert (r.uplifts > 0) == lifts
    assert np.isfinite(r.theta_max) and r.energy_balance_error < 1e-6
    if lifts:
        assert r.theta_max < 1e-3 * f.overturning_angle    # a tiny excursion, not a runaway
        assert r.impacts >= 1


def test_impact_then_uplift_on_the_other_side():
    """DESIGN.md §1 note 13: a stiff building gives the momentum kept by VVEL back as base
    moment and lifts at once on the other side."""
    b = rf.uniform_building("shear", 3, 0.02, damping=0.02)
    f = rf.Foundation(b, b.modes.effective_height[0] / 4.0, 5e4)
    rec = rf.sine_pulse(0.6, 2.0 * f.resisting_moment / f.excitation, dt=0.002)
    r = rf.simulate(f, rec, model="full")
    pairs = [(a, b_) for a, b_ in zip(r.events, r.events[1:]) if a.kind == "impact" and b_.kind == "uplift"]
    assert pairs, [e.kind for e in r.events]
    for imp, up in pairs:
        assert up.time == imp.time
        assert up.pivot == -imp.pivot
    assert r.energy_balance_error < 1e-6


def test_long_zero_tail_ends_at_rest():
    s = rf.load_system("section4-foundation")
    rec = rf.get_record("Northridge")
    t = np.concatenate([rec.time, rec.time[-1] + np.arange(1, 3001) * rec.dt])
    a = np.concatenate([rec.acceleration, np.zeros(3000)])
    r = rf.simulate(s, rf.Record(t, a), model="full")
    assert r.pivot[-1] == 0 and np.all(np.isfinite(r.theta))
    # the damped building has almost stopped 60 s after the record
    assert abs(r.roof_displacement[-1]) < 1e-3 * r.roof_displacement_max
    assert r.energy_balance_error < 1e-6


@pytest.mark.parametrize("dt", [1e-4, 1e-3, 0.01, 0.05])
def test_time_steps_from_1e4_to_005(dt):
    pod = rf.load_system("section4-podium")
    rec = rf.sine_pulse(1.0, 2.5 * pod.resisting_moment / pod.excitation, dt=dt, duration=6.0)
    r = rf.simulate(pod, rec, model="surrogate", series=False)
    assert r.uplifts >= 1 and np.isfinite(r.theta_max)
    assert r.energy_balance_error < 1e-6


def test_sampling_converges():
    """The piecewise-linear record converges with dt, and so does the response."""
    pod = rf.load_system("section4-podium")
    peaks = []
    for dt in (0.004, 0.002, 0.001):
        rec = rf.sine_pulse(1.0, 2.5 * pod.resisting_moment / pod.excitation, dt=dt, duration=6.0)
        peaks.append(rf.simulate(pod, rec, model="surrogate", series=False).theta_max)
    assert abs(peaks[2] - peaks[1]) < abs(peaks[1] - peaks[0])
    assert peaks[2] == pytest.approx(peaks[1], rel=1e-3)


def test_a_million_samples_with_peaks_only():
    s = rf.load_system("section4-foundation")
    el = rf.get_record("El Centro")
    reps = 1_000_000 // el.npts + 1
    rec = rf.Record(np.arange(el.npts * reps) * el.dt, np.tile(el.acceleration, reps))
    assert rec.npts >= 1_000_000
    r = rf.simulate(s, rec, model="surrogate", series=False, energy=False)
    assert r.uplifts > 10 and np.isfinite(r.theta_max)
    with pytest.raises(rf.InputError, match="series"):
        _ = r.theta


def test_superstructure_too_flexible_to_rock():
    """A very flexible building filters the motion: M_o never reaches M_r."""
    b = rf.uniform_building("shear", 10, 5.0)
    f = rf.Foundation(b, b.modes.effective_height[0] / 3.0, 1e5)
    r = rf.simulate(f, rf.get_record("El Centro"), model="full")
    assert r.uplifts == 0 and r.theta_max == 0.0
    rigid = rf.Foundation(rf.uniform_building("shear", 10, 0.05), f.half_width, 1e5)
    assert rf.simulate(rigid, rf.get_record("El Centro"), model="full", series=False).uplifts > 0


@pytest.mark.parametrize("model", ["surrogate", "full"])
def test_a_decay_into_a_long_zero_tail_ends_exactly_at_zero(model):
    """A stiff building on slender podium columns (r = 0.9992): a Zeno sequence of
    thousands of impacts, then free vibration that decays for minutes of zero record.
    The state must reach exactly zero rather than linger in subnormal numbers (which
    round to themselves under the decay and make every later step ~100× slower)."""
    b = rf.uniform_building("shear", 3, 0.02)
    pod = rf.Podium(b, 4, 1.0, 0.02, b.mass.mean() / 40, b.mass.mean())
    assert pod.restitution > 0.999
    a_up = pod.resisting_moment / pod.excitation
    pulse = rf.sine_pulse(0.3, 1.2 * a_up, dt=0.01, duration=1.0)
    t = np.arange(0.0, 240.0, 0.01)
    rec = rf.Record(t, np.interp(t, pulse.time, pulse.acceleration, right=0.0))
    r = rf.simulate(pod, rec, model=model)
    kinds = [e.kind for e in r.events]
    assert r.impacts > 3000 and kinds[-1] == "rest" and not r.overturned
    assert r.energy_balance_error < 1e-6
    assert np.all(r.q[-1] == 0.0) and r.theta[-1] == 0.0 and r.roof_displacement[-1] == 0.0
