"""Vibration properties of the uplifted system (paper §2.5).

Damping is dropped (DESIGN.md §1 note 7): the uplifted frequencies are those of the
undamped rocking-phase pencil ``(K, M)``. Its ``K`` has the negative entry ``−K_θ``, so
one eigenvalue ``λ_0 = ω*²`` is negative (the unstable rocking mode) and the other N are
the uplifted frequencies ``ω*_n``, one in each interval ``(ω_n, ω_{n+1})``
(``ω_{N+1} = ∞``).

Two independent computations are made and compared:

- the secular equation (Eq 28 foundation, Eq 30 podium), written for both as
  ``p²/λ − 1 = Σ_i w_i λ / (ω_i² − λ)`` with ``w_i = m*_i a_i² / I`` (``a_i = h*_i`` on a
  foundation, ``2H`` on a podium), one root bracketed per interval and solved by Brent's
  method; mode shapes by Eq 26 / Eq 29;
- the generalized symmetric eigenproblem of the rocking-phase matrices, by LAPACK
  (:func:`rocking_phase_eigenvalues`).

With the P-Δ coupling of a foundation (``K[θ, D_n] = −g m*_n``, model/gravity.py) the
rows of D give ``D_n = (λ a_n + g) θ / (ω_n² − λ)`` and the θ row the same secular
equation with the lever ``a_n`` replaced by ``a_n + g/λ``:
``p²/λ − 1 = Σ_i (m*_i/I) (a_i + g/λ)² λ / (ω_i² − λ)`` (:func:`p_delta_secular_roots`);
the pencil is still symmetric with M positive definite, so the roots still interlace.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from ..display import html_table
from .rocking import RockingSystem


@dataclass(frozen=True)
class UpliftedModes:
    """Uplifted vibration properties.

    Attributes
    ----------
    fixed_frequencies : (N,) fixed-base ω_n [rad/s]
    frequencies : (N,) uplifted ω*_n [rad/s], ascending (secular equation)
    ratios : (N,) ω*_n / ω_n
    rocking_eigenvalue : the negative eigenvalue λ_0 [s⁻²] of the rocking mode
    shapes : (N+1, N+1) mode shapes in physical coordinates ``[θ, u_1 … u_N]``, one per
        column, the rocking mode first; each scaled to unit generalized mass
        (``φᵀ M φ = 1``) with a positive θ entry
    eigen_frequencies : (N,) ω*_n from the generalized eigenproblem [rad/s]
    eigen_rocking_eigenvalue : λ_0 from the generalized eigenproblem [s⁻²]
    max_relative_difference : largest relative difference between the two methods
        over all N + 1 eigenvalues
    p2 : rocking frequency squared [s⁻²]
    """

    fixed_frequencies: np.ndarray
    frequencies: np.ndarray
    ratios: np.ndarray
    rocking_eigenvalue: float
    shapes: np.ndarray
    eigen_frequencies: np.ndarray
    eigen_rocking_eigenvalue: float
    max_relative_difference: float
    p2: float

    def _repr_html_(self) -> str:
        """The frequencies mode by mode as a short table (Jupyter shows it)."""
        w, ws = self.fixed_frequencies, self.frequencies
        rows = [(n + 1, float(w[n]), float(2 * np.pi / w[n]), float(ws[n]), float(2 * np.pi / ws[n]),
                 float(self.ratios[n])) for n in range(w.size)]
        return html_table(rows, header=("mode", "ω [rad/s]", "T [s]", "ω* [rad/s]", "T* [s]", "ω*/ω"),
                          caption=f"UpliftedModes: p² = {self.p2:.4g} s⁻², rocking eigenvalue "
                                  f"{self.rocking_eigenvalue:.4g} s⁻²")


def secular_weights(system: RockingSystem) -> np.ndarray:
    """``w_i = m*_i a_i² / I`` of Eq 28 (``m*_i h*_i² / I_θ``) / Eq 30 (``m*_i (2H)² / I_θ,p``)."""
    md = system.building.modes
    return md.effective_mass * system.modal_lever**2 / system.inertia


def secular_function(lam, p2: float, omega2: np.ndarray, w: np.ndarray):
    """``F(λ) = p²/λ − 1 − Σ w_i λ / (ω_i² − λ)``; the uplifted eigenvalues are its roots."""
    lam = np.asarray(lam, dtype=float)
    return p2 / lam - 1.0 - np.sum(w * lam[..., None] / (omega2 - lam[..., None]), axis=-1)


def _root_between(f, lo: float, hi: float) -> float:
    """Brent's root of ``f`` on ``(lo, hi)`` where f(lo⁺) > 0 > f(hi⁻) (poles at the ends)."""
    width = hi - lo
    a, b = lo + 1e-12 * width, hi - 1e-12 * width
    for _ in range(60):
        if f(a) > 0.0:
            break
        a = lo + 0.5 * (a - lo)
    for _ in range(60):
        if f(b) < 0.0:
            break
        b = hi - 0.5 * (hi - b)
    return scipy.optimize.brentq(f, a, b, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)


