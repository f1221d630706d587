"""The coefficients of the nominal step (numpy, once per system and step length).

Most steps of a record have its nominal length ``h``; their exact first-order-hold
coefficients (:func:`~rockflex.model.first_order_hold.propagation_coefficients`) are the
same in every step, so the kernel's fast path advances them as ``y ← E y + C0 u_0 + C1 u_1
+ s CC``.

The energy balance of such a step is in closed form too (:func:`work_forms`). Over the step
every output is ``Re(o·y(t)) = ρ(t)·z`` with ``z = [Re y_0, Im y_0, u_0, u_1, s]`` (the
coordinates at the step's start, the input at its ends, the pivot) and ``ρ(t)`` known, so the
input work ``−∫ u(t) Re(o_P·y) dt`` and the damping work ``Σ_i c_i ∫ Re(v_i·y)² dt`` are
quadratic forms ``zᵀ Q z`` whose matrices depend on the phase and ``h`` only. They are
integrated once here, on the exact solution (Gauss–Legendre on panels short enough for
round-off accuracy): the input work as two rows, O(m) a step, the damping work as a matrix —
the rest phase's modes are uncoupled, so a step at rest reads it in 2×2 blocks, O(m), and
rocking in full, O(m²) — with no quadrature node in the loop.

A (sub)step of any other length τ (the general path's, at events) has its work in closed form
too, from the Taylor polynomial in t of the exact solution: its coefficients are linear in the
same ``z`` (with ``u_0, u_1`` replaced by the ground acceleration at the substep's start and its
slope), and :func:`taylor_rows` gives them for the input row and every velocity, once per
system.
"""
from __future__ import annotations

import math

import numpy as np

from ..model.first_order_hold import propagation_coefficients
from ..model.hybrid import OUT_POWER, OUT_THETA_DOT, ROCK, Phases
from .records import TAYLOR_MAX, Step

__all__ = ["FORM_PANEL_ANGLE", "FORM_NODES", "FORM_DROP", "nominal_step", "nominal_steps", "work_forms",
           "taylor_rows"]

FORM_NODES = 8
"""Gauss–Legendre nodes per panel of the work forms' integration (once per system)."""
FORM_PANEL_ANGLE = 0.25
"""Largest |λ|·(panel width) there: a product of two coordinates turns by at most 0.5 rad per
panel, which 8 nodes integrate to round-off."""
FORM_DROP = 1e-15
"""An entry ``Q_rc`` of the damping form's coordinate block at or below this fraction of its
Cauchy–Schwarz bound ``√(Q_rr Q_cc)`` is round-off (of an uncoupled pair) and set to zero:
the work of the entries left out is below ``FORM_DROP`` of the step's diagonal damping terms."""


def nominal_step(phases: Phases, h: float, energy: bool = True, damping=None) -> Step:
    """The :class:`~rockflex.engine.records.Step` of one step of length h [s] in each
    phase: ``E, C0, C1, CC`` (2, m), and with ``energy`` the work forms of
    :func:`work_forms` (``damping``: the diagonal of the rocking-phase C, (k+1,)); without
    it they are empty (a run that does not balance energy never reads them)."""
    return nominal_steps([phases], h, energy, [damping])[0]


def nominal_steps(systems, h: float, energy: bool = True, dampings=None) -> list[Step]:
    """:func:`nominal_step` of many systems' :class:`Phases` (``dampings``: theirs, or
    None) at once: the coefficients of every phase of every system in one call, the same
    numbers entry by entry as one at a time, a fraction of the numpy calls (a sweep's chunk
    sets up its systems together)."""
    dampings = [None] * len(systems) if dampings is None else dampings
    gams = []
    for phases in systems:
        gam = np.zeros_like(phases.beta)
        gam[ROCK] = phases.gam_rock
        gams.append(gam)
    coefficients = propagation_coefficients(np.concatenate([p.lam.ravel() for p in systems]),
                                            np.concatenate([p.beta.ravel() for p in systems]),
                                            np.concatenate([g.ravel() for g in gams]), [h], h)
    steps, start = [], 0
    for phases, gam, damping in zip(systems, gams, dampings):
        lam, stop = phases.lam, start + phases.lam.size
        E, C0, C1, CC = (c[0, start:stop].reshape(lam.shape) for c in coefficients)
        start = stop
        if energy:
            hold, form, coupled = work_forms(phases, h, damping)
            taylor = taylor_rows(phases)
        else:
            hold, form, coupled = np.zeros((2, 2, 0)), np.zeros((2, 0, 0)), np.zeros(2, np.int64)
            taylor = np.zeros((2, 0, 0))
        accel, accel_ground, accel_pivot = theta_acceleration(phases, gam)
        lam_max = np.array([np.abs(lam[p, :phases.sizes[p]]).max(initial=0.0) for p in range(2)])
        steps.append(Step(float(h), E, C0, C1, CC, accel, accel_ground, accel_pivot, hold, form, coupled,
                          lam_max, taylor))
    return steps


