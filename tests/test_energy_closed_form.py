"""The energy balance in closed form (the nominal step's work forms): each form against an
independent integration of the physical state, and whole runs balanced to 1e-9."""
import math

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp

import rockflex as rf
from rockflex.engine.energy import (
    QUADRATURE_ANGLES,
    SIX_NODE_ANGLE,
    TAYLOR_ANGLE,
    TAYLOR_REACH,
    block_work,
    energy_quadrature,
    impact_loss,
    ramp_gauss_error,
    taylor_order,
    taylor_work,
)
from rockflex.engine.propagation import PHI_LENGTHS, SERIES_SIZE, advance, exp_phi, hold_solution, phi_terms
from rockflex.engine.records import STEP_BLOCK, TAYLOR_MAX, Propagator
from rockflex.model.hybrid import OUT_POWER, REST, ROCK
from rockflex.simulate import step_coefficients


def stiff_tall_foundation():
    """25 stories, T₁ = 0.05 s: the stiffest building of the issue (fast modes, λh ≫ 1)."""
    b = rf.uniform_building("shear", 25, 0.05, damping=0.05)
    return rf.Foundation(b, b.modes.effective_height[0] / 5.0, 5e5)


SYSTEMS = {
    "foundation-full": lambda: rf.HybridSystem(rf.load_system("section4-foundation"), 10),
    "podium-surrogate": lambda: rf.HybridSystem(rf.load_system("section4-podium"), 1),
    "stiff-tall": lambda: rf.HybridSystem(stiff_tall_foundation(), 25),
}


@njit
def block_work_rocking(hold, Q, coupled, block_z, block_u, forms, nb, n, acc):
    """block_work as the kernel calls it in the rocking phase: ``pivoted`` a constant of the
    compiled code. Called from Python with a bool, it would compile an overload for a bool
    that the kernel, compiled later in the same process, then picks over its own: a numba
    cache compiled by this test ran the surrogate's default call 2.8× slower."""
    block_work(hold, Q, coupled, block_z, block_u, forms, nb, n, True, acc)


@njit
def block_work_at_rest(hold, Q, coupled, block_z, block_u, forms, nb, n, acc):
    """block_work as the kernel calls it at rest (see :func:`block_work_rocking`)."""
    block_work(hold, Q, coupled, block_z, block_u, forms, nb, n, False, acc)


def steps_work(work, step, p, zs, us, s, acc=None):
    """The work (input, damping, gross) of the nominal steps from the states ``zs`` (one row
    each, read as floats) under the inputs ``us`` (rows u_0, u_1) about the pivots ``s`` (one,
    or one a step), as one block, added to ``acc`` (zeros by default)."""
    n, nb = zs.shape[1], zs.shape[0]
    block_z, block_u = np.zeros((n, STEP_BLOCK)), np.zeros((3, STEP_BLOCK))
    block_z[:, :nb], block_u[:2, :nb], block_u[2, :nb] = zs.T, np.asarray(us).T, s
    acc = np.zeros(4) if acc is None else acc
    forms = np.zeros((3 + n, STEP_BLOCK))
    work(step.hold[p], step.damping[p], step.coupled[p], block_z, block_u, forms, nb, n, acc)
    return acc


def reference_work(hs, p, x0, u0, u1, s, h):
    """∫ −u(t) P-row·x dt and ∫ żᵀ C ż dt over one step, integrated with the state itself
    (DOP853 at rtol 1e-13 on ẋ = A x + b_g u(t) + s b_r in physical coordinates: no
    eigenbasis, no first-order hold)."""
    n, nk = hs.state_size, hs.modes + 1
    A, bg = hs.A[p], hs.b_ground[p]
    br = hs.b_rock if p == ROCK else np.zeros(n)
    row, c = hs.outputs[p, OUT_POWER], hs.damping_diag

    def f(t, w):
        x = w[:n]
        u = u0 + (u1 - u0) * t / h
        zd = x[nk:]
        return np.concatenate([A @ x + bg * u + s * br, [-u * (row @ x), zd @ (c * zd)]])

    sol = solve_ivp(f, (0.0, h), np.concatenate([x0, [0.0, 0.0]]), method="DOP853", rtol=1e-13,
                    atol=1e-20)
    return sol.y[n, -1], sol.y[n + 1, -1]


