"""Validation of numbers read from users (system files, options): every failure is an
:class:`~rockflex.errors.InputError` naming the field. Shared by the loaders; no physics."""
from __future__ import annotations

import numpy as np

from .errors import InputError

__all__ = ["number", "positive", "non_negative", "integer", "vector", "entry", "matrix"]


# ----------------------------------------------------------------------------------

def number(field: str, value, where: str = "") -> float:
    """A finite real number; JSON strings and booleans are not numbers. ``where`` names
    an entry of a list or matrix in the message."""
    what = f"entry [{where}] " if where else ""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(field, f"{what}must be a number, got {value!r}")
    try:
        x = float(value)
    except OverflowError:
        raise InputError(field, f"{what}is too large: {str(value)[:20]}…") from None
    if not np.isfinite(x):
        raise InputError(field, f"{what}must be finite, got {value!r}")
    return x


def positive(field: str, value) -> float:
    x = number(field, value)
    if x <= 0.0:
        raise InputError(field, f"must be positive, got {value!r}")
    return x


def non_negative(field: str, value) -> float:
    x = number(field, value)
    if x < 0:
        raise InputError(field, f"must be >= 0, got {x:g}")
    return x


def integer(field: str, value) -> int:
    x = number(field, value)
    if x != int(x):
        raise InputError(field, f"must be a whole number, got {value!r}")
    return int(x)


def vector(field: str, value) -> np.ndarray:
    """A flat list of finite numbers (a numpy array is welcome)."""
    if isinstance(value, np.ndarray) and value.dtype.kind in "iuf":
        v = value.astype(float).reshape(-1) if value.ndim <= 1 else None
    elif isinstance(value, (list, tuple)):
        v = np.array([entry(field, x, i) for i, x in enumerate(value)], dtype=float)
    else:
        raise InputError(field, f"must be a list of numbers, got {value!r}")
    if v is None:
        raise InputError(field, "must be a flat list of numbers")
    if not np.all(np.isfinite(v)):
        raise InputError(field, "must contain finite numbers")
    return v


def entry(field: str, value, *index) -> float:
    return number(field, value, "][".join(str(i) for i in index))


def matrix(field: str, value) -> np.ndarray:
    """A 2-D array of finite numbers from nested lists (or a numpy array)."""
    if isinstance(value, np.ndarray) and value.dtype.kind in "iuf":
        return value.astype(float)
    rows_ok = isinstance(value, (list, tuple)) and all(isinstance(r, (list, tuple, np.ndarray))
                                                       for r in value)
    if not rows_ok:
        raise InputError(field, "must be an N×N matrix (a list of rows of numbers)")
    rows = [[entry(field, x, i, j) for j, x in enumerate(r)] for i, r in enumerate(value)]
    if len({len(r) for r in rows}) > 1:
        raise InputError(field, "rows must all have the same length")
    return np.array(rows, dtype=float)
