"""The 2DOF with a mode-acceleration recovery (model="surrogate-ma", rockflex.model.residual):
its energy balance, an independent integration of its equations with the recovery rebuilt
from the static flexibility k_s⁻¹, and the limits it must reach (k = N is the full model; a
quasi-static load at rest is recovered exactly, as the mode-acceleration method promises:
Craig & Kurdila, Fundamentals of Structural Dynamics, 2nd ed., §14.6)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import rockflex as rf
from rockflex.constants import G
from rockflex.model.residual import ModeAccelerationSystem

BUILDING = {"kind": "shear", "stories": 6, "period": 0.6, "story_height": 3.0, "story_mass": 1.0e5,
            "damping": 0.05}


def _foundation(**kw):
    return rf.system_from_dict({"building": {**BUILDING, **kw},
                                "base": {"kind": "foundation", "aspect_ratio": 5.0}})


def _podium():
    return rf.system_from_dict({"building": BUILDING, "base": {"kind": "podium", "column_half_height": 1.5,
                                                               "aspect_ratio": 5.0, "gamma": 10.0}})


def _pulse(amplitude_g, period=1.0, dt=0.005, tail=3.0):
    """A one-sine pulse of ground acceleration [m/s²], then zero."""
    t = np.arange(0.0, period + tail, dt)
    a = np.where(t < period, amplitude_g * G * np.sin(2 * np.pi * t / period), 0.0)
    return rf.Record(t, a, name="one-sine")


@pytest.mark.parametrize("make, amp", [(_foundation, 0.5), (_foundation, 0.3), (_podium, 0.15)])
def test_energy_balance_holds(make, amp):
    r = rf.simulate(make(), _pulse(amp), model="surrogate-ma")
    assert r.uplifts >= 1 and not r.overturned
    assert r.energy_balance_error < 1e-9


def test_recovery_changes_the_peaks_not_the_dynamics():
    s, rec = _foundation(), _pulse(0.5)
    plain = rf.simulate(s, rec, model="surrogate")
    ma = rf.simulate(s, rec, model="surrogate-ma")
    assert ma.theta_max == plain.theta_max and ma.uplifts == plain.uplifts
    assert abs(ma.roof_displacement_max / plain.roof_displacement_max - 1) > 1e-3
    # the peak without the series is the one with it
    lean = rf.simulate(s, rec, model="surrogate-ma", series=False, energy=False)
    assert not lean.has_series
    assert lean.roof_displacement_max == ma.roof_displacement_max
    assert lean.base_shear_max == ma.base_shear_max


def _reference_2dof(s, rec):
    """The foundation 2DOF (Eq 12 with k = 1, in q = Γ₁D₁ with a unit-modal-mass φ₁) integrated
    by solve_ivp (DOP853) with events: uplift |M_o| > M_r (Eq 15), impact θ = 0 with VVEL (Eq 18,
    then the uplift condition checked again at once, DESIGN.md §1 note 9). The roof displacement
    adds the truncated modes' quasi-static part rebuilt from the static flexibility: the load
    f = −m(ι ü_g + ι_h θ̈) deflects the building by k_s⁻¹ f, of which φ₁ φ₁ᵀ f / ω₁² is the
    first mode's. Returns θ_max and u_max over the samples and the events."""
    b = s.building
    m, ks, h = b.mass, b.stiffness, b.heights
    md = b.modes
    phi, w, z = md.shapes[:, 0], md.frequencies[0], b.damping
    c, L = phi @ (m * h), phi @ m
    inertia, k_theta, m_r, e_theta = s.inertia, s.rocking_stiffness, s.resisting_moment, s.excitation
    M = np.array([[inertia, c], [c, 1.0]])
    Minv = np.linalg.inv(M)
    flex = np.linalg.inv(ks)
    t, a = rec.time, rec.acceleration

    def ag(tt, i):
        return a[i] + (a[i + 1] - a[i]) * (tt - t[i]) / (t[i + 1] - t[i])

    def rock_acc(y, u, sgn):                       # [θ̈, q̈] while rocking
        force = -np.array([e_theta, L]) * u - np.array([-k_theta * y[0] + sgn * m_r, w * w * y[1]]) \
            - np.array([0.0, 2 * z * w * y[3]])
        return Minv @ force

    def roof(y, u, sgn):
        thdd = rock_acc(y, u, sgn)[0] if sgn else 0.0
        f = -m * (u + h * thdd)
        resid = flex @ f - phi * (phi @ f) / w**2
        return phi[-1] * y[1] + resid[-1]

    def mo(y, u):                                  # Eq 15 with the rest phase's q̈
        qdd = -2 * z * w * y[3] - w * w * y[1] - L * u
        return e_theta * u + c * qdd

    y = np.zeros(4)                                # θ, q, θ̇, q̇
    sgn = 0.0
    th_max = u_max = 0.0
    for i in range(t.size - 1):
        t0 = t[i]
        while True:
            if sgn == 0.0:
                def rhs(tt, yy, i=i):
                    return [0.0, yy[3], 0.0, -2 * z * w * yy[3] - w * w * yy[1] - L * ag(tt, i)]
                ev = [lambda tt, yy, i=i: mo(yy, ag(tt, i)) - m_r,
                      lambda tt, yy, i=i: -mo(yy, ag(tt, i)) - m_r]
            else:
                def rhs(tt, yy, s_=sgn, i=i):
                    acc = rock_acc(yy, ag(tt, i), s_)
                    return [yy[2], yy[3], acc[0], acc[1]]
                ev = [lambda tt, yy, s_=sgn: -s_ * yy[0]]
            for e in ev:
                e.terminal, e.direction = True, 1
            sol = solve_ivp(rhs, (t0, t[i + 1]), y, method="DOP853", rtol=1e-11, atol=1e-14, events=ev)
            y = sol.y[:, -1].copy()
            if sol.status != 1:
                break
            t0 = sol.t[-1]
            k_ev = next(j for j, te in enumerate(sol.t_events) if te.size)
            u_now = ag(t0, i)
            th_max, u_max = max(th_max, abs(y[0])), max(u_max, abs(roof(y, u_now, sgn)))
            if sgn == 0.0:                         # uplift: M_o > M_r starts the left pivot
                sgn = -1.0 if k_ev == 0 else 1.0
                y[0] = y[2] = 0.0
            else:                                  # impact: VVEL, rest, and maybe lift off at once
                y[3] += c * y[2]
                y[0] = y[2] = 0.0
                sgn = 0.0
                if abs(mo(y, u_now)) > m_r:
                    sgn = -float(np.sign(mo(y, u_now)))
        th_max, u_max = max(th_max, abs(y[0])), max(u_max, abs(roof(y, a[i + 1], sgn)))
    return th_max, u_max


