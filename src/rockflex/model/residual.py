"""The k-mode surrogate with a mode-acceleration recovery of the truncated modes.

The dynamics are those of the k-mode surrogate (Eq 12 / Eq 23; k = 1 is the paper's
2DOF), unchanged: the same phases, guards, resets and energy balance. What changes is how
the displacements and the base shear are recovered from it. The truncated modes
``n > k`` are taken as responding quasi-statically to the loads the kept coordinates put
on them. Their own rows of the full model (Eq 7 / Eq 22, in ``q`` with unit modal masses)
are ``q̈_n + 2ζω_n q̇_n + ω_n² q_n + K_nθ θ = −c_n θ̈ − L^h_n ü_g``. Dropping ``q̈_n`` and
``q̇_n`` gives

    q_n ≈ −(K_nθ θ + c_n θ̈ + L^h_n ü_g) / ω_n²        (θ = θ̈ = 0 at rest)

(``c_n = φ_nᵀ m b``; ``K_nθ = −g L^h_n`` only under P-Δ on a foundation, else 0). θ̈ is
the surrogate's own angular acceleration, a linear function of its state, ``ü_g`` and the
pivot. This is the mode-acceleration method of structural dynamics (Williams 1945; Craig &
Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed., §14.6; Chopra, *Dynamics of
Structures*, 4th ed., §12.11, where the same static correction recovers the missing mass).

Why it matters: while a foundation rocks, the floors' inertial load ``m (ι ü_g + ι_h θ̈)``
nearly cancels in the first mode, so the truncated modes carry a large share of the
deflection, and the 2DOF's roof displacement comes out about 10 % high (median;
docs/surrogate-accuracy.md). With k = N nothing is truncated and the recovery adds
nothing: the model is the full one.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .gravity import elastic_building
from .hybrid import OUT_ROOF, OUT_SHEAR, REST, ROCK, HybridSystem

__all__ = ["ModeAccelerationSystem", "mode_acceleration_system"]


@dataclass(eq=False)
class ModeAccelerationSystem(HybridSystem):
    """A :class:`~rockflex.model.hybrid.HybridSystem` of ``modes`` kept modes whose story
    displacements and base shear add the truncated modes' quasi-static response.

    Attributes (besides those of HybridSystem)
    ------------------------------------------
    recovery_rows : (2, N + 1, n) per phase, the rows of the correction that multiply the
        state x; rows 0…N−1 are the story displacements u_1…u_N [m], row N the base shear
        V_b [N]
    recovery_ground : (2, N + 1) the rows' ü_g coefficients (per m/s²)
    recovery_pivot : (2, N + 1) the rows' coefficients of the pivot s (0 at rest)
    """

    recovery_rows: np.ndarray = field(init=False, repr=False)
    recovery_ground: np.ndarray = field(init=False, repr=False)
    recovery_pivot: np.ndarray = field(init=False, repr=False)

    recovers = True
    """The Response's series of displacements and base shear add :meth:`recovery`; the
    engine's roof and shear outputs (so the peaks) carry it in their rows and their ü_g and
    pivot terms (:attr:`~rockflex.model.hybrid.HybridSystem.output_ground`)."""

    def __post_init__(self):
        super().__post_init__()
        sysm, k, n = self.system, self.modes, self.state_size
        N = sysm.building.stories
        md = sysm.building.modes
        _, _, K, e = sysm.generalized_matrices(N)
        c = sysm.shape_coupling
        w2 = md.frequencies**2
        shear = md.frequencies**2 * md.L_h
        if sysm.gravity == "p-delta":
            shear = elastic_building(sysm.building).stiffness.sum(axis=0) @ md.shapes
        # output rows of each truncated mode: u_s = Φ q (N rows), V_b (1 row)
        R = np.vstack([md.shapes, shear[None, :]])[:, k:]            # (N+1, N−k)
        g_theta = -R @ (K[1 + k:, 0] / w2[k:])                         # the θ term (P-Δ)
        g_acc = -R @ (c[k:] / w2[k:])                                  # the θ̈ term
        g_ground = -R @ (e[1 + k:] / w2[k:])                           # the ü_g term
        rows = np.zeros((2, N + 1, n))
        ground = np.zeros((2, N + 1))
        pivot = np.zeros((2, N + 1))
        ground[REST] = g_ground                                        # at rest θ = θ̈ = 0
        # rocking: θ̈ = A[θ̇ row] x + b_g[θ̇] ü_g + s b_r[θ̇]
        rows[ROCK] = np.outer(g_acc, self.A[ROCK, k + 1])
        rows[ROCK, :, 0] += g_theta
        ground[ROCK] = g_ground + g_acc * self.b_ground[ROCK, k + 1]
        pivot[ROCK] = g_acc * self.b_rock[k + 1]
        self.recovery_rows, self.recovery_ground, self.recovery_pivot = rows, ground, pivot
        # the engine's roof and base-shear outputs (its peaks) carry the recovery: rows on x, ü_g, s
        for out_row, r in ((OUT_ROOF, N - 1), (OUT_SHEAR, N)):
            self.outputs[:, out_row] += rows[:, r]
            self.output_ground[:, out_row] = ground[:, r]
            self.output_pivot[:, out_row] = pivot[:, r]

    def recovery(self, x: np.ndarray, ground: np.ndarray, pivot: np.ndarray) -> np.ndarray:
        """(T, N + 1) the truncated modes' story displacements [m] (columns 0…N−1) and base
        shear [N] (column N) at states x (T, n), ground accelerations (T,) [m/s²] and
        pivots (T,) (0 at rest, ±1 rocking)."""
        x = np.atleast_2d(x)
        ground = np.asarray(ground, float)
        pivot = np.asarray(pivot, float)
        rocking = pivot != 0
        out = np.empty((x.shape[0], self.recovery_rows.shape[1]))
        for p, sel in ((REST, ~rocking), (ROCK, rocking)):
            out[sel] = (x[sel] @ self.recovery_rows[p].T + np.outer(ground[sel], self.recovery_ground[p])
                        + np.outer(pivot[sel], self.recovery_pivot[p]))
        return out


def mode_acceleration_system(system, modes: int | None = 1, **kw) -> ModeAccelerationSystem:
    """The :class:`ModeAccelerationSystem` of ``system`` with ``modes`` kept modes (default 1,
    the paper's 2DOF with the recovery)."""
    return ModeAccelerationSystem(system, system.check_modes(1 if modes is None else modes), **kw)
