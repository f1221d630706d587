"""The energy balance of a run (compiled): the work of the ground and of damping over a
(sub)step — a nominal step in closed form (the Step's quadratic forms), a (sub)step of any
other length from the Taylor polynomial of the exact solution (its input work in closed
form, its damping work by 8 Gauss nodes on the polynomial, 6 on a short one; a dense
phase's, or a long one's, by Gauss quadrature on the exact solution) — and the kinetic
energy that impacts take.

The input power is ``P_in = −ü_g eᵀż`` (``OUT_POWER``), the damping power ``żᵀ C ż``
with the rocking-phase C's diagonal (the only damping of the modal coordinates); θ̇ has
no damping, so its term is skipped. :func:`taylor_work` and :func:`energy_quadrature` return
``(∫ P_in, ∫ P_d, |∫ P_in|)`` over a (sub)step, which the kernel adds up with :func:`add_work`;
:func:`block_work` adds those of a block of nominal steps itself, in their order (the last,
summed over the (sub)steps, is the gross input work: the scale of the balance).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .propagation import advance, dot_re, pivot_term
from .records import TAYLOR_MAX, WORK_DAMPING, WORK_GROSS, WORK_INPUT

__all__ = ["GAUSS_4", "GAUSS_6", "GAUSS_8", "QUADRATURE_ANGLES", "TAYLOR_ANGLE", "TAYLOR_REACH",
           "SIX_NODE_ANGLE", "ramp_gauss_error", "taylor_work", "node_damping", "taylor_order",
           "energy_quadrature", "node_power", "block_work", "impact_loss", "add_work"]


def _gauss(n):
    nodes, weights = np.polynomial.legendre.leggauss(n)
    return np.ascontiguousarray(nodes), np.ascontiguousarray(weights)


GAUSS_4, GAUSS_6, GAUSS_8 = _gauss(4), _gauss(6), _gauss(8)
"""Gauss–Legendre rules on [−1, 1] (nodes, weights) of the general path's quadrature and of
:func:`taylor_work`'s damping."""

QUADRATURE_ANGLES = (1.0, 4.0)
"""The largest turn ``2|λ|_max τ`` [rad] of a product of two coordinates over a (sub)step
whose work :func:`energy_quadrature` takes by 4 Gauss nodes in one panel (a dense phase's
short substep), and over each panel of 8 nodes beyond it. Measured on random states and
ramps of the test systems against 16 nodes on 8 panels, the relative error of a (sub)step by
8 nodes is at most 3.3e-13 at the second bound, and by 4 nodes 1.3e-6 at the first."""

TAYLOR_ANGLE = 2.0
"""The largest turn ``2|λ|_max τ`` [rad] over a (sub)step of a diagonal phase whose work
:func:`taylor_work` takes (beyond it, :func:`energy_quadrature`): a whole nominal step of
the section 4 buildings' full models (``|λ|_max h`` = 0.83 at h = 0.01 s), so their events'
substeps never fall back on advancing the solution to quadrature nodes."""

TAYLOR_REACH = np.array([0.0] * 3 + [(1e-17 * math.factorial(k + 1) / 2.0) ** (1.0 / (k - 1))
                                     for k in range(3, TAYLOR_MAX + 1)])
"""The largest |λτ| for which the Taylor polynomial of degree K is exact to 1e-17 of its
terms (index K): beyond the constant and the ramp's first terms, the coefficient of tʲ is
``c_2 (λτ)ʲ⁻² 2/j!``, so what degree K leaves out is at most about ``2|λτ|ᴷ⁻¹/(K+1)!`` of c_2."""
assert TAYLOR_REACH[TAYLOR_MAX] >= 0.5 * TAYLOR_ANGLE


def ramp_gauss_error(n, z):
    """The relative error of n Gauss–Legendre nodes on ``∫₀¹ p(s)² ds`` for the response to a
    ramp over a turn z = |λτ|, ``p(s) = 2(e^{zs} − 1 − zs)/z² = Σ_{j≥2} 2 zʲ⁻² sʲ/j!``: of a
    substep's terms, the one whose coefficients fall off slowest (:data:`TAYLOR_REACH`). The
    rule's remainder ``f⁽²ⁿ⁾(ξ) (n!)⁴/((2n+1) ((2n)!)³)`` with the leading term of f = p²,
    ``4 z²ⁿ⁻⁴ (4ⁿ − 2 − 4n) s²ⁿ/(2n)!`` (the sum of ``1/(j! l!)`` over j + l = 2n, j, l ≥ 2), over
    ``∫p² ≈ 1/5``. Computed in 50 digits (``benchmarks/gauss_nodes.py``), the error is at most
    1.6× this estimate for 4, 5, 6 and 8 nodes at z ≤ 1 (real z the worst), and at most 1.1× it
    at SIX_NODE_ANGLE for complex z of six phases from 0 to 3.1 rad."""
    return (20.0 * z ** (2 * n - 4) * (4 ** n - 2 - 4 * n) * math.factorial(n) ** 4
            / ((2 * n + 1) * math.factorial(2 * n) ** 3))