def theta_acceleration(phases: Phases, gam):
    """θ̈ in each phase as a functional of the eigen-coordinates y, the ground acceleration
    and the pivot s: ``θ̈ = Re(a·y) + a_g ü_g + s a_s`` with ``a = o∘λ``, ``a_g = Re(o·β)``,
    ``a_s = Re(o·γ)`` (o the θ̇ row; ẏ = λ y + β ü_g + s γ). A dense phase's entries are
    zero (the engine takes its θ̈ from the augmented matrix)."""
    o = phases.outputs[:, OUT_THETA_DOT, :]
    accel = np.ascontiguousarray(o * phases.lam)
    accel_ground = np.einsum("pi,pi->p", o, phases.beta).real.copy()
    accel_pivot = np.einsum("pi,pi->p", o, gam).real.copy()
    for p, Z in enumerate((phases.Z_rest, phases.Z_rock)):
        if Z.shape[0] > 0:
            accel[p], accel_ground[p], accel_pivot[p] = 0.0, 0.0, 0.0
    return accel, accel_ground, accel_pivot


def work_forms(phases: Phases, h: float, damping):
    """The input- and damping-work forms of one step of length h [s] in each phase, in the
    coordinates ``z = [Re y_1, Im y_1, …, Re y_m, Im y_m, u_0, u_1, s]`` (m = ``lam.shape[1]``):

    - ``hold`` (2, 2, 2m+3): the step's input work is ``u_0 hold[p, 0]·z + u_1 hold[p, 1]·z``;
    - ``damping`` (2, 2m+3, 2m+3): the symmetric damping form Q (the damping work ``zᵀ Q z``),
      the entries of its coordinate block below :data:`FORM_DROP` of their Cauchy–Schwarz
      bound set to zero;
    - ``coupled`` (2,) int64: 0 where that block is then 2×2-diagonal (the rest phase's modes
      are uncoupled: a step reads it in O(m)), 1 where it couples the coordinates (O(m²)).

    A dense phase (expm fallback) has zero forms: it never takes the fast path."""
    m = phases.lam.shape[1]
    hold = np.zeros((2, 2, 2 * m + 3))
    form = np.zeros((2, 2 * m + 3, 2 * m + 3))
    coupled = np.zeros(2, np.int64)
    pairs = np.kron(np.eye(m, dtype=bool), np.ones((2, 2), bool))     # the 2×2 blocks of Re y_j, Im y_j
    for p in range(2):
        if (phases.Z_rock if p == ROCK else phases.Z_rest).shape[0] > 0:
            continue
        hold[p], form[p] = phase_forms(phases, p, h, np.asarray(damping, float))
        d = np.sqrt(np.abs(np.diag(form[p])))
        block = form[p, :2 * m, :2 * m]
        kept = np.abs(block) > FORM_DROP * np.outer(d[:2 * m], d[:2 * m])
        block[~kept] = 0.0
        coupled[p] = int((kept & ~pairs).any())
    return hold, form, coupled