def test_engine_agrees_with_an_independent_integration():
    s, rec = _foundation(), _pulse(0.4, dt=0.01, tail=1.5)
    r = rf.simulate(s, rec, model="surrogate-ma", overturning="threshold")
    assert r.uplifts >= 1 and r.impacts >= 1
    th, u = _reference_2dof(s, rec)
    assert r.theta_max == pytest.approx(th, rel=1e-6)
    assert r.roof_displacement_max == pytest.approx(u, rel=1e-6)


@pytest.mark.parametrize("make", [_foundation, _podium])
def test_all_modes_kept_is_the_full_model(make):
    s = make()
    rec = _pulse(0.5 if make is _foundation else 0.15)
    n = s.building.stories
    hs = ModeAccelerationSystem(s, n)
    assert np.abs(hs.recovery_rows).max() == 0 and np.abs(hs.recovery_ground).max() == 0
    ma = rf.simulate(s, rec, model="surrogate-ma", modes=n)
    full = rf.simulate(s, rec, model="full")
    assert ma.theta_max == full.theta_max
    assert ma.roof_displacement_max == pytest.approx(full.roof_displacement_max, rel=1e-12)
    assert ma.base_shear_max == pytest.approx(full.base_shear_max, rel=1e-12)


def test_a_quasi_static_load_at_rest_is_recovered_exactly():
    """A slow ramp of ground acceleration that never uplifts: the full model's deflection is
    static, k_s⁻¹ m ι ü_g; the 2DOF misses the truncated modes' share of it (about 4 % of the
    roof displacement here), the recovery restores it."""
    s = _foundation()
    t = np.arange(0.0, 40.0, 0.01)
    rec = rf.Record(t, 0.05 * G * 0.5 * (1 - np.cos(np.pi * np.minimum(t / 30.0, 1.0))), name="ramp")
    full = rf.simulate(s, rec, model="full")
    plain = rf.simulate(s, rec, model="surrogate")
    ma = rf.simulate(s, rec, model="surrogate-ma")
    assert full.uplifts == 0
    static = np.linalg.solve(s.building.stiffness, s.building.mass * rec.acceleration[-1])[-1]
    assert full.roof_displacement_max == pytest.approx(abs(static), rel=2e-3)
    assert abs(plain.roof_displacement_max / full.roof_displacement_max - 1) > 0.02
    assert ma.roof_displacement_max == pytest.approx(full.roof_displacement_max, rel=2e-3)
    assert ma.base_shear_max == pytest.approx(full.base_shear_max, rel=2e-3)
    assert abs(plain.base_shear_max / full.base_shear_max - 1) > 0.05