SIX_NODE_ANGLE = 2.0 * (ramp_gauss_error(8, 0.5 * TAYLOR_ANGLE) / ramp_gauss_error(6, 1.0)) ** (1.0 / 8)
"""The largest turn ``2|λ|_max τ`` [rad] (≈ 0.37) over which :func:`taylor_work` takes the
damping work by 6 Gauss nodes instead of 8: there they leave out no more than 8 leave out at
TAYLOR_ANGLE (about 2e-17 of it, :func:`ramp_gauss_error`). Three quarters of the substeps of
a podium's full model between its chattering impacts are this short (under the noise record)."""

_INVERSE = np.array([0.0] + [1.0 / j for j in range(1, TAYLOR_MAX + 3)])
_NODE_WEIGHTS = 0.5 * GAUSS_8[1]
_NODE_POWERS = np.array([(0.5 * (1.0 + GAUSS_8[0])) ** j for j in range(TAYLOR_MAX + 1)])
_NODE_WEIGHTS_6 = 0.5 * GAUSS_6[1]
_NODE_POWERS_6 = np.array([(0.5 * (1.0 + GAUSS_6[0])) ** j for j in range(TAYLOR_MAX + 1)])
"""The 8 (and 6) Gauss–Legendre weights on (0, 1) and the powers sʲ of their nodes,
(TAYLOR_MAX+1, 8) and (TAYLOR_MAX+1, 6): a velocity's value at node g is ``Σ_j α_j s_gʲ``."""


@njit(cache=True, fastmath={"contract"})
def taylor_work(rows, damp, flat, n, sgn, tau, uc, slope, lam_max, scratch):
    """∫ input power, ∫ damping power and |∫ input power| over (0, τ) from the Taylor
    polynomial in t of the exact solution (a diagonal phase; ``rows`` its Taylor rows,
    :func:`~rockflex.engine.coefficients.taylor_rows`, ``flat`` the state y read as floats,
    ``n`` = 2m its live parts, ``damp`` the diagonal of C, ``scratch`` (2, (TAYLOR_MAX+2)(k+1))).
    For |λ|τ ≤ 1 the polynomial of :func:`taylor_order`'s degree K is the solution to 1e-17
    of its terms.

    The coefficients of tʲ of the input row, P_j, and of each velocity, A_ij, are one product
    of the rows with ``z = [y, u_c, σ, s]`` (a column of the rows per entry of z, two a pass,
    across all coefficients: the compiler vectorizes it). The input work is then exact,
    ``W_in = −Σ_j P_j (u_c τʲ⁺¹/(j+1) + σ τʲ⁺²/(j+2))``; the damping work is 8 Gauss–Legendre
    nodes on the polynomial, ``W_d = τ Σ_i c_i Σ_g w_g (Σ_j α_ij s_gʲ)²`` with ``α_ij = A_ij τʲ``.
    The damping power is a sum of exponentials whose rates are sums of two eigenvalues, at
    most ``2|λ|_max τ`` ≤ TAYLOR_ANGLE = 2 over (0, τ), which 8 nodes integrate to about 2e-17
    of it (the response to the ramp, :func:`ramp_gauss_error`, 3.4e-17 in 50 digits): as exact
    as the polynomial itself, for the 8·(K+1) products a velocity where the exact integral of
    the polynomial (its coefficients' Hilbert form) took (K+1)², and with its 8 sums in
    registers (two thirds of a full 10-story model's substep went to that form). A substep
    that turns by at most SIX_NODE_ANGLE takes 6 nodes, which leave out no more there.
    O((2m+3)(K+1)(k+1)) for the coefficients and O(8 k K) for the damping.

    Each product and the sum it goes into are one fused multiply-add where the machine has one
    (``fastmath={"contract"}``, and no other licence: every sum keeps its order): one rounding
    where there were two."""
    nk = damp.size
    k1 = taylor_order(lam_max * tau) + 1
    q = k1 * nk
    f = rows.shape[0] - 3
    out, pw = scratch[0], scratch[1]
    r_u, r_s, r_p = rows[f], rows[f + 1], rows[f + 2]
    for i in range(q):                                 # the inputs' terms, then the columns of y
        out[i] = r_u[i] * uc + r_s[i] * slope + r_p[i] * sgn
    c = 0
    while c + 1 < n:                                   # two columns a pass: half the stores
        za, zb, ca, cb = flat[c], flat[c + 1], rows[c], rows[c + 1]
        for i in range(q):
            out[i] = (out[i] + ca[i] * za) + cb[i] * zb
        c += 2
    if c < n:
        za, ca = flat[c], rows[c]
        for i in range(q):
            out[i] += ca[i] * za
    t = 1.0
    for j in range(k1 + 1):                            # τʲ
        pw[j] = t
        t *= tau
    w_in = 0.0
    for j in range(k1):
        w_in += out[j * nk] * pw[j + 1] * (uc * _INVERSE[j + 1] + slope * tau * _INVERSE[j + 2])
    if 2.0 * lam_max * tau <= SIX_NODE_ANGLE:          # a short substep: 6 nodes do
        w_d = node_damping(out, pw, damp, nk, k1, _NODE_WEIGHTS_6, _NODE_POWERS_6, True)
    else:
        w_d = node_damping(out, pw, damp, nk, k1, _NODE_WEIGHTS, _NODE_POWERS, False)
    return -w_in, tau * w_d, abs(w_in)