@pytest.mark.parametrize("name", SYSTEMS)
@pytest.mark.parametrize("p", [REST, ROCK])
def test_nominal_step_work_forms_equal_an_independent_integration(name, p):
    hs = SYSTEMS[name]()
    ph = hs.kernel_arrays()
    if (ph.Z_rock if p == ROCK else ph.Z_rest).shape[0] > 0:
        pytest.skip("a dense phase never takes the fast path")
    h = 0.01
    step = step_coefficients(hs, h, True)
    n, nk, m = hs.state_size, hs.modes + 1, ph.lam.shape[1]
    rng = np.random.default_rng(7 + p)
    scale = np.concatenate([np.full(nk, 1e-3), np.full(nk, 1e-2)])
    for _ in range(3):
        x0 = rng.standard_normal(n) * scale
        if p == REST:
            x0[0] = x0[nk] = 0.0                    # at rest θ = θ̇ = 0
        y0 = np.zeros(m, complex)
        y0[:ph.sizes[p]] = (ph.W[p] @ x0)[:ph.sizes[p]]
        np.testing.assert_allclose((ph.V[p] @ y0).real, x0, rtol=0, atol=1e-12 * np.abs(x0).max())
        u0, u1 = rng.standard_normal(2) * 3.0
        s = 1.0 if p == ROCK else 0.0
        z = y0.view(np.float64)[:2 * ph.sizes[p]]
        work = block_work_rocking if p == ROCK else block_work_at_rest
        w_in, w_d, w_abs = steps_work(work, step, p, z[None, :], [(u0, u1)], s)[:3]
        if p == REST:                               # the rest phase's s terms, left out, are zero
            assert (w_in, w_d, w_abs) == tuple(steps_work(block_work_rocking, step, p, z[None, :], [(u0, u1)],
                                                          s)[:3])
        ref_in, ref_d = reference_work(hs, p, x0, u0, u1, s, h)
        assert w_in == pytest.approx(ref_in, rel=1e-9, abs=1e-12 * abs(ref_d))
        assert w_d == pytest.approx(ref_d, rel=1e-9)
        assert w_abs == abs(w_in)
        assert w_d > 0.0


@pytest.mark.parametrize("name", SYSTEMS)
@pytest.mark.parametrize("p", [REST, ROCK])
def test_a_block_of_steps_is_its_steps_one_by_one_bit_for_bit(name, p):
    """block_work on a whole block (the kernel's case) and on part of one gives the sums of
    its steps taken one block of one step each, in order, to the bit: each step's forms run
    across the block's lanes in the order of a step alone. Rocking, the block's steps are
    about either pivot (the kernel's block spans the impacts between runs of fast steps), and
    its pivot terms are those a step about its pivot alone has."""
    hs = SYSTEMS[name]()
    ph = hs.kernel_arrays()
    step = step_coefficients(hs, 0.01, True)
    n = 2 * ph.sizes[p]
    work = block_work_rocking if p == ROCK else block_work_at_rest
    rng = np.random.default_rng(3 + p)
    for nb in (STEP_BLOCK, 13):
        zs = rng.standard_normal((nb, n)) * 1e-3
        us = rng.standard_normal((nb, 2)) * 3.0
        s = rng.choice([-1.0, 1.0], nb) if p == ROCK else np.zeros(nb)
        start = rng.standard_normal(4) * 1e3
        block = steps_work(work, step, p, zs, us, s, start.copy())
        one_by_one = start.copy()
        for k in range(nb):
            steps_work(work, step, p, zs[k:k + 1], us[k:k + 1], s[k], one_by_one)
        assert np.array_equal(block, one_by_one)
        assert not np.array_equal(block[:3], start[:3])
        if p == ROCK:                                  # the pivot's terms are there
            flipped = steps_work(work, step, p, zs, us, -s, start.copy())
            assert not np.array_equal(flipped[:3], block[:3])


