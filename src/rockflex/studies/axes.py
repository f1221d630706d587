"""Values of the axes of a sweep specification — a list, a number, or a range — and the
whole numbers it counts with; every error names the field."""
from __future__ import annotations

import numpy as np

from .. import validate
from ..errors import InputError
from ..io.systems import check_keys

__all__ = ["axis_values", "whole"]


def axis_values(fld: str, value, *, minimum: float | None = None, strict: bool = True,
                integer: bool = False) -> list:
    """Values of an axis: a list, a number, or ``{start, stop, num[, spacing]}`` (both
    ends included); distinct, at least (``strict``: above) ``minimum``, whole numbers
    when ``integer``. Errors name ``fld`` (and the entry)."""
    if isinstance(value, dict):
        vals = _range(fld, value, integer)
    elif isinstance(value, (list, tuple)):
        if not value:
            raise InputError(fld, "must not be empty")
        vals = [validate.number(f"{fld}[{i}]", v) for i, v in enumerate(value)]
    elif isinstance(value, np.ndarray):
        return axis_values(fld, value.tolist(), minimum=minimum, strict=strict, integer=integer)
    else:
        vals = [validate.number(fld, value)]
    for i, v in enumerate(vals):
        if integer and v != int(v):
            raise InputError(f"{fld}[{i}]", f"must be a whole number, got {v:g}")
        if minimum is not None and (v < minimum or (strict and v == minimum)):
            raise InputError(f"{fld}[{i}]", f"must be {'>' if strict else '>='} {minimum:g}, got {v:g}")
    if len(set(vals)) != len(vals):
        dup = next(v for v in vals if vals.count(v) > 1)
        raise InputError(fld, f"repeats the value {dup:g} (axis values must be distinct)")
    return vals


def _range(fld: str, value: dict, integer: bool) -> list:
    check_keys(value, ("start", "stop", "num", "spacing"), fld)
    for key in ("start", "stop", "num"):
        if key not in value:
            raise InputError(f"{fld}.{key}", "missing (a range needs start, stop and num)")
    a, b = validate.number(f"{fld}.start", value["start"]), validate.number(f"{fld}.stop", value["stop"])
    n = whole(f"{fld}.num", value["num"], minimum=1)
    spacing = value.get("spacing", "linear")
    if spacing == "linear":
        vals = np.linspace(a, b, n)
    elif spacing == "log":
        if a <= 0 or b <= 0:
            raise InputError(f"{fld}.spacing", "log spacing needs positive start and stop")
        vals = np.geomspace(a, b, n)
    else:
        raise InputError(f"{fld}.spacing", f"must be 'linear' or 'log', got {spacing!r}")
    if n == 1 and a != b:
        raise InputError(f"{fld}.num", "a range of one value needs start == stop")
    vals = [float(v) for v in vals]
    if integer:
        vals = [float(round(v)) for v in vals]
    return vals


def whole(fld: str, value, minimum: int = 0) -> int:
    """A whole number of at least ``minimum`` (:func:`rockflex.validate.integer`, then the bound)."""
    x = validate.integer(fld, value)
    if x < minimum:
        raise InputError(fld, f"must be at least {minimum}, got {x}")
    return x
