"""NSGA-II survival: fast non-dominated sorting, crowding distance, selection and tournaments.

Everything here MINIMISES every objective (Deb et al. 2002); a caller whose objectives are to be
maximised negates them first. One objective is the same algorithm: the fronts are then the
groups of equal values, so ranking is sorting, and the single-objective (ESO) runs of the paper
use exactly this code with ``m = 1``.

Where Deb's algorithm leaves an order open (equal rank and crowding in survival, which of
several equal values is a front's boundary point in crowding), the *tie rule* decides
(:data:`TIE_RULES`, the paper does not say):

* ``"random"`` — ties are broken by a random permutation drawn from the run's generator, as
  pymoo's rank-and-crowding survival (``randomized_argsort``) and Deb's C code (its quicksort on
  a shuffled population) effectively do. Under a flat fitness (every target genome = 1 before
  any rover finishes the trail) about half of the merged parents + offspring survive from each.
* ``"parents"`` — ties go to the lower index, i.e. the order in ``F``; survival merges parents
  first, so on ties the members already in the population are kept: under a flat fitness only
  about one offspring enters per generation (the two boundary points of crowding).

The binary tournament keeps Deb's coin toss for equal rank and crowding under both rules, drawn
from the explicit generator. What it compares before crowding is the *tournament rule*
(:data:`TOURNAMENT_RULES`, the paper does not say either):

* ``"rank"`` — the lower non-domination rank wins: the crowded-comparison operator of Deb et al.
  (2002), section III-C, as the NSGA-II paper states it.
* ``"dominance"`` — the competitor that Pareto-dominates the other wins, else crowding decides:
  what Deb's reference C code (``tourselect.c``) and pymoo's NSGA2 (``comp_by_dom_and_crowding``,
  its default) do. Two competitors of different ranks that do not dominate each other go to
  crowding, so the best front's grip on the mating pool is weaker.

With one objective the two rules are the same (a lower value is both a lower rank and
dominance), so the ESO and target runs do not depend on it; the EMO source runs do.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "TIE_RULES",
    "TOURNAMENT_RULES",
    "a_wins_tournament",
    "binary_tournament",
    "check_ties",
    "check_tournament",
    "crowding_distance",
    "dominates",
    "non_dominated_fronts",
    "non_dominated_rank",
    "rank_and_crowding",
    "ranked_order",
    "select_best",
    "survivors",
    "tournament_winners",
]

TIE_RULES = ("random", "parents")
"""How survival breaks ties in (rank, crowding): see the module docstring."""

TOURNAMENT_RULES = ("rank", "dominance")
"""What a binary tournament compares before crowding: see the module docstring."""


def check_tournament(rule: str) -> str:
    """`rule` if it is one of TOURNAMENT_RULES, else ValueError naming the allowed ones."""
    if rule not in TOURNAMENT_RULES:
        raise ValueError(f"tournament must be one of {', '.join(TOURNAMENT_RULES)}, got {rule!r}")
    return rule


def _as_objectives(F: ArrayLike) -> NDArray[np.float64]:
    """Validate objectives: shape (n, m) (a 1-D array is one objective), finite values."""
    arr = np.asarray(F, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[1] < 1:
        raise ValueError(f"objectives must have shape (n, m) with m >= 1, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("objectives must be finite (no NaN or inf)")
    return arr


def dominates(F: ArrayLike) -> NDArray[np.bool_]:
    """Domination matrix: ``D[i, j]`` is True when i dominates j (minimising).

    i dominates j when it is no worse in every objective and better in at least one.
    F: (n, m) -> D: (n, n) bool.
    """
    arr = _as_objectives(F)
    a = arr[:, None, :]
    b = arr[None, :, :]
    dominance: NDArray[np.bool_] = np.all(a <= b, axis=2) & np.any(a < b, axis=2)
    return dominance


def non_dominated_fronts(F: ArrayLike) -> list[NDArray[np.intp]]:
    """Fast non-dominated sorting (Deb et al. 2002): the fronts, best first.

    F: (n, m) -> list of index arrays; front 0 is the non-dominated set, front r holds the points
    dominated only by points of fronts < r. Each front's indices are in increasing order.
    """
    arr = _as_objectives(F)
    n = arr.shape[0]
    if n == 0:
        return []
    if arr.shape[1] == 1:
        # One objective: a point dominates exactly the points with a larger value, so the fronts
        # are the groups of equal values in increasing order (same result, O(n log n)).
        _, inverse = np.unique(arr[:, 0], return_inverse=True)
        return [np.flatnonzero(inverse == r) for r in range(int(inverse.max()) + 1)]
    dom = dominates(arr)
    # How many points dominate each point; a front is the set whose count has reached zero.
    dominated_by = dom.sum(axis=0)
    assigned = np.zeros(n, dtype=bool)
    fronts: list[NDArray[np.intp]] = []
    while not assigned.all():
        front = np.flatnonzero((dominated_by == 0) & ~assigned)
        assigned[front] = True
        dominated_by = dominated_by - dom[front].sum(axis=0)
        fronts.append(front)
    return fronts


def non_dominated_rank(F: ArrayLike) -> NDArray[np.intp]:
    """Non-domination rank of every point (0 = non-dominated). F: (n, m) -> rank: (n,)."""
    arr = _as_objectives(F)
    rank = np.empty(arr.shape[0], dtype=np.intp)
    for r, front in enumerate(non_dominated_fronts(arr)):
        rank[front] = r
    return rank


def crowding_distance(F: ArrayLike) -> NDArray[np.float64]:
    """Crowding distance of the points of ONE front (Deb et al. 2002). F: (n, m) -> (n,).

    For each objective the front is sorted (stable, so equal values keep index order); the first
    and last points get +inf, every other point adds (f[next] - f[prev]) / (f_max - f_min). An
    objective whose values are all equal adds 0 to the interior points (its boundary points are
    still +inf). Contributions are summed over objectives, not averaged (Deb's definition; pymoo
    divides by m, which orders the points the same way). Fronts of one or two points are all +inf.
    """
    arr = _as_objectives(F)
    n, m = arr.shape
    distance = np.zeros(n, dtype=np.float64)
    if n <= 2:
        distance[:] = np.inf
        return distance
    for j in range(m):
        order = np.argsort(arr[:, j], kind="stable")
        values = arr[order, j]
        span = values[-1] - values[0]
        if span > 0:
            distance[order[1:-1]] += (values[2:] - values[:-2]) / span
        distance[order[0]] = np.inf
        distance[order[-1]] = np.inf
    return distance


def rank_and_crowding(F: ArrayLike) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Non-domination rank and per-front crowding distance of every point.

    F: (n, m) -> (rank (n,) int, crowding (n,) float; +inf at each front's boundary points).
    """
    arr = _as_objectives(F)
    n = arr.shape[0]
    rank = np.empty(n, dtype=np.intp)
    crowding = np.empty(n, dtype=np.float64)
    for r, front in enumerate(non_dominated_fronts(arr)):
        rank[front] = r
        crowding[front] = crowding_distance(arr[front])
    return rank, crowding


