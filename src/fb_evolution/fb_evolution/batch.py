"""NSGA-II over a stack of independent runs at once: the runs of a group as arrays.

`ask_stack` and `tell_stack` give, run for run, exactly what :func:`fb_evolution.nsga2.ask`
and :func:`~fb_evolution.nsga2.tell` give (bit for bit, under both tie rules): each run keeps its
own generator and draws from it the same numbers in the same order (the same calls with the same
shapes: tournament permutations and coins, SBX's pair, variable, spread and exchange uniforms,
mutation's gene and spread uniforms; survival's permutation under ``ties="random"``), and only the
arithmetic that follows the draws runs over the whole stack: the operators' formulas are
element-wise (`sbx_from_draws`, `polynomial_mutation_from_draws` on the stacked rows), the
tournaments are comparisons, and the survival of each run (fronts, crowding, order) is computed
for every run at once with the same sums in the same order as :mod:`fb_evolution.survival`.

Unlike :class:`~fb_evolution.nsga2.NSGA2State`, a :class:`RunStack` is not a value: its
generators are live and `ask_stack` advances them. Convert with `RunStack.from_states` /
`RunStack.to_states` (the checkpoint form).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from fb_evolution.nsga2 import NSGA2Config, NSGA2Error, NSGA2State, _generator
from fb_evolution.operators import polynomial_mutation_from_draws, sbx_from_draws
from fb_evolution.survival import a_wins_tournament, check_ties

__all__ = ["RunStack", "ask_stack", "rank_and_crowding_stack", "ranked_order_stack", "tell_stack"]

_Scalar = TypeVar("_Scalar", bound=np.generic)


@dataclass
class RunStack:
    """r runs of one NSGA-II configuration at the same generation.

    generation: tells done (shared by the runs). X: (r, n, n_var) the populations (before the
    first tell: the initial ones). F: (r, n, n_obj) minimised objectives, rank: (r, n),
    crowding: (r, n), each None before the first tell. rngs: one live Generator per run.
    """

    generation: int
    X: NDArray[np.float64]
    F: NDArray[np.float64] | None
    rank: NDArray[np.intp] | None
    crowding: NDArray[np.float64] | None
    rngs: list[np.random.Generator]

    @property
    def runs(self) -> int:
        return len(self.rngs)

    @classmethod
    def from_states(cls, states: Sequence[NSGA2State]) -> RunStack:
        """The stack of per-run states (all at one generation, all evaluated or none)."""
        generations = {s.generation for s in states}
        if len(states) == 0 or len(generations) != 1:
            raise NSGA2Error(f"a stack needs runs at one generation, got {sorted(generations)}")
        evaluated = {s.F is not None for s in states}
        if len(evaluated) != 1:
            raise NSGA2Error("a stack needs every run evaluated, or none")
        X = np.stack([s.X for s in states])
        F: NDArray[np.float64] | None = None
        rank: NDArray[np.intp] | None = None
        crowding: NDArray[np.float64] | None = None
        if evaluated == {True}:  # every run's F, rank and crowding, none left out
            F = np.stack([s.F for s in states if s.F is not None])
            rank = np.stack([s.rank for s in states if s.rank is not None])
            crowding = np.stack([s.crowding for s in states if s.crowding is not None])
        return cls(
            states[0].generation, X, F, rank, crowding, [_generator(s.rng_state) for s in states]
        )

    def to_states(self) -> list[NSGA2State]:
        """One NSGA2State per run (copies; the generators' current states)."""
        return [
            NSGA2State(
                self.generation,
                self.X[r],
                None if self.F is None else self.F[r],
                None if self.rank is None else self.rank[r],
                None if self.crowding is None else self.crowding[r],
                rng.bit_generator.state,
            )
            for r, rng in enumerate(self.rngs)
        ]


def _take(a: NDArray[_Scalar], index: NDArray[np.intp]) -> NDArray[_Scalar]:
    """a[r, index[r, i]] for every row r: (r, N, ...) by (r, k) -> (r, k, ...)."""
    taken: NDArray[_Scalar] = a[np.arange(a.shape[0])[:, None], index]
    return taken


def _put(out: NDArray[_Scalar], index: NDArray[np.intp], values: NDArray[_Scalar]) -> None:
    """out[r, index[r, i]] = values[r, i] for every row r."""
    out[np.arange(out.shape[0])[:, None], index] = values


def ask_stack(stack: RunStack, config: NSGA2Config) -> NDArray[np.float64]:
    """The genomes every run evaluates next: (r, pop_size, n_var); advances the generators.

    Before the first tell: the initial populations (no draws). Afterwards per run what
    :func:`fb_evolution.nsga2.make_offspring` makes from the same draws: with P =
    ceil(pop_size / 2) pairs, ceil(4P / n) permutations of n and 2P coins (the tournaments),
    then P pair uniforms and (P, n_var) variable, spread and exchange uniforms (SBX), then
    (pop_size, n_var) gene and spread uniforms (mutation), from that run's generator in that
    order.
    """
    if stack.F is None:
        return np.array(stack.X)
    # F, rank and crowding are None together (from_states and tell_stack set them together).
    assert stack.rank is not None and stack.crowding is not None
    r, n, n_var = stack.X.shape
    n_children = config.pop_size
    n_pairs = -(-n_children // 2)
    n_winners = 2 * n_pairs
    n_competitors = 2 * n_winners
    n_perm = -(-n_competitors // n)
    rate = config.mutation_rate
    order = np.empty((r, n_competitors), dtype=np.intp)
    coin = np.empty((r, n_winners))
    pair = np.empty((r, n_pairs), dtype=bool)
    var = np.empty((r, n_pairs, n_var), dtype=bool)
    u_sbx = np.empty((r, n_pairs, n_var))
    swap = np.empty((r, n_pairs, n_var), dtype=bool)
    mutate = np.empty((r, n_children, n_var), dtype=bool)
    u_pm = np.empty((r, n_children, n_var))
    for k, rng in enumerate(stack.rngs):  # each run's draws, in make_offspring's order
        order[k] = np.concatenate([rng.permutation(n) for _ in range(n_perm)])[:n_competitors]
        coin[k] = rng.random(n_winners)
        pair[k] = rng.random(n_pairs) < config.p_crossover
        var[k] = rng.random((n_pairs, n_var)) < config.p_var
        u_sbx[k] = rng.random((n_pairs, n_var))
        swap[k] = rng.random((n_pairs, n_var)) < config.p_swap
        mutate[k] = rng.random((n_children, n_var)) < rate
        u_pm[k] = rng.random((n_children, n_var))
    # binary tournaments (survival's rule, run by run as rows)
    a, b = order[:, 0::2], order[:, 1::2]
    by_dominance = config.tournament == "dominance"
    a_wins = a_wins_tournament(
        _take(stack.rank, a),
        _take(stack.rank, b),
        _take(stack.crowding, a),
        _take(stack.crowding, b),
        coin,
        _take(stack.F, a) if by_dominance else None,
        _take(stack.F, b) if by_dominance else None,
    )
    winners = np.where(a_wins, a, b)  # (r, 2P)
    parents_a = _take(stack.X, winners[:, 0::2]).reshape(-1, n_var)
    parents_b = _take(stack.X, winners[:, 1::2]).reshape(-1, n_var)
    cross = (pair[:, :, None] & var).reshape(-1, n_var)
    child_a, child_b = sbx_from_draws(
        parents_a,
        parents_b,
        config.lower,
        config.upper,
        config.eta_c,
        cross,
        u_sbx.reshape(-1, n_var),
        swap.reshape(-1, n_var),
    )
    children = np.empty((r, n_winners, n_var))
    children[:, 0::2] = child_a.reshape(r, n_pairs, n_var)
    children[:, 1::2] = child_b.reshape(r, n_pairs, n_var)
    mutated = polynomial_mutation_from_draws(
        children[:, :n_children].reshape(-1, n_var),
        config.lower,
        config.upper,
        config.eta_m,
        mutate.reshape(-1, n_var),
        u_pm.reshape(-1, n_var),
    )
    return mutated.reshape(r, n_children, n_var)


def _fronts_stack(F: NDArray[np.float64]) -> NDArray[np.intp]:
    """Non-domination rank of every point of every run: F (r, N, m) -> (r, N) (0 = best).
    The fronts are those of survival.non_dominated_fronts (a property of the points)."""
    r, N, m = F.shape
    if m == 1:
        # one objective: the fronts are the groups of equal values, in increasing order
        values = F[..., 0]
        order = np.argsort(values, axis=1, kind="stable")
        ordered = _take(values, order)
        new = np.ones((r, N), dtype=np.intp)
        new[:, 0] = 0
        new[:, 1:] = ordered[:, 1:] != ordered[:, :-1]
        rank = np.empty((r, N), dtype=np.intp)
        _put(rank, order, np.cumsum(new, axis=1))
        return rank
    a, b = F[:, :, None, :], F[:, None, :, :]
    dom = np.all(a <= b, axis=3) & np.any(a < b, axis=3)  # (r, N, N): i dominates j
    dominated_by = dom.sum(axis=1)
    assigned = np.zeros((r, N), dtype=bool)
    rank = np.zeros((r, N), dtype=np.intp)
    k = 0
    while not assigned.all():
        front = (dominated_by == 0) & ~assigned
        rank[front] = k
        assigned |= front
        dominated_by = dominated_by - (dom & front[:, :, None]).sum(axis=1)
        k += 1
    return rank


def rank_and_crowding_stack(
    F: NDArray[np.float64],
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """survival.rank_and_crowding of every run at once: F (r, N, m) -> (rank (r, N),
    crowding (r, N)), the same numbers: per front and objective the points sorted by value
    (ties by index), the boundary points +inf, every interior point adding
    (next - previous) / (max - min) over the objectives in order; fronts of <= 2 points +inf."""
    r, N, m = F.shape
    rank = _fronts_stack(F)
    position = np.broadcast_to(np.arange(N), (r, N))
    distance = np.zeros((r, N))
    boundary = np.zeros((r, N), dtype=bool)
    for j in range(m):
        order = np.lexsort((position, F[..., j], rank), axis=-1)
        ranks = _take(rank, order)
        values = _take(F[..., j], order)
        first = np.ones((r, N), dtype=bool)
        first[:, 1:] = ranks[:, 1:] != ranks[:, :-1]
        last = np.ones((r, N), dtype=bool)
        last[:, :-1] = ranks[:, :-1] != ranks[:, 1:]
        start = np.maximum.accumulate(np.where(first, position, 0), axis=1)
        stop = np.minimum.accumulate(np.where(last, position, N)[:, ::-1], axis=1)[:, ::-1]
        span = _take(values, stop) - _take(values, start)
        interior = ~first & ~last & (span > 0)
        step = np.zeros((r, N))
        step[:, 1:-1] = values[:, 2:] - values[:, :-2]
        with np.errstate(divide="ignore", invalid="ignore"):
            term = np.where(interior, step / np.where(interior, span, 1.0), 0.0)
        contribution = np.empty((r, N))
        _put(contribution, order, term)
        distance = distance + contribution
        ends = np.empty((r, N), dtype=bool)
        _put(ends, order, first | last)
        boundary |= ends
    distance[boundary] = np.inf
    return rank, distance


def ranked_order_stack(
    F: NDArray[np.float64],
    ties: str,
    rngs: Sequence[np.random.Generator],
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.float64]]:
    """survival.ranked_order of every run: F (r, N, m) -> (order (r, N) best first, rank (r, N),
    crowding (r, N) indexed like F). ``ties="random"`` draws one ``rng.permutation(N)`` from each
    run's generator."""
    r, N, _ = F.shape
    if check_ties(ties) == "random":
        perm = np.stack([rng.permutation(N) for rng in rngs])
    else:
        perm = np.broadcast_to(np.arange(N), (r, N))
    rank_p, crowding_p = rank_and_crowding_stack(_take(F, perm))
    index = np.broadcast_to(np.arange(N), (r, N))
    best = np.lexsort((index, -crowding_p, rank_p), axis=-1)
    order = _take(perm, best)
    rank = np.empty((r, N), dtype=np.intp)
    crowding = np.empty((r, N))
    _put(rank, perm, rank_p)
    _put(crowding, perm, crowding_p)
    return order, rank, crowding


def tell_stack(
    stack: RunStack, config: NSGA2Config, X: NDArray[np.float64], F: NDArray[np.float64]
) -> RunStack:
    """The next stack given every run's minimised objectives F (r, n, n_obj) of X (r, n, n_var):
    per run :func:`fb_evolution.nsga2.tell` (the first tell ranks the initial population; later
    ones merge parents first and keep the best pop_size by rank, crowding and the tie rule).
    Uses (and advances) the stack's generators; the old stack must not be used again."""
    X = np.asarray(X, dtype=np.float64)
    F = np.asarray(F, dtype=np.float64)
    r = stack.runs
    if X.shape[0] != r or X.ndim != 3 or X.shape[2] != config.n_var:
        raise NSGA2Error(f"X must have shape ({r}, n, {config.n_var}), got {X.shape}")
    if F.shape != (r, X.shape[1], config.n_obj):
        raise NSGA2Error(f"F must have shape ({r}, {X.shape[1]}, {config.n_obj}), got {F.shape}")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(F))):
        raise NSGA2Error("X and F must be finite")
    if np.any(X < config.lower) or np.any(X > config.upper):
        raise NSGA2Error("X has genes outside the bounds [xl, xu]")
    if stack.F is None:
        if X.shape[1] != config.pop_size:
            raise NSGA2Error(
                f"the initial population has {config.pop_size} genomes, got {X.shape[1]}"
            )
        _, rank, crowding = ranked_order_stack(F, config.ties, stack.rngs)
        return RunStack(stack.generation + 1, X.copy(), F.copy(), rank, crowding, stack.rngs)
    merged_X = np.concatenate([stack.X, X], axis=1)
    merged_F = np.concatenate([stack.F, F], axis=1)
    order, rank, crowding = ranked_order_stack(merged_F, config.ties, stack.rngs)
    keep = order[:, : config.pop_size]
    return RunStack(
        stack.generation + 1,
        _take(merged_X, keep),
        _take(merged_F, keep),
        _take(rank, keep),
        _take(crowding, keep),
        stack.rngs,
    )
