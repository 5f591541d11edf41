"""SBX and polynomial mutation: the formulas on fixed draws, the bounds, the draw order."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fb_evolution.operators import (
    polynomial_mutation,
    polynomial_mutation_from_draws,
    sbx,
    sbx_from_draws,
)


def sbx_scalar(a, b, lo, hi, eta, u):
    """Deb's bounded SBX for one variable, written out independently: (child_a, child_b)."""
    y1, y2 = min(a, b), max(a, b)
    delta = y2 - y1

    def betaq(beta):
        alpha = 2.0 - beta ** (-(eta + 1.0))
        if u <= 1.0 / alpha:
            return (u * alpha) ** (1.0 / (eta + 1.0))
        return (1.0 / (2.0 - u * alpha)) ** (1.0 / (eta + 1.0))

    c_low = 0.5 * (y1 + y2 - betaq(1.0 + 2.0 * (y1 - lo) / delta) * delta)
    c_high = 0.5 * (y1 + y2 + betaq(1.0 + 2.0 * (hi - y2) / delta) * delta)
    c_low, c_high = min(max(c_low, lo), hi), min(max(c_high, lo), hi)
    return (c_low, c_high) if a <= b else (c_high, c_low)


def pm_scalar(x, lo, hi, eta, u):
    """Deb's bounded polynomial mutation for one gene, written out independently."""
    d1 = (x - lo) / (hi - lo)
    d2 = (hi - x) / (hi - lo)
    p = 1.0 / (eta + 1.0)
    if u <= 0.5:
        dq = (2 * u + (1 - 2 * u) * (1 - d1) ** (eta + 1)) ** p - 1
    else:
        dq = 1 - (2 * (1 - u) + 2 * (u - 0.5) * (1 - d2) ** (eta + 1)) ** p
    return min(max(x + dq * (hi - lo), lo), hi)


def test_sbx_hand_number():
    # a = 0.25, b = 0.75 in [0, 1], eta = 1, u = 0.5:
    #   delta = 0.5, beta_low = 1 + 2 * 0.25 / 0.5 = 2, alpha = 2 - 2^-2 = 1.75, 1/alpha = 0.571
    #   u <= 1/alpha -> betaq = (0.5 * 1.75)^(1/2) = 0.9354143
    #   c_low = (1 - 0.9354143 * 0.5) / 2 = 0.2661464; by symmetry c_high = 0.7338536
    ca, cb = sbx_from_draws([[0.25]], [[0.75]], [0.0], [1.0], 1.0, [[True]], [[0.5]], [[False]])
    assert ca[0, 0] == pytest.approx(0.2661464, abs=1e-7)
    assert cb[0, 0] == pytest.approx(0.7338536, abs=1e-7)
    # With the exchange flag the children swap; with a > b child a stays on a's (upper) side.
    ca, cb = sbx_from_draws([[0.25]], [[0.75]], [0.0], [1.0], 1.0, [[True]], [[0.5]], [[True]])
    assert (ca[0, 0], cb[0, 0]) == pytest.approx((0.7338536, 0.2661464), abs=1e-7)
    ca, cb = sbx_from_draws([[0.75]], [[0.25]], [0.0], [1.0], 1.0, [[True]], [[0.5]], [[False]])
    assert (ca[0, 0], cb[0, 0]) == pytest.approx((0.7338536, 0.2661464), abs=1e-7)