def secular_roots(p2: float, omega: np.ndarray, w: np.ndarray):
    """Roots of the secular equation: the negative rocking eigenvalue and the N uplifted
    eigenvalues ``ω*_n²``, the n-th in ``(ω_n², ω_{n+1}²)``.

    A mode with no coupling (``w_n = 0``) is not changed by uplift: ``ω*_n = ω_n``.
    """
    omega2 = np.asarray(omega, dtype=float) ** 2
    w = np.asarray(w, dtype=float)
    coupled = w > 1e-14 * max(w.sum(), np.finfo(float).tiny)
    wc, oc = w[coupled], omega2[coupled]

    def F(lam):
        return float(p2 / lam - 1.0 - np.sum(wc * lam / (oc - lam)))

    # Rocking root: F(p²) > 0 and F(λ) < 0 for λ < p²/(1 − Σw) (Σw < 1, see module doc).
    total = wc.sum()
    lower = p2 / (1.0 - total) * 1.01 if total < 1.0 else 1e3 * p2
    while F(lower) >= 0.0:
        lower *= 2.0
    rocking = scipy.optimize.brentq(F, lower, p2, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)

    roots = omega2.copy()                         # uncoupled modes stay where they are
    poles = np.concatenate([oc, [np.inf]])
    idx = np.flatnonzero(coupled)
    for j, i in enumerate(idx):
        lo, hi = poles[j], poles[j + 1]
        if np.isinf(hi):                          # last interval: F(∞) = Σw − 1 < 0
            hi = 4.0 * lo
            while F(hi) >= 0.0:
                hi *= 4.0
        roots[i] = _root_between(F, lo, hi)
    return rocking, roots


def p_delta_secular_roots(p2: float, omega: np.ndarray, mass_ratio: np.ndarray, lever: np.ndarray,
                          g: float):
    """Roots of the secular equation with the P-Δ coupling ``g`` [m/s²] (module doc):
    ``F(λ) = p²/λ − 1 − Σ μ_i (a_i + g/λ)² λ / (ω_i² − λ)``, ``μ_i = m*_i/I``,
    ``a_i`` [m] the modal levers. Returns the negative rocking eigenvalue and the N
    uplifted ``ω*_n²`` (the n-th in ``(ω_n², ω_{n+1}²)``), as :func:`secular_roots`."""
    omega2 = np.asarray(omega, dtype=float) ** 2
    mu, a = np.asarray(mass_ratio, dtype=float), np.asarray(lever, dtype=float)
    coupled = mu > 1e-14 * max(mu.sum(), np.finfo(float).tiny)
    mc, ac, oc = mu[coupled], a[coupled], omega2[coupled]

    def F(lam):
        return float(p2 / lam - 1.0 - np.sum(mc * (ac + g / lam) ** 2 * lam / (oc - lam)))

    total = float(np.sum(mc * ac**2))              # F(−∞) = Σ μ a² − 1 < 0
    lower = p2 / (1.0 - total) * 1.01 if total < 1.0 else 1e3 * p2
    while F(lower) >= 0.0:
        lower *= 2.0
    rocking = scipy.optimize.brentq(F, lower, p2, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)
    roots = omega2.copy()
    poles = np.concatenate([oc, [np.inf]])
    for j, i in enumerate(np.flatnonzero(coupled)):
        lo, hi = poles[j], poles[j + 1]
        if np.isinf(hi):
            hi = 4.0 * lo
            while F(hi) >= 0.0:
                hi *= 4.0
        roots[i] = _root_between(F, lo, hi)
    return rocking, roots


