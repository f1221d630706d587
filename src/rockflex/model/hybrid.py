"""A rocking system as a piecewise-linear hybrid system: all its numbers, no I/O.

State ``x = [z, ż]`` with ``z = [θ, q_1 … q_k]`` (``u_s = Φ q`` with unit-modal-mass
shapes; the paper's ``D_n = q_n/Γ_n``, which is no coordinate for a mode that does not
participate; ``k`` retained modes, ``k = N`` is the full model). Three linear phases
share it:

- *rest* (pivot ``s = 0``, Eq 1): ``θ = θ̇ = 0``; ``q̈_n + 2ζω_n q̇_n + ω_n² q_n = −L^h_n ü_g``;
- *rocking* about the right (``s = +1``) or left (``s = −1``) pivot (Eq 12 / Eq 23, in
  the symmetric form of :meth:`~rockflex.model.rocking.RockingSystem.generalized_matrices`):
  ``M z̈ + C ż + K z + s M_r e_θ = −e ü_g``.

With ``gravity="p-delta"`` (model/gravity.py) the modes are those of ``k_s − k_G``, the
rocking phase's K couples θ to q (``−g L^h`` on a foundation), ``M_o`` carries that term
too, θ_ov is the rocking phase's static equilibrium and the base shear uses the elastic
``k_s``. Each phase is ``ẋ = A x + b_g ü_g(t) + s b_r`` with ``ü_g`` linear between samples, so it
is advanced exactly in the eigenbasis of ``A`` (first-order hold, O(n) per step).

Guards (functions that fire when they cross zero upwards): uplift ``±M_o − M_r`` at rest
(Eq 15 / Eq 24); impact ``−s θ`` and overturning ``s θ − θ_ov`` while rocking. Resets:
VVEL for the foundation (``q̇ += Φᵀ m b θ̇``, i.e. ``Ḋ += h* θ̇``, ``θ̇ = 0``, rest;
Eq 18), restitution for the podium (``θ̇ ← r θ̇``, the pivot changes, ``q̇`` kept;
Eq 21), with the podium returned to rest when ``|θ̇|`` after an impact is below
``rest_velocity`` (the end of a Zeno sequence of impacts).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
from functools import cached_property
from typing import NamedTuple

import numpy as np

from ..errors import InputError
from .gravity import elastic_building
from .linalg import balance_scaling
from .rocking import Podium, RockingSystem

__all__ = ["Phase", "REST", "ROCK", "ImpactRule", "VVEL", "RESTITUTION", "OutputRow", "OUT_THETA",
           "OUT_THETA_DOT", "OUT_ROOF", "OUT_SHEAR", "OUT_MO", "OUT_POWER", "ZENO_FRACTION", "ZENO_AMPLITUDE",
           "CONDITION_LIMIT", "Phases", "HybridSystem", "conjugate_representatives", "hybrid_system"]


class Phase(IntEnum):
    """The index of a phase in every ``(2, …)`` array."""

    REST = 0
    ROCK = 1      # about either pivot: the pivot s = ±1 is an input


class ImpactRule(IntEnum):
    """The reset at an impact (``θ = 0`` while rocking)."""

    VVEL = 0          # foundation: q̇ += Φᵀ m b θ̇, θ̇ = 0, rest (Eq 18)
    RESTITUTION = 1   # podium: θ̇ ← r θ̇ about the other pivot, q̇ kept (Eq 21)


class OutputRow(IntEnum):
    """The rows of :attr:`HybridSystem.outputs`: linear functionals of the state x."""

    THETA = 0
    THETA_DOT = 1
    ROOF = 2          # roof displacement u_N
    SHEAR = 3         # base shear V_b
    MO = 4            # overturning moment M_o without its ü_g term (``mo_ground``)
    POWER = 5         # eᵀż: the input power is −ü_g eᵀż


# plain ints of the same (for indexing, and for the compiled engine, which freezes them)
REST, ROCK = int(Phase.REST), int(Phase.ROCK)
VVEL, RESTITUTION = int(ImpactRule.VVEL), int(ImpactRule.RESTITUTION)
OUT_THETA, OUT_THETA_DOT, OUT_ROOF, OUT_SHEAR, OUT_MO, OUT_POWER = (int(r) for r in OutputRow)

ZENO_FRACTION = 1e-6
"""The podium returns to rest after an impact that leaves ``|θ̇|`` below
``ZENO_FRACTION · θ_ov · √(−p²)`` (a millionth of the angular velocity scale of a
rocking excursion to θ_ov). Below it the remaining impacts form a geometric sequence
(ratio ``r``) whose rocking amplitudes are below ~1e-12 θ_ov. The sequence also ends at
an impact whose rebound ``θ̇₊²/(2|θ̈₊|)`` would rise less than
:data:`ZENO_AMPLITUDE` θ_ov (``rest_amplitude``): a superstructure can keep
|θ̇₊| above the velocity threshold while it pushes θ straight back, and such bounces,
far below the resolution of θ, would otherwise chatter on."""

ZENO_AMPLITUDE = 1e-12
"""A podium's Zeno sequence of impacts ends (rest) at an impact whose rebound would
rise less than this fraction of θ_ov (:attr:`HybridSystem.rest_amplitude`)."""

CONDITION_LIMIT = 1e3
"""Largest condition number of a phase's (balanced) eigenbasis that is used as is; a
phase above it is advanced by matrix exponentials (the expm fallback). The eigenbasis
path loses digits about as cond²·1e-17 (measured near critical damping: 1e-10 at cond
1.4e3, 2e-8 at 1.4e5, 5e-6 at 1.4e6); over the valid parameter ranges the condition
number stays below ~500 (median 30)."""


class Phases(NamedTuple):
    """Both phases in their (reduced) eigenbasis, as the engine takes them
    (:meth:`HybridSystem.kernel_arrays`). Index 0 is the rest phase, 1 the rocking phase
    (:class:`Phase`); each has ``m`` coordinates of which the first ``sizes[p]`` are live
    (the rest are inert padding); ``n`` is the state size."""

    lam: np.ndarray           # (2, m) complex: eigenvalues
    V: np.ndarray             # (2, n, m) complex: x = Re(V y)
    W: np.ndarray             # (2, m, n) complex: y = W x
    beta: np.ndarray          # (2, m) complex: W b_g, the weights of ü_g
    gam_rock: np.ndarray      # (m,) complex: W b_r of the rocking phase, the weight of the pivot s
    outputs: np.ndarray       # (2, 6, m) complex: the OutputRow rows, Re(o·y)
    mo_rate_row: np.ndarray   # (2, m) complex: Ṁ_o = Re(R·y) + r_β ü_g (+ mo_ground ü_g')
    mo_rate_beta: np.ndarray  # (2,) float: r_β
    sizes: np.ndarray         # (2,) int64: live coordinates of each phase
    Z_rest: np.ndarray        # (n+3, n+3) augmented matrix of a dense rest phase, else (0, 0)
    Z_rock: np.ndarray        # (n+3, n+3) augmented matrix of a dense rocking phase, else (0, 0)
    out_ground: np.ndarray    # (2, 6) float: each output row's ü_g term (the row is Re(o·y) + this ü_g
    out_pivot: np.ndarray     # (2, 6) float: ... + this s; zero but for a mode-acceleration recovery)
    V_columns: np.ndarray     # (2, m, 2, n) float: V by column, [p, j, 0 | 1, i] = Re | Im V[p, i, j]
    W_columns: np.ndarray     # (2, n, 2m) float: W by column, [p, j, 2i | 2i+1] = Re | Im W[p, i, j]


@dataclass(eq=False)
class HybridSystem:
    """The numbers of a rocking system with ``modes`` retained modes.

    Attributes (SI units)
    ---------------------
    system : the :class:`~rockflex.model.rocking.RockingSystem` it was made from
    modes : k
    M, C, K, e : rocking-phase matrices and load vector, ``(k+1, k+1)`` / ``(k+1,)``
    A : (2, n, n) state matrices of the rest and rocking phases, ``n = 2(k+1)``
    b_ground : (2, n) ground-acceleration input vectors
    b_rock : (n,) the input of the constant ``M_r`` term (times the pivot ``s``)
    outputs : (2, 6, n) rows giving θ, θ̇, roof displacement, base shear, M_o and
        ``eᵀż`` (for the input power) from x in each phase (:class:`OutputRow`);
        ``mo_ground`` the ü_g term of M_o
    resisting_moment, overturning_angle : M_r [N·m], θ_ov [rad]
    impact : the :class:`ImpactRule`; ``lever`` (k,) its VVEL lever, ``restitution`` r
    rest_velocity, rest_amplitude : a podium returns to rest after an impact that leaves
        |θ̇| below ``rest_velocity`` [rad/s] or whose rebound would rise less than
        ``rest_amplitude`` [rad]
    """

    system: RockingSystem
    modes: int
    rest_velocity: float | None = None
    propagation: str = "auto"
    """How the phases are advanced: "auto" (in their eigenbasis, by matrix exponentials
    when that basis is ill-conditioned: condition number above CONDITION_LIMIT),
    "eigen" (always the eigenbasis) or "expm" (always matrix exponentials)."""
    M: np.ndarray = field(init=False)
    C: np.ndarray = field(init=False)
    K: np.ndarray = field(init=False)
    e: np.ndarray = field(init=False)

    def __post_init__(self):
        sysm = self.system
        k = self.modes = sysm.check_modes(self.modes)
        md = sysm.building.modes
        self.M, self.C, self.K, self.e = sysm.generalized_matrices(k)
        n = 2 * (k + 1)
        Minv = np.linalg.inv(self.M)
        A = np.zeros((2, n, n))
        bg = np.zeros((2, n))
        # rocking phase
        A[ROCK, : k + 1, k + 1:] = np.eye(k + 1)
        A[ROCK, k + 1:, : k + 1] = -Minv @ self.K
        A[ROCK, k + 1:, k + 1:] = -Minv @ self.C
        bg[ROCK, k + 1:] = -Minv @ self.e
        self.b_rock = np.zeros(n)
        self.b_rock[k + 1:] = -Minv[:, 0] * sysm.resisting_moment
        # rest phase: θ, θ̇ frozen; modes decoupled (Eq 1: q̈ + 2ζωq̇ + ω²q = −L^h ü_g)
        w, z = md.frequencies[:k], sysm.building.damping
        d = np.arange(1, k + 1)
        A[REST, d, k + 1 + d] = 1.0
        A[REST, k + 1 + d, d] = -(w**2)
        A[REST, k + 1 + d, k + 1 + d] = -2.0 * z * w
        bg[REST, k + 2:] = -md.L_h[:k]
        self.A, self.b_ground = A, bg

        self.shapes = md.shapes[:, :k]                            # u_s = Φ q
        self.roof_row = self.shapes[-1]                           # u_N = Σ φ_Nn q_n
        self.shear_row = w**2 * md.L_h[:k]                        # V_b = Σ ω² m* D = Σ ω² L^h q
        if sysm.gravity == "p-delta":      # V_b = ιᵀ k_s u_s with the elastic k_s (not k_s − k_G)
            self.shear_row = elastic_building(sysm.building).stiffness.sum(axis=0) @ self.shapes
        coupling = sysm.shape_coupling[:k]
        out = np.zeros((2, 6, n))
        for p in (REST, ROCK):
            out[p, OUT_THETA, 0] = 1.0
            out[p, OUT_THETA_DOT, k + 1] = 1.0
            out[p, OUT_ROOF, 1:k + 1] = self.roof_row
            out[p, OUT_SHEAR, 1:k + 1] = self.shear_row
            # M_o = E_θ ü_g + Σ c_n q̈_n with q̈ from the rest phase (Eq 15 / Eq 24)
            out[p, OUT_MO, 1:k + 1] = -coupling * w**2
            out[p, OUT_MO, k + 2:] = -coupling * 2.0 * z * w
            if sysm.p_delta_coupling != 0.0:
                # and the floors' offsets: the θ row's −g L^h q (P-Δ, model/gravity.py)
                out[p, OUT_MO, 1:k + 1] += self.K[0, 1:]
            out[p, OUT_POWER, k + 1:] = self.e
        self.outputs = out
        # the outputs' ü_g and pivot terms (zero here; model.residual's recovery sets the roof's and shear's)
        self.output_ground, self.output_pivot = np.zeros((2, 6)), np.zeros((2, 6))
        self.mo_ground = sysm.excitation - coupling @ md.L_h[:k]
        self.lever = coupling.copy()               # VVEL (Eq 18): q̇ += Φᵀ m b θ̇ (Ḋ += h* θ̇)
        self.impact = ImpactRule.RESTITUTION if isinstance(sysm, Podium) else ImpactRule.VVEL
        self.restitution = float(sysm.restitution) if self.impact == ImpactRule.RESTITUTION else 0.0
        if self.rest_velocity is None:
            self.rest_velocity = ZENO_FRACTION * sysm.overturning_angle * np.sqrt(-sysm.p2)
        self.damping_diag = np.diag(self.C).copy()
        self.resisting_moment = float(sysm.resisting_moment)      # M_r [N·m]
        self.overturning_angle = float(sysm.overturning_angle)    # θ_ov [rad]
        if sysm.p_delta_coupling != 0.0:      # the static θ_ov of the k kept modes
            self.overturning_angle = self.resisting_moment / sysm.effective_rocking_stiffness(k)
        # a podium also comes to rest at an impact whose rebound would rise less than this [rad]
        self.rest_amplitude = ZENO_AMPLITUDE * self.overturning_angle
        self._eigen = None
        self._kernel = None

    @property
    def state_size(self) -> int:
        return 2 * (self.modes + 1)

    def eigen(self):
        """Eigen-decomposition of both phases: ``(lam, V, W, cond)`` with ``A = V Λ W``.

        Each phase is decomposed in balanced coordinates ``x = T x̃`` (diagonal T), so
        that displacements and velocities of modes whose frequencies span decades are
        of one size; ``cond`` is the condition number of the balanced eigenbasis, the
        one that bounds the round-off of the x ↔ y conversions at events. The rest phase
        (θ block zero, one 2×2 block per mode, ``T = diag(1, 1/ω_n, 1, 1)``) is
        decomposed analytically; the rocking phase by LAPACK after balancing
        (:func:`~rockflex.model.linalg.balance_scaling`: LAPACK's, without permutations);
        computed once (:func:`decompose`, which also takes many systems at once).
        """
        if self._eigen is None:
            decompose([self])
        return self._eigen

    @cached_property
    def dense(self) -> np.ndarray:
        """(2,) bool: the phases advanced by matrix exponentials instead of their eigenbasis."""
        if self.propagation not in ("auto", "eigen", "expm"):
            raise InputError("propagation", f"must be 'auto', 'eigen' or 'expm', got {self.propagation!r}")
        if self.propagation == "expm":
            return np.ones(2, bool)
        cond = self.eigen()[3]
        return (cond > CONDITION_LIMIT) & (self.propagation == "auto")

    @cached_property
    def notes(self) -> list[str]:
        """Numerical warnings about this system (ill-conditioned eigenbasis, and what was done)."""
        cond = self.eigen()[3]
        notes = []
        for p, name in ((REST, "rest"), (ROCK, "rocking")):
            if cond[p] > CONDITION_LIMIT:
                action = ("it is advanced by matrix exponentials instead (expm fallback)" if self.dense[p]
                          else "events may lose digits (propagation='eigen')")
                notes.append(f"eigenbasis of the {name} phase is ill-conditioned (cond {cond[p]:.2e}); "
                             f"{action}")
        return notes

    def kernel_arrays(self) -> Phases:
        """The arrays the integrator takes, in the eigenbasis (computed once): a :class:`Phases`.

        A real state has conjugate coordinates on a conjugate pair of eigenvalues, so
        only one of each pair is integrated (:func:`conjugate_representatives`): ``lam``
        is ``(2, m)`` with ``m ≈ n/2 + 1``, ``V`` ``(2, n, m)`` and ``W`` ``(2, m, n)``,
        and ``x = Re(V y)`` still; phase p uses the first ``sizes[p]`` entries. A dense
        phase (:attr:`dense`) keeps y = x and comes with its augmented matrix ``Z``
        (``ż = Z z`` for ``z = [x, ü_g, ü_g', s]``); the other's ``Z`` is (0, 0)."""
        if self._kernel is None:
            k, n = self.modes, self.state_size
            lam, V, W, _ = self.eigen()
            # at rest θ = θ̇ = 0: their (zero-eigenvalue, unit-vector) coordinates are dropped
            lam, V, W, sizes = conjugate_representatives(lam, V, W, frozen=((0, k + 1), ()))
            dense = self.dense
            b_rock = np.stack([np.zeros(n), self.b_rock])
            Z = [np.zeros((0, 0)), np.zeros((0, 0))]
            if dense.any():
                m = n
                lam = np.pad(lam, ((0, 0), (0, m - lam.shape[1])))
                V = np.pad(V, ((0, 0), (0, 0), (0, m - V.shape[2])))
                W = np.pad(W, ((0, 0), (0, m - W.shape[1]), (0, 0)))
                for p in np.flatnonzero(dense):
                    lam[p], V[p], W[p], sizes[p] = 0.0, np.eye(n), np.eye(n), n
                    Z[p] = np.zeros((n + 3, n + 3))
                    Z[p][:n, :n] = self.A[p]
                    Z[p][:n, n] = self.b_ground[p]
                    Z[p][n, n + 1] = 1.0
                    Z[p][:n, n + 2] = b_rock[p]
            beta = np.einsum("pij,pj->pi", W, self.b_ground)
            gam = np.einsum("pij,pj->pi", W, b_rock)
            outputs = np.einsum("pri,pij->prj", self.outputs.astype(complex), V)
            # rate of M_o at rest: Re(R · y) + r_β ü_g (+ the ü_g term's slope), with
            # R = o∘λ in the eigenbasis, o A in a dense phase
            mo = outputs[:, OUT_MO, :]
            mo_rate_row = mo * lam
            mo_rate_beta = np.ascontiguousarray(np.einsum("pi,pi->p", mo, beta).real)
            for p in np.flatnonzero(dense):
                mo_rate_row[p] = self.outputs[p, OUT_MO] @ self.A[p]
                mo_rate_beta[p] = self.outputs[p, OUT_MO] @ self.b_ground[p]
            self._kernel = Phases(lam, V, W, beta, np.ascontiguousarray(gam[ROCK]), outputs, mo_rate_row,
                                  mo_rate_beta, sizes, Z[REST], Z[ROCK], self.output_ground.copy(),
                                  self.output_pivot.copy(), *by_column(V, W))
        return self._kernel

    def kinetic_energy(self, x) -> float:
        zd = x[self.modes + 1:]
        return 0.5 * float(zd @ self.M @ zd)

    def potential_energy(self, x) -> float:
        """Strain + gravity: ``½ zᵀKz + M_r |θ|`` (K holds ``−K_θ``) [J]."""
        zz = x[: self.modes + 1]
        return 0.5 * float(zz @ self.K @ zz) + self.resisting_moment * abs(float(zz[0]))


def decompose(systems):
    """:meth:`HybridSystem.eigen` of every system not decomposed yet, those of one state
    size together: each phase of each system balanced and decomposed by LAPACK as one
    matrix of a stack (``numpy.linalg`` runs it on each matrix in turn: the numbers of one
    system alone, in a fraction of the calls; a sweep's chunk sets up its systems
    together)."""
    sizes: dict = {}                                # state size → the systems of that size
    for hs in {id(hs): hs for hs in systems if hs._eigen is None}.values():
        sizes.setdefault(hs.state_size, []).append(hs)
    for n, group in sizes.items():
        S = len(group)
        lam = np.zeros((S, 2, n), complex)
        Vb = np.zeros((S, 2, n, n), complex)       # balanced eigenvectors
        T = np.ones((S, 2, n))
        rocking = np.empty((S, n, n))
        for s, hs in enumerate(group):
            k = hs.modes
            # rest: θ and θ̇ have zero eigenvalues with unit eigenvectors
            Vb[s, REST, 0, 0] = Vb[s, REST, k + 1, k + 1] = 1.0
            md = hs.system.building.modes
            z = hs.system.building.damping
            for i in range(1, k + 1):
                w = md.frequencies[i - 1]
                root = np.sqrt(complex(z * z - 1.0))
                l1, l2 = w * (-z + root), w * (-z - root)
                lam[s, REST, i], lam[s, REST, k + 1 + i] = l1, l2
                T[s, REST, i] = 1.0 / w                     # x̃ = (ω D, Ḋ)
                Vb[s, REST, i, i], Vb[s, REST, k + 1 + i, i] = w, l1
                Vb[s, REST, i, k + 1 + i], Vb[s, REST, k + 1 + i, k + 1 + i] = w, l2
            rocking[s], T[s, ROCK] = balance_scaling(hs.A[ROCK])
        lam[:, ROCK], Vb[:, ROCK] = np.linalg.eig(rocking)
        Vb /= np.linalg.norm(Vb, axis=2)[:, :, None, :]
        cond = np.linalg.cond(Vb)
        V = T[:, :, :, None] * Vb
        W = np.linalg.inv(Vb) / T[:, :, None, :]
        for s, hs in enumerate(group):
            hs._eigen = (lam[s], V[s], W[s], cond[s])


def by_column(V, W):
    """V (2, n, m) and W (2, m, n) laid out by column for the engine's maps x = Re(V y) and
    y = W x (:func:`~rockflex.engine.propagation.to_state`, ``to_modal``): V as
    (2, m, 2, n) real and imaginary parts, W as (2, n, 2m) with the parts interleaved."""
    V_columns = np.ascontiguousarray(np.stack([V.real, V.imag], axis=2).transpose(0, 3, 2, 1))
    W_columns = np.ascontiguousarray(np.swapaxes(W, 1, 2)).view(np.float64)
    return V_columns, W_columns


def conjugate_representatives(lam, V, W, frozen=((), ())):
    """Keep one eigenvalue of each conjugate pair of both phases.

    For a real state ``x = V y`` the coordinates on a pair ``λ, λ̄`` (conjugate
    eigenvectors, which LAPACK and the analytic rest phase give exactly) are conjugate,
    so ``V_λ y_λ + V_λ̄ y_λ̄ = 2 Re(V_λ y_λ)``: the pair's column of ``V`` is doubled and
    its partner dropped; real eigenvalues are kept as they are. ``frozen[p]`` lists
    coordinates of phase p that stay zero there (θ and θ̇ at rest) and are dropped.
    Both phases are padded to one length m with inert entries (λ = 0, zero rows and
    columns). Returns ``lam (2, m)``, ``V (2, n, m)``, ``W (2, m, n)`` and the number
    of live entries of each phase, ``sizes (2,)``."""
    keep = []
    for p in range(lam.shape[0]):
        l = lam[p].tolist()                         # Python complex: the same comparisons, faster
        rows, factor, used = [], [], [False] * len(l)
        for i in frozen[p]:
            used[i] = True
        for i in range(len(l)):
            if used[i]:
                continue
            used[i] = True
            if l[i].imag == 0.0:
                rows.append(i)
                factor.append(1.0)
                continue
            partner = next_partner(l, used, V[p], i)
            if partner >= 0:
                used[partner] = True
                rows.append(i)
                factor.append(2.0)
            else:                                   # no exact partner: integrate it as it is
                rows.append(i)
                factor.append(1.0)
        keep.append((np.array(rows, int), np.array(factor)))
    m = max(r.size for r, _ in keep)
    n = lam.shape[1]
    lam_r = np.zeros((lam.shape[0], m), complex)
    V_r = np.zeros((lam.shape[0], n, m), complex)
    W_r = np.zeros((lam.shape[0], m, n), complex)
    for p, (rows, factor) in enumerate(keep):
        lam_r[p, :rows.size] = lam[p, rows]
        V_r[p, :, :rows.size] = V[p][:, rows] * factor
        W_r[p, :rows.size] = W[p][rows]
    return lam_r, V_r, W_r, np.array([r.size for r, _ in keep], dtype=np.int64)


def next_partner(l, used, V, i) -> int:
    """The first unused j of the eigenvalues ``l`` (a list) with ``l[j] = conj(l[i])`` and
    eigenvector ``V[:, j] = conj(V[:, i])`` exactly, or −1 (every j < i is used already)."""
    target, column = l[i].conjugate(), None
    for j in range(i + 1, len(l)):
        if not used[j] and l[j] == target:
            if column is None:
                column = np.conj(V[:, i])
            if np.array_equal(V[:, j], column):
                return j
    return -1


def hybrid_system(system: RockingSystem, modes: int | None = None, **kw) -> HybridSystem:
    """The :class:`HybridSystem` of ``system`` with ``modes`` modes (default all)."""
    return HybridSystem(system, system.check_modes(modes), **kw)
