"""Overturning as the linear theory decides it (``overturning="free-motion"``, the default)
against Zhang & Makris (2001), "Rocking response of free-standing blocks under cycloidal
pulses", J. Eng. Mech. 127(5): their closed-form boundary of overturning without impact
(eq. 47, tests/zhang_makris.py) and an independent integration of their linearized block
equations (tests/zhang_makris.py, solve_ivp, nothing of rockflex), for one-sine (type-a)
and one-cosine (type-b) pulses. The rockflex system is a near-rigid podium, which rocks as
their block (tests/test_engine.py)."""
import importlib
import json
import math

import numpy as np
import pytest

import rockflex as rf
from rockflex.errors import InputError
from rockflex.model import overturning as ov
from zhang_makris import G, overturning_without_impact_amplitude, rock


def _block():
    b = rf.uniform_building("shear", 3, 0.003, damping=0.2)
    return rf.Podium(b, 4, 1.5, 0.15, 2e3, 1e5)


POD = _block()
P, ALPHA, R = math.sqrt(-POD.p2), POD.overturning_angle, POD.restitution
GRID = np.arange(1.0, 14.01, 0.25)          # a_p / (g α)


def _pulse(kind, ratio, amplitude_ratio):
    """One pulse of ω_p = ratio·p and peak ``amplitude_ratio``·g α, then two periods of rest."""
    tp = 2 * math.pi / (ratio * P)
    return rf.cycloidal_pulse(tp, amplitude_ratio * G * ALPHA, kind=kind, dt=tp / 200, duration=3 * tp)


def _run(kind, ratio, amplitude_ratio, rule="free-motion", **kw):
    return rf.simulate(POD, _pulse(kind, ratio, amplitude_ratio), model="full", overturning=rule,
                       series=kw.pop("series", False), energy=kw.pop("energy", False), **kw)


def _reference(kind, ratio, amplitude_ratio):
    rec = _pulse(kind, ratio, amplitude_ratio)
    return rock(P, ALPHA, R, rec.time, rec.acceleration)


def _first_overturning(kind, ratio, rule="free-motion", rtol=1e-4):
    """The least a_p/(gα) that overturns: the first grid point that does, then bisection."""
    over = [_run(kind, ratio, a, rule).overturned for a in GRID]
    i = over.index(True)
    lo, hi = GRID[i - 1], GRID[i]
    while hi / lo - 1 > rtol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if _run(kind, ratio, mid, rule).overturned else (mid, hi)
    return hi, over


@pytest.mark.parametrize("ratio", [1.5, 3.0])
def test_eq47_boundary_of_overturning_without_impact(ratio):
    """Just above eq. 47 the block overturns before any impact; just below it does not
    overturn without an impact (it may still overturn after one)."""
    a47 = overturning_without_impact_amplitude(ratio)
    above = _run("type-a", ratio, 1.002 * a47)
    assert above.overturned and above.impacts == 0
    below = _run("type-a", ratio, 0.998 * a47)
    assert not (below.overturned and below.impacts == 0)


@pytest.mark.parametrize("kind, ratio", [("type-a", 2.0), ("type-b", 2.0), ("type-a", 6.0)])
def test_minimum_overturning_amplitude_agrees_with_the_independent_block(kind, ratio):
    a_min, _ = _first_overturning(kind, ratio)
    assert not _reference(kind, ratio, 0.995 * a_min)[0]
    assert _reference(kind, ratio, 1.005 * a_min)[0]
    if kind == "type-a" and _run(kind, ratio, 1.001 * a_min).impacts == 0:
        # the least overturning amplitude is one without impact: eq. 47 itself
        assert a_min == pytest.approx(overturning_without_impact_amplitude(ratio), rel=1e-3)