@njit(cache=True, fastmath={"contract"}, inline="always")
def node_damping(out, pw, damp, nk, k1, w, S, six):
    """:func:`taylor_work`'s ``Σ_i c_i Σ_g w_g (Σ_j α_ij s_gʲ)²`` from the coefficients ``out``
    and the powers τʲ ``pw``, by the 8 nodes of weights w and powers S, or the first 6 of
    theirs (``six``, a constant where it is inlined: the two last sums are left out). Each
    node's sum is a register of its own; θ̇ (i = 0) has no damping."""
    w_d = 0.0
    for i in range(1, nk):
        v0 = v1 = v2 = v3 = v4 = v5 = v6 = v7 = 0.0    # the velocity at the nodes
        for j in range(k1):
            a, s = out[j * nk + i] * pw[j], S[j]
            v0 += a * s[0]
            v1 += a * s[1]
            v2 += a * s[2]
            v3 += a * s[3]
            v4 += a * s[4]
            v5 += a * s[5]
            if not six:
                v6 += a * s[6]
                v7 += a * s[7]
        x = (w[0] * v0 * v0 + w[1] * v1 * v1 + w[2] * v2 * v2 + w[3] * v3 * v3 + w[4] * v4 * v4
             + w[5] * v5 * v5)
        if not six:
            x = x + w[6] * v6 * v6
            x = x + w[7] * v7 * v7
        w_d += damp[i] * x
    return w_d


@njit(cache=True, inline="always")
def taylor_order(z):
    """The degree K of the Taylor polynomial for |λτ| ≤ z over a (sub)step: the smallest
    whose remainder is below 1e-17 of the terms (:data:`TAYLOR_REACH`)."""
    k = 3
    while k < TAYLOR_MAX and z > TAYLOR_REACH[k]:
        k += 1
    return k


@njit(cache=True)
def energy_quadrature(prop, power_row, V_columns, sgn, y0, tau, uc, slope, damp, lam_max, state, v):
    """∫ input power, ∫ damping power and |∫ input power| over (0, τ) by Gauss–Legendre on
    the exact solution (``power_row``: the OUT_POWER row, ``V_columns`` the phase's V by
    column for its live coordinates (m, 2, n), ``lam_max`` its largest |λ|; ``state`` (m,)
    complex and ``v`` (k+1,) scratch), one :func:`~rockflex.engine.propagation.advance` a
    node: 4 nodes where the fastest product of two coordinates turns by at most
    :data:`QUADRATURE_ANGLES` [0] radians (a dense phase's short substep), else 8 on each
    panel of at most [1] radians."""
    angle = 2.0 * lam_max * tau
    if angle <= QUADRATURE_ANGLES[0]:
        nodes, weights = GAUSS_4
        panels = 1
    else:
        nodes, weights = GAUSS_8
        panels = int(angle / QUADRATURE_ANGLES[1]) + 1
    w_in = 0.0
    w_d = 0.0
    width = tau / panels
    for pnl in range(panels):
        left = pnl * width
        for g in range(nodes.size):
            tg = left + 0.5 * width * (1.0 + nodes[g])
            advance(prop, sgn, y0, tg, uc, slope, state)
            p_in, p_d = node_power(power_row, V_columns, damp, state, v)
            w_in -= 0.5 * width * weights[g] * (uc + slope * tg) * p_in
            w_d += 0.5 * width * weights[g] * p_d
    return w_in, w_d, abs(w_in)


