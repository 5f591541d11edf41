"""fb_evolution.inference: exact paired tests, Fisher, the bootstrap interval, Holm."""

import itertools
import math

import numpy as np
import pytest
from scipy import stats as scipy_stats

from fb_evolution.inference import (
    bootstrap_interval,
    fisher_exact,
    holm,
    minimum_p,
    paired_exact,
    paired_permutation,
    sign_test,
)


def test_three_of_three_cannot_go_below_a_quarter():
    """Three source seeds, each favouring ESO: the best an exact two-sided test can say."""
    eso, emo = [18, 5, 9], [2, 1, 3]
    for test in (paired_exact(eso, emo), paired_exact(eso, emo, "mean"), sign_test(eso, emo)):
        assert test.p_value == pytest.approx(0.25)
        assert test.effect > 0
    assert minimum_p(3) == 0.25
    assert minimum_p(10) == pytest.approx(2 / 1024)


def test_paired_exact_counts_the_sign_patterns_by_hand():
    a = np.array([3.0, 1.0, -2.0, 0.0])
    b = np.zeros(4)
    # the zero drops out; ranks of |3|, |1|, |2| are 3, 1, 2; observed W+ - W- = 3 + 1 - 2 = 2
    result = paired_exact(a, b)
    assert (result.statistic, result.n, result.n_nonzero) == (2.0, 4, 3)
    sums = [abs(3 * s1 + 1 * s2 + 2 * s3) for s1, s2, s3 in itertools.product((-1, 1), repeat=3)]
    assert result.p_value == pytest.approx(sum(v >= 2 for v in sums) / 8)
    assert result.effect == pytest.approx(2 / 6)


def test_paired_exact_with_ties_agrees_with_scipys_exact_permutation_test():
    rng = np.random.default_rng(3)
    a = rng.integers(0, 5, 9).astype(float)
    b = rng.integers(0, 5, 9).astype(float)
    ours = paired_exact(a, b, "mean")
    theirs = scipy_stats.permutation_test(
        (a, b),
        lambda x, y, axis=-1: np.mean(x - y, axis=axis),
        permutation_type="samples",
        n_resamples=np.inf,
        alternative="two-sided",
    )
    assert ours.p_value == pytest.approx(theirs.pvalue)


def test_no_difference_is_p_one_and_bad_input_is_refused():
    assert paired_exact([1, 2], [1, 2]).p_value == 1.0
    assert sign_test([1, 2], [1, 2]).p_value == 1.0
    with pytest.raises(ValueError, match="equal"):
        paired_exact([1, 2], [1])
    with pytest.raises(ValueError, match="n <= 20"):
        paired_exact(np.arange(1, 22), np.zeros(21))
    with pytest.raises(ValueError, match="statistic"):
        paired_exact([1], [0], "median")


def test_fisher_exact_is_the_hypergeometric_sum():
    # 2 of 60 against 0 of 60: the two-sided p sums the tables as or less likely than the one seen
    result = fisher_exact(2, 60, 0, 60)
    total = math.comb(120, 2)
    probability = [math.comb(60, k) * math.comb(60, 2 - k) / total for k in range(3)]
    seen = probability[2]
    assert result.p_value == pytest.approx(sum(q for q in probability if q <= seen * (1 + 1e-7)))
    assert result.difference == pytest.approx(2 / 60)
    assert result.odds_ratio == math.inf
    assert math.isnan(fisher_exact(0, 5, 0, 5).odds_ratio)
    with pytest.raises(ValueError, match="group b"):
        fisher_exact(1, 5, 6, 5)


def test_bootstrap_interval_is_seeded_and_covers_the_estimate():
    values = np.random.default_rng(1).normal(1.0, 1.0, 12)
    one = bootstrap_interval(values, np.random.default_rng(7), resamples=2000)
    two = bootstrap_interval(values, np.random.default_rng(7), resamples=2000)
    assert one == two
    assert one.low < one.estimate < one.high
    assert one.estimate == pytest.approx(float(np.mean(values)))
    other = bootstrap_interval(values, np.random.default_rng(8), resamples=2000)
    assert (other.low, other.high) != (one.low, one.high)
    point = bootstrap_interval([2.0], np.random.default_rng(0))
    assert (point.low, point.estimate, point.high) == (2.0, 2.0, 2.0)
    median = bootstrap_interval(values, np.random.default_rng(7), np.median, resamples=500)
    assert median.estimate == pytest.approx(float(np.median(values)))


def test_holm_by_hand_and_in_the_inputs_order():
    adjusted = holm([0.04, 0.01, 0.03])
    # sorted 0.01, 0.03, 0.04 times 3, 2, 1 -> 0.03, 0.06, 0.04 -> monotone 0.03, 0.06, 0.06
    assert adjusted == pytest.approx([0.06, 0.03, 0.06])
    assert holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])
    assert holm([]).size == 0
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        holm([0.2, 1.5])


def test_zero_differences_do_not_count_towards_the_enumeration():
    """Zero differences flip to themselves: 25 pairs of which 10 differ give the p-value of
    those 10 alone (and are enumerated, though 25 > MAX_EXACT_PAIRS)."""
    rng = np.random.default_rng(4)
    a, b = rng.normal(size=10), rng.normal(size=10)
    padded = paired_exact(np.r_[a, np.ones(15)], np.r_[b, np.ones(15)])
    alone = paired_exact(a, b)
    assert padded.p_value == alone.p_value and padded.n == 25 and padded.n_nonzero == 10


def test_paired_permutation_is_exact_when_it_can_be_and_drawn_otherwise():
    rng = np.random.default_rng(11)
    # up to 20 non-zero differences: the exact test itself, whatever the number of pairs
    a, b = rng.normal(size=30), rng.normal(size=30)
    b[:12] = a[:12]
    exact = paired_permutation(a, b, np.random.default_rng(0))
    assert exact == paired_exact(a, b) and exact.test == "wilcoxon"
    # 30 non-zero differences: drawn, reproducible from the generator, within Monte Carlo error
    # of the exact distribution's p (scipy's exact Wilcoxon, no ties here)
    a, b = rng.normal(size=30) + 0.35, rng.normal(size=30)
    drawn = paired_permutation(a, b, np.random.default_rng(1), draws=40_000)
    again = paired_permutation(a, b, np.random.default_rng(1), draws=40_000)
    assert drawn == again and drawn.test == "wilcoxon~" and drawn.n_nonzero == 30
    truth = scipy_stats.wilcoxon(a, b, method="exact").pvalue
    error = math.sqrt(truth * (1 - truth) / 40_000)
    assert abs(drawn.p_value - truth) < 4 * error + 1 / 40_001
    # the observed pattern is one of the null's: p is never 0
    far = paired_permutation(
        np.arange(1, 31) + 100.0, np.zeros(30), np.random.default_rng(2), draws=99
    )
    assert far.p_value == pytest.approx(1 / 100)
    with pytest.raises(ValueError, match="draws"):
        paired_permutation(a, b, np.random.default_rng(1), draws=0)
