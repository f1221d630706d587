"""The contact reactions a rocking phase implies, and when they say the model broke.

The model assumes the pivots stay on their contacts. Linearized (vertical rises first
order in θ, the flexible displacements horizontal), every mass of a rocking system rises
in proportion to ``|θ|``, so each contact's vertical reaction is the weight it carries
plus a multiple of ``s θ̈`` (docs/physics.md, "Contact reactions"):

* foundation, the pivot on the ground: every mass rises by ``B|θ|``, so
  ``N = m_t (g + B s θ̈)``;
* podium, the columns under the cap: the cap and the superstructure rise by ``2B|θ|``,
  ``N_cap = (m_b + m_s)(g + 2B s θ̈)``; the columns on the ground carry that and their own
  weight, whose centres rise by ``B|θ|``: ``N_ground = N_cap + N_c m_c (g + B s θ̈)``.

In units of the weight each contact carries, ``N/W = 1 + L s θ̈ / g`` with the lever
``L`` of :func:`contact_levers`; a reaction turns negative (the contact would have to
pull: the body lifts off) when ``s θ̈ < −g / L``. θ̈ in a rocking phase is a linear
functional of the state plus the ground input, so the kernel tracks the least ``s θ̈``
at every sample and event at no cost.
"""
from __future__ import annotations

from ..constants import G
from .rocking import Podium, RockingSystem


def contact_levers(system: RockingSystem) -> dict[str, float]:
    """``{contact: L}`` [m] with ``N/W = 1 + L s θ̈ / g`` for each contact of ``system``:
    foundation ``{"ground": B}``; podium ``{"cap": 2B, "ground": B (2m_up + m_col)/(m_up +
    m_col)}`` (``m_up`` cap and superstructure, ``m_col`` all columns)."""
    if isinstance(system, Podium):
        b = system.column_half_width
        m_up = system.cap_mass + system.building.total_mass
        m_col = system.columns * system.column_mass
        return {"cap": 2.0 * b, "ground": b * (2.0 * m_up + m_col) / (m_up + m_col)}
    return {"ground": system.half_width}


def lift_off_acceleration(system: RockingSystem) -> float:
    """The ``s θ̈`` [rad/s²] below which the first contact lifts off: ``−g / max L``."""
    return -G / max(contact_levers(system).values())


def reactions(system: RockingSystem, s_theta_ddot: float) -> dict[str, float]:
    """Each contact's reaction over the weight it carries at a given ``s θ̈`` [rad/s²] (a
    number, or an array of them: then an array per contact)."""
    return {name: 1.0 + lever * s_theta_ddot / G for name, lever in contact_levers(system).items()}
