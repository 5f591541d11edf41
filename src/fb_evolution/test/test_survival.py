"""Non-dominated sorting, crowding, survival and tournaments against hand-worked examples."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fb_evolution.survival import (
    binary_tournament,
    check_tournament,
    crowding_distance,
    dominates,
    non_dominated_fronts,
    non_dominated_rank,
    rank_and_crowding,
    select_best,
    tournament_winners,
)

INF = np.inf

# Hand example, two objectives, both minimised:
#   idx  point   dominated by           rank
#   0  A (1, 5)  -                      0
#   1  B (2, 3)  -                      0
#   2  C (4, 1)  -                      0
#   3  D (3, 4)  B, G                   1
#   4  E (5, 5)  A, B, C, D, F, G      2 (D and F, of rank 1, dominate it)
#   5  F (4, 2)  C                      1
#   6  G (2, 3)  - (a copy of B: equal points do not dominate each other)   0
HAND_F = np.array([[1, 5], [2, 3], [4, 1], [3, 4], [5, 5], [4, 2], [2, 3]], dtype=float)
HAND_FRONTS = [[0, 1, 2, 6], [3, 5], [4]]
# Crowding of front 0 = {A, B, C, G}:
#   f1 sorted (stable): A 1, B 2, G 2, C 4; span 3 -> A, C inf; B (2-1)/3 = 1/3; G (4-2)/3 = 2/3
#   f2 sorted (stable): C 1, B 3, G 3, A 5; span 4 -> C, A inf; B (3-1)/4 = 1/2; G (5-3)/4 = 1/2
#   B = 1/3 + 1/2 = 5/6, G = 2/3 + 1/2 = 7/6.
# Fronts 1 (two points) and 2 (one point): all inf.
HAND_CROWDING = np.array([INF, 5 / 6, INF, INF, INF, INF, 7 / 6])


def test_hand_example_fronts_and_rank():
    fronts = non_dominated_fronts(HAND_F)
    assert [f.tolist() for f in fronts] == HAND_FRONTS
    assert non_dominated_rank(HAND_F).tolist() == [0, 0, 0, 1, 2, 1, 0]


def test_hand_example_domination_matrix():
    D = dominates(HAND_F)
    assert D[1, 3] and D[6, 3] and not D[0, 3] and not D[2, 3]  # D dominated by B, G only
    assert D[2, 5] and not D[1, 5]  # F dominated by C only
    assert not D[1, 6] and not D[6, 1]  # copies do not dominate each other
    assert not D.diagonal().any()


def test_hand_example_crowding():
    rank, crowding = rank_and_crowding(HAND_F)
    assert rank.tolist() == [0, 0, 0, 1, 2, 1, 0]
    np.testing.assert_allclose(crowding, HAND_CROWDING)


def test_hand_example_select_best():
    # rank 0 by crowding descending: A inf (0), C inf (2) -- ties to the lower index --,
    # G 7/6 (6), B 5/6 (1); then rank 1: D inf (3), F inf (5); then E (4).
    assert select_best(HAND_F, 7).tolist() == [0, 2, 6, 1, 3, 5, 4]
    assert select_best(HAND_F, 5).tolist() == [0, 2, 6, 1, 3]
    assert select_best(HAND_F, 0).tolist() == []
    with pytest.raises(ValueError):
        select_best(HAND_F, 8)


def test_crowding_of_a_four_point_front():
    # (0,4), (1,2.5), (2,1), (4,0):
    #   f1: 0, 1, 2, 4 (span 4): (1,2.5) -> (2-0)/4 = 0.5;   (2,1) -> (4-1)/4 = 0.75
    #   f2: 0, 1, 2.5, 4 (span 4): (2,1) -> (2.5-0)/4 = 0.625; (1,2.5) -> (4-1)/4 = 0.75
    #   (1,2.5) = 1.25, (2,1) = 1.375, ends inf
    F = np.array([[0, 4], [1, 2.5], [2, 1], [4, 0]])
    np.testing.assert_allclose(crowding_distance(F), [INF, 1.25, 1.375, INF])


def test_crowding_small_fronts_and_flat_objective():
    assert np.all(np.isinf(crowding_distance(np.array([[1.0, 2.0]]))))
    assert np.all(np.isinf(crowding_distance(np.array([[1.0, 2.0], [2.0, 1.0]]))))
    # An objective with zero span adds nothing to interior points; its ends are still inf.
    F = np.array([[0.0, 1.0], [1.0, 1.0], [3.0, 1.0], [4.0, 1.0]])
    # f1: interior (1,.) -> (3-0)/4 = 0.75, (3,.) -> (4-1)/4 = 0.75; f2 all equal: stable order
    # puts index 0 first and index 3 last -> those inf (already), interior + 0.
    np.testing.assert_allclose(crowding_distance(F), [INF, 0.75, 0.75, INF])


def test_one_objective():
    # Fronts are the groups of equal values: 1 -> {1, 3}, 2 -> {2, 4}, 3 -> {0}, 5 -> {5}
    F = np.array([3.0, 1.0, 2.0, 1.0, 2.0, 5.0])
    assert [f.tolist() for f in non_dominated_fronts(F)] == [[1, 3], [2, 4], [0], [5]]
    rank, crowding = rank_and_crowding(F[:, None])
    assert rank.tolist() == [2, 0, 1, 0, 1, 3]
    assert np.all(np.isinf(crowding))  # every front has <= 2 points
    assert select_best(F, 3).tolist() == [1, 3, 2]
    # Three equal values: the stable ends inf, the middle 0.
    np.testing.assert_allclose(crowding_distance(np.array([[2.0], [2.0], [2.0]])), [INF, 0, INF])


def test_rejects_bad_objectives():
    with pytest.raises(ValueError):
        rank_and_crowding(np.array([[1.0, np.nan]]))
    with pytest.raises(ValueError):
        rank_and_crowding(np.zeros((2, 2, 2)))
    assert non_dominated_fronts(np.zeros((0, 2))) == []


@settings(max_examples=60, deadline=None)
@given(
    arrays(
        np.float64,
        st.tuples(st.integers(1, 30), st.integers(1, 3)),
        elements=st.integers(0, 5).map(float),
    )
)
def test_rank_properties(F):
    """Definition of the fronts: no point is dominated within its front, and every point of
    front r > 0 is dominated by some point of front r - 1 (small integer grid: many ties)."""
    rank = non_dominated_rank(F)
    D = dominates(F)
    for j in range(F.shape[0]):
        dominators = rank[D[:, j]]
        assert np.all(dominators < rank[j])
        if rank[j] > 0:
            assert np.any(dominators == rank[j] - 1)


def test_rank_matches_pymoo():
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    rng = np.random.default_rng(3)
    for m in (2, 3):
        F = rng.integers(0, 8, size=(120, m)).astype(float)
        theirs = NonDominatedSorting().do(F, return_rank=True)[1]
        assert np.array_equal(non_dominated_rank(F), theirs)


def test_tournament_winners_hand():
    rank = np.array([0, 1, 0, 0])
    crowding = np.array([1.0, INF, 2.0, 1.0])
    a = np.array([0, 1, 0, 0, 0, 2])
    b = np.array([1, 0, 2, 3, 3, 2])
    coin = np.array([0.9, 0.9, 0.1, 0.3, 0.7, 0.5])
    # 0 v 1: rank 0 wins; 1 v 0: rank; 0 v 2: crowding 2 > 1; 0 v 3 tie: coin .3 -> a, .7 -> b;
    # 2 v 2: itself.
    assert tournament_winners(rank, crowding, a, b, coin).tolist() == [0, 0, 2, 0, 3, 2]


def test_the_dominance_rule_lets_crowding_decide_between_mutually_non_dominated_ranks():
    # 0 (rank 0) and 1 (rank 1) do not dominate each other: 1 is dominated by 2, not by 0.
    F = np.array([[0.0, 3.0], [2.0, 2.0], [1.0, 1.0], [0.0, 3.0]])
    rank = non_dominated_rank(F)
    assert rank.tolist() == [0, 1, 0, 0]
    crowding = np.array([1.0, INF, 2.0, 1.0])
    a = np.array([0, 1, 2, 0, 0, 0])
    b = np.array([1, 0, 1, 3, 3, 2])
    coin = np.array([0.9, 0.9, 0.9, 0.3, 0.7, 0.5])
    # by rank: 0 beats 1 both ways; by dominance crowding decides (1 has +inf), 2 dominates 1;
    # 0 and 3 are equal points: the coin either way; 0 v 2 (both rank 0): crowding 2 > 1.
    assert tournament_winners(rank, crowding, a, b, coin).tolist() == [0, 0, 2, 0, 3, 2]
    assert tournament_winners(rank, crowding, a, b, coin, F).tolist() == [1, 1, 2, 0, 3, 2]


def test_with_one_objective_the_two_tournament_rules_are_one():
    rng = np.random.default_rng(5)
    for _ in range(50):
        F = rng.integers(0, 6, size=(30, 1)).astype(float)
        rank, crowding = rank_and_crowding(F)
        a, b = rng.integers(0, 30, 200), rng.integers(0, 30, 200)
        coin = rng.random(200)
        assert np.array_equal(
            tournament_winners(rank, crowding, a, b, coin),
            tournament_winners(rank, crowding, a, b, coin, F),
        )


def test_a_tournament_rule_that_does_not_exist_is_refused():
    assert check_tournament("dominance") == "dominance"
    with pytest.raises(ValueError, match="tournament must be one of rank, dominance"):
        check_tournament("domination")


def test_binary_tournament_draws_and_participation():
    rank = np.array([0, 0, 1, 1, 2, 0])
    crowding = np.array([INF, 0.5, INF, 1.0, INF, 0.5])
    rng = np.random.default_rng(11)
    replay = np.random.default_rng(11)
    winners = binary_tournament(rank, crowding, 6, rng)
    # Documented draw order: ceil(2 * 6 / 6) = 2 permutations, then 6 coins.
    order = np.concatenate([replay.permutation(6), replay.permutation(6)])
    coin = replay.random(6)
    expected = tournament_winners(rank, crowding, order[0::2], order[1::2], coin)
    assert np.array_equal(winners, expected)
    assert rng.bit_generator.state == replay.bit_generator.state
    # n winners from n: everybody competes exactly twice (Deb's scheme).
    counts = np.bincount(order, minlength=6)
    assert counts.tolist() == [2] * 6


def test_binary_tournament_odd_and_more_winners():
    rank = np.zeros(5, dtype=int)
    crowding = np.ones(5)
    w = binary_tournament(rank, crowding, 8, np.random.default_rng(0))
    assert w.shape == (8,) and w.min() >= 0 and w.max() < 5
    assert binary_tournament(rank, crowding, 0, np.random.default_rng(0)).shape == (0,)
