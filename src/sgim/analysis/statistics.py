"""The statistical tests of the claims, each returning a :class:`Comparison`.

Every comparison between two conditions is a one-sided Welch t-test (the statistic and
Welch-Satterthwaite degrees of freedom of ``scipy.stats.ttest_ind(equal_var=False)``, p from
``scipy.stats.t``; exact when a sample is constant) on one number per run, with the difference
of means, its percentile bootstrap 95% interval (runs resampled with replacement within each
condition, from an explicit ``numpy.random.Generator``) and Hedges' ``g``; one-sample t-tests
and a Welch contrast of several means follow the same pattern. :func:`mean_ci` is the Student-t
interval of the report's tables and figures.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import stats as sps

from sgim.types import FloatArray

Alternative = Literal["greater", "less", "two-sided"]


@dataclass(frozen=True)
class Comparison:
    """One statistical test: ``estimate`` is ``mean_a - mean_b`` (or ``mean_a - reference``)."""

    description: str
    test: str
    alternative: Alternative
    n_a: int
    mean_a: float
    mean_b: float
    estimate: float
    ci_low: float
    ci_high: float
    statistic: float
    df: float
    p_value: float
    #: Hedges' g for two samples; (mean - reference) / sd for one sample
    effect_size: float
    n_b: int = 0

    def significant(self, alpha: float) -> bool:
        return bool(np.isfinite(self.p_value) and self.p_value < alpha)


def mean_ci(x: Sequence[float] | FloatArray, level: float = 0.95) -> tuple[float, float, float]:
    """Mean and Student-t interval ``mean ± t_{(1+level)/2, n-1} s / sqrt(n)`` (NaN for n < 2)."""
    a = np.asarray(x, dtype=float)
    m = float(a.mean()) if a.size else math.nan
    if a.size < 2:
        return m, math.nan, math.nan
    half = float(sps.t.ppf((1 + level) / 2, a.size - 1) * a.std(ddof=1) / math.sqrt(a.size))
    return m, m - half, m + half


def _boot_means(x: FloatArray, n_boot: int, rng: np.random.Generator) -> FloatArray:
    idx = rng.integers(0, x.size, size=(n_boot, x.size))
    return np.asarray(x[idx].mean(axis=1), dtype=float)


def _p_from_t(t: float, df: float, alternative: Alternative) -> float:
    if alternative == "greater":
        return float(sps.t.sf(t, df))
    if alternative == "less":
        return float(sps.t.cdf(t, df))
    return float(2 * sps.t.sf(abs(t), df))


def _degenerate_p(diff: float, alternative: Alternative) -> float:
    """p-value when every sample has zero variance: the difference is exact."""
    if diff == 0:
        return 1.0
    if alternative == "two-sided":
        return 0.0
    return 0.0 if (diff > 0) == (alternative == "greater") else 1.0


def welch(
    a: Sequence[float] | FloatArray,
    b: Sequence[float] | FloatArray,
    *,
    alternative: Alternative,
    rng: np.random.Generator,
    n_boot: int = 5000,
    description: str = "",
) -> Comparison:
    """Welch's t-test of ``mean(a) - mean(b)`` with a bootstrap 95% interval and Hedges' g."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.size < 2 or y.size < 2:
        raise ValueError(f"welch: need >= 2 values per sample, got {x.size} and {y.size}")
    diff = float(x.mean() - y.mean())
    vx, vy = float(x.var(ddof=1)), float(y.var(ddof=1))
    se2 = vx / x.size + vy / y.size
    if se2 == 0:
        t, df, p = (
            (math.copysign(math.inf, diff) if diff else 0.0),
            math.nan,
            _degenerate_p(diff, alternative),
        )
    else:  # as scipy.stats.ttest_ind(equal_var=False), without its warning for constant samples
        t = diff / math.sqrt(se2)
        df = se2**2 / ((vx / x.size) ** 2 / (x.size - 1) + (vy / y.size) ** 2 / (y.size - 1))
        p = _p_from_t(t, df, alternative)
    boots = _boot_means(x, n_boot, rng) - _boot_means(y, n_boot, rng)
    lo, hi = np.quantile(boots, [0.025, 0.975])
    n = x.size + y.size
    sp = math.sqrt(((x.size - 1) * vx + (y.size - 1) * vy) / (n - 2))
    g = (
        diff / sp * (1 - 3 / (4 * n - 9))
        if sp > 0
        else math.copysign(math.inf, diff)
        if diff
        else 0.0
    )
    return Comparison(
        description,
        "Welch t",
        alternative,
        int(x.size),
        float(x.mean()),
        float(y.mean()),
        diff,
        float(lo),
        float(hi),
        t,
        float(df),
        p,
        float(g),
        n_b=int(y.size),
    )


