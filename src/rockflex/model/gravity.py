"""Gravity (P-Δ) coupling: the linear gravity terms the paper's Eq 3 / Eq 20 drop.

``gravity="none"`` (the default) is the paper's model: gravity enters only as the
rocking terms ``−K_θ θ`` and ``M_r s``. ``gravity="p-delta"`` keeps every quadratic
term of the gravity potential (Acikgoz & DeJong 2014, linearized; docs/physics.md
"Gravity (P-Δ)"):

- in every phase, the story P-Δ of the superstructure: each story's columns are chords
  between floors, so a drift ``Δu_j`` lowers everything above by ``Δu_j²/(2Δh_j)`` and
  the lateral stiffness becomes ``k_s − k_G`` with the geometric stiffness
  ``k_G = Σ_j (N_j/Δh_j) d_j d_jᵀ`` (``N_j = g Σ_{i≥j} m_i`` the weight above story j,
  ``d_j = e_j − e_{j−1}`` its drift) — the fixed-base building and its modes are those of
  ``k_s − k_G`` (a SDOF: ``ω²_pΔ = ω² − g/h``);
- while a foundation rocks, the floors tilt with it: the weight has a component ``m_i g θ``
  along them and the floor offsets ``u_i`` add ``g Σ m_i u_i`` to the rocking moment,
  i.e. ``K[θ, u_i] = K[u_i, θ] = −g m_i``. A podium's cap translates without rotating, so
  its superstructure has the story P-Δ only.

Everything stays linear, so rockflex's exact integrator applies unchanged.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..constants import G
from ..errors import InputError
from .buildings import Building

GRAVITY = ("none", "p-delta")
"""``gravity`` options: the paper's equations, or with the linear P-Δ terms."""


def check_gravity(value) -> str:
    """``value`` if it is one of :data:`GRAVITY`, else an InputError naming ``gravity``."""
    if value not in GRAVITY:
        raise InputError("gravity", f"must be one of {', '.join(GRAVITY)}, got {value!r}")
    return value


def geometric_stiffness(mass, heights) -> np.ndarray:
    """Story P-Δ geometric stiffness ``k_G`` (N×N) [N/m] of floors ``mass`` [kg] at
    ``heights`` [m] above the base: ``½ uᵀ k_G u = g Σ_i m_i δ_i`` with
    ``δ_i = Σ_{j≤i} (u_j − u_{j−1})² / (2Δh_j)`` the drop of floor i (``u_0 = 0``)."""
    m = np.asarray(mass, dtype=float)
    dh = np.diff(np.concatenate([[0.0], np.asarray(heights, dtype=float)]))
    n = m.size
    out = np.zeros((n, n))
    for j in range(n):
        k = G * float(m[j:].sum()) / dh[j]          # N_j / Δh_j
        out[j, j] += k
        if j > 0:
            out[j - 1, j - 1] += k
            out[j - 1, j] -= k
            out[j, j - 1] -= k
    return out


@dataclass(frozen=True, eq=False)
class PDeltaBuilding(Building):
    """A :class:`Building` whose stiffness is ``k_s − k_G`` (its fixed-base modes are
    those under gravity); ``elastic`` is the building without gravity (its ``k_s`` gives
    the base shear ``ιᵀ k_s u_s``)."""

    elastic: Building | None = None

    def with_period(self, period: float) -> "PDeltaBuilding":
        """The elastic building rescaled to ``T_1 = period`` [s] (without gravity), then
        under gravity again."""
        return p_delta_building(self.elastic.with_period(period))


def elastic_building(building: Building) -> Building:
    """The building without the P-Δ terms (``building`` itself if it has none)."""
    return building.elastic if isinstance(building, PDeltaBuilding) else building


def p_delta_building(building: Building) -> PDeltaBuilding:
    """``building`` under gravity: stiffness ``k_s − k_G`` (:func:`geometric_stiffness`).
    InputError if the building would buckle under its own weight (``k_s − k_G`` not
    positive definite)."""
    if isinstance(building, PDeltaBuilding):
        return building
    b = building
    k = b.stiffness - geometric_stiffness(b.mass, b.heights)
    try:
        np.linalg.cholesky(k)
    except np.linalg.LinAlgError:
        raise InputError("gravity", "the building is unstable under its own weight with P-Δ "
                                    "(k_s − k_G is not positive definite): stiffen it") from None
    return PDeltaBuilding(b.mass, k, b.heights, b.damping, b.kind, elastic=b)


def building_under(building: Building, gravity: str) -> Building:
    """The fixed-base building a rocking system with ``gravity`` uses."""
    b = elastic_building(building)
    return p_delta_building(b) if check_gravity(gravity) == "p-delta" else b


def with_gravity(system, gravity: str):
    """The same rocking system (:class:`~rockflex.model.rocking.Foundation` or
    ``Podium``) with the ``gravity`` option; ``system`` itself if it already has it."""
    if check_gravity(gravity) == system.gravity:
        return system
    return replace(system, building=elastic_building(system.building), gravity=gravity)