def substep_work(hs, step, p, y0, tau, uc, slope, s):
    """The work of a (sub)step off the fast path by the rule the kernel takes for it
    (kernel.substep_work): by the Taylor rows up to TAYLOR_ANGLE, else Gauss quadrature on the
    exact solution."""
    ph = hs.kernel_arrays()
    m, nk = ph.sizes[p], hs.modes + 1
    lam_max = step.lam_max[p]
    if 2.0 * lam_max * tau <= TAYLOR_ANGLE:
        return taylor_work(step.taylor[p], hs.damping_diag, np.ascontiguousarray(y0.view(np.float64)), 2 * m,
                           s, tau, uc, slope, lam_max, np.zeros((2, (TAYLOR_MAX + 2) * nk)))
    gam = ph.gam_rock[:m] if p == ROCK else np.zeros(m, complex)
    prop = Propagator(ph.lam[p, :m], ph.beta[p, :m], gam, np.zeros((0, 0)), np.zeros((3, 0, 0)))
    return energy_quadrature(prop, ph.outputs[p, OUT_POWER, :m], ph.V_columns[p, :m], s, y0, tau, uc, slope,
                             hs.damping_diag, lam_max, np.zeros(m, complex), np.zeros(nk))


@pytest.mark.parametrize("name", SYSTEMS)
@pytest.mark.parametrize("p", [REST, ROCK])
def test_general_path_work_equals_an_independent_integration(name, p):
    """The energy of a (sub)step off the fast path — after an event, or of a length not the
    nominal one — by the rule its fastest product of coordinates calls for: short ones in
    the Taylor rows (a low degree, a middle one, and the highest near the bound), long ones by
    8 Gauss nodes on the exact solution (one panel and several), each against the same DOP853
    integration of the physical state."""
    hs = SYSTEMS[name]()
    ph = hs.kernel_arrays()
    if (ph.Z_rock if p == ROCK else ph.Z_rest).shape[0] > 0:
        pytest.skip("a dense phase's quadrature reads its expm, not the eigenbasis")
    step = step_coefficients(hs, 0.01, True)
    n, nk, m = hs.state_size, hs.modes + 1, ph.sizes[p]
    lam_max = step.lam_max[p]
    assert lam_max == np.abs(ph.lam[p, :m]).max()
    rng = np.random.default_rng(11 + p)
    scale = np.concatenate([np.full(nk, 1e-3), np.full(nk, 1e-2)])
    angles = [0.01 * TAYLOR_ANGLE, 0.4 * TAYLOR_ANGLE, 0.99 * TAYLOR_ANGLE,
              0.5 * (TAYLOR_ANGLE + QUADRATURE_ANGLES[1]), 2.5 * QUADRATURE_ANGLES[1]]
    assert taylor_order(0.5 * angles[2]) == TAYLOR_MAX
    assert QUADRATURE_ANGLES[0] < TAYLOR_ANGLE < angles[3] < QUADRATURE_ANGLES[1]
    for angle in angles:
        tau = angle / (2.0 * lam_max)
        x0 = rng.standard_normal(n) * scale
        if p == REST:
            x0[0] = x0[nk] = 0.0
        y0 = (ph.W[p] @ x0)[:m]
        u0, u1 = rng.standard_normal(2) * 3.0
        s = 1.0 if p == ROCK else 0.0
        w_in, w_d, w_abs = substep_work(hs, step, p, y0, tau, u0, (u1 - u0) / tau, s)
        ref_in, ref_d = reference_work(hs, p, x0, u0, u1, s, tau)
        assert w_in == pytest.approx(ref_in, rel=1e-10, abs=1e-12 * abs(ref_d)), angle
        assert w_d == pytest.approx(ref_d, rel=1e-10), angle
        assert w_abs == abs(w_in)


