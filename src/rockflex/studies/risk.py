"""Annual frequency of overturning: a lognormal overturning fragility integrated over a
site's hazard curve, λ = ∫ P(overturn | sa) |dλ(sa)|.

The hazard curve λ(sa) (mean annual frequency of exceeding Sa(T₁) = sa [g]) is given at
points and interpolated log-log (a power law λ = k₀ sa^−k on each segment); beyond its
first and last points it continues as the power law of its end segment (the *tails*, whose
share of the result is reported). :func:`power_law_frequency` is the closed form for a
hazard that is one power law everywhere (Cornell et al. 2002, eq. 11; Jalayer & Cornell
2009): λ = k₀ θ̂^−k exp(k²β²/2). The user manual is ``docs/design.md`` §3.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from .. import validate
from ..errors import InputError
from ..io.systems import check_keys

__all__ = ["YEARS", "QUADRATURE_POINTS", "HazardCurve", "hazard_curve", "annual_frequency",
           "power_law_frequency", "probability_in_years", "risk_summary", "risk_spec"]

YEARS = 50
"""The exposure time of the reported probability (ASCE 7-16 §1.3.1.3: 50 years)."""

QUADRATURE_POINTS = 4001
"""Points of the quadrature in ln sa over the fragility's ±10 β (Simpson's rule); the
relative quadrature error on a power-law hazard is below 1e-9 (tests/test_risk.py)."""

_SPAN = 10.0          # the fragility is integrated over median · exp(±10 β): Φ(−10) = 7.6e-24


@dataclass(frozen=True, eq=False)
class HazardCurve:
    """A hazard curve: ``sa`` [g] increasing, ``annual_frequency`` [1/yr] decreasing
    (both > 0); ``source`` says where it came from (``"inline"`` or the file)."""

    sa: np.ndarray
    annual_frequency: np.ndarray
    source: str = "inline"

    @property
    def slopes(self) -> np.ndarray:
        """k of each segment, λ ∝ sa^−k (shape (n − 1,))."""
        return -np.diff(np.log(self.annual_frequency)) / np.diff(np.log(self.sa))

    def frequency(self, sa) -> np.ndarray:
        """λ(sa) [1/yr]: log-log interpolation, the end segments' power laws beyond the ends."""
        ls = np.log(np.asarray(sa, dtype=float))
        x, y, k = np.log(self.sa), np.log(self.annual_frequency), self.slopes
        j = np.clip(np.searchsorted(x, ls, side="right") - 1, 0, x.size - 2)
        return np.exp(y[j] - k[j] * (ls - x[j]))

    def slope(self, sa) -> np.ndarray:
        """k at ``sa`` (the segment's; the end segments' beyond the ends)."""
        ls = np.log(np.asarray(sa, dtype=float))
        j = np.clip(np.searchsorted(np.log(self.sa), ls, side="right") - 1, 0, self.sa.size - 2)
        return self.slopes[j]

    def as_dict(self) -> dict:
        return {"sa": self.sa.tolist(), "annual_frequency": self.annual_frequency.tolist(),
                "source": self.source}


def hazard_curve(value, *, field: str = "risk.hazard_curve", base_dir=None) -> HazardCurve:
    """Read a ``hazard_curve`` table: ``{"sa": [...], "annual_frequency": [...]}`` or
    ``{"file": path}`` (two columns, sa [g] and λ [1/yr]; ``#`` comments, commas or
    blanks; relative to ``base_dir``). At least two points, sa increasing and λ
    decreasing, all positive and finite; errors name the field."""
    if isinstance(value, HazardCurve):
        return value
    if not isinstance(value, Mapping):
        raise InputError(field, "must be a table {sa = [...], annual_frequency = [...]} or {file = ...}")
    check_keys(value, ("sa", "annual_frequency", "file"), field)
    if "file" in value:
        if set(value) != {"file"}:
            raise InputError(field, "give file, or sa and annual_frequency, not both")
        sa, lam, source = _read_curve(value["file"], f"{field}.file", base_dir)
    else:
        for key in ("sa", "annual_frequency"):
            if key not in value:
                raise InputError(f"{field}.{key}", "missing")
        sa = validate.vector(f"{field}.sa", value["sa"])
        lam = validate.vector(f"{field}.annual_frequency", value["annual_frequency"])
        source = "inline"
        if sa.size != lam.size:
            raise InputError(f"{field}.annual_frequency", f"has {lam.size} values for {sa.size} sa values")
    _check_curve(sa, lam, field)
    return HazardCurve(np.asarray(sa, dtype=float), np.asarray(lam, dtype=float), source)


def _read_curve(path, fld: str, base_dir) -> tuple[np.ndarray, np.ndarray, str]:
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(fld, f"must be a file name, got {path!r}")
    p = Path(path)
    p = p if p.is_absolute() or base_dir is None else Path(base_dir) / p
    try:
        text = p.read_text()
    except OSError as exc:
        raise InputError(fld, f"cannot read {p}: {exc.strerror or exc}") from None
    rows = []
    for n, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].replace(",", " ").strip()
        if not line:
            continue
        parts = line.split()
        try:
            vals = [float(v) for v in parts]
        except ValueError:
            raise InputError(fld, f"line {n}: not numbers: {line!r}") from None
        if len(vals) != 2:
            raise InputError(fld, f"line {n}: needs two columns (sa [g], annual frequency), got {len(vals)}")
        rows.append(vals)
    if not rows:
        raise InputError(fld, f"no data in {p}")
    a = np.array(rows)
    return a[:, 0], a[:, 1], str(p)


