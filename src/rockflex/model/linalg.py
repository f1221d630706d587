"""The two dense eigen-solvers of the model, on numpy alone: the fixed-base modes
(``k φ = ω² m φ`` with a diagonal mass) and the balancing of a phase matrix before its
eigen-decomposition. They are the steps of the LAPACK drivers ``scipy.linalg`` calls
(``eigh(k, diag(m))``: xSYGVD; ``matrix_balance(A, permute=False)``: xGEBAL, job 'S'), done
in the same order so that, on one LAPACK, they give the same bits; written here so that
a simulation does not import scipy (a third of its start-up).
"""
from __future__ import annotations

import sys

import numpy as np

from .balance_loop import balance_sweeps

__all__ = ["eigh_diagonal_mass", "balance_scaling", "BALANCE_RADIX", "BALANCE_FACTOR"]

BALANCE_RADIX = 2.0
"""The balancing scales by powers of this (exact in binary floating point)."""
BALANCE_FACTOR = 0.95
"""A row and column are rescaled only when that lowers their combined norm below this
fraction (LAPACK's FACTOR)."""

_SAFE_MIN = np.finfo(float).tiny / (np.finfo(float).eps / 2)     # dlamch('S') / dlamch('P')


def eigh_diagonal_mass(stiffness: np.ndarray, mass: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending) and mass-orthonormal eigenvectors of ``k φ = ω² m φ``.

    stiffness : (N, N) symmetric (its lower triangle is read); mass : (N,) positive.
    Returns ``ω²`` (N,) and ``Φ`` (N, N), ``Φᵀ m Φ = I``. The reduction of xSYGVD with the
    Cholesky factor ``L = diag(√m)``: ``C = L⁻¹ k L⁻ᵀ`` as xSYGS2 forms it (column k times
    ``1/√m_k``, then divided by ``√m_j``; the diagonal over ``(√m_k)²``), ``C = Y Ω² Yᵀ``
    by xSYEVD (``numpy.linalg.eigh``), ``Φ = L⁻ᵀ Y`` as xTRSM forms it (times ``1/√m_j``).
    """
    k = np.asarray(stiffness, dtype=float)
    root = np.sqrt(np.asarray(mass, dtype=float))
    inverse = 1.0 / root
    c = (k * inverse[None, :]) / root[:, None]
    c[np.diag_indices_from(c)] = np.diag(k) / (root * root)
    omega2, y = np.linalg.eigh(c, UPLO="L")
    return omega2, y * inverse[:, None]


def balance_scaling(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The balanced matrix ``D⁻¹ A D`` and the diagonal of ``D`` (powers of 2), by the
    iteration of LAPACK's xGEBAL with job 'S' (Parlett and Reinsch; the 2-norms of
    LAPACK ≥ 3.5): sweep over the rows and columns, rescaling row and column ``i`` by
    the power of 2 that best equalizes their norms, until a sweep changes none.

    A : (n, n) real, finite. Returns ``(B, d)``, (n, n) and (n,), as
    ``scipy.linalg.matrix_balance(A, permute=False, separate=True)`` gives ``(B, (d, _))``.

    The sweeps run compiled (:func:`rockflex.model.gebal.balance_in_place`) where numba is
    loaded already (a simulation's process: 1–2 ms of Python per 22×22 matrix was a tenth
    of a sweep of the full 10-story model), else as Python on lists of floats (building a
    system loads no numba): one function, :func:`rockflex.model.balance_loop.balance_sweeps`,
    so the same bits.
    """
    a = np.array(A, dtype=float)                  # a copy, rescaled in place
    if not np.isfinite(a).all():
        raise ValueError("balance_scaling: the matrix has non-finite entries")
    n = a.shape[0]
    scale = np.ones(n)
    radix = BALANCE_RADIX
    sfmin1, sfmax1 = _SAFE_MIN, 1.0 / _SAFE_MIN
    sfmin2 = sfmin1 * radix
    sfmax2 = 1.0 / sfmin2
    limits = (radix, BALANCE_FACTOR, sfmin1, sfmax1, sfmin2, sfmax2)
    if "numba" in sys.modules:
        from .gebal import balance_in_place
        balance_in_place(a, scale, *limits)
        return a, scale
    rows, factors = a.tolist(), scale.tolist()      # Python floats: ~5x faster than array items
    balance_sweeps(rows, factors, *limits)
    return np.array(rows, dtype=float).reshape(a.shape), np.array(factors)