def taylor_case(name, p):
    """The system, its kernel arrays, its Step at h = 0.01 s and phase p's Taylor rows as
    (entry of z, power of t, output); skipped for a dense phase, which has none."""
    hs = SYSTEMS[name]()
    ph = hs.kernel_arrays()
    if (ph.Z_rock if p == ROCK else ph.Z_rest).shape[0] > 0:
        pytest.skip("a dense phase has no Taylor rows")
    step = step_coefficients(hs, 0.01, True)
    return hs, ph, step, step.taylor[p].reshape(-1, TAYLOR_MAX + 1, hs.modes + 1)


@pytest.mark.parametrize("name", SYSTEMS)
@pytest.mark.parametrize("p", [REST, ROCK])
def test_taylor_rows_give_the_exact_solution_s_outputs(name, p):
    """The Taylor rows' polynomials (coefficients.taylor_rows, of the degree taylor_order
    picks) give the input row and every velocity of the exact solution that advance gives
    (its φ functions, not a series in t) at times up to the (sub)step's end, for |λτ| from
    1e-6 to the Taylor bound: to round-off of the outputs' scale."""
    hs, ph, step, rows = taylor_case(name, p)
    m, nk, f = ph.sizes[p], hs.modes + 1, rows.shape[0] - 3
    gam = ph.gam_rock[:m] if p == ROCK else np.zeros(m, complex)
    prop = Propagator(ph.lam[p, :m], ph.beta[p, :m], gam, np.zeros((0, 0)), np.zeros((3, 0, 0)))
    out = np.vstack([ph.outputs[p, OUT_POWER, :m][None, :], ph.V[p, nk + 1:, :m]])
    rng = np.random.default_rng(31 + p)
    degrees = set()
    for z in np.geomspace(1e-6, TAYLOR_REACH[TAYLOR_MAX], 12):
        tau = z / step.lam_max[p]
        y0 = (rng.standard_normal(m) + 1j * rng.standard_normal(m)) * 1e-2
        uc, slope, s = rng.standard_normal() * 3.0, rng.standard_normal() * 300.0, 1.0 if p == ROCK else 0.0
        zv = np.concatenate([y0.view(np.float64), np.zeros(f - 2 * m), [uc, slope, s]])
        k = taylor_order(z)
        degrees.add(k)
        coefficients = np.einsum("c,cjr->jr", zv, rows)[:k + 1]            # (j, output)
        for t in (0.3 * tau, tau):
            y = np.zeros(m, complex)
            advance(prop, s, y0, t, uc, slope, y)
            exact = (out @ y).real
            poly = (t ** np.arange(k + 1)) @ coefficients
            scale = np.abs(out).sum(axis=1) * max(np.abs(y).max(), np.abs(y0).max())
            assert np.all(np.abs(poly - exact) <= 1e-13 * scale), (z, t)
    assert len(degrees) > 5


@pytest.mark.parametrize("name", SYSTEMS)
@pytest.mark.parametrize("p", [REST, ROCK])
def test_taylor_work_integrates_its_polynomial_exactly(name, p):
    """taylor_work's damping work, 8 Gauss nodes on the Taylor polynomial, equals the exact
    integral of the polynomial's square (the Hilbert form of its coefficients,
    ``τ Σ_i c_i Σ_jl α_ij α_il/(j+l+1)``, summed here term by term with math.fsum) to 1e-14,
    and its input work the polynomial's exact integral, for turns 2|λ|τ up to TAYLOR_ANGLE:
    the nodes leave out about 2e-17 (4 nodes would leave 4e-6 at the bound), and 6 nodes up to
    SIX_NODE_ANGLE no more (both sides of it are tried)."""
    hs, ph, step, rows = taylor_case(name, p)
    m, nk, f = ph.sizes[p], hs.modes + 1, rows.shape[0] - 3
    rng = np.random.default_rng(41 + p)
    for angle in (0.02, 0.999 * SIX_NODE_ANGLE, 1.001 * SIX_NODE_ANGLE, 0.5, 1.2, TAYLOR_ANGLE):
        tau = angle / (2.0 * step.lam_max[p])
        y0 = (rng.standard_normal(m) + 1j * rng.standard_normal(m)) * 1e-2
        uc, slope, s = rng.standard_normal() * 3.0, rng.standard_normal() * 300.0, 1.0 if p == ROCK else 0.0
        flat = np.ascontiguousarray(y0.view(np.float64))
        w_in, w_d, _ = taylor_work(step.taylor[p], hs.damping_diag, flat, 2 * m, s, tau, uc, slope,
                                   step.lam_max[p], np.zeros((2, (TAYLOR_MAX + 2) * nk)))
        k = taylor_order(0.5 * angle)
        zv = np.concatenate([flat, np.zeros(f - 2 * m), [uc, slope, s]])
        alpha = np.einsum("c,cjr->jr", zv, rows)[:k + 1] * (tau ** np.arange(k + 1))[:, None]
        exact_d = tau * math.fsum(hs.damping_diag[i] * alpha[j, i] * alpha[l, i] / (j + l + 1)
                                  for i in range(1, nk) for j in range(k + 1) for l in range(k + 1))
        exact_in = -tau * math.fsum(alpha[j, 0] * (uc / (j + 1) + slope * tau / (j + 2))
                                    for j in range(k + 1))
        assert w_d == pytest.approx(exact_d, rel=1e-14, abs=0.0), angle
        assert w_in == pytest.approx(exact_in, rel=1e-13, abs=1e-15 * abs(exact_d)), angle