def _check_curve(sa: np.ndarray, lam: np.ndarray, field: str) -> None:
    if sa.size < 2:
        raise InputError(f"{field}.sa", f"needs at least two points, got {sa.size}")
    for key, v in (("sa", sa), ("annual_frequency", lam)):
        if not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise InputError(f"{field}.{key}", "must be positive and finite")
    if np.any(np.diff(sa) <= 0):
        raise InputError(f"{field}.sa", "must increase strictly")
    if np.any(np.diff(lam) >= 0):
        raise InputError(f"{field}.annual_frequency", "must decrease strictly as sa increases "
                                                      "(a frequency of exceedance)")


def annual_frequency(curve: HazardCurve, median: float, beta: float,
                     points: int = QUADRATURE_POINTS) -> dict:
    """λ of overturning = ∫ P(overturn | sa) |dλ(sa)/dsa| dsa for the fragility
    P = Φ(ln(sa/median)/β).

    On a segment λ = k₀ sa^−k, so |dλ| = k λ(sa) d ln sa; the integral runs in ln sa over
    median · exp(±10 β) and the hazard curve's own range, by Simpson's rule on each piece
    between the curve's points (where the slope k jumps), and adds the rest above in
    closed form (where P ≈ 1: λ at the upper end).

    Parameters
    ----------
    curve : HazardCurve;  median : the fragility's median [g];  beta : its dispersion
    points : quadrature points

    Returns
    -------
    dict: ``annual_frequency`` [1/yr], ``tail_low`` and ``tail_high`` (the fractions of it
    from sa below and above the curve's points, where the curve is extrapolated)
    """
    from scipy.integrate import simpson
    from scipy.stats import norm

    median = validate.positive("fragility_median", median)
    beta = validate.positive("fragility_beta", beta)
    lo = min(math.log(median) - _SPAN * beta, math.log(curve.sa[0]))
    hi = max(math.log(median) + _SPAN * beta, math.log(curve.sa[-1]))
    knots = np.log(curve.sa)
    edges = np.unique(np.concatenate([[lo, hi], knots]))
    low = high = middle = 0.0
    for a, b in zip(edges, edges[1:]):      # one power law on each piece: Simpson converges fast
        n = 2 * max(int(math.ceil(0.5 * points * (b - a) / (hi - lo))), 2) + 1
        u = np.linspace(a, b, n)
        sa = np.exp(u)
        k = curve.slope(np.exp(0.5 * (a + b)))
        piece = simpson(norm.cdf((u - math.log(median)) / beta) * k * curve.frequency(sa), x=u)
        if b <= knots[0]:
            low += piece
        elif a >= knots[-1]:
            high += piece
        else:
            middle += piece
    sa = np.exp(edges)
    above = float(norm.cdf((hi - math.log(median)) / beta) * curve.frequency(sa[-1]))
    total = float(low + middle + high) + above
    return {"annual_frequency": total, "tail_low": float(low) / total if total else 0.0,
            "tail_high": (float(high) + above) / total if total else 0.0}


def power_law_frequency(k0: float, k: float, median: float, beta: float) -> float:
    """The closed form for λ(sa) = k₀ sa^−k: λ_overturn = k₀ median^−k exp(k²β²/2)."""
    return float(k0 * median ** (-k) * math.exp(0.5 * (k * beta) ** 2))


def probability_in_years(frequency: float, years: float = YEARS) -> float:
    """Probability of at least one overturning in ``years`` (Poisson): 1 − exp(−λ t)."""
    return float(-math.expm1(-frequency * years))


def risk_summary(curve: HazardCurve, median: float, beta: float, *, basis: str = "") -> dict:
    """The ``risk`` document of ``assessment.json``: ``fragility_median`` [g],
    ``fragility_beta``, ``fragility_basis`` (what the fragility is), ``annual_frequency``
    [1/yr], ``probability_50_years``, ``return_period`` [yr], the tails' shares and the
    curve."""
    r = annual_frequency(curve, median, beta)
    lam = r["annual_frequency"]
    return {"fragility_median": float(median), "fragility_beta": float(beta), "fragility_basis": basis,
            "annual_frequency": lam, "probability_50_years": probability_in_years(lam),
            "return_period": (1.0 / lam) if lam > 0 else None,
            "tail_low": r["tail_low"], "tail_high": r["tail_high"],
            "tails": "the hazard curve continues beyond its first and last points as the power law "
                     "of its end segment (log-log extrapolation)",
            "hazard_curve": curve.as_dict()}


def risk_spec(value, *, field: str = "risk", base_dir=None) -> HazardCurve:
    """Read a ``risk`` table: ``{"hazard_curve": {"sa": [...], "annual_frequency": [...]}}``,
    ``{"hazard_curve": {"file": ...}}`` or ``{"file": ...}`` (:func:`hazard_curve`)."""
    if not isinstance(value, Mapping):
        raise InputError(field, "must be a table {hazard_curve = {sa = [...], annual_frequency = [...]}}")
    check_keys(value, ("hazard_curve", "file"), field)
    if "file" in value:
        if "hazard_curve" in value:
            raise InputError(f"{field}.file", "give hazard_curve or file, not both")
        return hazard_curve({"file": value["file"]}, field=field, base_dir=base_dir)
    if "hazard_curve" not in value:
        raise InputError(f"{field}.hazard_curve", "missing (Sa(T1) [g] and annual frequencies of exceedance)")
    return hazard_curve(value["hazard_curve"], field=f"{field}.hazard_curve", base_dir=base_dir)