@pytest.mark.parametrize("kind, ratio", [("type-a", 6.0), ("type-b", 2.0)])
def test_safe_band_above_the_first_overturning_amplitude(kind, ratio):
    """Amplitudes above the least overturning one at which the block survives (their
    "safe" regions); the threshold rule calls them overturned. Survivors pass θ_ov."""
    over = [_run(kind, ratio, a).overturned for a in GRID]
    first = over.index(True)
    safe = [a for a, o in zip(GRID[first:], over[first:]) if not o]
    assert safe, "no safe band found"
    for a in safe[:2]:
        assert not _reference(kind, ratio, a)[0]
        survivor = _run(kind, ratio, a)
        assert survivor.theta_max > ALPHA
        threshold = _run(kind, ratio, a, "threshold")
        assert threshold.overturned and threshold.theta_max == pytest.approx(ALPHA, rel=1e-12)


def test_threshold_rule_stops_at_the_first_crossing_of_theta_ov():
    """Today's rule: the run ends where the free-motion run first reaches |θ| = θ_ov, with
    the same events before it."""
    a = 9.25
    free = _run("type-a", 6.0, a, series=True, energy=True)
    thr = _run("type-a", 6.0, a, "threshold", series=True, energy=True)
    assert thr.overturned and thr.overturning_decided_by == "threshold" and thr.tail_duration == 0.0
    assert thr.events[-1].kind == "overturn"
    i = int(np.flatnonzero(np.abs(free.theta) >= ALPHA)[0])
    assert free.time[i - 1] < thr.overturning_time <= free.time[i]
    before = [(e.time, e.kind, e.pivot) for e in free.events if e.time < thr.overturning_time]
    assert before == [(e.time, e.kind, e.pivot) for e in thr.events[:-1]]
    assert thr.energy_balance_error < 1e-6 and free.energy_balance_error < 1e-6


def test_bound_and_free_motion_decision():
    """Past the bound 3θ_ov the run stops ("bound"); a run that ends diverging is decided
    by its unstable coordinate ("free motion") without running on."""
    big = _run("type-a", 2.0, 12.0, series=True)
    assert big.overturned and big.overturning_decided_by == "bound"
    assert big.theta_max == pytest.approx(ov.BOUND_FACTOR * ALPHA, rel=1e-12)
    assert big.events[-1].kind == "overturn" and big.time[-1] == pytest.approx(big.overturning_time)
    early = _run("type-a", 6.0, 4.0, series=True)
    assert early.overturned and early.overturning_decided_by == "free motion"
    # continued in zero input, the same run does reach the bound
    rec = _pulse("type-a", 6.0, 4.0)
    long = rf.Record(np.concatenate([rec.time, rec.time[-1] + rec.dt * np.arange(1, 20001)]),
                     np.concatenate([rec.acceleration, np.zeros(20000)]))
    on = rf.simulate(POD, long, model="full", series=False, energy=False)
    assert on.overturning_decided_by == "bound" and on.overturning_time > early.overturning_time


def test_rule_is_named_in_every_output(tmp_path):
    r = _run("type-a", 6.0, 9.25)
    doc = r.summary()
    assert doc["overturning"] == "free-motion" and doc["overturned"] is False
    assert doc["overturning_bound"] == pytest.approx(3 * ALPHA)
    assert _run("type-a", 6.0, 9.25, "threshold").summary()["overturning"] == "threshold"
    with pytest.raises(InputError, match="overturning"):
        _run("type-a", 6.0, 2.0, "first-crossing")
    from rockflex.cli import main
    from rockflex.io.output import write_series
    write_series(_run("type-a", 6.0, 9.25, series=True), tmp_path / "s.csv")
    assert (tmp_path / "s.csv").read_text().splitlines()[-1].startswith("# overturning=free-motion")
    rec = _pulse("type-a", 6.0, 9.25)
    np.savetxt(tmp_path / "pulse.txt", np.column_stack([rec.time, rec.acceleration / G]))
    (tmp_path / "pod.json").write_text(json.dumps(rf.system_to_dict(POD)))
    import contextlib
    import io
    for rule, code in (("threshold", 0), ("free-motion", 0), ("sometimes", 2)):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
            got = main(["simulate", str(tmp_path / "pod.json"), "--record", str(tmp_path / "pulse.txt"),
                        "--model", "full", "--json", "--overturning", rule])
        assert got == code
        if code == 0:
            out = json.loads(buf.getvalue())
            assert out["overturning"] == rule and out["overturned"] is (rule == "threshold")


