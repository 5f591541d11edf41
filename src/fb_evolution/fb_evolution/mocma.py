"""MO-CMA-ES (Voss, Hansen & Igel 2010) as an ask/tell strategy whose state is a value, on DEAP.

The paper suggests (its ref. [17]) that MO-CMA-ES may suit the evolution of multi-objective
neuro-controllers better than NSGA-II. The algorithm is DEAP's ``cma.StrategyMultiObjective``
(pinned in requirements.lock), not ours; this module only makes it look like
:mod:`fb_evolution.nsga2`: a run is an :class:`MOCMAState` moved on by pure ``ask`` and ``tell``,
seeded from an explicit generator, checkpointed and resumed bit-identically.

Conventions (as nsga2): every objective is MINIMISED; ``generation`` counts ``tell`` calls; a
run of G generations evaluates ``pop_size * G`` genomes (mu = lambda = pop_size: the initial
population, then pop_size offspring per generation, one per parent: the same budget as an
NSGA-II run of the same size).

Decisions that are ours (DEAP leaves them to the caller):

* Initial population: uniform in the gene bounds, one ``rng.random((pop_size, n_var))``, as
  nsga2's; initial step size ``sigma`` (default 0.3 of the mean gene range: the DEAP example's
  choice of a few tenths of the box).
* Bounds: CMA-ES samples unbounded. A genome is evaluated at its closest point in the bounds
  (clipped) and every objective is penalised by ``penalty * ||x - clip(x)||^2`` (DEAP's
  ``ClosestValidPenalty`` idea); the reported population is clipped.
* Randomness: DEAP draws from numpy's legacy global generator. Each ``ask`` seeds it from the
  run's own generator (one ``rng.integers(2**32)``) and restores the global state afterwards,
  so runs neither read nor disturb anyone else's random numbers.
"""

from __future__ import annotations

import dataclasses
import pickle
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from deap import base, cma
from numpy.typing import ArrayLike, NDArray

from fb_evolution.nsga2 import _generator, _make_rng

__all__ = ["MOCMAConfig", "MOCMAState", "ask", "initialize", "tell"]


class _Fitness(base.Fitness):  # type: ignore[misc]  # DEAP has no type information
    """DEAP fitness of minimised objectives (weights -1 each, set per number of objectives)."""

    weights = (-1.0, -1.0)


class _Individual(list[float]):
    """A DEAP individual: a genome (list of floats) with a fitness."""

    objectives: tuple[float, ...]  # the objectives as evaluated, set by tell

    def __init__(self, genes: ArrayLike) -> None:
        super().__init__(float(g) for g in np.asarray(genes, dtype=np.float64))
        self.fitness = _Fitness()


@dataclass(frozen=True)
class MOCMAConfig:
    """What an MO-CMA-ES run is. xl, xu: gene bounds (n_var each); n_obj: 2 (the EMO
    objectives); sigma: initial step size as a share of the mean gene range; penalty: weight
    of the squared distance outside the bounds added to every objective."""

    pop_size: int
    xl: tuple[float, ...]
    xu: tuple[float, ...]
    n_obj: int = 2
    sigma: float = 0.3
    penalty: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "xl", tuple(float(v) for v in self.xl))
        object.__setattr__(self, "xu", tuple(float(v) for v in self.xu))
        if int(self.pop_size) != self.pop_size or self.pop_size < 2:
            raise ValueError(f"pop_size must be an integer >= 2, got {self.pop_size!r}")
        if len(self.xl) == 0 or len(self.xl) != len(self.xu):
            raise ValueError("xl and xu must be non-empty and of equal length")
        if self.n_obj != 2:
            raise ValueError(
                f"MO-CMA-ES here evolves the two EMO objectives, got n_obj {self.n_obj}"
            )
        if not self.sigma > 0 or not self.penalty >= 0:
            raise ValueError("sigma must be > 0 and penalty >= 0")

    @property
    def lower(self) -> NDArray[np.float64]:
        return np.asarray(self.xl)

    @property
    def upper(self) -> NDArray[np.float64]:
        return np.asarray(self.xu)