def _best_first(rank: NDArray[np.intp], crowding: NDArray[np.float64]) -> NDArray[np.intp]:
    """Order by rank ascending, then crowding descending, then index ascending."""
    index = np.arange(rank.shape[0])
    return np.lexsort((index, -crowding, rank))


def check_ties(ties: str) -> str:
    """The tie rule, validated (ValueError naming the allowed rules)."""
    if ties not in TIE_RULES:
        raise ValueError(f"ties must be one of {', '.join(TIE_RULES)}, got {ties!r}")
    return ties


def ranked_order(
    F: ArrayLike, ties: str = "parents", rng: np.random.Generator | None = None
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.float64]]:
    """Every point best first by rank, then crowding (larger first), ties by the tie rule.

    F: (n, m) -> (order (n,), rank (n,), crowding (n,)), rank and crowding indexed like F.
    ``ties="parents"``: no randomness; equal values keep the order of F (the lower index is the
    boundary point of crowding and wins a tie). ``ties="random"``: draws one
    ``rng.permutation(n)`` and computes everything on F in that order, so which of equal values
    is a boundary point, and who wins a tie, is random.
    """
    arr = _as_objectives(F)
    n = arr.shape[0]
    if check_ties(ties) == "random":
        if rng is None:
            raise ValueError("ties='random' needs a numpy Generator")
        perm = rng.permutation(n)
    else:
        perm = np.arange(n)
    rank_p, crowding_p = rank_and_crowding(arr[perm])
    order = perm[_best_first(rank_p, crowding_p)]
    rank = np.empty(n, dtype=np.intp)
    crowding = np.empty(n, dtype=np.float64)
    rank[perm] = rank_p
    crowding[perm] = crowding_p
    return order, rank, crowding


def survivors(
    F: ArrayLike, k: int, ties: str = "parents", rng: np.random.Generator | None = None
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.float64]]:
    """NSGA-II survival of k of the n points of F (n, m) under a tie rule (:func:`ranked_order`).

    -> (indices (k,) best first, rank (n,), crowding (n,) of all n points). ``ties="random"``
    draws exactly one ``rng.permutation(n)``.
    """
    arr = _as_objectives(F)
    if not 0 <= k <= arr.shape[0]:
        raise ValueError(f"k must be in [0, {arr.shape[0]}], got {k}")
    order, rank, crowding = ranked_order(arr, ties, rng)
    return order[:k], rank, crowding


