"""Fixed-base buildings: lumped floor masses on lateral degrees of freedom.

Conventions (used throughout rockflex): SI units (m, s, kg, N, rad); floors are numbered
from the bottom, ``i = 1 … N``; ``heights[i]`` is the height of floor ``i`` above the
base (foundation) or cap beam (podium); ``u_s`` are floor displacements relative to it.

A :class:`Building` carries the mass ``m_s`` (diagonal, stored as a vector), the
condensed lateral stiffness ``k_s`` (N×N), the floor heights and one modal damping ratio
ζ. Its damping matrix ``c_s`` is the superposition of modal damping matrices with that
ratio in every mode (Chopra, §11.4), so that ``Φᵀ c_s Φ`` is diagonal.

:func:`shear_building`, :func:`flexural_building` and :func:`frame_building` build
uniform buildings whose stiffness is scaled to a given fundamental period ``T_1``.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .. import validate
from ..errors import InputError
from .linalg import eigh_diagonal_mass


@dataclass(frozen=True)
class ModalProperties:
    """Fixed-base modal properties of a building (paper Eqs 8–14).

    All arrays have one entry per mode, modes sorted by ascending frequency. The
    quantities are independent of how the eigenvectors are scaled, except ``shapes``
    itself (columns scaled so that the roof entry of each mode is positive and
    ``φᵀ m φ = 1``).

    Attributes
    ----------
    frequencies : (N,) circular frequencies ω_n [rad/s]
    shapes : (N, N) mode shapes Φ, one per column
    L_h : (N,) ``L^h = Φᵀ m ι`` [kg]  (Eq 8)
    L_theta : (N,) ``L^θ = Φᵀ m ι_h`` [kg·m]  (Eq 9)
    gamma : (N,) participation factors ``Γ_n = L^h_n / (φ_nᵀ m φ_n)``  (Eq 10)
    gamma_theta : (N,) ``Γ_θ,n = L^θ_n / (φ_nᵀ m φ_n)`` [m]  (Eq 11)
    effective_mass : (N,) ``m*_n = (L^h_n)² / (φ_nᵀ m φ_n)`` [kg]  (Eq 13)
    effective_height : (N,) ``h*_n = L^θ_n / L^h_n`` [m]  (Eq 14)
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    L_h: np.ndarray
    L_theta: np.ndarray
    gamma: np.ndarray
    gamma_theta: np.ndarray
    effective_mass: np.ndarray
    effective_height: np.ndarray

    @property
    def periods(self) -> np.ndarray:
        """Fixed-base periods T_n = 2π/ω_n [s]."""
        return 2.0 * np.pi / self.frequencies

    @property
    def modal_vectors(self) -> np.ndarray:
        """(N, N) ``Ψ = Φ diag(Γ)``: floor displacements per unit ``D_n`` (``u_s = Ψ D``)."""
        return self.shapes * self.gamma


def modal_properties(mass: np.ndarray, stiffness: np.ndarray, heights: np.ndarray,
                     shapes: np.ndarray | None = None) -> ModalProperties:
    """Modal properties (Eqs 8–14) of ``k Φ = m Φ Ω²``.

    Parameters
    ----------
    mass : (N,) floor masses [kg]
    stiffness : (N, N) lateral stiffness [N/m]
    heights : (N,) floor heights above the base [m]
    shapes : (N, N), optional
        Mode shapes to use instead of solving the eigenproblem (any scaling of each
        column); used to show that the results do not depend on the scaling.
    """
    m = np.asarray(mass, dtype=float)
    k = np.asarray(stiffness, dtype=float)
    h = np.asarray(heights, dtype=float)
    if shapes is None:
        omega2, shapes = eigh_diagonal_mass(k, m)
    else:
        shapes = np.asarray(shapes, dtype=float)
        omega2 = np.einsum("in,ij,jn->n", shapes, k, shapes) / np.einsum("in,i,in->n", shapes, m, shapes)
    order = np.argsort(omega2)
    omega2, shapes = omega2[order], shapes[:, order]
    modal_mass = np.einsum("in,i,in->n", shapes, m, shapes)          # φ_nᵀ m φ_n
    L_h = shapes.T @ m                                               # Eq 8
    L_theta = shapes.T @ (m * h)                                     # Eq 9
    gamma = L_h / modal_mass                                         # Eq 10
    gamma_theta = L_theta / modal_mass                               # Eq 11
    effective_mass = L_h**2 / modal_mass                             # Eq 13
    with np.errstate(divide="ignore", invalid="ignore"):
        effective_height = np.where(L_h != 0.0, L_theta / L_h, 0.0)  # Eq 14
    # A canonical scaling for reporting: unit modal mass, positive roof entry.
    sign = np.where(shapes[-1] < 0.0, -1.0, 1.0)
    normalized = shapes * sign / np.sqrt(modal_mass)
    return ModalProperties(
        frequencies=np.sqrt(np.maximum(omega2, 0.0)),
        shapes=normalized,
        L_h=L_h * sign / np.sqrt(modal_mass),
        L_theta=L_theta * sign / np.sqrt(modal_mass),
        gamma=gamma * sign * np.sqrt(modal_mass),
        gamma_theta=gamma_theta * sign * np.sqrt(modal_mass),
        effective_mass=effective_mass,
        effective_height=effective_height,
    )


