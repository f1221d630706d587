"""Self-checks of the independent reference integrator (tests/reference.py).

The reference is the yardstick for rockflex's engine, so it is checked here against
things that do not share its code: a fixed-base linear solution computed by exact
first-order-hold discretisation (scipy.signal.lsim), the closed form of the linearized
rigid rocking block, energy bookkeeping written from the paper's equations, and the
symmetry of the problem.  Test buildings are built here (uniform shear buildings).
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar
from scipy.signal import lsim

sys.path.insert(0, os.path.dirname(__file__))
from reference import reference_response  # noqa: E402

G = 9.81


# --------------------------------------------------------------------------------------
# test systems, built independently of the reference
# --------------------------------------------------------------------------------------
def shear_building(stories, period, story_mass=1.0e5, story_height=3.0, zeta=0.05):
    """Uniform shear building: masses, stiffness, classical modal damping, heights."""
    n = stories
    k = np.zeros((n, n))
    for i in range(n):
        k[i, i] += 1.0
        if i + 1 < n:
            k[i, i] += 1.0
            k[i, i + 1] -= 1.0
            k[i + 1, i] -= 1.0
    m = np.full(n, story_mass)
    w2 = np.linalg.eigvalsh(k / story_mass)
    k *= (2.0 * np.pi / period) ** 2 / w2[0]
    w2, phi = np.linalg.eigh(k / story_mass)  # uniform masses: symmetric problem
    Mphi = m[:, None] * phi
    mn = np.einsum("ij,ij->j", phi, Mphi)
    c = Mphi @ np.diag(2.0 * zeta * np.sqrt(w2) / mn) @ Mphi.T
    h = story_height * np.arange(1, n + 1)
    return m, k, c, h


def foundation(B, m_b=1.0e5):
    return {"kind": "foundation", "half_width": B, "mass": m_b}


def podium(H=1.5, B=0.3, Nc=4, m_c=2.5e3, m_b=1.0e5):
    return {"kind": "podium", "columns": Nc, "column_half_height": H,
            "column_half_width": B, "column_mass": m_c, "cap_mass": m_b}


def base_numbers(m, h, base):
    """(M_r, K_theta, theta_ov, rotational inertia, coupling vector, excitation L)."""
    msum = m.sum()
    if base["kind"] == "foundation":
        B, m_b = base["half_width"], base["mass"]
        L0 = m @ h
        I = m @ (h**2 + B**2) + m_b * B**2
        return (msum + m_b) * G * B, L0 * G, (msum + m_b) * B / L0, I, m * h, L0
    H, B = base["column_half_height"], base["column_half_width"]
    Nc, m_c, m_b = base["columns"], base["column_mass"], base["cap_mass"]
    M_theta = Nc * m_c + 2 * m_b + 2 * msum
    I = (4 / 3 * Nc * m_c + 4 * m_b + 4 * msum) * (B**2 + H**2)
    return M_theta * G * B, M_theta * G * H, B / H, I, 2 * H * m, M_theta * H


def restitution(m, base):
    H, B = base["column_half_height"], base["column_half_width"]
    Nc, m_c, m_b = base["columns"], base["column_mass"], base["cap_mass"]
    msum = m.sum()
    alpha = math.atan2(B, H)
    return 1 - 2 * math.sin(alpha) ** 2 * (Nc * m_c + 4 * m_b + 4 * msum) / (
        4 / 3 * Nc * m_c + 4 * m_b + 4 * msum)


def record(duration=8.0, dt=0.01, seed=0):
    """A deterministic broadband motion: random-phase sines under an envelope (peak 1)."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration + 0.5 * dt, dt)
    freqs = np.linspace(0.3, 6.0, 25)
    phases = rng.uniform(0, 2 * np.pi, freqs.size)
    amps = 1.0 / np.sqrt(freqs)
    a = (amps[:, None] * np.sin(2 * np.pi * freqs[:, None] * t + phases[:, None])).sum(0)
    a *= (t / 2.0) ** 2 * np.exp(-(t / 2.0) ** 2 + 1.0)  # envelope, 1 at t = 2 s
    return t, a / np.abs(a).max()


