"""The exact solution of one linear phase (compiled): advance it, and read outputs off it.

Between events every phase is linear time-invariant and the ground acceleration is
linear between samples, so in the eigenbasis ``y = W x`` of the phase's state matrix
the solution over a time ``τ`` from a state ``y_0`` is exact and diagonal::

    y(τ) = e^{λτ} y_0 + β (u_c τ φ₁(λτ) + σ τ² φ₂(λτ)) + s γ τ φ₁(λτ)

with ``φ₁(z) = (eᶻ − 1)/z``, ``φ₂(z) = (eᶻ − 1 − z)/z²``, ``u_c`` the ground
acceleration at the start, ``σ`` its slope, ``β = W b_g``, ``γ = W b_r`` and ``s`` the
pivot (the first-order hold of :mod:`rockflex.model.first_order_hold`, evaluated at any
τ). Every output is a linear functional ``Re(o·y)``. A phase whose eigenbasis is
ill-conditioned is *dense*: y = x, advanced by the exponential of its augmented matrix.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.first_order_hold import TINY

__all__ = ["EXPM_TERMS", "PHI_LENGTHS", "SERIES_SIZE", "angle2", "exp_phi", "phi_terms", "largest_angle2",
           "advance_by_series", "hold_solution", "matmul_into", "expm", "advance_dense",
           "advance", "dot_re", "dot_re_rate", "to_state", "to_modal", "fast_step_outputs", "copy_into",
           "flush_tiny_parts"]

_INV_FACT2 = np.array([1.0 / math.factorial(m + 2) for m in range(18)])   # φ₂ = Σ zᵐ/(m+2)!


@njit(cache=True, inline="always")
def angle2(z):
    """|z|², as every series length is chosen from it (:func:`phi_terms`)."""
    return z.real * z.real + z.imag * z.imag


@njit(cache=True, inline="always")
def exp_phi(z):
    """eᶻ, φ₁(z), φ₂(z) without cancellation near z = 0: there φ₂ by Horner's rule with
    as many terms as |z| needs for full precision (|z|ᵗ/(t+2)! < 1e-17), then
    φ₁ = 1 + z φ₂ and eᶻ = 1 + z φ₁."""
    r2 = angle2(z)                              # compared with the squared bounds
    if r2 < 1.0:
        top = phi_terms(r2)
        p2 = complex(_INV_FACT2[top])
        for m in range(top - 1, -1, -1):
            p2 = p2 * z + _INV_FACT2[m]
        p1 = 1.0 + z * p2
        return 1.0 + z * p1, p1, p2
    ez = np.exp(z)
    iz = 1.0 / z
    p1 = (ez - 1.0) * iz
    return ez, p1, (p1 - 1.0) * iz


@njit(cache=True, inline="always")
def phi_terms(r2):
    """The Horner terms of φ₂(z) for |z|² = r2 < 1 (:func:`exp_phi`)."""
    if r2 > 0.0625:                               # |z| > 0.25
        return 17
    if r2 > 2.5e-3:                               # |z| > 0.05
        return 12
    if r2 > 2.5e-5:                               # |z| > 5e-3
        return 8
    if r2 > 1e-8:                                 # |z| > 1e-4
        return 5
    return 3


PHI_LENGTHS = (3, 5, 8, 12, 17)
"""The numbers of Horner terms :func:`phi_terms` picks. :func:`advance_by_series` is compiled
once for each, as a loop of that constant length over every coordinate: the compiler unrolls
it and the coordinates' chains of products overlap, where a loop whose length is known only
at run time (and a call of ``np.exp`` in the same loop) ran them one after another — 2.0–2.3×
slower for the 12 coordinates of the 10-story model's rocking phase."""