def test_sbx_matches_formula_on_fixed_draws():
    lo = np.array([0.0, -1.0, 0.0, 0.0, -5.0, 2.0])
    hi = np.array([1.0, 1.0, 1.0, 1.0, 5.0, 2.0])
    a = np.array([[0.2, 0.9, 0.5, 0.3, -4.9, 2.0], [0.0, -1.0, 0.99, 0.01, 4.0, 2.0]])
    b = np.array([[0.6, -0.7, 0.5, 0.7, 3.0, 2.0], [1.0, 1.0, 0.01, 0.99, 4.5, 2.0]])
    u = np.array([[0.3, 0.8, 0.5, 0.1, 0.999, 0.4], [0.0001, 0.9999, 0.6, 0.45, 0.2, 0.7]])
    cross = np.array([[True, True, True, False, True, True], [True, True, True, True, True, True]])
    swap = np.array(
        [[False, True, False, False, True, False], [True, False, False, True, False, True]]
    )
    eta = 15.0
    ca, cb = sbx_from_draws(a, b, lo, hi, eta, cross, u, swap)
    for i in range(2):
        for j in range(6):
            if not cross[i, j] or a[i, j] == b[i, j] or lo[j] == hi[j]:
                # not crossed, equal parents (var 2 of pair 0) or fixed gene: copies
                expected = (a[i, j], b[i, j])
            else:
                expected = sbx_scalar(a[i, j], b[i, j], lo[j], hi[j], eta, u[i, j])
                if swap[i, j]:
                    expected = expected[::-1]
            assert (ca[i, j], cb[i, j]) == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_sbx_draw_order():
    rng = np.random.default_rng(5)
    replay = np.random.default_rng(5)
    a = rng.random((7, 4))
    b = rng.random((7, 4))
    replay.random((7, 4))
    replay.random((7, 4))
    ca, cb = sbx(a, b, np.zeros(4), np.ones(4), 15.0, rng, p_crossover=0.6)
    pair = replay.random(7) < 0.6
    var = replay.random((7, 4)) < 0.5
    u = replay.random((7, 4))
    swap = replay.random((7, 4)) < 0.5
    ea, eb = sbx_from_draws(a, b, np.zeros(4), np.ones(4), 15.0, pair[:, None] & var, u, swap)
    assert np.array_equal(ca, ea) and np.array_equal(cb, eb)
    assert rng.bit_generator.state == replay.bit_generator.state
    # Pairs that do not cross are copies.
    assert np.array_equal(ca[~pair], a[~pair]) and np.array_equal(cb[~pair], b[~pair])


def test_sbx_children_keep_the_parents_mean():
    # Parents centred in the bounds have equal room on both sides (beta_low = beta_high =
    # 1 + 2 * 0.3 / 0.4 = 2.5), so the two spread factors are equal and c1 + c2 = y1 + y2.
    a = np.full((1, 1), 0.3)
    b = np.full((1, 1), 0.7)
    ca, cb = sbx_from_draws(a, b, [0.0], [1.0], 15.0, [[True]], [[0.77]], [[False]])
    assert ca[0, 0] + cb[0, 0] == pytest.approx(1.0)


@settings(max_examples=200, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 200.0),
    st.floats(-10.0, 10.0),
    st.floats(0.0, 20.0),
)
def test_sbx_and_pm_stay_in_bounds(seed, eta, low, width):
    rng = np.random.default_rng(seed)
    n_var = 6
    lo = np.full(n_var, low)
    hi = lo + width
    hi[0] = lo[0]  # a fixed gene
    X = lo + rng.random((8, n_var)) * (hi - lo)
    X[0] = lo  # parents on the bounds
    X[1] = hi
    X[2] = X[3]  # twins
    ca, cb = sbx(X[0::2], X[1::2], lo, hi, eta, rng)
    for C in (ca, cb):
        assert np.all(np.isfinite(C)) and np.all(C >= lo) and np.all(C <= hi)
    M = polynomial_mutation(np.vstack([ca, cb, X]), lo, hi, eta, rng, p_gene=1.0)
    assert np.all(np.isfinite(M)) and np.all(M >= lo) and np.all(M <= hi)
    assert np.all(M[:, 0] == lo[0])


def test_pm_hand_numbers():
    # x = 0.5 in [0, 1], eta = 1: d1 = d2 = 0.5, power 1/2
    #   u = 0.25: val = 0.5 + 0.5 * 0.5^2 = 0.625, deltaq = sqrt(0.625) - 1 = -0.2094306
    #   u = 0.75: val = 0.5 + 0.5 * 0.5^2 = 0.625, deltaq = 1 - sqrt(0.625) = +0.2094306
    X = np.array([[0.5, 0.5, 0.5]])
    out = polynomial_mutation_from_draws(
        X, 0.0, 1.0, 1.0, [[True, True, False]], [[0.25, 0.75, 0.1]]
    )
    np.testing.assert_allclose(out, [[0.2905694, 0.7094306, 0.5]], atol=1e-7)