def phase_forms(phases: Phases, p: int, h: float, damping):
    """The input rows ``hold`` (2, 2m+3) and the dense symmetric damping form ``Q_d``
    (2m+3, 2m+3) of phase p (:func:`work_forms`), integrated on the exact solution at
    Gauss–Legendre nodes."""
    lam, m = phases.lam[p], phases.lam.shape[1]
    gam = phases.gam_rock if p == ROCK else np.zeros(m, complex)
    nodes, weights = np.polynomial.legendre.leggauss(FORM_NODES)
    panels = int(np.abs(lam).max() * h / FORM_PANEL_ANGLE) + 1
    width = h / panels
    t = (np.arange(panels)[:, None] * width + 0.5 * width * (1.0 + nodes[None, :])).ravel()
    w = np.tile(0.5 * width * weights, panels)
    E, A0, A1, AC = propagation_coefficients(lam, phases.beta[p], gam, t, h)
    nk = phases.V.shape[1] // 2

    def rho(o):                      # (T, 2m+3): Re(o·y(t)) = rho(t)·z
        oE = o[None, :] * E
        r = np.empty((t.size, 2 * m + 3))
        r[:, 0:2 * m:2], r[:, 1:2 * m:2] = oE.real, -oE.imag
        r[:, 2 * m], r[:, 2 * m + 1], r[:, 2 * m + 2] = (A0 @ o).real, (A1 @ o).real, (AC @ o).real
        return r

    r_pow = rho(phases.outputs[p, OUT_POWER])
    hold = -np.stack([(w * (1.0 - t / h)) @ r_pow, (w * t / h) @ r_pow])     # P_in = −u(t) Re(o_P·y)
    Q_d = np.zeros((2 * m + 3, 2 * m + 3))
    for i in range(1, nk):           # θ̇ (i = 0) has no damping
        if damping[i] != 0.0:
            r = rho(phases.V[p, nk + i])
            Q_d += damping[i] * ((r * w[:, None]).T @ r)
    return hold, Q_d


def taylor_rows(phases: Phases) -> np.ndarray:
    """The Taylor rows of each phase, (2, 2m+3, (TAYLOR_MAX+1)(k+1)): entry ``[p, c, j(k+1) + r]``
    is the weight of ``z_c`` in the coefficient of t^j of output r over a (sub)step of phase p
    from its start, ``z = [Re y_1, Im y_1, …, Re y_m, Im y_m, u_c, σ, s]`` (the coordinates, the
    ground acceleration at the start and its slope, the pivot; m = ``lam.shape[1]``); output 0
    is the input row ``Re(o_P·y)``, output i ≥ 1 the velocity ``ż_i = Re(V[k+1+i]·y)``.

    The exact solution of each coordinate (the module docstring of :mod:`.propagation`) has
    the Taylor coefficients ``c_j = λʲ/j! y_0 + (β u_c + s γ) λʲ⁻¹/j! + β σ λʲ⁻²/j!`` (the
    last two from j = 1 and j = 2 on). A dense phase (expm fallback) has zero rows: its work is
    a quadrature."""
    m = phases.lam.shape[1]
    nk = phases.V.shape[1] // 2
    j = np.arange(TAYLOR_MAX + 1)
    fact = np.array([float(math.factorial(i)) for i in j])
    rows = np.zeros((2, 2 * m + 3, TAYLOR_MAX + 1, nk))
    for p in range(2):
        if (phases.Z_rock if p == ROCK else phases.Z_rest).shape[0] > 0:
            continue
        live = phases.sizes[p]
        lam, beta = phases.lam[p, :live], phases.beta[p, :live]
        gam = phases.gam_rock[:live] if p == ROCK else np.zeros(live, complex)
        out = np.vstack([phases.outputs[p, OUT_POWER, :live][None, :],       # (k+1, m')
                         phases.V[p, nk + 1:, :live]])
        power = lam[None, :] ** j[:, None]                                                  # λʲ
        a = out[None, :, :] * (power / fact[:, None])[:, None, :]                           # (j, r, m')
        rows[p, 0:2 * live:2] = a.real.transpose(2, 0, 1)
        rows[p, 1:2 * live:2] = -a.imag.transpose(2, 0, 1)
        lower = power[:-1] / fact[1:, None]                                                 # λʲ⁻¹/j!
        rows[p, 2 * m, 1:] = ((lower * beta[None, :]) @ out.T).real
        rows[p, 2 * m + 2, 1:] = ((lower * gam[None, :]) @ out.T).real
        rows[p, 2 * m + 1, 2:] = (((power[:-2] / fact[2:, None]) * beta[None, :]) @ out.T).real
    return np.ascontiguousarray(rows.reshape(2, 2 * m + 3, (TAYLOR_MAX + 1) * nk))
