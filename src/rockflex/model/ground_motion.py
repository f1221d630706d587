"""A ground motion: one horizontal ground-acceleration history, linear between samples
(the input of every analysis). Reading files and the installed suites is
:mod:`rockflex.io.records`."""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import validate
from ..errors import InputError

__all__ = ["Record"]


def _array(value, field: str) -> np.ndarray:
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(field, "must be an array of numbers") from None
    if a.ndim != 1:
        raise InputError(field, f"must be a 1-D array, got shape {a.shape}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise InputError(field, f"sample {bad[0]} is {a[bad[0]]} (values must be finite)")
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class Record:
    """One horizontal ground-acceleration history.

    Parameters
    ----------
    time : array_like
        Sample times, s; strictly increasing, may start anywhere and be uneven.
    acceleration : array_like
        Ground acceleration, m/s^2, same length as ``time``.
    name, event, station : str
        Short name (e.g. ``"El Centro"``, ``"NF01a"`` or a file stem), earthquake and
        recording station.

    Notes
    -----
    Both arrays are stored as read-only float64 copies, so a record (including the
    cached suite records) cannot be changed in place. Equality is identity.
    """

    time: np.ndarray
    acceleration: np.ndarray
    name: str = ""
    event: str = ""
    station: str = ""

    def __post_init__(self):
        t = _array(self.time, "time")
        a = _array(self.acceleration, "acceleration")
        if t.size != a.size:
            raise InputError("time", f"has {t.size} samples but acceleration has {a.size}")
        if a.size < 2:
            raise InputError("acceleration", f"needs at least two samples, got {a.size}")
        step = np.diff(t)
        if np.any(step <= 0):
            i = int(np.flatnonzero(step <= 0)[0]) + 1
            raise InputError("time", f"not strictly increasing at sample {i} (t = {t[i]:g} s)")
        for field in ("name", "event", "station"):
            if not isinstance(getattr(self, field), str):
                raise InputError(field, f"must be a string, got {getattr(self, field)!r}")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "acceleration", a)

    @property
    def dt(self) -> float:
        """Median time step, s."""
        return float(np.median(np.diff(self.time)))

    @property
    def duration(self) -> float:
        """Last minus first sample time, s."""
        return float(self.time[-1] - self.time[0])

    @property
    def pga(self) -> float:
        """Peak ground acceleration max |a|, m/s^2."""
        return float(np.max(np.abs(self.acceleration)))

    @property
    def npts(self) -> int:
        """Number of samples."""
        return int(self.time.size)

    def scaled(self, factor: float) -> "Record":
        """Return a copy with the acceleration multiplied by ``factor`` (>= 0, finite)."""
        return replace(self, acceleration=self.acceleration * validate.non_negative("scale", factor))

    def __repr__(self) -> str:
        return (f"Record(name={self.name!r}, npts={self.npts}, dt={self.dt:g} s, "
                f"duration={self.duration:g} s, pga={self.pga:.4g} m/s^2)")