def test_unknown_model_names_the_choices():
    with pytest.raises(rf.InputError, match="surrogate-ma"):
        rf.simulate(_foundation(), _pulse(0.1), model="surrogate-ritz")


def test_sweeps_and_the_command_line_run_it_as_simulate_does():
    """model="surrogate-ma" in a sweep specification and on the command line: a sweep's
    batched peaks are the single runs' (bit for bit), and they differ from the paper's 2DOF
    in the displacement (the recovery is there) but not in θ (the dynamics are the same)."""
    import json
    import subprocess
    import sys

    from rockflex.studies import sweep as sw
    recs = [_pulse(0.5), _pulse(0.35, period=0.6)]
    system = {"building": BUILDING, "base": {"kind": "foundation", "aspect_ratio": 5.0}}
    ds = {kind: sw.run_sweep(system=system, sweep={"scale": [0.8, 1.0]}, records=recs, workers=1,
                             model={"kind": kind, "modes": 1})
          for kind in ("surrogate-ma", "surrogate")}
    for i, rec in enumerate(recs):
        for j, scale in enumerate((0.8, 1.0)):
            one = rf.simulate(_foundation(), rec, model="surrogate-ma", scale=scale, series=False,
                              energy=False)
            cell = ds["surrogate-ma"].isel(scale=j, record=i)
            assert float(cell["roof_displacement_max"]) == one.roof_displacement_max
            assert float(cell["base_shear_max"]) == one.base_shear_max
            plain = ds["surrogate"].isel(scale=j, record=i)
            assert float(cell["theta_max"]) == float(plain["theta_max"])
            if one.theta_max > 0.0:
                assert float(cell["roof_displacement_max"]) != float(plain["roof_displacement_max"])
    out = subprocess.run([sys.executable, "-m", "rockflex", "simulate", "section4-foundation", "--record",
                          "Northridge", "--model", "surrogate-ma", "--json"], capture_output=True, text=True,
                         check=True)
    doc = json.loads(out.stdout)
    one = rf.simulate(rf.load_system("section4-foundation"), rf.get_record("Northridge"),
                      model="surrogate-ma")
    assert doc["model"] == "surrogate-ma" and doc["roof_displacement_max"] == one.roof_displacement_max