@pytest.mark.parametrize("n", [4, 5, 6])
@pytest.mark.parametrize("z", [0.5, 1.0])
def test_ramp_gauss_error_bounds_the_rule_s_error(n, z):
    """energy.ramp_gauss_error, the estimate that sets how short a substep takes 6 Gauss
    nodes (SIX_NODE_ANGLE), against the rule's own error on ∫₀¹ p(s)² ds, p the response to a
    ramp, ``Re 2(e^{zs} − 1 − zs)/z²``, measured beside 40 nodes where it is large enough for
    double precision, for z real (the worst: within 1.2–1.6× of the estimate) and of six
    phases (a decaying oscillation; each at most 1.6× it)."""
    def rule(k, zc):
        x, w = np.polynomial.legendre.leggauss(k)
        s = 0.5 * (1.0 + x)
        return 0.5 * np.dot(w, (2.0 * (np.exp(zc * s) - 1.0 - zc * s) / zc ** 2).real ** 2)

    for phase in (0.0, 0.6, 1.2, 1.9, 2.5, 3.1):
        zc = z * np.exp(1j * phase)
        measured = abs(rule(n, zc) - rule(40, zc)) / rule(40, zc)
        assert measured < 1.6 * ramp_gauss_error(n, z), (phase, measured)
        if phase == 0.0:
            assert measured > 1.2 * ramp_gauss_error(n, z)


@pytest.mark.parametrize("name", SYSTEMS)
def test_impact_loss_is_the_drop_of_kinetic_energy(name):
    """impact_loss, ½ (ż₋ − ż₊)ᵀ M (ż₋ + ż₊) over the velocities that jump, equals the drop
    ½ ż₋ᵀ M ż₋ − ½ ż₊ᵀ M ż₊ of the rocking phase's kinetic energy, for a restitution
    impact (θ̇ alone changes, Eq 21) and a VVEL one (every velocity changes, Eq 18)."""
    hs = SYSTEMS[name]()
    M, nk = hs.M, hs.modes + 1
    rng = np.random.default_rng(5)
    for _ in range(5):
        x = rng.standard_normal(2 * nk)
        before = x[nk:].copy()
        for after in (np.concatenate([[0.7 * before[0]], before[1:]]),
                      before + rng.standard_normal(nk)):
            x[nk:] = after
            drop = 0.5 * before @ M @ before - 0.5 * after @ M @ after
            loss = impact_loss(M, before, x, nk)
            assert loss == pytest.approx(drop, rel=1e-12, abs=1e-14 * (before @ M @ before))