def test_spec_carries_the_rule():
    from rockflex.studies.plan import make_plan
    from rockflex.studies.spec import spec_from_dict
    base = {"system": "section4-podium", "records": {"names": ["El Centro"]}}
    default = spec_from_dict(base)
    thr = spec_from_dict(dict(base, model={"kind": "surrogate", "overturning": "threshold"}))
    assert default.overturning == "free-motion" and thr.overturning == "threshold"
    assert make_plan(thr, "response").overturning == "threshold"
    assert make_plan(thr, "response").sweep_id != make_plan(default, "response").sweep_id
    with pytest.raises(InputError, match="model.overturning"):
        spec_from_dict(dict(base, model={"kind": "full", "overturning": "never"}))


def test_surely_safe_implies_the_free_motion_verdict_safe():
    """overturning.surely_safe (a sweep's test of many end states at once) may only say
    True where free_motion says SAFE; over the states of runs that rest, rock and
    overturn on both bases it must also say True for most of the SAFE ones."""
    import warnings
    warnings.simplefilter("ignore")
    agree = total = 0
    for name in ("section3-foundation", "section3-podium"):
        hs = rf.HybridSystem(rf.system_from_dict(rf.preset(name)), 1)
        states = []
        pulses = (rf.sine_pulse(0.5, 2.0, dt=0.01, duration=2.0), rf.ricker(0.8, 3.0, dt=0.01, duration=3.0))
        for scale in (0.2, 1.0, 2.5, 6.0, 15.0):
            for rec in pulses:
                r = rf.simulate(hs.system, rec, scale=scale, overturning="threshold", energy=False)
                states.extend(r._states[1][::7])                  # the state x at samples and events
        states = np.array(states)
        sure = ov.surely_safe(hs, states)
        exact = np.array([ov.free_motion(hs, x)[0] == ov.SAFE for x in states])
        assert (states[:, 0] == 0.0).any() and (states[:, 0] != 0.0).any()
        assert not (sure & ~exact).any()
        agree += int((sure & exact).sum())
        total += int(exact.sum())
    assert total > 0 and agree >= 0.8 * total



@pytest.mark.parametrize("kind, ratio, amplitude", [("type-b", 2.0, 5.0), ("type-a", 6.0, 2.0)])
def test_tail_written_into_the_run_series_as_joined_by_copies(monkeypatch, kind, ratio, amplitude):
    """A kept series has room for the first tail of zero input, whose run writes its states
    in place (one tail: the run's own array is the series, nothing copied); longer tails are
    joined on by copies. The series, events and work are those of every piece joined by
    copies (the run given no room), to the bit."""
    sim = importlib.import_module("rockflex.simulate")       # the module (rf.simulate is the function)
    integrate, made = sim._integrate, []

    def recorded(*a, **k):
        made.append(integrate(*a, **k))
        return made[-1]

    monkeypatch.setattr(sim, "_integrate", recorded)
    kept = _run(kind, ratio, amplitude, series=True, energy=True)
    first_tail = ov.first_tail(sim.model_system(POD, "full"))
    assert kept.tail_duration > 0
    assert (kept._series[0] is made[0][1].series) == (kept.tail_duration == first_tail)
    monkeypatch.setattr(sim, "_integrate", lambda *a, spare=0, **k: integrate(*a, spare=0, **k))
    copied = _run(kind, ratio, amplitude, series=True, energy=True)
    assert copied.tail_duration == kept.tail_duration
    for name in ("time", "theta", "theta_dot", "q", "pivot"):
        assert np.array_equal(getattr(kept, name), getattr(copied, name)), name
    assert [(e.time, e.kind, e.pivot) for e in kept.events] == [(e.time, e.kind, e.pivot)
                                                                for e in copied.events]
    assert kept.energy == copied.energy
