"""The one exact first-order hold: a linear time-invariant system ``ẋ = A x + b u`` over a
step ``h`` with the input ``u`` linear between the step's ends (numpy; scipy's ``expm`` only
in the near-critical fallback; used by the integrator's coefficients, the SDOF spectra and
the paper's SDOF comparisons).

Algorithm. With ``u(τ) = u_0 + (u_1 − u_0) τ/h`` the exact solution is::

    x(τ) = e^{Aτ} x_0 + ∫_0^τ e^{A(τ−s)} b u(s) ds.

In the eigenbasis ``A = V Λ V⁻¹`` this is diagonal: with ``φ₁(z) = (eᶻ − 1)/z`` and
``φ₂(z) = (eᶻ − 1 − z)/z²`` each coordinate advances as
``y(τ) = e^{λτ} y_0 + β (u_0 τ φ₁(λτ) + σ τ² φ₂(λτ)) + γ τ φ₁(λτ)`` (``σ`` the input's
slope, ``β = V⁻¹ b``, ``γ`` a constant input's weight) — :func:`propagation_coefficients`.
Where the eigenbasis is ill-conditioned (near-critical damping) the same step is the
exponential of the augmented matrix ``[[A h, b h, 0], [0, 0, 1], [0, 0, 0]]``
(the construction of ``scipy.signal.lsim``) — :func:`augmented_exponential`.
"""
from __future__ import annotations

import functools
import math

import numpy as np

__all__ = ["TINY", "phi12", "propagation_coefficients", "flush_tiny", "augmented_exponential",
           "sdof_step", "PHI_SERIES_RADIUS"]

TINY = 1e-250
"""Parts of coordinates and coefficients below this are zero (SI units: far below any
physical quantity, far above the subnormal range that would slow the arithmetic)."""

PHI_SERIES_RADIUS = 1.0
"""Below this |z|, φ₁ and φ₂ are summed as power series (:data:`PHI_SERIES_TERMS` terms:
exact to rounding)."""
PHI_SERIES_TERMS = 20
_SERIES_DIVISORS = np.array([[[m + 1.0], [(m + 1.0) * (m + 2.0)]] for m in range(PHI_SERIES_TERMS)])


def phi12(z):
    """Vectorized φ₁(z) = (eᶻ − 1)/z, φ₂(z) = (eᶻ − 1 − z)/z² (series near 0)."""
    z = np.asarray(z, dtype=complex)
    p1 = np.empty_like(z)
    p2 = np.empty_like(z)
    small = np.abs(z) < PHI_SERIES_RADIUS
    zs = z[small]
    terms = np.empty((PHI_SERIES_TERMS, zs.size), complex)     # zᵐ/m!, each from the one before
    terms[0] = 1.0
    for m in range(PHI_SERIES_TERMS - 1):
        np.multiply(terms[m], zs, out=terms[m + 1])
        terms[m + 1] /= m + 1.0
    # φ₁ = Σ zᵐ/(m+1)!, φ₂ = Σ zᵐ/(m+2)!: the terms over (m+1) and (m+1)(m+2), summed in order of m
    p1[small], p2[small] = np.add.reduce(terms[:, None, :] / _SERIES_DIVISORS, axis=0)
    zl = z[~small]
    ez = np.exp(zl)
    p1[~small] = (ez - 1.0) / zl
    p2[~small] = (ez - 1.0 - zl) / (zl * zl)
    return p1, p2


def propagation_coefficients(lam, beta, gam, times, h):
    """For each time t in ``times`` within a step of length h, the coefficients of
    ``y(t) = E y_0 + A0 u_0 + A1 u_1 + s AC`` in the eigenbasis (``u_0, u_1`` the input at
    the step's ends, ``s`` the weight of the constant input ``gam``).

    lam, beta, gam : (n,) eigenvalues and input weights; times : (T,) in 0 ≤ t ≤ h [s].
    Returns E, A0, A1, AC, each (T, n) complex, parts below :data:`TINY` zeroed.
    """
    t = np.asarray(times, float)[:, None]
    z = lam[None, :] * t
    p1, p2 = phi12(z)
    E = np.exp(z)
    A1 = beta * t * t * p2 / h
    A0 = beta * t * p1 - A1
    AC = gam * t * p1
    return tuple(flush_tiny(np.stack((E, A0, A1, AC))))         # one pass over the four


def flush_tiny(c):
    """Zero the parts below TINY (subnormal arithmetic is ~100× slower, and they weigh nothing)."""
    return np.where(np.abs(c.real) < TINY, 0.0, c.real) + 1j * np.where(np.abs(c.imag) < TINY, 0.0, c.imag)


def augmented_exponential(A, b, h):
    """One exact step by the matrix exponential: ``x_1 = Ad x_0 + g_hold u_0 + g_ramp (u_1 − u_0)``.

    A : (n, n); b : (n,); h : step [s]. Returns ``(Ad, g_hold, g_ramp)``, shapes (n, n),
    (n,), (n,): the blocks of ``expm([[A h, b h, 0], [0, 0, 1], [0, 0, 0]])``.
    """
    import scipy.linalg  # here: a simulation never needs it (start-up)

    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    M = np.zeros((n + 2, n + 2))
    M[:n, :n] = A * h
    M[:n, n] = np.asarray(b, dtype=float) * h
    M[n, n + 1] = 1.0
    E = scipy.linalg.expm(M)
    return E[:n, :n], E[:n, n], E[:n, n + 1]


@functools.lru_cache(maxsize=4096)
def sdof_step(omega: float, zeta: float, h: float):
    """Exact one-step matrices of the SDOF ``ü + 2ζωu̇ + ω²u = −a`` for ``a`` linear over a
    step h: ``x_{k+1} = Φ x_k + Γ0 a_k + Γ1 a_{k+1}``, ``x = [u, u̇]``.

    In the eigenbasis of A (λ = ω(−ζ ± i√(1−ζ²))): Φ = V e^{Λh} V⁻¹,
    Γ_a = h V φ₁(Λh) V⁻¹ b, Γ_b = h V φ₂(Λh) V⁻¹ b, Γ0 = Γ_a − Γ_b, Γ1 = Γ_b; near
    critical damping (ζ > 0.99), where the eigenbasis degenerates, the augmented
    exponential. Returns Φ (2, 2), Γ0 (2,), Γ1 (2,).
    """
    if zeta > 0.99:
        A = np.array([[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]])
        Ad, g_hold, g_ramp = augmented_exponential(A, np.array([0.0, -1.0]), h)
        return Ad, g_hold - g_ramp, g_ramp
    wd = omega * math.sqrt(1.0 - zeta * zeta)
    lam = np.array([complex(-zeta * omega, wd), complex(-zeta * omega, -wd)])
    V = np.array([[1.0, 1.0], lam])
    Vi = np.array([[lam[1], -1.0], [-lam[0], 1.0]]) / (lam[1] - lam[0])
    zh = lam * h
    p1, p2 = phi12(zh)
    vb = Vi @ np.array([0.0, -1.0])
    Phi = ((V * np.exp(zh)) @ Vi).real
    ga = (h * (V * p1) @ vb).real
    gb = (h * (V * p2) @ vb).real
    return Phi, ga - gb, gb
