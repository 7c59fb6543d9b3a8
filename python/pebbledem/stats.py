"""Ensemble statistics of the studies: the mean, the spread and a bootstrap
interval over rocks, paired differences between cases that share rocks, and
the verdict rule a claim is judged by (SPEC 7, issue 15).

A claim about a quantity's sign (a case difference, a stick fraction) is
*reproduced* when its interval excludes zero in the paper's direction,
*contradicted* when it excludes zero the other way, and *inconclusive*
otherwise. The interval is the percentile bootstrap of the mean over rocks
(``scipy.stats.bootstrap``, 90% by default, a fixed random seed so a rerun
gives the same interval). With three rocks a bootstrap has only ten distinct
resamples: the interval is crude, but it never lets one rock decide.
"""

from __future__ import annotations

import math

import numpy as np

from ._core import InputError

__all__ = ["LEVEL", "Estimate", "estimate", "paired", "verdict"]

#: Confidence level of every interval.
LEVEL = 0.90
#: Bootstrap resamples and the seed of their generator (deterministic).
RESAMPLES = 9999
SEED = 20231215


class Estimate(dict):
    """``mean``, ``std`` (sample standard deviation), ``lo`` and ``hi`` (the
    interval), ``n`` (rocks) and ``values``: a dict, so it goes into JSON as it is."""

    @property
    def interval(self) -> tuple[float, float]:
        return self["lo"], self["hi"]


def estimate(values, what: str = "values", level: float = LEVEL, fast: bool = False) -> Estimate:
    """Mean, spread and the bootstrap interval of the mean of ``values`` (one
    per rock). Fewer than two finite values cannot make an interval: refused,
    naming ``what``. ``fast``: the same percentile bootstrap (the same
    resamples of the same generator) computed in one vectorised pass instead
    of by ``scipy.stats.bootstrap``, about 30 × quicker and equal to it but
    for the rounding of the resample means (a few ulps; tested), for the
    thousands of intervals of a null (:func:`pebbledem.cutting.claims.null_rates`)."""
    x = np.asarray([v for v in values if v is not None], dtype=float)
    x = x[np.isfinite(x)]
    if len(x) < 2:
        raise InputError(f"invalid input `{what}`: {len(x)} finite value(s); an interval needs at least 2 rocks")
    if not (0 < level < 1):
        raise InputError(f"invalid input `level` = {level}: in (0, 1)")
    mean = float(x.mean())
    if np.ptp(x) == 0:
        lo = hi = mean
    elif fast:
        idx = np.random.default_rng(SEED).integers(0, len(x), (RESAMPLES, len(x)))
        a = 50 * (1 - level)
        lo, hi = (float(v) for v in np.percentile(x[idx].mean(axis=-1), [a, 100 - a]))
    else:
        from scipy.stats import bootstrap

        r = bootstrap((x,), np.mean, confidence_level=level, n_resamples=RESAMPLES, method="percentile",
                      random_state=np.random.default_rng(SEED))
        lo, hi = float(r.confidence_interval.low), float(r.confidence_interval.high)
    return Estimate(mean=mean, std=float(x.std(ddof=1)), lo=lo, hi=hi, n=int(len(x)), level=level, values=x.tolist())


def paired(a: dict, b: dict, what: str = "difference", level: float = LEVEL, fast: bool = False) -> Estimate:
    """The difference ``b − a`` over the rocks both ran on (``a``, ``b``: rock
    → value), paired by rock: the rock-to-rock spread common to both cancels."""
    common = sorted(set(a) & set(b))
    d = [b[k] - a[k] for k in common if a[k] is not None and b[k] is not None]
    e = estimate(d, what, level, fast)
    e["rocks"] = common
    return e


def verdict(e: Estimate, direction: int) -> str:
    """``reproduced`` when the interval excludes zero on the side of
    ``direction`` (+1: positive, −1: negative), ``contradicted`` when it
    excludes zero on the other side, else ``inconclusive``."""
    if direction not in (1, -1):
        raise InputError(f"invalid input `direction` = {direction}: +1 or -1")
    lo, hi = e["lo"], e["hi"]
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "inconclusive"
    if lo > 0:
        return "reproduced" if direction > 0 else "contradicted"
    if hi < 0:
        return "reproduced" if direction < 0 else "contradicted"
    return "inconclusive"