def fixed_base_system(m, k, c):
    """State space x = [u, u'] of Eq 1 with input ag."""
    n = m.size
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-k / m[:, None], -c / m[:, None]]])
    B = np.concatenate((np.zeros(n), -np.ones(n)))[:, None]
    return A, B, np.eye(2 * n), np.zeros((2 * n, 1))


def fixed_base_response(m, k, c, t, a):
    """Exact first-order-hold solution of Eq 1 at the samples: states (len(t), 2N).

    (lsim measures time from t[0] = 0; the records here start at 0.)"""
    _, _, x = lsim(fixed_base_system(m, k, c), a, t, interp=True)
    return x


def propagate(m, k, c, t, a, x, j, tt):
    """Exact fixed-base state at tt in [t[j], t[j+1]] from the sample state x[j]."""
    if tt == t[j]:
        return x[j]
    _, _, xs = lsim(fixed_base_system(m, k, c), [a[j], np.interp(tt, t, a)],
                    [0.0, tt - t[j]], X0=x[j], interp=True)
    return xs[-1]


def rest_moment(x, ag, m, k, c, h, base):
    """Overturning moment (Eq 2 / Eq 19) of the structure at rest, from Eq 1."""
    n = m.size
    u, v = x[..., :n], x[..., n:]
    udd = -(u @ k.T + v @ c.T) / m - np.asarray(ag)[..., None]
    if base["kind"] == "foundation":
        return (udd + np.asarray(ag)[..., None]) @ (m * h)
    _, _, _, _, _, L = base_numbers(m, h, base)
    H = base["column_half_height"]
    return L * np.asarray(ag) + 2 * H * (udd @ m)


def energy(state, m, k, h, base):
    """Kinetic + strain + (linearized) gravity energy of a state [theta, u, theta', u']."""
    n = m.size
    M_r, K_theta, _, I, a, _ = base_numbers(m, h, base)
    th, u, thd, ud = state[0], state[1:n + 1], state[n + 1], state[n + 2:]
    kinetic = 0.5 * I * thd**2 + thd * (a @ ud) + 0.5 * ud @ (m * ud)
    return kinetic + 0.5 * u @ k @ u - 0.5 * K_theta * th**2 + M_r * abs(th)


# --------------------------------------------------------------------------------------
# (1) no uplift: the plain fixed-base linear solution
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("base", [foundation(B=3.0), podium()], ids=["foundation", "podium"])
def test_weak_record_is_fixed_base_linear(base):
    m, k, c, h = shear_building(5, 0.6)
    t, a1 = record(duration=6.0)
    x1 = fixed_base_response(m, k, c, t, a1)  # linear in the scale of the record
    M_r = base_numbers(m, h, base)[0]
    scale = 0.8 * M_r / np.abs(rest_moment(x1, a1, m, k, c, h, base)).max()
    a = scale * a1
    res = reference_response(m, k, c, h, base, t, a)
    assert res["uplifts"] == 0 and res["impacts"] == 0 and not res["overturned"]
    assert res["events"] == []
    assert np.all(res["theta"] == 0.0) and res["theta_max"] == 0.0

    x = scale * x1
    roof = x[:, m.size - 1]
    err = np.abs(res["roof_displacement"] - roof).max()
    assert err <= 1e-8 * np.abs(roof).max()
    assert res["roof_displacement_max"] == pytest.approx(np.abs(roof).max(), rel=1e-8)
    shear = x[:, :m.size] @ k.sum(axis=0)
    assert np.abs(res["base_shear"] - shear).max() <= 1e-8 * np.abs(shear).max()
    assert res["base_shear_max"] == pytest.approx(np.abs(shear).max(), rel=1e-8)
    velocities = x[:, m.size:]
    v_err = np.abs(res["state"][:, m.size + 2:] - velocities).max()
    assert v_err <= 1e-8 * np.abs(velocities).max()