def rocking_phase_eigenvalues(system: RockingSystem) -> np.ndarray:
    """Eigenvalues (ascending, [s⁻²]) of the undamped rocking-phase pencil, by LAPACK.

    Solved on the all-modes matrices of Eq 12 / Eq 23 (a congruence of Eq 3 / Eq 20 by
    ``u = Ψ D``, hence the same eigenvalues) scaled to a unit mass diagonal: for tall
    flexural buildings, whose ``k_s`` spans many decades, this keeps the small
    eigenvalues accurate to ~1e-12 where the physical-coordinate pencil loses digits.
    """
    M, _, K, _ = system.modal_matrices()
    s = 1.0 / np.sqrt(np.diag(M))
    return np.sort(scipy.linalg.eigh(K * np.outer(s, s), M * np.outer(s, s), eigvals_only=True))


def uplifted_modes(system: RockingSystem) -> UpliftedModes:
    """Uplifted frequencies and mode shapes of a rocking system by both methods."""
    b = system.building
    md = b.modes
    w = secular_weights(system)
    p2 = system.p2
    g = system.p_delta_coupling
    if g != 0.0:
        mu = md.effective_mass / system.inertia
        rocking, roots = p_delta_secular_roots(p2, md.frequencies, mu, system.modal_lever, g)
        w = np.where(mu > 1e-14 * mu.sum(), mu, 0.0)     # coupled modes (through g too)
    else:
        rocking, roots = secular_roots(p2, md.frequencies, w)

    # Mode shapes from Eq 26 / Eq 29 in D coordinates, then to physical u = Ψ D.
    lam = np.concatenate([[rocking], roots])
    a = system.modal_lever
    omega2 = md.frequencies**2
    coupled = w > 1e-14 * w.sum()
    D = np.zeros((md.frequencies.size, lam.size))
    if g != 0.0:                                 # D_n = (λ a_n + g) θ / (ω_n² − λ)
        D[coupled] = (lam[None, :] * a[coupled, None] + g) / (omega2[coupled, None] - lam[None, :])
    else:
        D[coupled] = lam[None, :] * a[coupled, None] / (omega2[coupled, None] - lam[None, :])
    shapes = np.vstack([np.ones(lam.size), md.modal_vectors @ D])
    for i in np.flatnonzero(~coupled):           # an uncoupled mode: θ = 0, u = φ_i
        shapes[:, i + 1] = np.concatenate([[0.0], md.shapes[:, i]])
    M = system.physical_matrices()[0]
    shapes /= np.sqrt(np.einsum("in,ij,jn->n", shapes, M, shapes))
    shapes *= np.where(shapes[0] < 0, -1.0, 1.0)

    eig = rocking_phase_eigenvalues(system)
    diff = np.abs(eig - lam) / np.abs(lam)
    return UpliftedModes(
        fixed_frequencies=md.frequencies,
        frequencies=np.sqrt(roots),
        ratios=np.sqrt(roots) / md.frequencies,
        rocking_eigenvalue=float(rocking),
        shapes=shapes,
        eigen_frequencies=np.sqrt(np.maximum(eig[1:], 0.0)),
        eigen_rocking_eigenvalue=float(eig[0]),
        max_relative_difference=float(diff.max()),
        p2=p2,
    )