def _series_at(terms):
    """:func:`advance`'s coordinates for a time at which the longest series has ``terms``
    terms, each coordinate's own shorter one padded with zero coefficients until its first
    term (0·z + 0 is 0): the numbers of :func:`exp_phi`, to the bit."""
    @njit(inline="always")
    def series(lam, beta, gam, sgn, y0, tau, uc, slope, out):
        for i in range(lam.size):
            z = lam[i] * tau
            n = phi_terms(angle2(z))
            p2 = complex(_INV_FACT2[terms] if n == terms else 0.0)
            for m in range(terms - 1, -1, -1):
                p2 = p2 * z + (_INV_FACT2[m] if m <= n else 0.0)
            p1 = 1.0 + z * p2
            out[i] = hold_solution(1.0 + z * p1, p1, p2, y0[i], beta[i], gam[i], tau, uc, slope, sgn)
    return series


_at_3, _at_5, _at_8, _at_12, _at_17 = (_series_at(n) for n in PHI_LENGTHS)

SERIES_SIZE = 8
"""The fewest coordinates for which :func:`advance` takes :func:`advance_by_series`. A phase
with fewer (the surrogate's three) runs each coordinate's own series, shorter for its slow
coordinates than the fastest one's: padded to the fastest one's, the surrogate's ``advance``
was 15 % slower. The series' code beside its loop still costs it about 10 ns an ``advance``
(4–11 % of the podium surrogate's run under 3,000 s of noise, benchmarks/RESULTS-engine.md)."""


@njit(cache=True, inline="always")
def largest_angle2(lam, tau):
    """max |λ τ|² over the phase's eigenvalues (:func:`angle2`)."""
    r2 = 0.0
    for i in range(lam.size):
        z = lam[i] * tau
        r2 = max(r2, angle2(z))
    return r2


@njit(cache=True, inline="always")
def hold_solution(ez, p1, p2, y0, beta, gam, tau, uc, slope, sgn):
    """One coordinate's y(τ) from y0 by its ``e^{λτ}, φ₁(λτ), φ₂(λτ)`` (the module
    docstring's formula)."""
    return ez * y0 + beta * (uc * tau * p1 + slope * tau * tau * p2) + sgn * gam * tau * p1


EXPM_TERMS = 18
"""Taylor terms of the matrix exponential after scaling to norm ≤ 1/2 (error < 1e-21)."""


@njit(cache=True)
def matmul_into(A, B, out):
    """out ← A B (square, out apart from A and B): the kernel allocates nothing."""
    n = A.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = 0.0
        for k in range(n):
            a = A[i, k]
            for j in range(n):
                out[i, j] += a * B[k, j]


@njit(cache=True)
def expm(Z, tau, scratch):
    """scratch[0] ← exp(Zτ) by scaling and squaring of its Taylor series (Horner's rule);
    ``scratch`` (3, n, n) is its workspace (the kernel allocates nothing)."""
    n = Z.shape[0]
    F, X, T = scratch[0], scratch[1], scratch[2]
    norm = 0.0
    for i in range(n):
        row = 0.0
        for j in range(n):
            row += abs(Z[i, j])
        norm = max(norm, row * tau)
    squarings = 0
    while norm > 0.5:
        norm *= 0.5
        squarings += 1
    scale = tau / 2.0**squarings
    for i in range(n):
        for j in range(n):
            X[i, j] = Z[i, j] * scale
            F[i, j] = 1.0 if i == j else 0.0
    for term in range(EXPM_TERMS, 0, -1):       # F ← I + X F / term
        matmul_into(X, F, T)
        for i in range(n):
            for j in range(n):
                F[i, j] = (1.0 if i == j else 0.0) + T[i, j] / term
    for _ in range(squarings):
        matmul_into(F, F, T)
        for i in range(n):
            for j in range(n):
                F[i, j] = T[i, j]


@njit(cache=True)
def advance_dense(Z, scratch, sgn, y0, tau, uc, slope, out):
    """out ← x(τ) of a dense phase (y = x): the exponential of its augmented matrix
    ``Z`` acting on ``[x, ü_g, ü_g', s]`` (the expm fallback; ``scratch`` its workspace)."""
    n = Z.shape[0] - 3
    expm(Z, tau, scratch)
    F = scratch[0]
    for i in range(n):
        acc = F[i, n] * uc + F[i, n + 1] * slope + F[i, n + 2] * sgn
        for j in range(n):
            acc += F[i, j] * y0[j].real
        out[i] = acc