@pytest.mark.parametrize("base", [foundation(B=3.0), podium()], ids=["foundation", "podium"])
def test_uplift_onset_matches_linear_crossing(base):
    """The first uplift happens where the linear |M_o| first reaches M_r, on its side."""
    m, k, c, h = shear_building(5, 0.6)
    t, a1 = record(duration=6.0)
    x1 = fixed_base_response(m, k, c, t, a1)
    M_r = base_numbers(m, h, base)[0]
    mo1 = rest_moment(x1, a1, m, k, c, h, base)
    scale = 1.3 * M_r / np.abs(mo1).max()
    a, x, mo = scale * a1, scale * x1, scale * mo1
    j = int(np.argmax(np.abs(mo) > M_r))  # first sample past the threshold
    side = np.sign(mo[j])

    def g(tt):  # side * M_o - M_r on the exact fixed-base solution
        xx = propagate(m, k, c, t, a, x, j - 1, tt)
        return side * rest_moment(xx, np.interp(tt, t, a), m, k, c, h, base) - M_r

    t_cross = brentq(g, t[j - 1], t[j], xtol=1e-14, rtol=1e-15)
    keep = j + 30  # the first uplift and a little rocking are all this test needs
    t, a, x = t[:keep], a[:keep], x[:keep]
    res = reference_response(m, k, c, h, base, t, a, rest_velocity=1e-3)
    t_up, kind, pivot = res["events"][0]
    assert kind == "uplift"
    assert pivot == -side  # M_o > 0 -> left pivot (theta < 0)
    assert t_up == pytest.approx(t_cross, abs=1e-7)
    # before the uplift the response is the fixed-base one
    before = t < t_up
    roof = x[before, m.size - 1]
    assert np.abs(res["roof_displacement"][before] - roof).max() <= 1e-8 * np.abs(roof).max()
    assert np.all(res["theta"][before] == 0.0)
    # and theta leaves on the side of the pivot
    first_after = int(np.argmax(~before))
    assert np.sign(res["theta"][first_after]) in (0.0, pivot)
    assert res["uplifts"] >= 1


# --------------------------------------------------------------------------------------
# (2) a nearly rigid building rocks as the linearized rigid block
# --------------------------------------------------------------------------------------
def rigid_block_theta(tt, t_u, s, knots, values, K_theta, I, M_r, L):
    """Closed-form rocking angle of the linearized rigid block (u = 0):

        I theta'' = K_theta theta - s M_r - L ag(t),   theta(t_u) = theta'(t_u) = 0,

    for ag piecewise linear through (knots, values).  On a piece where ag is linear,
    theta_p = (s M_r + L ag(t)) / K_theta is a particular solution (theta_p'' = 0), and
    theta = theta_p + C1 cosh p(t - t_k) + C2 sinh p(t - t_k),  p^2 = K_theta / I.
    """
    p = math.sqrt(K_theta / I)
    tt = np.asarray(tt, dtype=float)
    out = np.zeros_like(tt)
    breaks = [t_u] + [kt for kt in knots if kt > t_u] + [math.inf]
    th, thd = 0.0, 0.0
    for t0, t1 in zip(breaks[:-1], breaks[1:]):
        a0 = np.interp(t0, knots, values)
        slope = np.interp(min(t1, knots[-1]), knots, values) - a0
        slope = slope / (min(t1, knots[-1]) - t0) if min(t1, knots[-1]) > t0 else 0.0
        c1 = th - (s * M_r + L * a0) / K_theta
        c2 = (thd - L * slope / K_theta) / p

        def theta(x, t0=t0, a0=a0, slope=slope, c1=c1, c2=c2):
            tau = x - t0
            return ((s * M_r + L * (a0 + slope * tau)) / K_theta
                    + c1 * np.cosh(p * tau) + c2 * np.sinh(p * tau))

        def theta_dot(x, t0=t0, slope=slope, c1=c1, c2=c2):
            tau = x - t0
            return L * slope / K_theta + p * (c1 * np.sinh(p * tau) + c2 * np.cosh(p * tau))

        sel = (tt >= t0) & (tt <= t1)
        out[sel] = theta(tt[sel])
        if math.isfinite(t1):
            th, thd = float(theta(t1)), float(theta_dot(t1))
    return out, theta


@pytest.mark.parametrize("base", [foundation(B=1.5), podium(H=1.5, B=0.3)],
                         ids=["foundation", "podium"])
