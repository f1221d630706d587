"""The flexible coordinates a reduced model keeps, and how they couple to rocking.

A reduced model keeps θ and k fixed-base modes ``u_s = Φ_k q`` (unit modal masses). Its
rocking phase has the form of Eq 12 / Eq 23 in ``[θ, q]``:
``M = [[I, cᵀ], [c, 1]]``, ``K = diag(−K_θ, ω²)``, ``e = [E_θ, L^h]``. Two choices of
``I`` and ``c`` (:data:`COUPLINGS`):

- ``"modal"``: the true ones, ``I`` the rotational inertia of all the masses and
  ``c = Φ_kᵀ m b`` (the paper's component mode synthesis; k = 1 is its 2DOF). The
  truncated modes ride rigidly on the rocking body, so the reduced rocking phase is too
  stiff: its lowest uplifted frequency ω*_1 is up to twice the full model's on a
  foundation (k = 1; Eq 28).
- ``"uplifted"``: ``I`` and ``c`` chosen so that the reduced rocking phase has *exactly*
  the full model's k + 1 lowest eigenvalues — the rocking mode's ``λ_0 < 0`` and the
  uplifted ``ω*_1² … ω*_k²`` of Eq 28 / Eq 30 (:func:`matched_coupling`). It is a
  residual-mass correction: the truncated modes' dynamic share is taken out of ``I``
  and ``c`` (here by 0.01–2 % and 4–10 % for k = 1). The rest phase, the uplift criterion
  (``M_o`` with the true coupling, Eq 15 / Eq 24), ``K_θ`` (hence θ_ov), ``M_r`` and the
  ground input are kept, and so is the impact map. With k = N the equations are solved by
  the true ``I`` and ``c``: the correction vanishes and the model is the full one.

The k + 1 conditions are linear in ``(I, c_1², …, c_k²)``. For an eigenvalue ``λ`` of the
pencil, ``det(K − λM) = 0`` reads (the secular equation of Eq 28 / Eq 30, multiplied by
``−I``)

    I + λ Σ_j c_j² / (ω_j² − λ) = −K_θ / λ,

one row per target ``λ``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .rocking import RockingSystem

__all__ = ["COUPLINGS", "Coupling", "modal_coupling", "matched_coupling", "rocking_coupling"]

COUPLINGS = ("modal", "uplifted")


@dataclass(frozen=True, eq=False)
class Coupling:
    """How the k kept modes couple to θ in the rocking phase (SI units).

    Attributes
    ----------
    kind : "modal" or "uplifted"
    inertia : ``I`` of the rocking phase [kg·m²]
    coupling : (k,) ``c`` of the rocking phase [kg^½·m]
    """

    kind: str
    inertia: float
    coupling: np.ndarray

    @property
    def modes(self) -> int:
        return self.coupling.size

    def generalized_matrices(self, system: RockingSystem):
        """Rocking-phase ``(M, C, K, e)`` in ``[θ, q_1 … q_k]``: those of
        :meth:`~rockflex.model.rocking.RockingSystem.generalized_matrices` with this
        ``I`` and ``c``."""
        M, C, K, e = system.generalized_matrices(self.modes)
        M[0, 0] = self.inertia
        M[0, 1:] = M[1:, 0] = self.coupling
        return M, C, K, e


def modal_coupling(system: RockingSystem, k: int) -> Coupling:
    """The true inertia and coupling of k fixed-base modes (Eq 12 / Eq 23)."""
    return Coupling("modal", float(system.inertia), system.shape_coupling[:k].copy())


def matched_coupling(system: RockingSystem, k: int) -> Coupling:
    """``I`` and ``c`` that give the reduced rocking phase the full model's k + 1 lowest
    eigenvalues (λ_0 and ω*_1² … ω*_k², :func:`~rockflex.model.uplifted.rocking_phase_eigenvalues`);
    each ``c_j`` keeps the sign of the true coupling. InputError (field ``model``) when no
    such positive-definite rocking phase exists (e.g. a mode that does not couple to θ)."""
    from .uplifted import rocking_phase_eigenvalues
    k = system.check_modes(k)
    w2 = system.building.modes.frequencies[:k] ** 2
    lam = rocking_phase_eigenvalues(system)[:k + 1]
    true = system.shape_coupling[:k]
    # columns scaled by the true values: the unknowns are I/I_true and c_j²/c_j,true² (~1)
    scale = np.concatenate([[system.inertia], true**2])
    with np.errstate(all="ignore"):
        A = np.column_stack([np.ones(k + 1), lam[:, None] / (w2[None, :] - lam[:, None])]) * scale
        rhs = -system.rocking_stiffness / lam
        try:
            x = np.linalg.solve(A, rhs) * scale
        except np.linalg.LinAlgError:
            x = np.full(k + 1, np.nan)
    inertia, c2 = x[0], x[1:]
    if not (np.all(np.isfinite(x)) and np.all(c2 > 0.0) and inertia > c2.sum()):
        raise InputError("model", "the uplifted frequencies of this system cannot be matched with "
                                  f"{k} mode(s); use model='surrogate' or 'full'")
    return Coupling("uplifted", float(inertia), np.sign(true) * np.sqrt(c2))


def rocking_coupling(system: RockingSystem, k: int, kind: str = "modal") -> Coupling:
    """The coupling ``kind`` (one of :data:`COUPLINGS`) of k kept modes."""
    if kind == "modal":
        return modal_coupling(system, system.check_modes(k))
    if kind == "uplifted":
        return matched_coupling(system, k)
    raise InputError("coupling", f"unknown coupling {kind!r} ({', '.join(COUPLINGS)})")