def one_sample(
    a: Sequence[float] | FloatArray,
    reference: float,
    *,
    alternative: Alternative,
    rng: np.random.Generator,
    n_boot: int = 5000,
    description: str = "",
) -> Comparison:
    """One-sample t-test of ``mean(a) - reference``, bootstrap 95% interval, ``(m - ref) / sd``."""
    x = np.asarray(a, dtype=float)
    if x.size < 2:
        raise ValueError(f"one_sample: need >= 2 values, got {x.size}")
    diff = float(x.mean() - reference)
    sd = float(x.std(ddof=1))
    if sd == 0:
        t, p = (math.copysign(math.inf, diff) if diff else 0.0), _degenerate_p(diff, alternative)
    else:
        t = diff / (sd / math.sqrt(x.size))
        p = _p_from_t(t, x.size - 1, alternative)
    lo, hi = np.quantile(_boot_means(x, n_boot, rng) - reference, [0.025, 0.975])
    eff = diff / sd if sd > 0 else (math.copysign(math.inf, diff) if diff else 0.0)
    return Comparison(
        description,
        "one-sample t",
        alternative,
        int(x.size),
        float(x.mean()),
        float(reference),
        diff,
        float(lo),
        float(hi),
        float(t),
        float(x.size - 1),
        p,
        float(eff),
    )


def welch_contrast(
    groups: Sequence[Sequence[float] | FloatArray],
    weights: Sequence[float],
    *,
    alternative: Alternative,
    rng: np.random.Generator,
    n_boot: int = 5000,
    description: str = "",
) -> Comparison:
    """t-test of the contrast ``L = Σ w_i mean_i`` with unequal variances.

    ``se^2 = Σ w_i^2 s_i^2 / n_i``; Welch-Satterthwaite
    ``df = se^4 / Σ (w_i^2 s_i^2 / n_i)^2 / (n_i - 1)``.
    ``mean_a`` holds ``L``; the effect size is ``L`` over the pooled within-group sd.
    """
    xs = [np.asarray(g, dtype=float) for g in groups]
    if len(xs) != len(weights) or any(x.size < 2 for x in xs):
        raise ValueError("welch_contrast: need one weight per group and >= 2 values per group")
    w = np.asarray(weights, dtype=float)
    est = float(sum(wi * x.mean() for wi, x in zip(w, xs, strict=True)))
    terms = [wi**2 * x.var(ddof=1) / x.size for wi, x in zip(w, xs, strict=True)]
    se2 = float(sum(terms))
    if se2 == 0:
        t, df, p = (
            (math.copysign(math.inf, est) if est else 0.0),
            math.nan,
            _degenerate_p(est, alternative),
        )
    else:
        df = se2**2 / sum(tm**2 / (x.size - 1) for tm, x in zip(terms, xs, strict=True))
        t = est / math.sqrt(se2)
        p = _p_from_t(t, df, alternative)
    boots = sum(wi * _boot_means(x, n_boot, rng) for wi, x in zip(w, xs, strict=True))
    lo, hi = np.quantile(np.asarray(boots), [0.025, 0.975])
    dof = sum(x.size - 1 for x in xs)
    sp = math.sqrt(sum((x.size - 1) * x.var(ddof=1) for x in xs) / dof)
    eff = est / sp if sp > 0 else (math.copysign(math.inf, est) if est else 0.0)
    n = sum(x.size for x in xs)
    return Comparison(
        description,
        "Welch contrast",
        alternative,
        int(n),
        est,
        0.0,
        est,
        float(lo),
        float(hi),
        float(t),
        float(df),
        p,
        float(eff),
    )


__all__ = [
    "Alternative",
    "Comparison",
    "mean_ci",
    "one_sample",
    "welch",
    "welch_contrast",
]
