"""The named constants of the engine: guards, event kinds and run status.

Each is an :class:`~enum.IntEnum` for Python, and a plain module-level ``int`` of the same
value for the compiled code (numba freezes module-level ints into the machine code, so a
named constant costs nothing there). The impact rules (:class:`~rockflex.model.hybrid.ImpactRule`),
phases and output rows belong to the model that defines them (:mod:`rockflex.model.hybrid`).
"""
from __future__ import annotations

from enum import IntEnum

__all__ = ["Guard", "GUARD_UPLIFT_LEFT", "GUARD_UPLIFT_RIGHT", "GUARD_IMPACT", "GUARD_OVERTURN",
           "EventKind", "EV_UPLIFT", "EV_IMPACT", "EV_REST", "EV_OVERTURN", "EVENT_NAMES",
           "Status", "OK", "EVENTS_FULL", "MESSAGES"]


class Guard(IntEnum):
    """A guard: a function of the state that fires when it crosses zero upwards."""

    UPLIFT_LEFT = 0    # at rest, M_o − M_r: rocking starts about the left pivot (s = −1)
    UPLIFT_RIGHT = 1   # at rest, −M_o − M_r: rocking starts about the right pivot (s = +1)
    IMPACT = 2         # rocking, −s θ: back at θ = 0
    OVERTURN = 3       # rocking, s θ − θ_ov: the unstable equilibrium reached


GUARD_UPLIFT_LEFT, GUARD_UPLIFT_RIGHT, GUARD_IMPACT, GUARD_OVERTURN = (int(g) for g in Guard)


class EventKind(IntEnum):
    """The kind of a recorded event (``Response.events``)."""

    UPLIFT = 0
    IMPACT = 1
    REST = 2          # the end of a podium's Zeno sequence of impacts
    OVERTURN = 3


EV_UPLIFT, EV_IMPACT, EV_REST, EV_OVERTURN = (int(e) for e in EventKind)
EVENT_NAMES = tuple(e.name.lower() for e in EventKind)
"""The names of the event kinds, by value: ("uplift", "impact", "rest", "overturn")."""


class Status(IntEnum):
    """How a run of :func:`rockflex.engine.kernel.run` ended."""

    OK = 0
    EVENTS_FULL = 1


OK, EVENTS_FULL = (int(s) for s in Status)

MESSAGES = {
    Status.OK: "The integration reached the end of the record (or the system overturned).",
    Status.EVENTS_FULL: "The event buffer is full; run again with a larger one.",
}