def test_rigid_building_rocks_as_rigid_block(base):
    """A very stiff, critically damped building under a strong acceleration step.

    The step is reached by a 1 s ramp (ag = A min(t / 1 s, 1), L A = 2 M_r): a sudden
    jump leaves the building a transient whose relative momentum (m a)^T u' ~ L A/omega_1
    shifts theta' at uplift by O(p/omega_1) (3e-4 for omega_1 = 3000/s), whereas under a
    ramp u' follows the quasi-static solution, u' = -k^-1 m iota A/t_ramp, and the
    rigid-ness error is O(p/(omega_1^2 t_ramp)) + O(p^2/omega_1^2): 5e-7 of max|theta| at
    omega_1 = 4000/s (it scales as 1/omega_1^2: 2e-6 at 2000/s), the overturning time
    within 2e-7 s.

    Rigid block: M_o = L ag (L = L0 for the foundation, M_theta H for the podium), so it
    uplifts when L ag = M_r, about the left pivot (A > 0), and then
    I theta'' = K_theta theta + M_r - L ag until |theta| = theta_ov (it never lands).
    """
    # one stiff story keeps the explicit integrator's steps (~1/omega) affordable
    m, k, c, h = shear_building(1, 2 * np.pi / 4000.0, zeta=1.0)
    M_r, K_theta, theta_ov, I, _, L = base_numbers(m, h, base)
    A, t_ramp = 2.0 * M_r / L, 1.0
    t = np.linspace(0.0, 3.0, 301)
    a = A * np.minimum(t / t_ramp, 1.0)
    res = reference_response(m, k, c, h, base, t, a)

    (t_u, kind, pivot), *rest = res["events"]
    assert kind == "uplift" and pivot == -1
    assert t_u == pytest.approx(t_ramp * M_r / (L * A), abs=1e-6)
    assert res["overturned"] and [e[1] for e in rest] == ["overturn"]
    assert res["impacts"] == 0

    reached = np.isfinite(res["theta"])
    assert np.all(t[reached] <= res["overturning_time"])
    assert np.all(np.isnan(res["theta"][~reached])) and np.any(~reached)
    knots, values = [0.0, t_ramp, t[-1]], [0.0, A, A]
    closed, last_piece = rigid_block_theta(t[reached], t_u, -1, knots, values,
                                           K_theta, I, M_r, L)
    err = np.abs(res["theta"][reached] - closed).max()
    assert err <= 1e-6 * np.abs(closed).max()
    assert np.all(res["theta"][reached] <= 0.0)
    # overturning instant of the closed form: theta = -theta_ov on the last piece
    t_ov = brentq(lambda x: float(last_piece(x)) + theta_ov, t_ramp, 10.0, xtol=1e-14)
    assert res["overturning_time"] == pytest.approx(t_ov, abs=1e-6)
    assert res["theta_max"] == pytest.approx(theta_ov, rel=1e-9)


# --------------------------------------------------------------------------------------
# (3) energy: conserved between impacts without damping, lost exactly by the impact maps
# --------------------------------------------------------------------------------------
def _post_impact(state, m, h, base, r):
    """Impact map written from the paper: VVEL (Eq 6) or Housner-type (Eq 21)."""
    n = m.size
    after = state.copy()
    after[0] = 0.0
    if base["kind"] == "foundation":
        after[n + 2:] = state[n + 2:] + h * state[n + 1]
        after[n + 1] = 0.0
    else:
        after[n + 1] = r * state[n + 1]
    return after


@pytest.mark.parametrize(
    "base, amplitude, rest_velocity",
    [(foundation(B=2.0), 0.35, 0.0), (podium(H=1.5, B=0.3), 0.3, 2e-3),
     (podium(H=1.5, B=0.3), 0.3, 0.1)],
    ids=["foundation", "podium", "podium-comes-to-rest"])
