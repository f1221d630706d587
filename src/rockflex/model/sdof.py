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
def _peak_displacements(acc, which, coefficients, peaks):
    """``peaks`` (P,) ← max_k |u(t_k)| of P oscillators under one record, all advanced
    sample by sample (their steps are independent: the processor overlaps them);
    ``coefficients`` (H, 8, P): for each of the H step lengths the rows Φ₀₀, Φ₀₁, Γ0₀, Γ1₀,
    Φ₁₀, Φ₁₁, Γ0₁, Γ1₁ over the oscillators; ``which`` (samples − 1,) each sample's."""
    P = coefficients.shape[2]
    d = np.zeros(P)
    v = np.zeros(P)
    peaks[:] = 0.0
    for k in range(acc.size - 1):
        c = coefficients[which[k]]
        a0 = acc[k]
        a1 = acc[k + 1]
        for p in range(P):
            dn = c[0, p] * d[p] + c[1, p] * v[p] + c[2, p] * a0 + c[3, p] * a1
            vn = c[4, p] * d[p] + c[5, p] * v[p] + c[6, p] * a0 + c[7, p] * a1
            d[p] = dn
            v[p] = vn
            if abs(dn) > peaks[p]:
                peaks[p] = abs(dn)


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
    w = 2.0 * math.pi / T.ravel()
    coefficients = np.empty((hs.size, 8, w.size))      # each step length's, over the periods
    for j in range(w.size):
        for i, h in enumerate(hs):
            Phi, G0, G1 = sdof_step(float(w[j]), damping, float(h))
            coefficients[i, :, j] = (Phi[0, 0], Phi[0, 1], G0[0], G1[0], Phi[1, 0], Phi[1, 1], G0[1], G1[1])
    peaks = np.empty(w.size)
    _peak_displacements(acc, which, coefficients, peaks)      # every period in one pass
    return (w * w * peaks).reshape(T.shape)
