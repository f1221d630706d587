"""Lift-off: the contact reactions a rocking phase implies (rockflex.model.contact,
docs/physics.md "Contact reactions"), tracked by the kernel at every sample and event.

Independent checks: θ̈ by finite differences of the exact θ̇ series (the method of
benchmarks/opensees.py's ``pivot_reaction``, which found the case of issue 12: a 3-story
building with h*/B = 2 under a near-field record × 2.5 reaching N ≈ −0.67 m_t g), and the
closed form of a rigid body's reaction at an impact: there θ = 0 and, with no ground
input, a foundation has I_θ θ̈ = −s M_r (N/(m_t g) = 1 − m_t B²/I_θ) and a rocking frame
θ̈ = −s p̂² α (N_cap/W = 1 − 2B p̂² α / g)."""
import contextlib
import io
import json
import warnings

import numpy as np
import pytest

import rockflex as rf
from rockflex.model.contact import contact_levers, lift_off_acceleration
from rockflex.simulate import LiftOffWarning

G = rf.G

ISSUE_SYSTEM = {"building": {"kind": "shear", "stories": 3, "period": 0.3, "story_height": 3.0,
                             "story_mass": 1.0e5, "damping": 0.05},
                "base": {"kind": "foundation", "aspect_ratio": 2.0, "mass": 1.0e5}}


