"""Family ancestors: the genomes that seed every target task, chosen from the source-stage runs.

docs/DESIGN.md's definitions (paper section IV-C), over the final populations of the source runs:

* EMO ancestors, the paper's rule (``k=None``, config ``source.ancestors: nondominated``): the
  union of the runs' final fronts (rank 0 of each run's final population), non-dominated sorting
  of that union, and its whole non-dominated set ("the union is then sorted to obtain the
  non-dominated set from all the runs. In the current study the later set contained 86
  individuals"), best first by crowding within that set.
* EMO ancestors, a fixed size k (today's 86, a variant the paper does not describe): the union
  of the fronts sorted as above, the k best by rank then crowding distance. If the
  union of the fronts holds fewer than k genomes, all of them are taken and the rest is filled
  with the best of the other genomes of the final populations (again by rank then crowding,
  sorted among themselves). The paper's union held exactly 86, so it never needed a rule.
* ESO ancestors: the k best by the one objective (F2) of the union of the final populations,
  k the EMO set's size (under the paper's rule, the size of the non-dominated set); equal
  objective values keep the order of the runs and of the populations.

Decision on duplicates: "union" is read as a set. Exact duplicate genomes (rows of X equal bit
for bit) occur often in converged runs (a child that SBX leaves unchanged, as for twin parents,
and that escapes mutation, which happens with probability (54/55)^55 = 0.37); the simulator has
no noise, so a copy adds nothing but weight. With ``unique=True`` (the default) each genome is
counted once, at its first occurrence; only if fewer than k distinct genomes exist are the
copies used to fill up, in the same order. ``unique=False`` keeps every copy.

Objectives are in the NSGA-II convention: MINIMISED (the source stage's F1, F2 negated), as
stored in :class:`~fb_evolution.nsga2.NSGA2State`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fb_evolution.survival import non_dominated_rank, rank_and_crowding

__all__ = ["N_ANCESTORS", "UnionFronts", "emo_ancestors", "eso_ancestors", "union_fronts"]

N_ANCESTORS = 86
"""The paper's ancestor-set size (its EMO union's non-dominated set held 86 genomes)."""


def _stack(
    X_runs: Sequence[ArrayLike], F_runs: Sequence[ArrayLike]
) -> tuple[list[NDArray[np.float64]], list[NDArray[np.float64]]]:
    if len(X_runs) == 0 or len(X_runs) != len(F_runs):
        raise ValueError(
            f"need one F per X and at least one run ({len(X_runs)} X, {len(F_runs)} F)"
        )
    xs: list[NDArray[np.float64]] = []
    fs: list[NDArray[np.float64]] = []
    for i, (X, F) in enumerate(zip(X_runs, F_runs, strict=True)):
        x = np.asarray(X, dtype=np.float64)
        f = np.asarray(F, dtype=np.float64)
        if f.ndim == 1:
            f = f[:, None]
        if x.ndim != 2 or f.ndim != 2 or x.shape[0] != f.shape[0]:
            raise ValueError(f"run {i}: X {x.shape} and F {f.shape} must be (n, n_var), (n, m)")
        if xs and (x.shape[1] != xs[0].shape[1] or f.shape[1] != fs[0].shape[1]):
            raise ValueError(f"run {i}: genome length or objective count differs from run 0")
        xs.append(x)
        fs.append(f)
    return xs, fs


def _first_occurrence(X: NDArray[np.float64]) -> NDArray[np.bool_]:
    """True for the first copy of every distinct row of X (n, n_var) -> (n,)."""
    _, first = np.unique(X, axis=0, return_index=True)
    mask = np.zeros(X.shape[0], dtype=bool)
    mask[first] = True
    return mask


def _rank_crowding_order(F: NDArray[np.float64]) -> NDArray[np.intp]:
    """Indices of F (n, m) best first by rank, then crowding (larger first), then index."""
    if F.shape[0] == 0:
        return np.empty(0, dtype=np.intp)
    rank, crowding = rank_and_crowding(F)
    return np.lexsort((np.arange(F.shape[0]), -crowding, rank))


def _ordered_by_tiers(
    F: NDArray[np.float64], tiers: Sequence[NDArray[np.bool_]], order: str
) -> NDArray[np.intp]:
    """All of tier 0 first, then tier 1, ...; within a tier by rank-crowding or by value."""
    chosen: list[NDArray[np.intp]] = []
    for tier in tiers:
        idx = np.flatnonzero(tier)
        if order == "rank":
            chosen.append(idx[_rank_crowding_order(F[idx])])
        else:
            chosen.append(idx[np.argsort(F[idx, 0], kind="stable")])
    return np.concatenate(chosen) if chosen else np.empty(0, dtype=np.intp)


@dataclass(frozen=True)
class UnionFronts:
    """The sizes behind an EMO ancestor set: the union of the runs' final fronts (distinct
    genomes), and how many of them are non-dominated in that union."""

    union: int
    nondominated: int


def union_fronts(X_runs: Sequence[ArrayLike], F_runs: Sequence[ArrayLike]) -> UnionFronts:
    """Sizes of the union of the runs' final fronts and of its non-dominated set (distinct
    genomes). X_runs: per run (n_i, n_var); F_runs: per run (n_i, m) minimised objectives."""
    xs, fs = _stack(X_runs, F_runs)
    in_front = np.concatenate([non_dominated_rank(f) == 0 for f in fs])
    X = np.vstack(xs)[in_front]
    F = np.vstack(fs)[in_front]
    distinct = _first_occurrence(X)
    return UnionFronts(int(distinct.sum()), int((non_dominated_rank(F[distinct]) == 0).sum()))


def emo_ancestors(
    X_runs: Sequence[ArrayLike],
    F_runs: Sequence[ArrayLike],
    k: int | None = N_ANCESTORS,
    unique: bool = True,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """EMO family ancestors from the final populations of the EMO source runs.

    X_runs: per run (n_i, n_var) final genomes; F_runs: per run (n_i, m) minimised objectives.
    -> (X (k, n_var), F (k, m)), best first. ``k=None``: the paper's rule, the whole
    non-dominated set of the union of the run fronts (distinct genomes with ``unique``), by
    crowding. An integer k, in this order of preference (see the module docstring):
    distinct members of the union of the run fronts by rank then crowding within that union;
    then distinct other genomes by rank then crowding among themselves; then (only with
    ``unique``) the duplicate copies in the same two tiers. Raises ValueError if the runs hold
    fewer than k genomes in all.
    """
    if k is None:
        xs, fs = _stack(X_runs, F_runs)
        in_front = np.concatenate([non_dominated_rank(f) == 0 for f in fs])
        X = np.vstack(xs)[in_front]
        F = np.vstack(fs)[in_front]
        keep = _first_occurrence(X) if unique else np.ones(X.shape[0], dtype=bool)
        idx = np.flatnonzero(keep)
        order = idx[_rank_crowding_order(F[idx])]
        order = order[non_dominated_rank(F[order]) == 0]
        return X[order], F[order]
    xs, fs = _stack(X_runs, F_runs)
    in_front = np.concatenate([non_dominated_rank(f) == 0 for f in fs])
    X = np.vstack(xs)
    F = np.vstack(fs)
    if X.shape[0] < k:
        raise ValueError(f"the runs hold {X.shape[0]} genomes, fewer than k = {k}")
    # Fronts are preferred to the rest, so a genome's first copy is looked for among the
    # front members first: a genome in one run's front and in another run's back stays a front
    # member.
    tier_order = np.concatenate([np.flatnonzero(in_front), np.flatnonzero(~in_front)])
    first = np.zeros(X.shape[0], dtype=bool)
    first[tier_order[_first_occurrence(X[tier_order])]] = True
    if not unique:
        first[:] = True
    tiers = [in_front & first, ~in_front & first, in_front & ~first, ~in_front & ~first]
    order = _ordered_by_tiers(F, tiers, "rank")[:k]
    return X[order], F[order]


def eso_ancestors(
    X_runs: Sequence[ArrayLike],
    F_runs: Sequence[ArrayLike],
    k: int = N_ANCESTORS,
    unique: bool = True,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """ESO family ancestors: the k best by the single minimised objective of all final genomes.

    X_runs: per run (n_i, n_var); F_runs: per run (n_i,) or (n_i, 1) minimised objective (-F2).
    -> (X (k, n_var), F (k, 1)), best first; equal values keep run and population order. With
    ``unique``, distinct genomes come first and copies only fill up. Raises ValueError if the
    runs hold fewer than k genomes in all.
    """
    xs, fs = _stack(X_runs, F_runs)
    if fs[0].shape[1] != 1:
        raise ValueError(f"ESO runs have one objective, got {fs[0].shape[1]}")
    X = np.vstack(xs)
    F = np.vstack(fs)
    if X.shape[0] < k:
        raise ValueError(f"the runs hold {X.shape[0]} genomes, fewer than k = {k}")
    # Sort first, so the copy kept of a genome is its best-placed one (copies have equal F).
    by_value = np.argsort(F[:, 0], kind="stable")
    first = np.ones(X.shape[0], dtype=bool)
    if unique:
        first = np.zeros(X.shape[0], dtype=bool)
        first[by_value[_first_occurrence(X[by_value])]] = True
    order = _ordered_by_tiers(F, [first, ~first], "value")[:k]
    return X[order], F[order]
