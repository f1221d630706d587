"""The rest phase that systems differing only in their base share (compiled).

Systems of a sweep that share a building and differ in their base (its width, its mass)
have one rest phase: the same eigen-coordinates, nominal step and output rows of the
flexural response (M_o's flexural part, its rate, the roof displacement, the base shear).
From rest, until the first step that the fast path of one of them refuses, their motion
is the same numbers; what differs is the guard — M_o's ground term and the resisting
moment — and so where each leaves the shared motion. Most of a sweep's samples come
before the first uplift (70 % on the far-field records at 30 s, where 58 % of the runs
never uplift).

:func:`rest_prefix` takes those steps once for all of them, by the fast path's
arithmetic (:func:`~rockflex.engine.propagation.fast_step_outputs`, the same flushes),
keeping the state and the four outputs at every sample; :func:`run_shared` then runs one
system on one record: its guards and peaks along the shared samples, in the fast path's
expressions, up to the first step its fast path would refuse, and from there the kernel
(:func:`~rockflex.engine.kernel.run_from`) — the numbers of a run of its own, bit for bit.
"""
from __future__ import annotations

from numba import njit

from ..model.first_order_hold import TINY
from ..model.hybrid import OUT_ROOF, OUT_SHEAR, REST
from .guards import hermite_may_cross
from .kernel import FLUSH_INTERVAL, any_nonzero, is_nominal, run, run_from
from .propagation import copy_into, fast_step_outputs
from .records import PEAK_ROOF, PEAK_SHEAR, Mode

__all__ = ["rest_prefix", "run_shared"]


@njit(cache=True, _nrt=False)
def rest_prefix(time, accel, starts, E, C0, C1, CC, row_mo, rate_mo, row_roof, row_shear, h0, series, outputs,
                limits, y, ynew):
    """Records r = 0 … R−1 (samples ``starts[r]:starts[r+1]``) from rest by nominal steps
    ``y ← E y + C0 u_0 + C1 u_1`` of the rest phase, up to the record's end or its first
    step that is not nominal (``limits[r]``: the steps taken). ``series`` (samples, 2m)
    ← y at each sample (read as floats, its parts below TINY zeroed every
    FLUSH_INTERVAL steps as the kernel does), ``outputs`` (samples, 4) ← Re(o·y) for
    M_o's flexural part, its rate, the roof displacement and the base shear, as
    ``fast_step_outputs`` gives them; ``y``, ``ynew`` (2m,) scratch."""
    n = y.size
    for r in range(starts.size - 1):
        a, b = starts[r], starts[r + 1]
        for i in range(n):
            y[i] = 0.0
            series[a, i] = 0.0
        for i in range(4):
            outputs[a, i] = 0.0
        j = 0
        while j < b - a - 1:
            k = a + j
            if not is_nominal(time[k + 1] - time[k], h0, time[k + 1]):
                break
            u0, u1 = accel[k], accel[k + 1]
            o_mo, o_rate, o_roof, o_shear = fast_step_outputs(E, C0, C1, CC, 0.0, y, u0, u1, ynew, row_mo,
                                                              rate_mo, row_roof, row_shear, False, False,
                                                              series, 0)
            y, ynew = ynew, y
            if j & (FLUSH_INTERVAL - 1) == FLUSH_INTERVAL - 1:    # as record_sample flushes y
                flush_tiny_pairs(y)
            out = outputs[k + 1]
            out[0] = o_mo
            out[1] = o_rate
            out[2] = o_roof
            out[3] = o_shear
            row = series[k + 1]
            for i in range(n):
                row[i] = y[i]
            j += 1
        limits[r] = j


@njit(cache=True, forceinline=True)
def flush_tiny_pairs(flat):
    """:func:`~rockflex.engine.propagation.flush_tiny_parts` on y read as floats."""
    for i in range(flat.size):
        if abs(flat[i]) < TINY:
            flat[i] = 0.0


@njit(cache=True, _nrt=False)
def run_shared(time, accel, series, outputs, limit, phases, contact, inertia, step, buf):
    """:func:`~rockflex.engine.kernel.run` of one record on one system whose rest phase's
    first ``limit`` steps :func:`rest_prefix` took (``series``, ``outputs``: this
    record's rows): along them this system's uplift guards and peaks, up to the first step
    its fast path refuses, then the kernel from there. A run that does not start from
    rest, or starts above its threshold, is run by ``run`` itself."""
    g_prev = 0.0 + contact.mo_ground * accel[0]              # M_o at the start, as run() has it
    if (time.size < 2 or buf.start_pivot != 0.0 or any_nonzero(buf.workspace.y) or buf.store or buf.energy
            or abs(g_prev) > contact.m_r):
        return run(time, accel, phases, contact, inertia, step, buf)
    r_prev = 0.0
    m_r, mo_ground, rate_beta = contact.m_r, contact.mo_ground, phases.mo_rate_beta[REST]
    ground, pivot = phases.out_ground[REST], phases.out_pivot[REST]
    g_roof, g_shear, p_roof, p_shear = ground[OUT_ROOF], ground[OUT_SHEAR], pivot[OUT_ROOF], pivot[OUT_SHEAR]
    roof_peak, shear_peak = buf.peaks[PEAK_ROOF], buf.peaks[PEAK_SHEAR]   # update_peaks', in registers
    sgn = 0.0
    j = 0
    while j < limit:                                  # fast_rest_outputs and fast_step, this system's terms
        u0, u1 = accel[j], accel[j + 1]
        h = time[j + 1] - time[j]
        slope = (u1 - u0) / h
        out = outputs[j + 1]
        mo1, dmo1, roof1, vb1 = out[0], out[1], out[2], out[3]
        mo1 += mo_ground * u1
        dmo1 += rate_beta * u1 + mo_ground * slope
        if (mo1 - m_r > 0.0 or -mo1 - m_r > 0.0
                or hermite_may_cross(g_prev - m_r, r_prev, mo1 - m_r, dmo1, h)
                or hermite_may_cross(-g_prev - m_r, -r_prev, -mo1 - m_r, -dmo1, h)):
            break
        roof1 += g_roof * u1 + p_roof * sgn
        vb1 += g_shear * u1 + p_shear * sgn
        if abs(roof1) > roof_peak:
            roof_peak = abs(roof1)
        if abs(vb1) > shear_peak:
            shear_peak = abs(vb1)
        g_prev, r_prev = mo1, dmo1
        j += 1
    buf.peaks[PEAK_ROOF], buf.peaks[PEAK_SHEAR] = roof_peak, shear_peak
    copy_into(buf.workspace.flat, series[j])
    return run_from(time, accel, phases, contact, inertia, step, buf, j, Mode(REST, sgn, False, False, True),
                    g_prev, r_prev, j + 1, 0)