def test_energy_between_and_at_impacts(base, amplitude, rest_velocity):
    m, k, _, h = shear_building(3, 0.5)
    c = np.zeros_like(k)  # undamped
    dt, t_pulse = 0.005, 0.6
    t = np.arange(0.0, 6.0 + dt / 2, dt)
    a = np.where(t <= t_pulse, amplitude * G * np.sin(np.pi * t / t_pulse), 0.0)
    res = reference_response(m, k, c, h, base, t, a, rest_velocity=rest_velocity)
    r = restitution(m, base) if base["kind"] == "podium" else None
    assert res["impacts"] >= 3 and not res["overturned"]

    free = np.nonzero(t >= t_pulse)[0]
    E0 = energy(res["state"][free[0]], m, k, h, base)
    assert E0 > 0
    tol = 1e-8 * E0
    expected = E0
    events = list(zip(res["events"], res["event_states"]))
    drops = 0
    for j0, j1 in zip(free[:-1], free[1:]):
        between = [(ev, st) for ev, st in events if t[j0] < ev[0] <= t[j1]]
        i = 0
        while i < len(between):
            (t_e, kind, pivot), (before, after) = between[i]
            assert energy(before, m, k, h, base) == pytest.approx(expected, abs=tol)
            if kind == "impact":
                assert before[0] == pytest.approx(0.0, abs=1e-12)
                assert pivot * before[m.size + 1] < 0  # heading back to theta = 0
                want = _post_impact(before, m, h, base, r)
                if i + 1 < len(between) and between[i + 1][0][1] == "rest":
                    assert abs(want[m.size + 1]) < rest_velocity
                    want[m.size + 1] = 0.0
                    after = between[i + 1][1][1]
                    i += 1
                elif base["kind"] == "podium":
                    assert abs(want[m.size + 1]) >= rest_velocity
                np.testing.assert_allclose(after, want, rtol=0, atol=1e-12)
                # the energy changes by exactly the kinetic-energy jump of the map; VVEL
                # always loses energy, the podium map (theta' <- r theta', u' kept) need
                # not: its kinetic energy has the cross term theta' (2H m iota)^T u'
                drop = energy(before, m, k, h, base) - energy(want, m, k, h, base)
                if base["kind"] == "foundation":
                    assert drop > 0
                expected -= drop
                drops += 1
            else:
                assert kind == "uplift"
                np.testing.assert_array_equal(before, after)
            i += 1
        assert energy(res["state"][j1], m, k, h, base) == pytest.approx(expected, abs=tol)
    assert drops >= 3
    kinds = [e[1] for e in res["events"]]
    assert ("rest" in kinds) == (rest_velocity >= 0.1)  # the third case must come to rest
    if base["kind"] == "foundation":
        # VVEL loses exactly the vertical kinetic energy 1/2 m_t B^2 theta'^2 (Eq 4 = Eq 5)
        m_t = m.sum() + base["mass"]
        for (_t_e, kind, _), (before, after) in events:
            if kind == "impact":
                loss = energy(before, m, k, h, base) - energy(after, m, k, h, base)
                assert loss == pytest.approx(0.5 * m_t * base["half_width"] ** 2
                                             * before[m.size + 1] ** 2, rel=1e-9)


# --------------------------------------------------------------------------------------
# (4) overturning
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("base, amplitude", [(foundation(B=2.0), 0.8), (podium(), 0.6)],
                         ids=["foundation", "podium"])
def test_strong_pulse_overturns(base, amplitude):
    m, k, c, h = shear_building(5, 0.6)
    theta_ov = base_numbers(m, h, base)[2]
    dt, t_pulse = 0.01, 1.0
    t = np.arange(0.0, 8.0 + dt / 2, dt)
    pulse = np.where(t <= t_pulse, np.sin(np.pi * t / t_pulse), 0.0)
    res = reference_response(m, k, c, h, base, t, amplitude * G * pulse)
    assert res["overturned"]
    t_ov = res["overturning_time"]
    assert t[0] < t_ov < t[-1]
    assert res["events"][-1][:2] == (t_ov, "overturn")
    before, _ = res["event_states"][-1]
    assert abs(before[0]) == pytest.approx(theta_ov, rel=1e-9)
    assert np.sign(before[0]) == res["events"][-1][2]
    assert res["theta_max"] == pytest.approx(theta_ov, rel=1e-9)
    reached = t <= t_ov
    assert np.all(np.isfinite(res["theta"][reached]))
    assert np.all(np.isnan(res["theta"][~reached]))
    assert np.all(np.abs(res["theta"][reached]) <= theta_ov)

    weaker = reference_response(m, k, c, h, base, t, 0.5 * amplitude * G * pulse)
    assert weaker["uplifts"] >= 1 and not weaker["overturned"]
    assert weaker["overturning_time"] is None
    assert weaker["theta_max"] < theta_ov