def test_work_forms_are_not_read_past_their_couplings_at_rest():
    """The rest phase's modes are uncoupled: its damping form is read in 2×2 blocks (O(m) a
    step), the rocking phase's in full (O(m²)); what the blocks leave out is round-off."""
    hs = SYSTEMS["foundation-full"]()
    ph = hs.kernel_arrays()
    step = step_coefficients(hs, 0.01, True)
    assert list(step.coupled) == [0, 1]
    n = 2 * ph.sizes[REST]
    Q = step.damping[REST, :n, :n]
    blocks = np.kron(np.eye(n // 2), np.ones((2, 2))) > 0
    assert np.all(Q[~blocks] == 0.0) and np.all(np.diag(Q) > 0.0)
    nr = 2 * ph.sizes[ROCK]
    assert np.count_nonzero(step.damping[ROCK, :nr, :nr]) > nr * nr // 2


def lyapunov_form(ph, p, damping):
    """The Lyapunov form P (2m, 2m) of phase p's damping in the floats z of its m live
    coordinates, ``Aᵀ P + P A = −Q_c`` (Q_c the damping power's form), in closed form in the
    eigenbasis, where ``ẏ_j = λ_j y_j``: the power ``Σ_i c_i Re(v_i·y)²`` is
    ``½ Re Σ a_jk y_j y_k + ½ Σ b_jk y_j ȳ_k`` (``a = Σ c_i v_i v_iᵀ``, ``b = Σ c_i v_i v_iᴴ``), so
    P has the entries ``−a_jk/(λ_j + λ_k)`` and ``−b_jk/(λ_j + λ̄_k)``. Built here from the
    eigenvalues and the velocity rows alone: nothing of the step's quadrature."""
    m, nk = ph.sizes[p], ph.V.shape[1] // 2
    lam = ph.lam[p, :m]
    v = ph.V[p, nk + 1:, :m] * np.sqrt(np.asarray(damping, float)[1:])[:, None]     # θ̇ has none
    a, b = v.T @ v, v.T @ v.conj()
    pa = -a / (lam[:, None] + lam[None, :])
    pb = -b / (lam[:, None] + lam.conj()[None, :])
    j = np.arange(m)
    T = np.zeros((m, 2 * m), complex)                  # y = T z
    T[j, 2 * j], T[j, 2 * j + 1] = 1.0, 1j
    P = 0.5 * (T.T @ pa @ T).real + 0.5 * (T.T @ pb @ T.conj()).real
    return 0.5 * (P + P.T)


@pytest.mark.parametrize("name", SYSTEMS)
@pytest.mark.parametrize("p", [REST, ROCK])
def test_the_damping_form_satisfies_lyapunov_s_equation(name, p):
    """The step's damping form, integrated by Gauss–Legendre on the exact solution
    (coefficients.work_forms), is ``Q_zz = P − Eᵀ P E`` for the Lyapunov form P of the damping
    in closed form in the eigenbasis (:func:`lyapunov_form`; the free motion's damping work
    over the step is the drop of zᵀPz): to 1e-12 of Q."""
    hs = SYSTEMS[name]()
    ph = hs.kernel_arrays()
    if (ph.Z_rock if p == ROCK else ph.Z_rest).shape[0] > 0:
        pytest.skip("a dense phase never takes the fast path")
    step = step_coefficients(hs, 0.01, True)
    m = ph.sizes[p]
    P = lyapunov_form(ph, p, hs.damping_diag)
    e = step.E[p, :m]
    E = np.zeros((2 * m, 2 * m))                       # E on the floats: 2×2 blocks [[Re, −Im], [Im, Re]]
    j = np.arange(m)
    E[2 * j, 2 * j] = E[2 * j + 1, 2 * j + 1] = e.real
    E[2 * j + 1, 2 * j], E[2 * j, 2 * j + 1] = e.imag, -e.imag
    Q = step.damping[p, :2 * m, :2 * m]
    assert np.abs(P - E.T @ P @ E - Q).max() <= 1e-12 * np.abs(Q).max()


def test_the_rest_phase_s_lyapunov_form_is_its_mechanical_energy():
    """At rest the modes are uncoupled damped oscillators, and the Lyapunov form of their
    damping is their mechanical energy (Lyapunov's equation has one solution, and the energy
    solves it: its rate along a free motion is minus the damping power): checked on random
    states against the model's own kinetic and strain energy, ``½żᵀMż + ½zᵀKz``."""
    hs = SYSTEMS["foundation-full"]()
    ph = hs.kernel_arrays()
    m, nk = ph.sizes[REST], hs.modes + 1
    P = lyapunov_form(ph, REST, hs.damping_diag)
    rng = np.random.default_rng(9)
    for _ in range(4):
        x = rng.standard_normal(2 * nk) * 1e-2
        x[0] = x[nk] = 0.0                             # at rest θ = θ̇ = 0
        z = (ph.W[REST] @ x)[:m].view(np.float64)
        assert z @ P @ z == pytest.approx(hs.kinetic_energy(x) + hs.potential_energy(x), rel=1e-12)


def noise_record(duration, pga, dt=0.01, seed=3):
    rng = np.random.default_rng(seed)
    a = np.convolve(rng.standard_normal(int(duration / dt) + 1), np.hanning(15), "same")
    return rf.Record(np.arange(a.size) * dt, a * pga * 9.81 / np.abs(a).max())


@pytest.mark.parametrize("make, record", [
    (lambda: rf.load_system("section4-foundation"), lambda: rf.get_record("El Centro")),
    (lambda: rf.load_system("section4-podium"), lambda: rf.get_record("Northridge")),
    (stiff_tall_foundation, lambda: noise_record(20.0, 0.6)),
    (lambda: rf.load_system("section4-podium"), lambda: noise_record(60.0, 0.35)),
])
@pytest.mark.parametrize("model", ["surrogate", "full"])
def test_runs_balance_energy_to_1e_9(make, record, model):
    system, rec = make(), record()
    r = rf.simulate(system, rec, model=model, series=False)
    assert r.uplifts > 0
    assert r.energy_balance_error < 1e-9, r.energy
    # the gross input work is the step-wise |∫ P_in|: at least |W_in|
    assert r.energy["gross_input_work"] >= abs(r.energy["input_work"])


@pytest.mark.parametrize("name", ["foundation-full", "stiff-tall"])
@pytest.mark.parametrize("p", [REST, ROCK])
def test_advance_by_series_is_exp_phi_s_bit_for_bit(name, p):
    """advance of a phase of SERIES_SIZE coordinates or more (φ₂'s series of one constant
    length for every coordinate, the shorter ones padded with zeros) gives each coordinate the
    number exp_phi's own series gives, to the bit, at times that take every series length and,
    beyond |λ|τ = 1, the fallback to eᶻ."""
    hs = SYSTEMS[name]()
    ph = hs.kernel_arrays()
    if (ph.Z_rock if p == ROCK else ph.Z_rest).shape[0] > 0:
        pytest.skip("a dense phase advances by its expm")
    m = ph.sizes[p]
    assert m >= SERIES_SIZE
    lam, beta = ph.lam[p, :m], ph.beta[p, :m]
    gam = ph.gam_rock[:m] if p == ROCK else np.zeros(m, complex)
    prop = Propagator(lam, beta, gam, np.zeros((0, 0)), np.zeros((3, 0, 0)))
    lam_max = np.abs(lam).max()
    rng = np.random.default_rng(31 + p)
    lengths, fallback = set(), 0
    for angle in np.geomspace(1e-6, 3.0, 40):                 # |λ|_max τ
        tau = angle / lam_max
        y0 = rng.standard_normal(m) + 1j * rng.standard_normal(m)
        uc, slope, s = rng.standard_normal() * 3.0, rng.standard_normal() * 300.0, 1.0 if p == ROCK else 0.0
        out = np.zeros(m, complex)
        advance(prop, s, y0, tau, uc, slope, out)
        ref = np.array([hold_solution(*exp_phi(lam[i] * tau), y0[i], beta[i], gam[i], tau, uc, slope, s)
                        for i in range(m)])
        assert np.array_equal(out.view(np.float64), ref.view(np.float64)), angle
        r2 = max(abs(z) ** 2 for z in lam * tau)
        if r2 < 1.0:
            lengths.add(phi_terms(r2))
        else:
            fallback += 1
    assert lengths == set(PHI_LENGTHS) and fallback > 0