def _quiet(*args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return rf.simulate(*args, **kw)


def _refined(rec, n=10):
    """The same ground motion (linear between samples) sampled n times as finely, so that
    finite differences of the response resolve θ̈."""
    t = np.linspace(rec.time[0], rec.time[-1], n * (rec.time.size - 1) + 1)
    return rf.Record(t, np.interp(t, rec.time, rec.acceleration), name=rec.name)


def _finite_difference_reaction(system, resp):
    """Least contact reaction from d(θ̇)/dt between consecutive instants of one rocking
    phase (midpoints), and the first midpoint at which it is negative."""
    t, thd, piv = resp.time, resp.theta_dot, resp.pivot
    dt = np.diff(t)
    same = (piv[1:] == piv[:-1]) & (piv[1:] != 0) & (dt > 1e-9)
    s_acc = np.diff(thd)[same] / dt[same] * piv[1:][same]
    lever = max(contact_levers(system).values())
    ratio = 1.0 + lever * s_acc / G
    tm = (0.5 * (t[1:] + t[:-1]))[same]
    neg = np.flatnonzero(ratio < 0)
    return ratio.min(), (tm[neg[0]] if neg.size else None)


def test_issue_example_lifts_off_near_minus_two_thirds():
    system = rf.system_from_dict(ISSUE_SYSTEM)
    rec = rf.get_record("NF24a")
    with pytest.warns(LiftOffWarning, match="lift-off"):
        resp = rf.simulate(system, rec, model="full", scale=2.5)
    assert resp.lifted_off and resp.lift_off_contact == "ground"
    assert resp.pivot_reaction_min == pytest.approx(-0.67, abs=0.01)
    # the kernel evaluates the reaction at the samples and events; on a 10× finer sampling
    # of the same (piecewise-linear) motion it agrees with finite differences of θ̇, and
    # the record's own samples see its minimum from above, within 1 %
    fine = _quiet(system, _refined(rec), model="full", scale=2.5, energy=False)
    fd_min, fd_time = _finite_difference_reaction(system, fine)
    assert fine.pivot_reaction_min == pytest.approx(fd_min, abs=2e-3)
    assert fine.pivot_reaction_min - 1e-9 <= resp.pivot_reaction_min <= fine.pivot_reaction_min + 0.01
    assert abs(resp.lift_off_time - fd_time) <= rec.dt
    # the series (the rocking phase's θ̇ row of A, in physical coordinates) and the kernel's
    # tracking (in the eigenbasis) are two computations of one number
    assert resp.pivot_reaction.min() == pytest.approx(resp.pivot_reaction_min, rel=1e-9, abs=1e-9)
    doc = resp.summary()
    assert doc["lifted_off"] is True and doc["lift_off_time"] == resp.lift_off_time
    assert any(v.startswith("lift-off") for v in doc["validity"])


def test_no_lift_off_below_the_level():
    system = rf.system_from_dict(ISSUE_SYSTEM)
    resp = _quiet(system, rf.get_record("NF24a"), model="full", scale=0.5)
    assert not resp.lifted_off and resp.lift_off_time is None and resp.pivot_reaction_min > 0
    assert not any(v.startswith("lift-off") for v in resp.validity)


def test_rigid_foundation_reaction_at_impact_is_closed_form():
    b = rf.uniform_building("shear", 3, 0.003, damping=0.2)
    f = rf.Foundation(b, 1.5, 1e5)
    amp = 1.5 * f.resisting_moment / f.excitation          # 1.5 × the uplift acceleration
    resp = _quiet(f, rf.sine_pulse(0.5, amp, dt=0.001, duration=3.0), model="full")
    t_imp = [e.time for e in resp.events if e.kind == "impact" and e.time > 0.5]
    assert t_imp
    idx = [int(np.flatnonzero((resp.time == t) & (resp.pivot != 0))[0]) for t in t_imp]
    expected = 1.0 - f.total_mass * f.half_width**2 / f.inertia
    np.testing.assert_allclose(resp.pivot_reaction[idx], expected, rtol=1e-4)


def test_rocking_frame_cap_reaction_at_impact_is_closed_form():
    b = rf.uniform_building("shear", 3, 0.003, damping=0.2)
    pod = rf.Podium(b, 4, 1.5, 0.15, 2e3, 1e5)
    amp = 2.0 * G * pod.column_half_width / pod.column_half_height
    resp = _quiet(pod, rf.sine_pulse(0.5, amp, dt=0.001, duration=3.0), model="full", overturning="threshold")
    t_imp = [e.time for e in resp.events if e.kind == "impact" and e.time > 0.5][:5]
    assert t_imp
    idx = [int(np.flatnonzero((resp.time == t) & (resp.pivot != 0))[0]) for t in t_imp]
    expected = 1.0 - 2.0 * pod.column_half_width * (-pod.p2) * pod.overturning_angle / G
    np.testing.assert_allclose(resp.pivot_reaction[idx], expected, rtol=1e-4)
    # the columns under the cap lift off first: they carry the mass that rises twice as fast
    levers = contact_levers(pod)
    assert levers["cap"] > levers["ground"] > pod.column_half_width
    assert lift_off_acceleration(pod) == pytest.approx(-G / levers["cap"])


def test_podium_lift_off_against_finite_differences():
    pod = rf.load_system("section4-podium")
    rec = rf.get_record("NF24a")
    resp = _quiet(pod, rec, model="full", scale=2.5)
    fine = _quiet(pod, _refined(rec), model="full", scale=2.5, energy=False)
    fd_min, fd_time = _finite_difference_reaction(pod, fine)
    assert fine.pivot_reaction_min == pytest.approx(fd_min, abs=2e-3)
    assert fine.pivot_reaction_min - 1e-9 <= resp.pivot_reaction_min <= fine.pivot_reaction_min + 0.02
    assert resp.lifted_off == (fd_time is not None)
    if resp.lifted_off:
        assert resp.lift_off_contact == "cap" and abs(resp.lift_off_time - fd_time) <= rec.dt


def test_cli_json_csv_and_validity(tmp_path):
    from rockflex.cli import main
    (tmp_path / "s.json").write_text(json.dumps(ISSUE_SYSTEM))
    base = ["simulate", str(tmp_path / "s.json"), "--record", "NF24a", "--scale", "2.5", "--model", "full"]
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(base + ["--json", "--out", str(tmp_path / "s.csv")]) == 0
    doc = json.loads(buf.getvalue())
    assert doc["lifted_off"] is True and doc["pivot_reaction_min"] < 0 and doc["lift_off_time"] > 0
    lines = (tmp_path / "s.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert "pivot_reaction" in header and "lifted_off=1" in lines[-1]
    data = np.loadtxt(tmp_path / "s.csv", delimiter=",", skiprows=1)
    assert data[:, header.index("pivot_reaction")].min() == pytest.approx(doc["pivot_reaction_min"], abs=1e-9)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(base) == 0
    assert "outside the model's validity domain (docs/physics.md): lift-off" in buf.getvalue()


def test_sweep_and_fragility_flag_lifted_off_runs():
    from rockflex.studies.collapse import collapse_scale
    spec = {"system": ISSUE_SYSTEM, "records": {"names": ["NF24a", "El Centro"], "scale": 2.5},
            "model": {"kind": "full"}}
    ds = rf.run_sweep(spec, workers=1)
    for name in ("NF24a", "El Centro"):
        one = _quiet(rf.system_from_dict(ISSUE_SYSTEM), rf.get_record(name), model="full", scale=2.5,
                     series=False, energy=False)
        point = ds.sel(record=name)
        assert bool(point["lifted_off"]) == one.lifted_off
        assert float(point["pivot_reaction_min"]) == one.pivot_reaction_min
    assert float(rf.summarize(ds)["lifted_off_fraction"]) == ds["lifted_off"].mean()
    res = collapse_scale(rf.system_from_dict(ISSUE_SYSTEM), rf.get_record("NF24a"), model="surrogate")
    hit = _quiet(rf.system_from_dict(ISSUE_SYSTEM), rf.get_record("NF24a"), scale=res.scale,
                 series=False, energy=False)
    assert hit.overturned and res.lifted_off == hit.lifted_off
