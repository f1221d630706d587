"""The event-driven integrator: closed-form limits, energy, resets, determinism."""
import numpy as np
import pytest
from scipy import signal
from scipy.integrate import solve_ivp

import rockflex as rf
from conftest import nonuniform_custom
from rockflex.constants import G


def stiff_foundation(T1=0.004, aspect=4.0):
    b = rf.uniform_building("shear", 4, T1, damping=0.02)
    return rf.Foundation(b, b.modes.effective_height[0] / aspect, 5e4)


def test_stiff_building_rocks_as_the_linearized_rigid_block_until_first_impact():
    """DESIGN.md §1 note 13: I θ̈ = L0 g θ ∓ M_r − L0 ü_g up to the first impact."""
    f = stiff_foundation()
    amp = 1.6 * G * f.resisting_moment / (f.L0 * G)          # 1.6 × the uplift acceleration
    rec = rf.sine_pulse(0.8, amp, dt=0.002)
    resp = rf.simulate(f, rec, model="full")
    assert resp.uplifts >= 1 and resp.impacts >= 1
    up = next(e for e in resp.events if e.kind == "uplift")
    imp = next(e for e in resp.events if e.kind == "impact")
    # rigid block: uplift when |L0 ü_g| = M_r, i.e. ü_g = M_r / L0 (first quarter of the sine)
    t_up = np.arcsin(f.resisting_moment / f.L0 / amp) * 0.8 / (2 * np.pi)
    assert up.time == pytest.approx(t_up, abs=2e-4)
    assert up.pivot == -1                                    # ü_g > 0 ⇒ M_o > 0 ⇒ left pivot

    def block(t, x):
        ag = np.interp(t, rec.time, rec.acceleration)
        return [x[1], (f.L0 * G * x[0] + f.resisting_moment - f.L0 * ag) / f.inertia]

    sel = (resp.time > up.time) & (resp.time < imp.time - 1e-9)
    sol = solve_ivp(block, (up.time, imp.time), [0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-14,
                    dense_output=True)
    theta_block = sol.sol(resp.time[sel])[0]
    err = np.abs(resp.theta[sel] - theta_block).max() / np.abs(theta_block).max()
    assert err < 2e-3
    assert np.abs(resp.theta[sel]).max() == pytest.approx(np.abs(theta_block).max(), rel=2e-3)


def test_vvel_impact_conserves_horizontal_kinetic_energy():
    """Eq 4 = Eq 5 at every VVEL impact, in physical coordinates."""
    b = nonuniform_custom(6, seed=2)
    f = rf.Foundation(b, 2.0, 5e4)
    rec = rf.ricker(0.6, 6.0, dt=0.005)
    resp = rf.simulate(f, rec, model="full")
    assert resp.impacts >= 2
    ev_x = resp.event_states
    psi = b.modes.modal_vectors
    k = resp.modes
    lever = f.modal_lever
    n_checked = 0
    for i, e in enumerate(resp.events):
        if e.kind != "impact":
            continue
        x = ev_x[i]
        thd, Dd = x[k + 1], x[k + 2:]
        u_dot = psi @ Dd
        before = 0.5 * np.sum(b.mass * (b.heights * thd + u_dot) ** 2)            # Eq 4
        after = 0.5 * np.sum(b.mass * (psi @ (Dd + lever * thd)) ** 2)             # Eq 5 with Eq 18
        assert after == pytest.approx(before, rel=1e-10)
        n_checked += 1
    assert n_checked == resp.impacts


def _free_rocking_podium(T1=0.003, half_width=0.15):
    # a stiff, heavily damped superstructure: its vibration at each impact dies at once,
    # so the podium behaves as a rigid rocking frame (error ∝ T1², ~1e-6 here)
    b = rf.uniform_building("shear", 3, T1, damping=0.2)
    return rf.Podium(b, 4, 1.5, half_width, 2e3, 1e5)


def test_rigid_superstructure_on_podium_is_the_makris_vassiliou_frame():
    """Free rocking after a pulse: each half cycle lasts (2/p) artanh(θ̇⁺/(p θ_ov)) and
    each impact multiplies θ̇ by r (Eq 21)."""
    pod = _free_rocking_podium()
    p = np.sqrt(-pod.p2)
    amp = 2.0 * G * pod.column_half_width / pod.column_half_height
    rec = rf.sine_pulse(0.5, amp, dt=0.001, duration=6.0)
    resp = rf.simulate(pod, rec, model="full")
    assert not resp.overturned
    # the free rocking inside the record (the tail of zero input after it rocks on until
    # its bounces are far below the resolution of θ)
    imps = [e for e in resp.events if e.kind == "impact" and 0.6 < e.time <= rec.time[-1]]
    assert len(imps) >= 6
    ev_x = resp.event_states
    idx = [i for i, e in enumerate(resp.events) if e.kind == "impact" and 0.6 < e.time <= rec.time[-1]]
    k = resp.modes
    v = np.array([ev_x[i][k + 1] for i in idx])        # θ̇ just before each impact
    # successive impacts alternate in sign; their ratio is −r
    np.testing.assert_allclose(-v[1:] / v[:-1], pod.restitution, rtol=1e-5)
    times = np.array([resp.events[i].time for i in idx])
    half = (2 / p) * np.arctanh(np.abs(pod.restitution * v[:-1]) / (p * pod.overturning_angle))
    np.testing.assert_allclose(np.diff(times), half, rtol=1e-5)


def test_podium_zeno_sequence_ends_at_rest():
    pod = _free_rocking_podium(half_width=0.45)                 # r = 0.84
    amp = 2.0 * G * pod.column_half_width / pod.column_half_height
    rec = rf.sine_pulse(0.5, amp, dt=0.002, duration=12.0)
    resp = rf.simulate(pod, rec, model="full")
    kinds = [e.kind for e in resp.events]
    assert "rest" in kinds
    last_rest = max(i for i, kk in enumerate(kinds) if kk == "rest")
    t_rest = resp.events[last_rest].time
    assert t_rest < 12.0
    assert np.all(resp.theta[resp.time > t_rest + 1e-9] == 0.0)
    assert resp.energy_balance_error < 1e-6


def test_overturning_is_reported_and_ends_the_run():
    pod = _free_rocking_podium()
    amp = 6.0 * G * pod.column_half_width / pod.column_half_height
    rec = rf.sine_pulse(1.0, amp, dt=0.002, duration=5.0)
    resp = rf.simulate(pod, rec, model="full", overturning="threshold")
    assert resp.overturned
    assert resp.events[-1].kind == "overturn"
    assert resp.theta_max == pytest.approx(pod.overturning_angle, rel=1e-12)
    assert resp.time[-1] == pytest.approx(resp.overturning_time)
    assert np.abs(resp.theta).max() <= pod.overturning_angle * (1 + 1e-9)
    assert resp.energy_balance_error < 1e-6


@pytest.mark.parametrize("base", ["foundation", "podium"])
def test_full_model_equals_surrogate_with_all_modes(base):
    system = rf.load_system("section4-" + base)
    rec = rf.get_record("El Centro")
    full = rf.simulate(system, rec, model="full", series=False)
    sur = rf.simulate(system, rec, model="surrogate", modes=10, series=False)
    for key in ("theta_max", "roof_displacement_max", "base_shear_max"):
        assert getattr(sur, key) == pytest.approx(getattr(full, key), rel=1e-9)
    assert (sur.uplifts, sur.impacts) == (full.uplifts, full.impacts)


@pytest.mark.parametrize("base", ["foundation", "podium"])
@pytest.mark.parametrize("model, modes", [("full", None), ("surrogate", 1), ("surrogate", 3)])
def test_energy_balance_on_real_records(base, model, modes):
    system = rf.load_system("section4-" + base)
    for name in ("El Centro", "Northridge"):
        r = rf.simulate(system, rf.get_record(name), model=model, modes=modes, series=False)
        assert r.uplifts > 0
        assert r.energy_balance_error < 1e-6, (name, r.energy)


def test_runs_are_deterministic_and_series_do_not_change_peaks():
    system = rf.load_system("section4-foundation")
    rec = rf.get_record("Northridge")
    a = rf.simulate(system, rec, model="full")
    b = rf.simulate(system, rec, model="full", series=False, energy=False)
    assert (a.theta_max, a.roof_displacement_max, a.base_shear_max) == \
        (b.theta_max, b.roof_displacement_max, b.base_shear_max)
    c = rf.simulate(system, rec, model="full")
    np.testing.assert_array_equal(a.theta, c.theta)
    assert [(e.time, e.kind) for e in a.events] == [(e.time, e.kind) for e in c.events]
    # peaks equal the maxima of the kept series
    assert np.abs(a.theta).max() == pytest.approx(a.theta_max, rel=1e-12)
    assert np.abs(a.roof_displacement).max() == pytest.approx(a.roof_displacement_max, rel=1e-12)
    assert np.abs(a.base_shear).max() == pytest.approx(a.base_shear_max, rel=1e-12)


def test_weak_record_is_the_linear_fixed_base_response():
    system = rf.load_system("section4-foundation")
    rec = rf.get_record("El Centro").scaled(0.02)
    r = rf.simulate(system, rec, model="full")
    assert r.uplifts == 0 and r.theta_max == 0.0
    # modal superposition by an independent exact scheme: each mode by scipy.signal.lsim
    # (matrix exponential with linear interpolation of the input)
    md = system.building.modes
    t = rec.time[:2000]
    roof = np.zeros_like(t)
    for n in range(3):
        w, z = md.frequencies[n], system.building.damping
        sys_n = signal.StateSpace([[0, 1], [-w * w, -2 * z * w]], [[0], [-1]], [[1, 0]], [[0]])
        _, d, _ = signal.lsim(sys_n, rec.acceleration[:2000], t, interp=True)
        roof += md.modal_vectors[-1, n] * d
    ours = r.roof_displacement[:2000]
    ours3 = r.D[:2000, :3] @ md.modal_vectors[-1, :3]
    np.testing.assert_allclose(ours3, roof, atol=1e-9 * np.abs(roof).max())
    # three modes carry nearly all of the roof response
    assert np.abs(ours - ours3).max() < 0.02 * np.abs(ours).max()


def test_uneven_time_steps_are_integrated_exactly():
    system = rf.load_system("section4-podium")
    rec = rf.get_record("Northridge")
    # insert midpoints in the first half: the piecewise-linear record is the same function
    t, a = rec.time, rec.acceleration
    half = t.size // 2
    tm = 0.5 * (t[:half - 1] + t[1:half])
    t2 = np.sort(np.concatenate([t, tm]))
    a2 = np.interp(t2, t, a)
    r1 = rf.simulate(system, rec, model="full", series=False)
    r2 = rf.simulate(system, rf.Record(t2, a2), model="full", series=False)
    assert r2.impacts == r1.impacts
    # extra samples can only add instants to the peak search
    assert r2.theta_max == pytest.approx(r1.theta_max, rel=1e-6)


@pytest.mark.parametrize("name", ["section4-foundation", "section4-podium"])
def test_conjugate_representatives_keep_the_state_and_the_outputs(name):
    """One coordinate per conjugate pair (and none for θ, θ̇ at rest): x = Re(V y) and
    every output row give what the whole eigenbasis gives, in both phases."""
    hs = rf.HybridSystem(rf.load_system(name), 3)
    lam, V, W, _ = hs.eigen()
    arrays = hs.kernel_arrays()
    lam_r, V_r, W_r, sizes = arrays.lam, arrays.V, arrays.W, arrays.sizes
    assert lam_r.shape[1] < lam.shape[1] and sizes[0] < sizes[1] == lam_r.shape[1]
    rng = np.random.default_rng(7)
    for p in (0, 1):
        x = rng.standard_normal(hs.state_size)
        if p == 0:
            x[0] = x[hs.modes + 1] = 0.0          # at rest θ = θ̇ = 0
        y_r = W_r[p] @ x
        assert np.all(y_r[sizes[p]:] == 0)
        np.testing.assert_allclose((V_r[p] @ y_r).real, x, rtol=0, atol=1e-12 * np.abs(x).max())
        # the kept eigenvalues are the originals', one of each pair
        assert set(np.round(lam_r[p][:sizes[p]], 9)) <= set(np.round(lam[p], 9))
        full = (hs.outputs[p] @ V[p]) @ (W[p] @ x)
        reduced = (hs.outputs[p] @ V_r[p]) @ y_r
        np.testing.assert_allclose(reduced.real, full.real, rtol=1e-12, atol=1e-14)


def test_every_status_has_a_message():
    from rockflex.engine import MESSAGES, Status
    assert set(MESSAGES) == set(Status) and all(MESSAGES.values())


def test_a_full_event_buffer_is_reported_and_the_run_repeats_the_same():
    """The kernel stops with EVENTS_FULL when the events outgrow their buffer; the run
    with room for them gives what simulate gives (under the threshold rule, which adds no
    tail of zero input after the record)."""
    from rockflex import engine
    from rockflex.simulate import step_coefficients
    pod = _free_rocking_podium(half_width=0.45)
    rec = rf.sine_pulse(0.5, 2.0 * G * pod.column_half_width / pod.column_half_height, dt=0.001, duration=4.0)
    hs = rf.HybridSystem(pod, pod.building.stories)
    ref = rf.simulate(pod, rec, model="full", series=False, energy=False, overturning="threshold")
    assert ref.impacts > 8
    phases = hs.kernel_arrays()
    t = rec.time
    h0 = (t[-1] - t[0]) / (t.size - 1)                  # as simulate takes it
    args = (t, rec.acceleration, phases, engine.contact_record(hs), engine.inertia_record(hs),
            step_coefficients(hs, h0, False))
    small = engine.empty_buffers(rec.npts, phases.lam.shape[1], hs.state_size, 4, False, False)
    assert engine.run(*args, small).status == engine.Status.EVENTS_FULL
    big = engine.empty_buffers(rec.npts, phases.lam.shape[1], hs.state_size, 10_000, False, False)
    out = engine.run(*args, big)
    assert out.status == engine.Status.OK and out.n_samples == rec.npts and not out.overturned
    assert big.peaks[0] == ref.theta_max and big.counts[1] == ref.impacts
