"""The two rocking systems of the paper: a building on a rocking foundation (§2.1) and a
building on a rocking podium (§2.3), and their rocking-phase matrices.

Sign conventions (DESIGN.md §1): ``θ > 0`` is rotation about the **right** pivot; the
constant term of the rocking equations is ``+M_r·sign(θ)``; a positive overturning
moment ``M_o`` starts rotation about the **left** pivot (``θ < 0``).

Both systems have the same structure, which is what lets one integrator serve them::

    [ I      bᵀm ] [θ̈ ]   [0  0 ] [θ̇ ]   [-K_θ 0 ] [θ]   [M_r s]     [E_θ]
    [ m b    m   ] [ü ] + [0  c ] [u̇ ] + [ 0   k ] [u] + [  0  ] = - [m ι] ü_g

with, for the foundation (Eq 3), ``I = I_θ``, ``b = ι_h`` (floor heights),
``K_θ = L_0^r g``, ``M_r = m_t g B``, ``E_θ = L_0^r``; and for the podium (Eq 20),
``I = I_θ,p``, ``b = 2H ι``, ``K_θ = M_θ g H``, ``M_r = M_θ g B``, ``E_θ = M_θ H``.
They differ in their impact map: VVEL for the foundation (Eq 6), Housner-type
restitution ``r`` (Eq 21) for the podium.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .. import validate
from ..constants import G
from ..errors import InputError
from .buildings import Building
from .gravity import building_under, check_gravity


class RockingSystem:
    """Common interface of :class:`Foundation` and :class:`Podium`.

    Subclasses define ``building``, ``inertia`` (I), ``lever`` (b, (N,) [m]),
    ``rocking_stiffness`` (K_θ [N·m/rad]), ``resisting_moment`` (M_r [N·m]),
    ``excitation`` (E_θ [kg·m]) and ``impact`` ("vvel" | "restitution").
    """

    building: Building
    impact: str
    gravity: str = "none"

    @property
    def p_delta_coupling(self) -> float:
        """``g_θ`` [m/s²]: with ``gravity="p-delta"`` on a foundation the floors tilt with
        the base, and the rocking-phase stiffness couples θ to the floors,
        ``K[θ, u_i] = −g_θ m_i`` (``−g_θ m*_n`` in D, ``−g_θ L^h_n`` in q coordinates):
        the weight's component ``m_i g θ`` along the tilted floors and the moment
        ``g Σ m_i u_i`` of the floors' offsets (docs/physics.md, "Gravity (P-Δ)"). ``g``
        there, 0 otherwise (a podium's cap does not rotate)."""
        return 0.0

    def _set_gravity(self):
        """Check ``gravity`` and put the building under it (``k_s − k_G`` with P-Δ)."""
        object.__setattr__(self, "gravity", check_gravity(self.gravity))
        object.__setattr__(self, "building", building_under(self.building, self.gravity))

    def effective_rocking_stiffness(self, modes: int | None = None) -> float:
        """``K_θ`` condensed statically over the ``modes`` kept modes [N·m/rad]:
        ``K_θ + Σ_n (g_θ L^h_n)² / ω_n²`` — the floors' static lean under the P-Δ
        coupling adds to the overturning term. ``K_θ`` without the coupling."""
        if self.p_delta_coupling == 0.0:
            return self.rocking_stiffness
        k = self.check_modes(modes)
        md = self.building.modes
        lean = self.p_delta_coupling * md.L_h[:k] / md.frequencies[:k]
        return self.rocking_stiffness + float(np.sum(lean**2))

    @property
    def p2(self) -> float:
        """Rocking frequency squared ``p² = −K_θ / I`` [s⁻²] (negative: unstable)."""
        return -self.rocking_stiffness / self.inertia

    @property
    def overturning_angle(self) -> float:
        """``θ_ov = M_r / K_θ`` [rad]: the unstable equilibrium of the linearized
        rocking equations (DESIGN.md §1 note 8); with the P-Δ coupling of a foundation
        ``M_r`` over :meth:`effective_rocking_stiffness` (all modes)."""
        if self.p_delta_coupling != 0.0:
            return self.resisting_moment / self.effective_rocking_stiffness()
        return self.resisting_moment / self.rocking_stiffness

    @property
    def restitution(self) -> float | None:
        return None

    # -- rocking-phase matrices ---------------------------------------------------

    def physical_matrices(self):
        """Rocking-phase ``(M, C, K, e)`` in physical coordinates ``[θ, u_1 … u_N]``
        (Eq 3 / Eq 20): ``M ẍ + C ẋ + K x + M_r s e_0 = −e ü_g``."""
        b = self.building
        n = b.stories
        mb = b.mass * self.lever
        M = np.zeros((n + 1, n + 1))
        M[0, 0] = self.inertia
        M[0, 1:] = M[1:, 0] = mb
        M[1:, 1:] = np.diag(b.mass)
        C = np.zeros_like(M)
        C[1:, 1:] = b.damping_matrix
        K = np.zeros_like(M)
        K[0, 0] = -self.rocking_stiffness
        K[1:, 1:] = b.stiffness                         # k_s − k_G with P-Δ
        if self.p_delta_coupling != 0.0:
            K[0, 1:] = K[1:, 0] = -self.p_delta_coupling * b.mass
        e = np.concatenate([[self.excitation], b.mass])
        return M, C, K, e

    @cached_property
    def modal_coupling(self) -> np.ndarray:
        """``Ψᵀ m b`` per mode [kg·m]: ``m*_n h*_n`` (foundation), ``2H m*_n`` (podium)."""
        md = self.building.modes
        return md.modal_vectors.T @ (self.building.mass * self.lever)

    @cached_property
    def shape_coupling(self) -> np.ndarray:
        """``Φᵀ m b`` per mode with unit-modal-mass shapes [kg^½·m]: the rocking
        coupling in ``q`` coordinates (``Ψᵀ m b = Γ_n Φᵀ m b``). Unlike the coupling in
        ``D`` it stays finite for a mode with no participation (Γ_n = 0)."""
        md = self.building.modes
        return md.shapes.T @ (self.building.mass * self.lever)

    def generalized_matrices(self, modes: int | None = None):
        """Rocking-phase ``(M, C, K, e)`` in ``[θ, q_1 … q_k]`` (``u_s = Φ q``, unit
        modal masses): the congruence of :meth:`modal_matrices` by ``D_n = q_n/Γ_n``,
        written directly so that it holds for every mode, participating or not.
        ``M = [[I_θ, cᵀ], [c, 1]]`` with ``c = Φᵀ m b``; ``e = [E_θ, L^h]``."""
        k = self.check_modes(modes)
        md = self.building.modes
        w = md.frequencies[:k]
        M = np.eye(k + 1)
        M[0, 0] = self.inertia
        M[0, 1:] = M[1:, 0] = self.shape_coupling[:k]
        C = np.diag(np.concatenate([[0.0], 2.0 * self.building.damping * w]))
        K = np.diag(np.concatenate([[-self.rocking_stiffness], w**2]))
        if self.p_delta_coupling != 0.0:                # u = Φ q: −g mᵀΦ q = −g L^h q
            K[0, 1:] = K[1:, 0] = -self.p_delta_coupling * md.L_h[:k]
        e = np.concatenate([[self.excitation], md.L_h[:k]])
        return M, C, K, e

    @cached_property
    def modal_lever(self) -> np.ndarray:
        """``a_n = (Ψᵀ m b)_n / m*_n`` [m]: ``h*_n`` (foundation, Eq 18) or ``2H``
        (podium). The VVEL impact adds ``a_n θ̇`` to ``Ḋ_n``."""
        md = self.building.modes
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(md.effective_mass > 0, self.modal_coupling / md.effective_mass, 0.0)

    def modal_matrices(self, modes: int | None = None):
        """Rocking-phase ``(M, C, K, e)`` in ``[θ, D_1 … D_k]`` with ``k`` modes kept
        (Eq 12 / Eq 23, rows of D multiplied by ``m*_n`` to make M symmetric).

        With all N modes this is a congruence of :meth:`physical_matrices` by
        ``u = Ψ D``, so it has the same eigenvalues and the same response.
        """
        k = self.check_modes(modes)
        md = self.building.modes
        ms, w = md.effective_mass[:k], md.frequencies[:k]
        M = np.zeros((k + 1, k + 1))
        M[0, 0] = self.inertia
        M[0, 1:] = M[1:, 0] = self.modal_coupling[:k]
        M[1:, 1:] = np.diag(ms)
        C = np.diag(np.concatenate([[0.0], 2.0 * self.building.damping * w * ms]))
        K = np.diag(np.concatenate([[-self.rocking_stiffness], w**2 * ms]))
        if self.p_delta_coupling != 0.0:                # u = Ψ D: −g mᵀΨ D = −g m* D
            K[0, 1:] = K[1:, 0] = -self.p_delta_coupling * ms
        e = np.concatenate([[self.excitation], ms])
        return M, C, K, e

    def check_modes(self, modes: int | None) -> int:
        n = self.building.stories
        if modes is None:
            return n
        if isinstance(modes, bool) or int(modes) != modes:
            raise InputError("modes", f"must be a whole number, got {modes!r}")
        modes = int(modes)
        if not 1 <= modes <= n:
            raise InputError("modes", f"must be between 1 and the number of stories ({n}), got {modes}")
        return modes


@dataclass(frozen=True, eq=False)
class Foundation(RockingSystem):
    """A building on a rigid rocking foundation of half width B (§2.1).

    Parameters
    ----------
    building : the fixed-base superstructure
    half_width : B [m] (> 0)
    mass : base mass m_b [kg] (≥ 0)
    gravity : "none" (the paper's Eq 3) or "p-delta" (with the linear gravity terms,
        :mod:`rockflex.model.gravity`); ``building`` is then the building under gravity
    """

    building: Building
    half_width: float
    mass: float
    gravity: str = "none"

    impact = "vvel"

    def __post_init__(self):
        self._set_gravity()
        B = validate.number("base.half_width", self.half_width)
        if B <= 0.0:
            raise InputError("base.half_width", f"must be positive, got {self.half_width!r}")
        mb = validate.number("base.mass", self.mass)
        if mb < 0.0:
            raise InputError("base.mass", f"must not be negative, got {self.mass!r}")
        object.__setattr__(self, "half_width", B)
        object.__setattr__(self, "mass", mb)

    @property
    def kind(self) -> str:
        return "foundation"

    @property
    def p_delta_coupling(self) -> float:
        return G if self.gravity == "p-delta" else 0.0

    @property
    def lever(self) -> np.ndarray:
        return self.building.heights

    @property
    def total_mass(self) -> float:
        """``m_t = ιᵀ m_s ι + m_b`` [kg]."""
        return self.building.total_mass + self.mass

    @property
    def L0(self) -> float:
        """``L_0^r = Σ m_i h_i`` [kg·m]."""
        return float(self.building.mass @ self.building.heights)

    @property
    def inertia(self) -> float:
        """``I_θ = Σ m_i (h_i² + B²) + m_b B²`` [kg·m²] about a pivot."""
        b, B = self.building, self.half_width
        return float(b.mass @ (b.heights**2 + B**2) + self.mass * B**2)

    @property
    def rocking_stiffness(self) -> float:
        return self.L0 * G

    @property
    def resisting_moment(self) -> float:
        """``M_r = m_t g B`` [N·m] (Eq 2)."""
        return self.total_mass * G * self.half_width

    @property
    def excitation(self) -> float:
        return self.L0

    @property
    def aspect_ratio(self) -> float:
        """``h*_1 / B``."""
        return float(self.building.modes.effective_height[0] / self.half_width)

    @property
    def critical_base_shear(self) -> float:
        """First-mode critical base shear ``V*_c,1 = m_t g B / h*_1`` [N] (Fig 8)."""
        return self.resisting_moment / float(self.building.modes.effective_height[0])


@dataclass(frozen=True, eq=False)
class Podium(RockingSystem):
    """A building on a rocking podium: ``N_c`` rigid rocking columns of height 2H and
    width 2B under a rigid cap beam (§2.3).

    Parameters
    ----------
    building : the superstructure
    columns : N_c (≥ 1)
    column_half_height : H [m];  column_half_width : B [m]
    column_mass : m_c [kg] per column (≥ 0);  cap_mass : m_b [kg] (≥ 0)
    gravity : "none" (Eq 20) or "p-delta" (the superstructure's story P-Δ,
        :mod:`rockflex.model.gravity`; the cap translates, so no θ coupling)
    """

    building: Building
    columns: int
    column_half_height: float
    column_half_width: float
    column_mass: float
    cap_mass: float
    gravity: str = "none"

    impact = "restitution"

    def __post_init__(self):
        self._set_gravity()
        nc = validate.number("base.columns", self.columns)
        if nc != int(nc):
            raise InputError("base.columns", f"must be a whole number, got {self.columns!r}")
        if nc < 1:
            raise InputError("base.columns", f"a podium needs at least one column, got {self.columns!r}")
        for field in ("column_half_height", "column_half_width"):
            v = validate.number(f"base.{field}", getattr(self, field))
            if v <= 0.0:
                raise InputError(f"base.{field}", f"must be positive, got {getattr(self, field)!r}")
            object.__setattr__(self, field, v)
        for field in ("column_mass", "cap_mass"):
            v = validate.number(f"base.{field}", getattr(self, field))
            if v < 0.0:
                raise InputError(f"base.{field}", f"must not be negative, got {getattr(self, field)!r}")
            object.__setattr__(self, field, v)
        object.__setattr__(self, "columns", int(nc))

    @property
    def kind(self) -> str:
        return "podium"

    @property
    def lever(self) -> np.ndarray:
        return np.full(self.building.stories, 2.0 * self.column_half_height)

    @property
    def M_theta(self) -> float:
        """``M_θ = N_c m_c + 2 m_b + 2 ιᵀ m_s ι`` [kg] (Eq 19)."""
        return self.columns * self.column_mass + 2.0 * self.cap_mass + 2.0 * self.building.total_mass

    @property
    def R(self) -> float:
        """Column semi-diagonal ``R = √(B² + H²)`` [m]."""
        return float(np.hypot(self.column_half_width, self.column_half_height))

    @property
    def alpha(self) -> float:
        """Column slenderness ``α = atan(B/H)`` [rad]."""
        return float(np.arctan2(self.column_half_width, self.column_half_height))

    @property
    def inertia(self) -> float:
        """``I_θ,p = (4/3) N_c m_c R² + 4 m_b R² + 4 ιᵀ m_s ι R²`` [kg·m²] (Eq 20)."""
        R2 = self.R**2
        return ((4.0 / 3.0) * self.columns * self.column_mass * R2
                + 4.0 * (self.cap_mass + self.building.total_mass) * R2)

    @property
    def rocking_stiffness(self) -> float:
        return self.M_theta * G * self.column_half_height

    @property
    def resisting_moment(self) -> float:
        """``M_r = M_θ g B`` [N·m] (Eq 19)."""
        return self.M_theta * G * self.column_half_width

    @property
    def excitation(self) -> float:
        return self.M_theta * self.column_half_height

    @property
    def restitution(self) -> float:
        """Coefficient of restitution ``r = θ̇₂/θ̇₁`` (Eq 21, ``N`` read as ``N_c``)."""
        ms, mc, mb, nc = self.building.total_mass, self.column_mass, self.cap_mass, self.columns
        ratio = (nc * mc + 4 * mb + 4 * ms) / ((4.0 / 3.0) * nc * mc + 4 * mb + 4 * ms)
        return 1.0 - 2.0 * np.sin(self.alpha) ** 2 * ratio

    @property
    def aspect_ratio(self) -> float:
        """Column aspect ratio ``H/B``."""
        return self.column_half_height / self.column_half_width

    @property
    def gamma(self) -> float:
        """``γ = m_b / (N_c m_c)``."""
        return self.cap_mass / (self.columns * self.column_mass) if self.column_mass > 0 else np.inf

    @property
    def eta(self) -> float:
        """``η = ιᵀ m_s ι / m_b``."""
        return self.building.total_mass / self.cap_mass if self.cap_mass > 0 else np.inf

    @property
    def critical_base_shear(self) -> float:
        """Critical base shear ``V_c = M_θ g B / (2H)`` [N] (Fig 7)."""
        return self.resisting_moment / (2.0 * self.column_half_height)