@njit(cache=True, forceinline=True)
def node_power(power_row, V_columns, damp, y, v):
    """The input row's output Re(o_P·y) and the damping power ``Σ c_i ż_i²`` in the state y.
    The velocities ``ż = Re(V[nk:] y)`` are formed column by column into ``v``: one
    multiply-add over all velocities per coordinate, independent across the velocities (the
    compiler vectorizes it), where a dot product per velocity was one chain of sums. Each
    velocity's sum runs over the coordinates in the same order either way: the same numbers."""
    nv = damp.size
    for i in range(nv):
        v[i] = 0.0
    for j in range(V_columns.shape[0]):
        yr, yi = y[j].real, y[j].imag
        re, im = V_columns[j, 0], V_columns[j, 1]
        for i in range(1, nv):                         # θ̇ (i = 0) has no damping
            v[i] += re[nv + i] * yr - im[nv + i] * yi
    pd = 0.0
    for i in range(1, nv):
        pd += damp[i] * v[i] * v[i]
    return dot_re(power_row, y), pd


@njit(cache=True)
def block_work(hold, Q, coupled, block_z, block_u, forms, nb, n, pivoted, acc):
    """acc[WORK_INPUT, WORK_DAMPING, WORK_GROSS] += the work of ``nb`` nominal steps of one
    phase, in their order, in closed form: the Step's forms of ``[z, u_0, u_1, s]``
    (:func:`~rockflex.engine.coefficients.work_forms`), step k's ``z = [Re y_1, Im y_1, …]``
    (its phase's n live coordinates at its start, the complex y read as floats) in column k
    of ``block_z`` and its ``u_0, u_1`` and pivot s in column k of ``block_u``; ``forms``
    (3 + n, :data:`~rockflex.engine.records.STEP_BLOCK`) scratch. The steps may come from
    several runs of fast steps, about either pivot (an impact between them).

    A step's input work is ``u_0 p_0 + u_1 p_1`` with ``p = H [z, u, s]`` and its damping
    work ``zᵀQ_zz z + 2 zᵀQ_zu u + uᵀQ_uu u``. An uncoupled phase (rest: its modes'
    velocities are independent) reads Q_zz in its 2×2 diagonal blocks, O(m); a coupled one
    forms ``v_r = 2 (Q_zu u)_r + Q_rr z_r + 2 Σ_{c<r} Q_rc z_c`` row by row, two columns of
    Q_zz's lower triangle a pass (the symmetric Q_zz: n(n−1)/2 products a step, where all of
    it took n²), then ``z·v``. Every loop over the steps is innermost (the vector lanes); each
    step's sums run over its coordinates in the same order as for one step alone, so each
    step's numbers are those of the block of that step alone, to the bit. ``pivoted``: False
    at rest, whose forms' s entries are zero (each s term is then −0.0, the identity of
    addition: :func:`~rockflex.engine.propagation.pivot_term`); every coefficient is read
    once a block, outside the loops over its steps."""
    f = hold.shape[1] - 3
    p0, p1, wd = forms[0], forms[1], forms[2]
    U0, U1, S = block_u[0], block_u[1], block_u[2]
    h0, h1 = hold[0], hold[1]
    Qf0, Qf1, Qf2 = Q[f], Q[f + 1], Q[f + 2]
    a0, b0, c0 = hold[0, f], hold[0, f + 1], hold[0, f + 2]
    a1, b1, c1 = hold[1, f], hold[1, f + 1], hold[1, f + 2]
    q00, q01, q02 = Qf0[f], Qf0[f + 1], Qf0[f + 2]
    q11, q12, q22 = Qf1[f + 1], Qf1[f + 2], Qf2[f + 2]
    for k in range(nb):                                # the u-only terms
        u0, u1, s = U0[k], U1[k], S[k]
        p0[k] = a0 * u0 + b0 * u1 + pivot_term(c0, s, pivoted)
        p1[k] = a1 * u0 + b1 * u1 + pivot_term(c1, s, pivoted)
        w = (q00 * u0 + 2.0 * (q01 * u1 + pivot_term(q02, s, pivoted))) * u0
        wd[k] = w + ((q11 * u1 + 2.0 * pivot_term(q12, s, pivoted)) * u1
                     + pivot_term(pivot_term(q22, s, pivoted), s, pivoted))
    if coupled:
        for r in range(n):
            fr0, fr1, fr2 = Qf0[r], Qf1[r], Qf2[r]
            q, zr, v, row = Q[r, r], block_z[r], forms[3 + r], Q[r]
            for k in range(nb):
                v[k] = 2.0 * (fr0 * U0[k] + fr1 * U1[k] + pivot_term(fr2, S[k], pivoted)) + q * zr[k]
            c = 0                                      # Q_zz's lower triangle, doubled (Q is symmetric)
            while c + 1 < r:
                qa, za, qb, zb = 2.0 * row[c], block_z[c], 2.0 * row[c + 1], block_z[c + 1]
                for k in range(nb):
                    v[k] = (v[k] + qa * za[k]) + qb * zb[k]
                c += 2
            if c < r:
                qa, za = 2.0 * row[c], block_z[c]
                for k in range(nb):
                    v[k] += qa * za[k]
            g0, g1 = h0[r], h1[r]
            for k in range(nb):
                wd[k] += zr[k] * v[k]
                p0[k] += g0 * zr[k]
                p1[k] += g1 * zr[k]
    else:
        for j in range(n >> 1):
            a, b = 2 * j, 2 * j + 1
            qaa, qab, qbb = Q[a, a], Q[a, b], Q[b, b]
            fa0, fa1, fa2 = Qf0[a], Qf1[a], Qf2[a]
            fb0, fb1, fb2 = Qf0[b], Qf1[b], Qf2[b]
            ga0, gb0, ga1, gb1 = h0[a], h0[b], h1[a], h1[b]
            za, zb = block_z[a], block_z[b]
            for k in range(nb):
                x, y, u0, u1, s = za[k], zb[k], U0[k], U1[k], S[k]
                wd[k] += (x * (qaa * x + 2.0 * (qab * y + fa0 * u0 + fa1 * u1 + pivot_term(fa2, s, pivoted)))
                          + y * (qbb * y + 2.0 * (fb0 * u0 + fb1 * u1 + pivot_term(fb2, s, pivoted))))
                p0[k] += ga0 * x + gb0 * y
                p1[k] += ga1 * x + gb1 * y
    w_in, w_d, w_gross = acc[WORK_INPUT], acc[WORK_DAMPING], acc[WORK_GROSS]
    for k in range(nb):                                # the sums, step by step in order
        w = U0[k] * p0[k] + U1[k] * p1[k]
        w_in += w
        w_d += wd[k]
        w_gross += abs(w)
    acc[WORK_INPUT], acc[WORK_DAMPING], acc[WORK_GROSS] = w_in, w_d, w_gross


@njit(cache=True, forceinline=True)
def add_work(acc, w):
    """acc[WORK_INPUT, WORK_DAMPING, WORK_GROSS] += the three integrals ``w`` of a (sub)step."""
    acc[WORK_INPUT] += w[0]
    acc[WORK_DAMPING] += w[1]
    acc[WORK_GROSS] += w[2]


@njit(cache=True)
def impact_loss(mass, before, x, nk):
    """The kinetic energy an impact takes, ½ ż₋ᵀ M ż₋ − ½ ż₊ᵀ M ż₊, from the velocities
    before (``before``) and after (``x[nk:]``) as ½ (ż₋ − ż₊)ᵀ M (ż₋ + ż₊): from the jump
    itself, so a small loss is not the difference of two large energies, and one row of M
    for each velocity that jumps (a restitution impact changes θ̇ alone: O(k), where the two
    energies were O(k²) each; a podium's full model has tens of thousands of impacts)."""
    loss = 0.0
    for a in range(nk):
        jump = before[a] - x[nk + a]
        if jump != 0.0:
            row = mass[a]
            acc = 0.0
            for b in range(nk):
                acc += row[b] * (before[b] + x[nk + b])
            loss += 0.5 * jump * acc
    return loss
