"""Lognormal fragility curves ``P(overturn | IM = x) = Φ(ln(x/θ)/β)`` fitted to the
collapse intensities of a record set, by maximum likelihood (right-censored records enter
through the survival function) or by the method of moments."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["LognormalFit", "fit_lognormal"]


@dataclass(frozen=True)
class LognormalFit:
    """``P(overturn | IM = x) = Φ(ln(x / median) / beta)``.

    median : θ [units of the IM];  beta : β (dispersion of ln IM);  n : records;
    n_censored : records that did not overturn;  method : "mle" | "moments"
    """

    median: float
    beta: float
    n: int
    n_censored: int
    method: str

    def cdf(self, x):
        """Probability of overturning at intensity ``x``."""
        from scipy.stats import norm
        x = np.asarray(x, dtype=float)
        with np.errstate(divide="ignore"):
            return norm.cdf(np.log(x / self.median) / self.beta)

    def ppf(self, p):
        """Intensity at which the probability of overturning is ``p``."""
        from scipy.stats import norm
        return self.median * np.exp(self.beta * norm.ppf(p))


def fit_lognormal(im, censored=None, method: str = "mle") -> LognormalFit:
    """Fit a lognormal fragility to collapse intensities.

    Parameters
    ----------
    im : (n,) intensity at which each record overturns (> 0); for a censored record the
        largest intensity it was run at without overturning
    censored : (n,) bool, or None (none censored)
    method : "mle" (maximum likelihood; censored records through the survival function)
        or "moments" (ln θ = mean ln IM, β = sample std of ln IM with n − 1; no censoring)

    Returns
    -------
    :class:`LognormalFit` (NaN median and β when fewer than two records overturn)
    """
    x = np.asarray(im, dtype=float).ravel()
    c = np.zeros(x.size, dtype=bool) if censored is None else np.asarray(censored, dtype=bool).ravel()
    if c.size != x.size:
        raise InputError("censored", f"has {c.size} entries for {x.size} intensities")
    if method not in ("mle", "moments"):
        raise InputError("method", f"must be 'mle' or 'moments', got {method!r}")
    if np.any(~np.isfinite(x[~c])) or np.any(x <= 0):
        raise InputError("im", "collapse intensities must be positive and finite")
    obs, cens = np.log(x[~c]), np.log(x[c])
    n, nc = int(x.size), int(c.sum())
    if obs.size < 2:
        return LognormalFit(math.nan, math.nan, n, nc, method)
    if method == "moments":
        if nc:
            raise InputError("method", "the method of moments needs every record to overturn "
                             f"({nc} did not); use method='mle'")
        return LognormalFit(float(np.exp(obs.mean())), float(obs.std(ddof=1)), n, nc, method)
    mu, beta = float(obs.mean()), float(obs.std(ddof=0))
    if nc and np.isfinite(cens).all():
        from scipy.optimize import minimize
        from scipy.stats import norm

        def nll(p):
            m, lb = p
            b = math.exp(lb)
            return -(norm.logpdf(obs, m, b).sum() + norm.logsf(cens, m, b).sum())

        res = minimize(nll, [mu, math.log(max(beta, 1e-3))], method="Nelder-Mead",
                       options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 4000})
        mu, beta = float(res.x[0]), float(math.exp(res.x[1]))
    return LognormalFit(float(math.exp(mu)), beta, n, nc, method)
