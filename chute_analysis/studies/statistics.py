"""Statistics of a study's table: mean, spread and quantiles with distribution-free bounds.

Quantile estimates are numpy's default (linear interpolation between order statistics,
Hyndman & Fan type 7). Their confidence bounds are order statistics, true for any
continuous distribution (David & Nagaraja, *Order Statistics*, sec. 7.1): with n runs
and X(1) <= ... <= X(n),

* ``upper``: the smallest X(k) with P(X(k) >= xi_p) = P(Binomial(n, p) <= k - 1) >= c,
  a one-sided upper bound of the p-quantile xi_p at confidence c. It exists only when
  1 - p^n >= c, i.e. n >= ln(1 - c) / ln(p) (the largest value as the bound): 852 runs
  for p = 99.73 % at c = 90 %, 230 for 99 %, 22 for 90 %;
* ``lower``: the largest X(k) with P(X(k) <= xi_p) = P(Binomial(n, p) >= k) >= c,
  which needs 1 - (1 - p)^n >= c.

A claim "99.73 % of descents stay below X with 90 % confidence" is X = ``upper``.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["QUANTILES", "CONFIDENCE", "runs_needed", "upper_rank", "lower_rank",
           "describe", "running_mean", "running_quantile"]

QUANTILES = (0.5, 0.9, 0.99, 0.9973)
CONFIDENCE = 0.9


def runs_needed(p: float, confidence: float = CONFIDENCE) -> int:
    """Fewest runs for which the largest value bounds the p-quantile from above at
    ``confidence``: the smallest n with 1 - p^n >= confidence."""
    if not (0.0 < p < 1.0 and 0.0 < confidence < 1.0):
        raise ValueError(f"p = {p!r}, confidence = {confidence!r} (both must be in (0, 1))")
    n = math.ceil(math.log1p(-confidence) / math.log(p))
    while 1.0 - p ** n < confidence:          # round-off at the boundary
        n += 1
    while n > 1 and 1.0 - p ** (n - 1) >= confidence:
        n -= 1
    return n


def upper_rank(n: int, p: float, confidence: float = CONFIDENCE) -> int | None:
    """1-based rank k of the one-sided upper bound X(k) of the p-quantile, or None."""
    if n < 1:
        return None
    from scipy.stats import binom      # here: scipy.stats takes ~1 s to import, and a
    k = np.arange(1, n + 1)            # study's workers import this module, never this
    ok = np.flatnonzero(binom.cdf(k - 1, n, p) >= confidence)
    return int(k[ok[0]]) if ok.size else None


def lower_rank(n: int, p: float, confidence: float = CONFIDENCE) -> int | None:
    """1-based rank k of the one-sided lower bound X(k) of the p-quantile, or None."""
    if n < 1:
        return None
    from scipy.stats import binom
    k = np.arange(1, n + 1)
    ok = np.flatnonzero(binom.sf(k - 1, n, p) >= confidence)
    return int(k[ok[-1]]) if ok.size else None


def describe(values, quantiles=QUANTILES, confidence: float = CONFIDENCE) -> dict:
    """Statistics of the finite values: count, mean, its standard error, standard
    deviation (n - 1), min, max, and each quantile with its bounds and the run count its
    upper bound needs."""
    x = np.sort(np.asarray(values, dtype=float))
    x = x[np.isfinite(x)]
    n = int(x.size)
    out = {"count": n}
    if n == 0:
        out.update(mean=None, std=None, mean_standard_error=None, min=None, max=None,
                   quantiles=[])
        return out
    std = float(np.std(x, ddof=1)) if n > 1 else None
    out.update(mean=float(np.mean(x)), std=std,
               mean_standard_error=None if std is None else std / math.sqrt(n),
               min=float(x[0]), max=float(x[-1]))
    qs = []
    for p in quantiles:
        ku, kl = upper_rank(n, p, confidence), lower_rank(n, p, confidence)
        qs.append({"p": p, "value": float(np.quantile(x, p)),
                   "lower": None if kl is None else float(x[kl - 1]),
                   "upper": None if ku is None else float(x[ku - 1]),
                   "confidence": confidence, "runs_needed_for_upper": runs_needed(p, confidence)})
    out["quantiles"] = qs
    return out


def running_mean(values) -> np.ndarray:
    """The mean of the first 1, 2, ..., n finite values (in run order)."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    return np.cumsum(x) / np.arange(1, x.size + 1) if x.size else x


def running_quantile(values, p: float, counts) -> np.ndarray:
    """The p-quantile of the first ``counts[i]`` finite values (in run order)."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    return np.array([np.quantile(x[:c], p) if c >= 1 else np.nan for c in counts])