@dataclass(frozen=True, eq=False)
class Building:
    """A fixed-base building: floor masses, lateral stiffness, heights, damping ratio.

    Parameters
    ----------
    mass : (N,) floor masses m_i [kg], all > 0
    stiffness : (N, N) condensed lateral stiffness k_s [N/m], symmetric positive definite
    heights : (N,) floor heights above the base [m], strictly increasing, > 0
    damping : modal damping ratio ζ in every mode, 0 ≤ ζ < 1
    kind : a label ("shear", "flexural", "frame", "custom")
    """

    mass: np.ndarray
    stiffness: np.ndarray
    heights: np.ndarray
    damping: float = 0.05
    kind: str = "custom"

    def __post_init__(self):
        m = validate.vector("building.mass", self.mass)
        n = m.size
        if n < 1:
            raise InputError("building.stories", "a building needs at least one story")
        if np.any(m <= 0.0):
            raise InputError("building.mass", "floor masses must be positive")
        h = validate.vector("building.heights", self.heights)
        if h.size != n:
            raise InputError("building.heights", f"expected {n} heights (one per floor), got {h.size}")
        if h[0] <= 0.0 or np.any(np.diff(h) <= 0.0):
            raise InputError("building.heights", "heights must be positive and strictly increasing")
        k = validate.matrix("building.stiffness", self.stiffness)
        if k.shape != (n, n):
            raise InputError("building.stiffness",
                             f"must be {n}×{n} (one row per floor), got shape {k.shape}")
        if not np.all(np.isfinite(k)):
            raise InputError("building.stiffness", "must contain finite numbers")
        if not np.allclose(k, k.T, rtol=1e-10, atol=1e-12 * np.abs(k).max()):
            raise InputError("building.stiffness", "must be symmetric")
        k = 0.5 * (k + k.T)
        try:
            np.linalg.cholesky(k)
        except np.linalg.LinAlgError:
            raise InputError("building.stiffness", "must be positive definite") from None
        z = validate.number("building.damping", self.damping)
        if not 0.0 <= z < 1.0:
            raise InputError("building.damping", f"damping ratio must be in [0, 1), got {z}")
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "heights", h)
        object.__setattr__(self, "stiffness", k)
        object.__setattr__(self, "damping", z)

    @property
    def stories(self) -> int:
        return self.mass.size

    @property
    def total_mass(self) -> float:
        """``ιᵀ m_s ι`` [kg]."""
        return float(self.mass.sum())

    @cached_property
    def modes(self) -> ModalProperties:
        """Fixed-base modal properties (Eqs 8–14)."""
        return modal_properties(self.mass, self.stiffness, self.heights)

    @cached_property
    def damping_matrix(self) -> np.ndarray:
        """``c_s = m Φ diag(2 ζ ω_n / M_n) Φᵀ m`` (superposed modal damping) [N·s/m]."""
        md = self.modes
        m_phi = self.mass[:, None] * md.shapes                # shapes have unit modal mass
        return m_phi @ np.diag(2.0 * self.damping * md.frequencies) @ m_phi.T

    def with_period(self, period: float) -> "Building":
        """The same building with its stiffness scaled so that ``T_1 = period`` [s]."""
        period = validate.number("building.period", period)
        if period <= 0.0:
            raise InputError("building.period", f"must be positive, got {period}")
        scale = (self.modes.periods[0] / period) ** 2
        return Building(self.mass, self.stiffness * scale, self.heights, self.damping, self.kind)


MAX_STORIES = 1000
"""Largest number of stories of a uniform building (its dense eigenproblem stays quick)."""

# ----------------------------------------------------------------------------------
# Uniform buildings
# ----------------------------------------------------------------------------------

