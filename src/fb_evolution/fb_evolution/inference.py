"""Tests as a referee makes them: exact where the data are few or tied, corrected over a table.

The unit of replication is what a claim is about. "EMO ancestors beat ESO ancestors" is a claim
about ancestor sets, so its data are one value per source seed (each seed's EMO and ESO sets),
paired by seed; the target runs of one set are repeated measurements of that set, summarised
before testing (e.g. its share of runs with a solver), never pooled as if independent.

    paired_exact(a, b)            exact paired test over sign flips (Wilcoxon's statistic or the
                                  mean difference), ties and zeros handled by enumeration
    paired_permutation(a, b, rng) the same test, exact up to MAX_EXACT_PAIRS non-zero pairs,
                                  else from random sign flips (many units, e.g. 30 trails)
    sign_test(a, b)               exact two-sided sign test
    fisher_exact(k_a, n_a, k_b, n_b)   counts: two-sided Fisher's exact test, the difference of
                                  the proportions and the odds ratio
    bootstrap_interval(values, rng, statistic)   a percentile bootstrap interval over units
    holm(p_values)                Holm's step-down correction over one table's family of tests

Every function takes arrays (n,), returns a frozen record of numbers, and draws randomness only
from an explicit numpy.random.Generator (the bootstrap). scipy (pinned) does the enumeration and
the hypergeometric sums: `scipy.stats.permutation_test`, `binomtest`, `fisher_exact`,
`bootstrap`.

With n paired units an exact two-sided test cannot go below 2 / 2^n (n = 3: 0.25; n = 10:
0.00195): with few source seeds a "significant" result is impossible, and the report says so
rather than reading a small sample's direction as a finding.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats as scipy_stats

__all__ = [
    "BootstrapInterval",
    "CountTest",
    "PairedTest",
    "bootstrap_interval",
    "fisher_exact",
    "holm",
    "minimum_p",
    "paired_exact",
    "paired_permutation",
    "sign_test",
]

MAX_EXACT_PAIRS = 20
"""paired_exact enumerates 2^n sign patterns of the n non-zero differences: up to n = 20 (about
a million)."""


@dataclass(frozen=True)
class PairedTest:
    """A two-sided paired test: the statistic, its exact p-value, the effect and the sizes.

    effect: the matched-pairs rank-biserial correlation (W+ - W-) / (W+ + W-) for "wilcoxon",
    the mean difference for "mean"; positive when a tends to exceed b. n: pairs, n_nonzero:
    pairs whose difference is not zero.
    """

    test: str
    statistic: float
    p_value: float
    effect: float
    n: int
    n_nonzero: int


@dataclass(frozen=True)
class CountTest:
    """Fisher's exact test of two proportions k_a / n_a and k_b / n_b (two-sided).

    difference: k_a / n_a - k_b / n_b; odds_ratio: the sample odds ratio (inf or 0 where a cell
    is 0, nan where it is 0 / 0).
    """

    p_value: float
    difference: float
    odds_ratio: float
    k_a: int
    n_a: int
    k_b: int
    n_b: int


@dataclass(frozen=True)
class BootstrapInterval:
    """A statistic over units with its percentile bootstrap interval (level, resamples)."""

    estimate: float
    low: float
    high: float
    level: float
    resamples: int


def _paired(a: ArrayLike, b: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    x = np.asarray(a, dtype=np.float64).ravel()
    y = np.asarray(b, dtype=np.float64).ravel()
    if x.shape != y.shape or x.size == 0:
        raise ValueError(f"paired samples need equal, non-zero lengths, got {x.size} and {y.size}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("paired samples must be finite")
    return x, y


def minimum_p(n: int) -> float:
    """The smallest two-sided p-value an exact paired test of n non-zero pairs can give."""
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    return min(1.0, 2.0 / 2.0**n)


def paired_exact(a: ArrayLike, b: ArrayLike, statistic: str = "wilcoxon") -> PairedTest:
    """Exact two-sided paired test of a against b, (n,) each, with at most MAX_EXACT_PAIRS
    non-zero differences.

    Under the null hypothesis each pair's difference is as likely positive as negative, so every
    one of the 2^n sign patterns of the differences is equally likely; the p-value is the share
    of patterns whose statistic is at least as far from 0 as the observed one (zeros flip to
    themselves; tied |d| keep their average ranks: no normal approximation anywhere).
    statistic: "wilcoxon" (the signed-rank sum W+ - W-) or "mean" (the mean difference).
    """
    x, y = _paired(a, b)
    d, magnitude, observed = _signed(x, y, statistic)
    nonzero = int(np.count_nonzero(d))
    if nonzero > MAX_EXACT_PAIRS:
        raise ValueError(
            f"paired_exact enumerates 2^n patterns of the n non-zero differences: "
            f"n <= {MAX_EXACT_PAIRS}, got {nonzero} (paired_permutation draws them instead)"
        )
    if nonzero == 0:
        return PairedTest(statistic, 0.0, 1.0, 0.0, x.size, 0)
    # every sign pattern of the non-zero differences (exact; 2^nonzero of them)
    m = magnitude[d != 0.0]
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=nonzero)))
    p = float(np.mean(_at_least_as_far(signs @ m, observed, m)))
    return PairedTest(statistic, observed, p, _effect(d, m, observed, statistic), x.size, nonzero)


def _signed(
    x: NDArray[np.float64], y: NDArray[np.float64], statistic: str
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """The differences d = x - y (n,), the magnitudes the statistic sums with d's signs (n,:
    the ranks of |d| among the non-zero ones, 0 for zeros; or |d| / n) and the observed
    statistic."""
    if statistic not in ("wilcoxon", "mean"):
        raise ValueError(f"statistic must be 'wilcoxon' or 'mean', got {statistic!r}")
    d = x - y
    if statistic == "wilcoxon":
        magnitude = np.zeros_like(d)
        magnitude[d != 0.0] = scipy_stats.rankdata(np.abs(d[d != 0.0]))
    else:
        magnitude = np.abs(d) / d.size
    return d, magnitude, float(np.sum(np.sign(d) * magnitude))


def _at_least_as_far(
    null: NDArray[np.float64], observed: float, magnitude: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """Which null statistics are at least as far from 0 as the observed one (up to rounding)."""
    tolerance = 1e-12 * max(1.0, float(np.sum(magnitude)))
    far: NDArray[np.bool_] = np.abs(null) >= abs(observed) - tolerance
    return far


def _effect(
    d: NDArray[np.float64], m: NDArray[np.float64], observed: float, statistic: str
) -> float:
    """The rank-biserial correlation (wilcoxon) or the mean difference (mean)."""
    return observed / float(np.sum(m)) if statistic == "wilcoxon" else float(np.mean(d))


def paired_permutation(
    a: ArrayLike,
    b: ArrayLike,
    rng: np.random.Generator,
    statistic: str = "wilcoxon",
    draws: int = 100_000,
) -> PairedTest:
    """paired_exact's test for any number of pairs: exact (by enumeration) when at most
    MAX_EXACT_PAIRS differences are non-zero, else from `draws` random sign patterns of the
    non-zero differences drawn from rng, the p-value (1 + hits) / (1 + draws) (never 0: the
    observed pattern counts as one of the null's). The record's `test` is the statistic's
    name, with "~" appended when the p-value was drawn."""
    x, y = _paired(a, b)
    d, magnitude, observed = _signed(x, y, statistic)
    nonzero = int(np.count_nonzero(d))
    if nonzero <= MAX_EXACT_PAIRS:
        return paired_exact(x, y, statistic)
    if draws < 1:
        raise ValueError(f"draws must be >= 1, got {draws}")
    m = magnitude[d != 0.0]
    hits = 0
    for start in range(0, draws, 10_000):  # in chunks: (10,000, n) signs at a time
        size = min(10_000, draws - start)
        signs = rng.integers(0, 2, size=(size, nonzero)) * 2.0 - 1.0
        hits += int(np.count_nonzero(_at_least_as_far(signs @ m, observed, m)))
    p = (1.0 + hits) / (1.0 + draws)
    return PairedTest(
        f"{statistic}~", observed, p, _effect(d, m, observed, statistic), x.size, nonzero
    )


def sign_test(a: ArrayLike, b: ArrayLike) -> PairedTest:
    """Exact two-sided sign test of a against b, (n,) each: the number of pairs with a > b
    among the non-zero differences, against Binomial(n_nonzero, 1/2). effect: (n+ - n-) /
    n_nonzero."""
    x, y = _paired(a, b)
    d = x - y
    plus = int(np.count_nonzero(d > 0.0))
    minus = int(np.count_nonzero(d < 0.0))
    nonzero = plus + minus
    if nonzero == 0:
        return PairedTest("sign", 0.0, 1.0, 0.0, x.size, 0)
    p = float(scipy_stats.binomtest(plus, nonzero, 0.5, alternative="two-sided").pvalue)
    return PairedTest("sign", float(plus), min(1.0, p), (plus - minus) / nonzero, x.size, nonzero)


def fisher_exact(k_a: int, n_a: int, k_b: int, n_b: int) -> CountTest:
    """Two-sided Fisher's exact test of k_a successes in n_a against k_b in n_b."""
    for name, k, n in (("a", k_a, n_a), ("b", k_b, n_b)):
        if not (0 <= k <= n) or n < 1:
            raise ValueError(f"group {name}: need 0 <= k <= n and n >= 1, got k={k}, n={n}")
    table = [[k_a, n_a - k_a], [k_b, n_b - k_b]]
    _, p = scipy_stats.fisher_exact(table, alternative="two-sided")
    num = k_a * (n_b - k_b)
    den = (n_a - k_a) * k_b
    odds = math.nan if num == 0 and den == 0 else (math.inf if den == 0 else num / den)
    return CountTest(min(1.0, float(p)), k_a / n_a - k_b / n_b, odds, k_a, n_a, k_b, n_b)


def bootstrap_interval(
    values: ArrayLike,
    rng: np.random.Generator,
    statistic: Callable[[NDArray[np.float64]], float] | None = None,
    level: float = 0.95,
    resamples: int = 10_000,
) -> BootstrapInterval:
    """The statistic (default: the mean) of values (n,), one per unit (e.g. per source seed's
    paired difference), with its percentile bootstrap interval over units (resampled with
    replacement, `resamples` times, from rng). With n = 1 the interval is the point."""
    x = np.asarray(values, dtype=np.float64).ravel()
    if x.size == 0 or not np.all(np.isfinite(x)):
        raise ValueError("values must be a non-empty array of finite values")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must lie in (0, 1), got {level}")
    stat = statistic if statistic is not None else (lambda v: float(np.mean(v)))
    estimate = float(stat(x))
    if x.size == 1 or np.all(x == x[0]):
        return BootstrapInterval(estimate, estimate, estimate, level, 0)
    result = scipy_stats.bootstrap(
        (x,),
        lambda v, axis=-1: np.apply_along_axis(stat, axis, v),
        n_resamples=resamples,
        confidence_level=level,
        method="percentile",
        random_state=rng,
        vectorized=True,
    )
    low, high = result.confidence_interval
    return BootstrapInterval(estimate, float(low), float(high), level, resamples)


def holm(p_values: Sequence[float] | ArrayLike) -> NDArray[np.float64]:
    """Holm's step-down adjusted p-values (m,), in the input's order: the k-th smallest p times
    (m - k + 1), made non-decreasing in that order, capped at 1. Reject at level alpha where
    the adjusted p <= alpha: the family-wise error stays <= alpha for any dependence."""
    p = np.asarray(p_values, dtype=np.float64).ravel()
    if p.size and (np.any(~np.isfinite(p)) or np.any(p < 0.0) or np.any(p > 1.0)):
        raise ValueError("p-values must lie in [0, 1]")
    m = p.size
    order = np.argsort(p, kind="stable")
    adjusted_sorted = np.minimum(1.0, np.maximum.accumulate(p[order] * (m - np.arange(m))))
    adjusted = np.empty(m)
    adjusted[order] = adjusted_sorted
    return adjusted