@dataclass(frozen=True, eq=False)
class MOCMAState:
    """One moment of a run.

    generation: tells so far; X: (pop_size, n_var) the parents (clipped to the bounds; before
    the first tell, the initial population); F: (pop_size, 2) their minimised objectives as
    evaluated (at the clipped genome, without the penalty selection saw), or None before the
    first tell; strategy: DEAP's strategy, pickled (None before
    the first tell); asked: the genomes of the last ask, unclipped (pickled with the strategy's
    parent tags), or None; rng_state: the run generator's bit-generator state.
    """

    generation: int
    X: NDArray[np.float64]
    F: NDArray[np.float64] | None
    strategy: bytes | None
    asked: bytes | None
    rng_state: Mapping[str, Any]


def initialize(
    config: MOCMAConfig, rng_or_seed: int | np.random.Generator | np.random.SeedSequence | None
) -> MOCMAState:
    """A new run: pop_size genomes uniform in the bounds (one ``rng.random((n, n_var))``)."""
    rng = _make_rng(rng_or_seed)
    span = config.upper - config.lower
    X = config.lower + rng.random((config.pop_size, len(config.xl))) * span
    return MOCMAState(
        0, np.clip(X, config.lower, config.upper), None, None, None, rng.bit_generator.state
    )


def _penalised(config: MOCMAConfig, raw: NDArray[np.float64], F: ArrayLike) -> NDArray[np.float64]:
    outside = raw - np.clip(raw, config.lower, config.upper)
    penalised: NDArray[np.float64] = (
        np.asarray(F, dtype=np.float64) + config.penalty * (outside**2).sum(axis=1)[:, None]
    )
    return penalised


def ask(state: MOCMAState, config: MOCMAConfig) -> tuple[NDArray[np.float64], MOCMAState]:
    """Genomes to evaluate (clipped to the bounds) and the state to tell their objectives to.
    Before the first tell: the initial population. ``ask`` on the same state gives the same
    genomes."""
    if state.strategy is None:
        return np.array(state.X), state
    rng = _generator(state.rng_state)
    strategy = pickle.loads(state.strategy)
    # DEAP samples from numpy's legacy global generator: seed it from the run's, then restore
    saved = np.random.get_state()  # noqa: NPY002
    try:
        np.random.seed(int(rng.integers(2**32)))  # noqa: NPY002
        offspring = strategy.generate(_Individual)
    finally:
        np.random.set_state(saved)  # noqa: NPY002
    raw = np.array([list(ind) for ind in offspring], dtype=np.float64)
    asked = pickle.dumps((strategy, offspring))
    return (
        np.clip(raw, config.lower, config.upper),
        dataclasses.replace(state, asked=asked, rng_state=rng.bit_generator.state),
    )


def tell(state: MOCMAState, config: MOCMAConfig, X: ArrayLike, F: ArrayLike) -> MOCMAState:
    """The next state, given the minimised objectives F (n, 2) of the genomes ``ask`` gave."""
    objectives = np.asarray(F, dtype=np.float64)
    genomes = np.asarray(X, dtype=np.float64)
    if objectives.shape != (genomes.shape[0], 2) or not np.all(np.isfinite(objectives)):
        raise ValueError(
            f"F must be finite of shape ({genomes.shape[0]}, 2), got {objectives.shape}"
        )
    if state.strategy is None:
        parents = [_Individual(x) for x in genomes]
        for ind, f in zip(parents, objectives, strict=True):
            ind.fitness.values = tuple(float(v) for v in f)
            ind.objectives = tuple(float(v) for v in f)
        strategy = cma.StrategyMultiObjective(
            parents,
            sigma=config.sigma * float(np.mean(config.upper - config.lower)),
            mu=config.pop_size,
            lambda_=config.pop_size,
        )
    else:
        if state.asked is None:
            raise ValueError("tell without an ask: no offspring to tell")
        strategy, offspring = pickle.loads(state.asked)
        raw = np.array([list(ind) for ind in offspring], dtype=np.float64)
        if not np.array_equal(np.clip(raw, config.lower, config.upper), genomes):
            raise ValueError("X is not the population the last ask gave")
        penalised = _penalised(config, raw, objectives)
        for ind, f, g in zip(offspring, penalised, objectives, strict=True):
            ind.fitness.values = tuple(float(v) for v in f)
            ind.objectives = tuple(float(v) for v in g)
        strategy.update(offspring)
    parents_raw = np.array([list(ind) for ind in strategy.parents], dtype=np.float64)
    parents_F = np.array([ind.objectives for ind in strategy.parents], dtype=np.float64)
    return MOCMAState(
        state.generation + 1,
        np.clip(parents_raw, config.lower, config.upper),
        parents_F,
        pickle.dumps(strategy),
        None,
        state.rng_state,
    )