def _beam_element(EI: float, L: float) -> np.ndarray:
    """Euler–Bernoulli element stiffness for dofs (u_bottom, θ_bottom, u_top, θ_top)."""
    return EI / L**3 * np.array([
        [12.0, 6 * L, -12.0, 6 * L],
        [6 * L, 4 * L**2, -6 * L, 2 * L**2],
        [-12.0, -6 * L, 12.0, -6 * L],
        [6 * L, 2 * L**2, -6 * L, 4 * L**2],
    ])


def frame_stiffness(stories: int, story_height: float, beam_column_ratio: float,
                    column_EI: float = 1.0) -> np.ndarray:
    """Lateral stiffness of a uniform one-bay frame, joint rotations condensed out.

    The two columns of a story are lumped into one of stiffness ``column_EI``; under
    lateral sway both joints of a floor rotate alike (antisymmetric), so the beam adds a
    rotational spring ``12 ρ EI_c / h`` at each floor, where
    ``ρ = Σ_beams EI_b/L_b ÷ Σ_columns EI_c/h`` (Chopra, Ch. 18–19).
    ``ρ = 0`` gives the flexural (cantilever) building; ``ρ → ∞`` the shear building.
    """
    n, h = stories, story_height
    K = np.zeros((2 * n + 2, 2 * n + 2))            # dofs: (u_0, θ_0, u_1, θ_1, …)
    element = _beam_element(column_EI, h)
    for i in range(n):
        K[2 * i:2 * i + 4, 2 * i:2 * i + 4] += element
        K[2 * i + 3, 2 * i + 3] += 12.0 * beam_column_ratio * column_EI / h
    K = K[2:, 2:]                                   # fixed base
    u, r = np.arange(0, 2 * n, 2), np.arange(1, 2 * n, 2)
    Kuu, Kur, Krr = K[np.ix_(u, u)], K[np.ix_(u, r)], K[np.ix_(r, r)]
    lateral = Kuu - Kur @ np.linalg.solve(Krr, Kur.T)   # static condensation
    return 0.5 * (lateral + lateral.T)


def shear_stiffness(stories: int, story_stiffness: float = 1.0) -> np.ndarray:
    """Tridiagonal lateral stiffness of a uniform shear building (ρ = ∞) [N/m]."""
    k = np.zeros((stories, stories))
    for i in range(stories):
        k[i, i] = 2.0 * story_stiffness if i < stories - 1 else story_stiffness
        if i > 0:
            k[i, i - 1] = k[i - 1, i] = -story_stiffness
    return k


def uniform_building(kind: str, stories: int, period: float, *, story_height: float = 3.0,
                     story_mass: float = 1.0e5, damping: float = 0.05,
                     beam_column_ratio: float | None = None) -> Building:
    """A uniform building of ``kind`` "shear", "flexural" or "frame", scaled to ``T_1``.

    Parameters
    ----------
    kind : "shear" (ρ = ∞), "flexural" (ρ = 0) or "frame" (needs ``beam_column_ratio``)
    stories : number of stories N ≥ 1
    period : fundamental period T_1 [s]
    story_height : [m];  story_mass : floor mass [kg];  damping : ζ
    """
    stories = validate.integer("building.stories", stories)
    if stories < 1:
        raise InputError("building.stories", f"a building needs at least one story, got {stories}")
    if stories > MAX_STORIES:
        raise InputError("building.stories", f"at most {MAX_STORIES} stories, got {stories}")
    story_height = validate.positive("building.story_height", story_height)
    story_mass = validate.positive("building.story_mass", story_mass)
    if kind == "shear":
        k = shear_stiffness(stories)
    elif kind == "flexural":
        k = frame_stiffness(stories, story_height, 0.0)
    elif kind == "frame":
        if beam_column_ratio is None:
            raise InputError("building.beam_column_ratio",
                             "a frame building needs beam_column_ratio (0 < ρ < ∞)")
        rho = validate.positive("building.beam_column_ratio", beam_column_ratio)
        if not np.isfinite(rho):
            raise InputError("building.beam_column_ratio", "must be finite (use kind 'shear' for ρ = ∞)")
        k = frame_stiffness(stories, story_height, rho)
    else:
        raise InputError("building.kind", f"unknown kind {kind!r} (shear, flexural, frame, custom)")
    heights = story_height * np.arange(1, stories + 1)
    b = Building(np.full(stories, story_mass), k, heights, damping, kind)
    return b.with_period(period)