def test_pm_matches_formula_on_fixed_draws():
    lo = np.array([0.0, -2.0, 0.0, 1.0])
    hi = np.array([1.0, 2.0, 10.0, 1.0])
    X = np.array([[0.0, 1.9, 5.0, 1.0], [1.0, -2.0, 0.3, 1.0], [0.4, 0.0, 9.99, 1.0]])
    u = np.array([[0.01, 0.99, 0.5, 0.3], [0.6, 0.2, 0.500001, 0.9], [0.0, 1.0 - 1e-12, 0.3, 0.1]])
    mutate = np.ones_like(X, dtype=bool)
    mutate[2, 1] = False
    eta = 20.0
    out = polynomial_mutation_from_draws(X, lo, hi, eta, mutate, u)
    for i in range(3):
        for j in range(4):
            if not mutate[i, j] or lo[j] == hi[j]:
                expected = X[i, j]
            else:
                expected = pm_scalar(X[i, j], lo[j], hi[j], eta, u[i, j])
            assert out[i, j] == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_pm_draw_order_and_rate():
    rng = np.random.default_rng(9)
    replay = np.random.default_rng(9)
    X = np.full((400, 55), 0.5)
    out = polynomial_mutation(X, -1.0, 1.0, 20.0, rng)
    mutate = replay.random((400, 55)) < 1.0 / 55
    u = replay.random((400, 55))
    assert np.array_equal(out, polynomial_mutation_from_draws(X, -1.0, 1.0, 20.0, mutate, u))
    # Rate 1/55 per gene: 400 genomes x 55 genes -> 400 expected, sd ~ 20.
    changed = int(np.sum(out != X))
    assert changed == int(mutate.sum())
    assert abs(changed - 400) < 100


def test_pm_eta_controls_the_spread():
    rng = np.random.default_rng(1)
    X = np.full((20000, 1), 0.5)
    wide = polynomial_mutation(X, 0.0, 1.0, 1.0, rng, p_gene=1.0)
    narrow = polynomial_mutation(X, 0.0, 1.0, 100.0, rng, p_gene=1.0)
    assert np.std(narrow) < np.std(wide)
    # From the centre of [0, 1] the perturbation is symmetric: the mean stays at 0.5.
    assert abs(float(np.mean(wide)) - 0.5) < 0.01


def test_operators_reject_out_of_bounds():
    with pytest.raises(ValueError):
        polynomial_mutation(np.array([[2.0]]), 0.0, 1.0, 20.0, np.random.default_rng(0))
    with pytest.raises(ValueError):
        sbx(np.array([[0.5]]), np.array([[1.5]]), [0.0], [1.0], 15.0, np.random.default_rng(0))
    with pytest.raises(ValueError):
        sbx(np.zeros((2, 3)), np.zeros((3, 3)), 0.0, 1.0, 15.0, np.random.default_rng(0))


def test_same_child_distributions_as_pymoo():
    """Two-sample KS tests: our SBX and PM children vs pymoo's, parents near a bound."""
    pytest.importorskip("pymoo")
    from pymoo.operators.crossover.sbx import cross_sbx
    from pymoo.operators.mutation.pm import mut_pm
    from scipy.stats import ks_2samp

    n = 20000
    lo, hi = np.zeros(1), np.ones(1)
    a = np.full((n, 1), 0.05)
    b = np.full((n, 1), 0.35)
    rng = np.random.default_rng(0)
    ours_a, ours_b = sbx(a, b, lo, hi, 15.0, rng, p_var=1.0)
    theirs = cross_sbx(
        np.stack([a, b]),
        lo,
        hi,
        np.full((n, 1), 15.0),
        np.full((n, 1), 1.0),
        np.full((n, 1), 0.5),
        random_state=np.random.default_rng(1),
    )
    for ours_c, their_c in ((ours_a, theirs[0]), (ours_b, theirs[1])):
        assert ks_2samp(ours_c[:, 0], their_c[:, 0]).pvalue > 1e-3

    X = np.full((n, 1), 0.9)
    ours_m = polynomial_mutation(X, lo, hi, 20.0, rng, p_gene=1.0)
    their_m = mut_pm(
        X,
        lo,
        hi,
        np.full(n, 20.0),
        np.full(n, 1.0),
        at_least_once=False,
        random_state=np.random.default_rng(2),
    )
    assert ks_2samp(ours_m[:, 0], their_m[:, 0]).pvalue > 1e-3