@njit(cache=True, forceinline=True)
def advance(prop, sgn, y0, tau, uc, slope, out):
    """out ← y(τ) from y0 by the phase's :class:`~rockflex.engine.records.Propagator`
    (see the module docstring); a dense phase by :func:`advance_dense`, one of at least
    :data:`SERIES_SIZE` coordinates by :func:`advance_by_series` where it can, else each
    coordinate by :func:`exp_phi`."""
    lam, beta, gam, Z, scratch = prop
    if Z.shape[0] > 0:
        advance_dense(Z, scratch, sgn, y0, tau, uc, slope, out)
        return
    if lam.size >= SERIES_SIZE and advance_by_series(lam, beta, gam, sgn, y0, tau, uc, slope, out):
        return
    for i in range(lam.size):
        ez, p1, p2 = exp_phi(lam[i] * tau)
        out[i] = hold_solution(ez, p1, p2, y0[i], beta[i], gam[i], tau, uc, slope, sgn)


@njit(cache=True)
def advance_by_series(lam, beta, gam, sgn, y0, tau, uc, slope, out):
    """:func:`advance` (the same numbers, to the bit) by φ₂'s series of one constant length
    for every coordinate (:data:`PHI_LENGTHS`, :func:`_series_at`) when every |λτ| < 1;
    False, ``out`` untouched, where some coordinate takes eᶻ itself (:func:`exp_phi`)."""
    r2 = largest_angle2(lam, tau)
    if r2 >= 1.0:
        return False
    terms = phi_terms(r2)
    if terms == 17:
        _at_17(lam, beta, gam, sgn, y0, tau, uc, slope, out)
    elif terms == 12:
        _at_12(lam, beta, gam, sgn, y0, tau, uc, slope, out)
    elif terms == 8:
        _at_8(lam, beta, gam, sgn, y0, tau, uc, slope, out)
    elif terms == 5:
        _at_5(lam, beta, gam, sgn, y0, tau, uc, slope, out)
    else:
        _at_3(lam, beta, gam, sgn, y0, tau, uc, slope, out)
    return True


@njit(cache=True)
def dot_re(o, y):
    """Re(o · y): the output of row ``o`` in the state ``y``."""
    acc = 0.0
    for i in range(o.size):
        acc += o[i].real * y[i].real - o[i].imag * y[i].imag
    return acc


@njit(cache=True, forceinline=True)
def dot_re_rate(o, prop, sgn, y, u):
    """Re(o · ẏ) with ẏ = λ y + β u + s γ (a dense phase: ẏ = A y + b_g u + s b_r)."""
    lam, beta, gam, Zp, _ = prop
    acc = 0.0
    if Zp.shape[0] > 0:
        n = Zp.shape[0] - 3
        for i in range(n):
            v = Zp[i, n] * u + Zp[i, n + 2] * sgn
            for j in range(n):
                v += Zp[i, j] * y[j].real
            acc += o[i].real * v
        return acc
    for i in range(o.size):
        v = lam[i] * y[i] + beta[i] * u + sgn * gam[i]
        acc += o[i].real * v.real - o[i].imag * v.imag
    return acc


@njit(cache=True)
def to_state(V_columns, y, x):
    """x ← Re(V y), V by column (``V_columns[j, 0 | 1, i] = Re | Im V[i, j]``,
    :class:`~rockflex.model.hybrid.Phases`): one multiply-add over the whole state per
    coordinate, which the compiler vectorizes. Each entry's sum runs over the coordinates in
    order, as a dot product per entry would (a chain of sums each): the same numbers."""
    for i in range(x.size):
        x[i] = 0.0
    for j in range(y.size):
        yr, yi = y[j].real, y[j].imag
        re, im = V_columns[j, 0], V_columns[j, 1]
        for i in range(x.size):
            x[i] += re[i] * yr - im[i] * yi


