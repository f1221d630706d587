"""The sweeps of LAPACK's xGEBAL (job 'S') as one plain function, without numba:
:func:`rockflex.model.linalg.balance_scaling` runs it as Python on lists of floats where
numba is not loaded, and :mod:`rockflex.model.gebal` compiles this same function for
arrays where it is (the same operations in the same order, so the same bits)."""
from __future__ import annotations

import math

__all__ = ["balance_sweeps"]


def balance_sweeps(a, scale, radix, factor, sfmin1, sfmax1, sfmin2, sfmax2):
    """Rescale row and column i of ``a`` (n × n, indexed ``a[i][k]``: a list of rows or an
    array) by the power of ``radix`` that best equalizes their 2-norms, sweep after sweep
    until one changes none; ``scale`` (n) ← the product of each i's factors (xGEBAL, job
    'S', the 2-norms of LAPACK ≥ 3.5). Both are changed in place."""
    n = len(a)
    changed = True
    while changed:
        changed = False
        for i in range(n):
            c = 0.0
            r = 0.0
            for k in range(n):
                c += a[k][i] * a[k][i]
                r += a[i][k] * a[i][k]
            c, r = math.sqrt(c), math.sqrt(r)
            if c == 0.0 or r == 0.0:
                continue
            g, f, s = r / radix, 1.0, c + r
            if not (c < g or c / radix >= r):         # neither loop below runs: ca, ra unread
                continue
            ca = 0.0
            ra = 0.0
            for k in range(n):
                ca = max(ca, abs(a[k][i]))
                ra = max(ra, abs(a[i][k]))
            while c < g and max(f, c, ca) < sfmax2 and min(r, g, ra) > sfmin2:
                f, c, ca, r, g, ra = f * radix, c * radix, ca * radix, r / radix, g / radix, ra / radix
            g = c / radix
            while g >= r and max(r, ra) < sfmax2 and min(f, c, g, ca) > sfmin2:
                f, c, g, ca, r, ra = f / radix, c / radix, g / radix, ca / radix, r * radix, ra * radix
            if c + r >= factor * s:
                continue
            if f < 1.0 and scale[i] < 1.0 and f * scale[i] <= sfmin1:
                continue
            if f > 1.0 and scale[i] > 1.0 and scale[i] >= sfmax1 / f:
                continue
            scale[i] *= f
            changed = True
            inv = 1.0 / f
            for k in range(n):
                a[i][k] *= inv
            for k in range(n):
                a[k][i] *= f
