"""Elastic response spectra of single-degree-of-freedom oscillators: the pseudo-acceleration
``Sa(T) = ω² max|u|`` of a record, advanced by the exact first-order hold
(:func:`rockflex.model.first_order_hold.sdof_step`), peaks over the record's samples."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import InputError
from .first_order_hold import sdof_step
from .ground_motion import Record

__all__ = ["SA_DAMPING", "pseudo_acceleration"]

SA_DAMPING = 0.05
"""Damping ratio of the elastic spectral acceleration used as intensity measure."""


@njit(cache=True)
def _peak_displacement(acc, which, Phi, G0, G1):
    d = 0.0
    v = 0.0
    peak = 0.0
    for k in range(acc.size - 1):
        i = which[k]
        a0 = acc[k]
        a1 = acc[k + 1]
        dn = Phi[i, 0, 0] * d + Phi[i, 0, 1] * v + G0[i, 0] * a0 + G1[i, 0] * a1
        vn = Phi[i, 1, 0] * d + Phi[i, 1, 1] * v + G0[i, 1] * a0 + G1[i, 1] * a1
        d = dn
        v = vn
        if abs(d) > peak:
            peak = abs(d)
    return peak


def pseudo_acceleration(record: Record, periods, damping: float = SA_DAMPING) -> np.ndarray:
    """Elastic pseudo-acceleration spectrum ``Sa(T) = (2π/T)² max_k |u(t_k)|`` [m/s²].

    Parameters
    ----------
    record : ground motion (time [s], acceleration [m/s²]), linear between samples; the
        SDOF starts at rest at the first sample (uneven steps are allowed)
    periods : float or array of periods T [s] (> 0)
    damping : ζ (default 0.05)

    Returns
    -------
    ndarray shaped like ``periods`` [m/s²]
    """
    if not isinstance(record, Record):
        raise InputError("record", "must be a rockflex Record")
    T = np.asarray(periods, dtype=float)
    if np.any(~np.isfinite(T)) or np.any(T <= 0):
        raise InputError("periods", "must be positive and finite")
    if not 0.0 <= damping < 1.0:
        raise InputError("damping", f"must be in [0, 1), got {damping!r}")
    t = np.asarray(record.time, dtype=float)
    acc = np.ascontiguousarray(record.acceleration, dtype=float)
    steps = np.diff(t)
    h0 = float(np.median(steps))
    uniform = np.abs(steps - h0) <= 1e-9 * h0
    if uniform.all():
        hs = np.array([h0])
        which = np.zeros(steps.size, dtype=np.int64)
    else:
        hs, which = np.unique(steps, return_inverse=True)
        which = which.astype(np.int64)
    out = np.empty(T.size)
    for j, period in enumerate(T.ravel()):
        w = 2.0 * math.pi / period
        Phi = np.empty((hs.size, 2, 2))
        G0 = np.empty((hs.size, 2))
        G1 = np.empty((hs.size, 2))
        for i, h in enumerate(hs):
            Phi[i], G0[i], G1[i] = sdof_step(w, damping, float(h))
        out[j] = w * w * _peak_displacement(acc, which, Phi, G0, G1)
    return out.reshape(T.shape)