# --------------------------------------------------------------------------------------
# robustness and conventions
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "base, period, amplitude, rest_velocity",
    [(foundation(B=2.0), 0.2, 0.5, 0.0), (podium(H=1.5, B=0.3), 0.5, 0.3, 0.1)],
    ids=["foundation", "podium"])
def test_every_uplift_satisfies_the_guard(base, period, amplitude, rest_velocity):
    """At each uplift |M_o| = M_r (located) or > M_r (at once after landing), and the
    pivot is the one Eq 2 / Eq 19 prescribe: M_o > 0 -> left (-1).  Both kinds occur."""
    m, k, c, h = shear_building(3, period)
    if base["kind"] == "podium":
        c = np.zeros_like(k)
    dt, t_pulse = 0.005, 0.6
    t = np.arange(0.0, 6.0 + dt / 2, dt)
    a = np.where(t <= t_pulse, amplitude * G * np.sin(np.pi * t / t_pulse), 0.0)
    res = reference_response(m, k, c, h, base, t, a, rest_velocity=rest_velocity)
    M_r = base_numbers(m, h, base)[0]
    n = m.size
    immediate = 0
    for i, ((t_e, kind, pivot), (_before, after)) in enumerate(
            zip(res["events"], res["event_states"])):
        if kind != "uplift":
            continue
        x = np.concatenate((after[1:n + 1], after[n + 2:]))
        assert after[0] == 0.0 and after[n + 1] == 0.0
        M_o = float(rest_moment(x, np.interp(t_e, t, a), m, k, c, h, base))
        assert pivot == -np.sign(M_o)
        landed_now = i > 0 and res["events"][i - 1][0] == t_e
        if landed_now:
            assert res["events"][i - 1][1] in ("impact", "rest")
            assert abs(M_o) > M_r
            immediate += 1
        else:
            assert abs(M_o) == pytest.approx(M_r, rel=1e-9)
    assert res["uplifts"] >= 3 and immediate >= 1


def test_podium_uplifts_at_the_first_sample():
    """At t_0 the state is zero but the podium's M_o = (N_c m_c + 2 m_b) H ag(t_0) is not."""
    m, k, c, h = shear_building(5, 0.6)
    base = podium()
    M_r = base_numbers(m, h, base)[0]
    H, Nc, m_c, m_b = (base[key] for key in ("column_half_height", "columns", "column_mass",
                                             "cap_mass"))
    a0 = 1.2 * M_r / ((Nc * m_c + 2 * m_b) * H)
    t = np.arange(0.0, 1.0, 0.01)
    a = a0 * np.exp(-t / 0.05)
    for sign in (+1, -1):
        res = reference_response(m, k, c, h, base, t, sign * a, rest_velocity=0.05)
        assert res["events"][0] == (0.0, "uplift", -sign)
        assert np.sign(res["theta"][1]) == -sign
    # and a foundation at rest with zero state cannot: M_o = -h^T (c u' + k u) = 0
    res = reference_response(m, k, c, h, foundation(B=3.0), t, 5.0 * a)
    assert not res["events"] or res["events"][0][0] > 0.0


@pytest.mark.parametrize("base", [foundation(B=3.0), podium()], ids=["foundation", "podium"])
def test_sign_symmetry(base):
    """Reversing the record mirrors the response: theta, u and pivots change sign."""
    m, k, c, h = shear_building(5, 0.6)
    t, a1 = record(duration=6.0, seed=3)
    x1 = fixed_base_response(m, k, c, t, a1)
    scale = 2.0 * base_numbers(m, h, base)[0] / np.abs(rest_moment(x1, a1, m, k, c, h, base)).max()
    plus = reference_response(m, k, c, h, base, t, scale * a1, rest_velocity=1e-3)
    minus = reference_response(m, k, c, h, base, t, -scale * a1, rest_velocity=1e-3)
    assert plus["uplifts"] >= 2 and plus["impacts"] >= 2
    assert [(e[1], -e[2]) for e in minus["events"]] == [(e[1], e[2]) for e in plus["events"]]
    np.testing.assert_allclose([e[0] for e in minus["events"]], [e[0] for e in plus["events"]],
                               rtol=0, atol=1e-8)
    for key in ("theta", "roof_displacement"):
        ref = np.abs(plus[key]).max()
        np.testing.assert_allclose(minus[key], -plus[key], rtol=0, atol=1e-7 * ref)
    for key in ("theta_max", "roof_displacement_max", "base_shear_max"):
        assert minus[key] == pytest.approx(plus[key], rel=1e-7)