def select_best(F: ArrayLike, k: int) -> NDArray[np.intp]:
    """NSGA-II survival: the k best points by rank, then by crowding distance (larger first).

    F: (n, m), k <= n -> indices (k,), best first. Crowding is computed over each whole front
    (also the front that is split), as in Deb's NSGA-II; remaining ties go to the lower index.
    """
    arr = _as_objectives(F)
    if not 0 <= k <= arr.shape[0]:
        raise ValueError(f"k must be in [0, {arr.shape[0]}], got {k}")
    rank, crowding = rank_and_crowding(arr)
    return _best_first(rank, crowding)[:k]


def a_wins_tournament(
    rank_a: NDArray[np.intp],
    rank_b: NDArray[np.intp],
    crowding_a: NDArray[np.float64],
    crowding_b: NDArray[np.float64],
    coin: NDArray[np.float64],
    F_a: NDArray[np.float64] | None = None,
    F_b: NDArray[np.float64] | None = None,
) -> NDArray[np.bool_]:
    """The one rule of a binary tournament, element-wise over competitors a and b.

    rank_*, crowding_*, coin: (...) of the same shape; F_*: (..., m) minimised objectives, given
    for the ``"dominance"`` rule and None for ``"rank"`` (:data:`TOURNAMENT_RULES`). -> (...)
    True where ``a`` wins: ``a`` has the lower rank (or dominates ``b``); undecided by that, the
    larger crowding distance wins; at equal crowding too, ``a`` wins when ``coin < 0.5``.
    """
    if F_a is None or F_b is None:
        a_better = rank_a < rank_b
        undecided = rank_a == rank_b
    else:
        a_better = np.all(F_a <= F_b, axis=-1) & np.any(F_a < F_b, axis=-1)
        b_better = np.all(F_b <= F_a, axis=-1) & np.any(F_b < F_a, axis=-1)
        undecided = ~(a_better | b_better)
    crowded = undecided & (crowding_a > crowding_b)
    tossed = undecided & (crowding_a == crowding_b) & (coin < 0.5)
    result: NDArray[np.bool_] = a_better | crowded | tossed
    return result


def tournament_winners(
    rank: ArrayLike,
    crowding: ArrayLike,
    a: ArrayLike,
    b: ArrayLike,
    coin: ArrayLike,
    F: ArrayLike | None = None,
) -> NDArray[np.intp]:
    """Binary tournaments between given competitors (no randomness of its own).

    rank, crowding: (n,); a, b: (t,) competitor indices; coin: (t,) uniforms in [0, 1); F: (n, m)
    minimised objectives for the ``"dominance"`` rule, None for ``"rank"``. -> winners (t,), by
    :func:`a_wins_tournament`.
    """
    r = np.asarray(rank)
    c = np.asarray(crowding, dtype=np.float64)
    ia = np.asarray(a, dtype=np.intp)
    ib = np.asarray(b, dtype=np.intp)
    u = np.asarray(coin, dtype=np.float64)
    objectives = None if F is None else _as_objectives(F)
    a_wins = a_wins_tournament(
        r[ia],
        r[ib],
        c[ia],
        c[ib],
        u,
        None if objectives is None else objectives[ia],
        None if objectives is None else objectives[ib],
    )
    winners: NDArray[np.intp] = np.where(a_wins, ia, ib)
    return winners


def binary_tournament(
    rank: ArrayLike,
    crowding: ArrayLike,
    n_winners: int,
    rng: np.random.Generator,
    F: ArrayLike | None = None,
) -> NDArray[np.intp]:
    """Binary tournament selection: indices of n_winners parents (:func:`tournament_winners`;
    F given: the ``"dominance"`` rule, else ``"rank"``).

    rank, crowding: (n,) -> (n_winners,). As in Deb's NSGA-II code, the competitors come from
    shuffled permutations of the population laid end to end and taken two by two, so every
    individual enters the same number of tournaments (two when n_winners == n).

    Draws from ``rng``, in this order: ``ceil(2 * n_winners / n)`` permutations of n, then
    ``n_winners`` uniforms for the coin tosses that settle ties.
    """
    r = np.asarray(rank)
    n = r.shape[0]
    if n == 0:
        raise ValueError("cannot run a tournament on an empty population")
    if n_winners < 0:
        raise ValueError(f"n_winners must be >= 0, got {n_winners}")
    if n_winners == 0:
        return np.empty(0, dtype=np.intp)
    n_competitors = 2 * n_winners
    n_perm = -(-n_competitors // n)
    order = np.concatenate([rng.permutation(n) for _ in range(n_perm)])[:n_competitors]
    coin = rng.random(n_winners)
    return tournament_winners(r, crowding, order[0::2], order[1::2], coin, F)