@njit(cache=True)
def to_modal(W_columns, x, y):
    """y ← W x, W by column (``W_columns[j, 2i | 2i+1] = Re | Im W[i, j]``): one
    multiply-add over y's parts per entry of x, into y read as floats (the same numbers as
    the complex sums of W's rows, entry by entry and in the same order)."""
    yf = y.view(np.float64)
    for i in range(yf.size):
        yf[i] = 0.0
    for j in range(x.size):
        xj = x[j]
        col = W_columns[j]
        for i in range(yf.size):
            yf[i] += col[i] * xj


@njit(cache=True)
def fast_step_outputs(E, C0, C1, CC, sgn, y, u0, u1, out, ra, rb, rc, rd, pivoted, keep, block, col):
    """One nominal step (out ← E y + C0 u_0 + C1 u_1 + s CC) and four outputs Re(r·out),
    in one pass; ``y`` and ``out`` are the coordinates read as floats, (2m,)
    ``[Re y_1, Im y_1, …]``. ``pivoted`` (a constant where it is inlined): False at rest,
    whose s and CC are zero — the term is left out (:func:`pivot_term`), two loads and two
    products a coordinate. ``keep`` (a constant there too): y also into column ``col`` of
    ``block`` (2m, ·), the energy balance's block of steps, from the registers the step
    reads it into (a copy after the step took 3 ns a 2DOF step at rest, 11 ns the full
    model's).

    Written in real arithmetic: a complex coefficient times a real input is two products,
    where complex arithmetic would multiply by its zero imaginary part too (the same sums in
    the same order, so the same numbers). The state is read and written by parts: a complex
    load of two parts just stored one by one waits for both stores (no store forwarding),
    and from one step to the next that wait was a third of a 2DOF step at rest in a loop of
    its own (20 → 14 ns; 4 % of a sweep's batch at rest)."""
    a = 0.0
    b = 0.0
    c = 0.0
    d = 0.0
    for i in range(E.size):
        e, p, q = E[i], C0[i], C1[i]
        zr, zi = y[2 * i], y[2 * i + 1]
        if keep:                                       # the step's start state, into its block column
            block[2 * i, col] = zr
            block[2 * i + 1, col] = zi
        vr = e.real * zr - e.imag * zi + p.real * u0 + q.real * u1 + pivot_term(CC[i].real, sgn, pivoted)
        vi = e.real * zi + e.imag * zr + p.imag * u0 + q.imag * u1 + pivot_term(CC[i].imag, sgn, pivoted)
        out[2 * i] = vr
        out[2 * i + 1] = vi
        a += ra[i].real * vr - ra[i].imag * vi
        b += rb[i].real * vr - rb[i].imag * vi
        c += rc[i].real * vr - rc[i].imag * vi
        d += rd[i].real * vr - rd[i].imag * vi
    return a, b, c, d


@njit(cache=True, forceinline=True)
def pivot_term(coefficient, sgn, pivoted):
    """``coefficient · s``, a term of the pivot's constant input, or −0.0 where the phase has
    none (``pivoted`` False: at rest s and its coefficients are zero). −0.0 is the identity of
    addition (x + −0.0 is x for every x), so the compiler drops the term and its loads; adding
    the zero product instead would change no number but the sign of a zero sum."""
    return coefficient * sgn if pivoted else -0.0


@njit(cache=True, forceinline=True)
def copy_into(out, a):
    """out[:] ← a, entry by entry (the kernel runs without numba's runtime, whose slice
    assignment it would need)."""
    for i in range(a.size):
        out[i] = a[i]


@njit(cache=True)
def flush_tiny_parts(y):
    """Zero the parts of y below TINY: a free vibration decaying in a long zero tail
    would otherwise end in subnormal numbers, whose arithmetic is ~100× slower (and
    which round to themselves under the decay, so they never reach zero)."""
    for i in range(y.size):
        re, im = y[i].real, y[i].imag
        if abs(re) < TINY or abs(im) < TINY:
            y[i] = complex(0.0 if abs(re) < TINY else re, 0.0 if abs(im) < TINY else im)