@pytest.mark.parametrize("excess", [1e-3, 1e-6, 1e-9])
def test_grazing_uplift_terminates(excess):
    """|M_o| exceeding M_r by a hair: a tiny excursion (or none), never a stall."""
    m, k, c, h = shear_building(5, 0.6)
    base = foundation(B=3.0)
    t, a1 = record(duration=6.0)
    x1 = fixed_base_response(m, k, c, t, a1)
    mo1 = rest_moment(x1, a1, m, k, c, h, base)
    M_r = base_numbers(m, h, base)[0]
    j = int(np.argmax(np.abs(mo1)))

    def neg_abs_moment(tt):
        xx = propagate(m, k, c, t, a1, x1, j - 1 if tt < t[j] else j, tt)
        return -abs(rest_moment(xx, np.interp(tt, t, a1), m, k, c, h, base))

    opt = minimize_scalar(neg_abs_moment, bounds=(t[j - 1], t[j + 1]), method="bounded",
                          options={"xatol": 1e-12})
    peak = max(-opt.fun, np.abs(mo1).max())
    # only the first crossing of M_r matters: cut the record 0.5 s after the peak
    cut = j + 50
    res = reference_response(m, k, c, h, base, t[:cut], a1[:cut] * M_r / peak * (1 + excess))
    kinds = [e[1] for e in res["events"]]
    if excess >= 1e-6:  # well above the integration accuracy: must be seen
        assert kinds == ["uplift", "impact"]
    assert kinds in ([], ["uplift", "impact"])
    assert res["theta_max"] < 1e-3 * excess
    if kinds:
        (t_up, _, p_up), (t_im, _, p_im) = res["events"]
        assert p_up == p_im and t_up < t_im
        assert t_im - t_up < 0.05


def test_podium_zeno_without_rest_velocity_terminates():
    """With rest_velocity = 0 the impact cascade of a podium ends (numerical Zeno limit)."""
    m, k, c, h = shear_building(3, 0.5)
    base = podium(H=1.5, B=0.3)
    dt, t_pulse = 0.01, 0.6
    t = np.arange(0.0, 4.0 + dt / 2, dt)
    a = np.where(t <= t_pulse, 0.3 * G * np.sin(np.pi * t / t_pulse), 0.0)
    res = reference_response(m, k, c, h, base, t, a, rest_velocity=0.0)
    assert not res["overturned"]
    kinds = [e[1] for e in res["events"]]
    assert "rest" in kinds and res["impacts"] > 50
    # the impact velocities decay towards the end of each cascade
    last_rest = len(kinds) - 1 - kinds[::-1].index("rest")
    speeds = [abs(st[0][m.size + 1]) for (ev, st) in
              zip(res["events"][:last_rest], res["event_states"][:last_rest]) if ev[1] == "impact"]
    assert speeds[-1] < 1e-7 * speeds[0]


def test_input_validation():
    m, k, c, h = shear_building(2, 0.5)
    t = np.array([0.0, 0.01, 0.02])
    a = np.zeros(3)
    with pytest.raises(ValueError):
        reference_response(m, k, c, h, {"kind": "raft"}, t, a)
    with pytest.raises(ValueError):
        reference_response(m, k[:1], c, h, foundation(2.0), t, a)
    with pytest.raises(ValueError):
        reference_response(m, k, c, h, foundation(2.0), t[::-1], a)
    with pytest.raises(ValueError):  # squat columns: Housner's r <= 0
        reference_response(m, k, c, h, podium(H=0.5, B=1.0), t, a)
    res = reference_response(m, k, c, h, foundation(2.0), t, a)
    assert res["theta_max"] == 0.0 and res["events"] == [] and res["restitution"] is None
