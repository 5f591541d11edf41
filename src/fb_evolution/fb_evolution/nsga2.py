"""NSGA-II (Deb et al. 2002) as an ask/tell strategy whose state is a value.

The whole run lives in an :class:`NSGA2State`: the population, its objectives, ranks and
crowding distances, the generation count and the random generator's state. ``ask`` and
``tell`` are pure functions that return new states, so a run can be driven from a node, a test
or a notebook, checkpointed after any call with :meth:`NSGA2State.to_dict` (plain JSON) and
resumed with :meth:`NSGA2State.from_dict` to exactly the result of an uninterrupted run.

Conventions:

* Every objective is MINIMISED. Objectives to be maximised (the paper's F1 and F2) are negated
  by the caller before ``tell``, and negated back when reported.
* One objective is the same algorithm (the paper's ESO runs: "NSGA-II with one objective").
* ``generation`` counts ``tell`` calls: 0 before the initial population is evaluated, 1 after,
  and a run of G generations is G tells (the initial population is generation 1, as pymoo's
  ``n_gen`` and Deb's C code count), i.e. ``pop_size * G`` evaluations.
* Offspring: ``pop_size`` per generation, made by binary tournament on (rank or dominance, then
  crowding: the config's ``tournament`` rule, :mod:`fb_evolution.survival`), SBX on consecutive
  winners, then polynomial mutation (see :func:`make_offspring` for the draw order).
* Survival: parents + offspring, best ``pop_size`` by rank then crowding (each front's crowding
  computed over the whole front); the survivors keep the rank and crowding of that merged
  computation (as in Deb's code), and are stored best first. Ties follow the config's tie rule
  (``ties``, :mod:`fb_evolution.survival`): ``"random"`` (the default, as pymoo and Deb's code)
  or ``"parents"`` (on ties the members already in the population are kept).
* Draw order of a run's generator: ``ask`` draws the offspring's operators
  (:func:`make_offspring`); ``tell`` draws nothing under ``"parents"``, and one permutation of
  the points it ranks under ``"random"`` (pop_size at the first tell, 2 pop_size afterwards).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fb_evolution.operators import ETA_C, ETA_M, P_SWAP, P_VAR, polynomial_mutation, sbx
from fb_evolution.survival import (
    TIE_RULES,
    TOURNAMENT_RULES,
    binary_tournament,
    ranked_order,
    survivors,
)

__all__ = [
    "STATE_FORMAT",
    "NSGA2Config",
    "NSGA2Error",
    "NSGA2State",
    "ask",
    "initialize",
    "make_offspring",
    "minimize",
    "non_dominated",
    "tell",
]

STATE_FORMAT = "fb_evolution.nsga2.state/1"
"""Tag written into :meth:`NSGA2State.to_dict` so a checkpoint names what it is."""


class NSGA2Error(ValueError):
    """A configuration, state or ask/tell argument that NSGA-II cannot use."""


def _probability(name: str, value: float) -> None:
    if not 0.0 <= value <= 1.0:
        raise NSGA2Error(f"{name} must be in [0, 1], got {value}")


@dataclass(frozen=True)
class NSGA2Config:
    """What an NSGA-II run is: population size, gene bounds, objectives, operator settings.

    xl, xu: gene bounds, one per variable (n_var = len(xl)); stored as tuples of floats.
    n_obj: number of objectives (1 for the ESO runs), all minimised.
    eta_c, eta_m: SBX and polynomial-mutation distribution indices (defaults 15 and 20).
    p_crossover: probability that a pair of parents crosses (1, the paper's crossover rate).
    p_mutation: per-gene mutation probability; None means 1 / n_var (the paper's 1/55).
    p_var, p_swap: per-variable SBX probability and child exchange probability (0.5 each, as in
    Deb's code and pymoo).
    ties: survival's tie rule, ``"random"`` (default) or ``"parents"`` (see
    :mod:`fb_evolution.survival`).
    tournament: what a mating tournament compares before crowding, ``"rank"`` (default, the
    NSGA-II paper's crowded comparison) or ``"dominance"`` (Deb's C code, pymoo); the same rule
    when n_obj == 1 (see :mod:`fb_evolution.survival`).
    """

    pop_size: int
    xl: tuple[float, ...]
    xu: tuple[float, ...]
    n_obj: int
    eta_c: float = ETA_C
    eta_m: float = ETA_M
    p_crossover: float = 1.0
    p_mutation: float | None = None
    p_var: float = P_VAR
    p_swap: float = P_SWAP
    ties: str = "random"
    tournament: str = "rank"

    def __post_init__(self) -> None:
        if self.ties not in TIE_RULES:
            raise NSGA2Error(f"ties must be one of {', '.join(TIE_RULES)}, got {self.ties!r}")
        if self.tournament not in TOURNAMENT_RULES:
            raise NSGA2Error(
                f"tournament must be one of {', '.join(TOURNAMENT_RULES)}, got {self.tournament!r}"
            )
        xl = tuple(float(v) for v in np.atleast_1d(np.asarray(self.xl, dtype=np.float64)))
        xu = tuple(float(v) for v in np.atleast_1d(np.asarray(self.xu, dtype=np.float64)))
        object.__setattr__(self, "xl", xl)
        object.__setattr__(self, "xu", xu)
        if isinstance(self.pop_size, bool) or int(self.pop_size) != self.pop_size:
            raise NSGA2Error(f"pop_size must be an integer, got {self.pop_size!r}")
        object.__setattr__(self, "pop_size", int(self.pop_size))
        if self.pop_size < 2:
            raise NSGA2Error(f"pop_size must be >= 2, got {self.pop_size}")
        if len(xl) == 0 or len(xl) != len(xu):
            raise NSGA2Error(
                f"xl and xu must be non-empty and of equal length ({len(xl)}, {len(xu)})"
            )
        if not all(np.isfinite(xl + xu)):
            raise NSGA2Error("gene bounds must be finite")
        if any(lo > hi for lo, hi in zip(xl, xu, strict=True)):
            raise NSGA2Error("every lower bound xl must be <= its upper bound xu")
        if int(self.n_obj) != self.n_obj or self.n_obj < 1:
            raise NSGA2Error(f"n_obj must be an integer >= 1, got {self.n_obj!r}")
        object.__setattr__(self, "n_obj", int(self.n_obj))
        for name in ("eta_c", "eta_m"):
            value = float(getattr(self, name))
            if not np.isfinite(value) or value < 0.0:
                raise NSGA2Error(f"{name} must be a finite number >= 0, got {value}")
            object.__setattr__(self, name, value)
        _probability("p_crossover", self.p_crossover)
        _probability("p_var", self.p_var)
        _probability("p_swap", self.p_swap)
        if self.p_mutation is not None:
            _probability("p_mutation", self.p_mutation)

    @property
    def n_var(self) -> int:
        """Number of genes."""
        return len(self.xl)

    @property
    def lower(self) -> NDArray[np.float64]:
        """Lower gene bounds as an array (n_var,)."""
        return np.asarray(self.xl, dtype=np.float64)

    @property
    def upper(self) -> NDArray[np.float64]:
        """Upper gene bounds as an array (n_var,)."""
        return np.asarray(self.xu, dtype=np.float64)

    @property
    def mutation_rate(self) -> float:
        """The per-gene mutation probability in use (1 / n_var unless set)."""
        return 1.0 / self.n_var if self.p_mutation is None else float(self.p_mutation)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-serialisable form (lists for the bounds)."""
        out = dataclasses.asdict(self)
        out["xl"] = list(self.xl)
        out["xu"] = list(self.xu)
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> NSGA2Config:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - names
        if unknown:
            raise NSGA2Error(f"unknown NSGA2Config fields: {sorted(unknown)}")
        return cls(**dict(data))


def _readonly(a: ArrayLike | None, dtype: type) -> NDArray[Any] | None:
    if a is None:
        return None
    arr: NDArray[Any] = np.array(a, dtype=dtype, copy=True)
    arr.flags.writeable = False
    return arr


def _encode_state(value: Any) -> Any:
    """A bit generator's state as plain Python: arrays become {"__ndarray__": [...], "dtype"}."""
    if isinstance(value, np.ndarray):
        return {"__ndarray__": value.tolist(), "dtype": str(value.dtype)}
    if isinstance(value, Mapping):
        return {str(k): _encode_state(v) for k, v in value.items()}
    if isinstance(value, np.integer):
        return int(value)
    return value


def _decode_state(value: Any) -> Any:
    if isinstance(value, Mapping):
        if "__ndarray__" in value:
            return np.asarray(value["__ndarray__"], dtype=value["dtype"])
        return {k: _decode_state(v) for k, v in value.items()}
    return value


def _generator(rng_state: Mapping[str, Any]) -> np.random.Generator:
    """A fresh Generator positioned at a (plain or encoded) bit-generator state."""
    name = rng_state.get("bit_generator")
    bit_generator_cls = getattr(np.random, str(name), None)
    if (
        bit_generator_cls is None
        or not isinstance(bit_generator_cls, type)
        or not issubclass(bit_generator_cls, np.random.BitGenerator)
    ):
        raise NSGA2Error(f"unknown bit generator {name!r} in the state")
    bit_generator = bit_generator_cls()
    try:
        bit_generator.state = _decode_state(rng_state)
    except (TypeError, ValueError, KeyError) as exc:
        raise NSGA2Error(f"invalid {name} state: {exc}") from exc
    return np.random.Generator(bit_generator)


@dataclass(frozen=True, eq=False)
class NSGA2State:
    """One moment of a run. Arrays are read-only copies; use the functions to move on.

    generation: number of ``tell`` calls so far (see the module docstring).
    X: (pop_size, n_var) the population (before the first tell: the initial population).
    F: (pop_size, n_obj) minimised objectives of X, or None before the first tell.
    rank, crowding: (pop_size,) non-domination rank and crowding distance, or None.
    rng_state: the numpy bit generator's ``state`` dict (PCG64 by default) as plain Python: any
    numpy array in it (MT19937, Philox, SFC64 states) stored as {"__ndarray__": list, "dtype"}.
    """

    generation: int
    X: NDArray[np.float64]
    F: NDArray[np.float64] | None
    rank: NDArray[np.intp] | None
    crowding: NDArray[np.float64] | None
    rng_state: Mapping[str, Any]

    def __post_init__(self) -> None:
        object.__setattr__(self, "X", _readonly(self.X, np.float64))
        object.__setattr__(self, "F", _readonly(self.F, np.float64))
        object.__setattr__(self, "rank", _readonly(self.rank, np.intp))
        object.__setattr__(self, "crowding", _readonly(self.crowding, np.float64))
        object.__setattr__(self, "rng_state", _encode_state(self.rng_state))

    @property
    def evaluated(self) -> bool:
        """Whether the population has objectives (at least one tell done)."""
        return self.F is not None

    def to_dict(self) -> dict[str, Any]:
        """Strict-JSON form (``json.dumps(..., allow_nan=False)`` works) that round-trips exactly.

        Arrays become nested lists of Python floats/ints (JSON keeps every float64 bit through
        Python's shortest-repr floats); an infinite crowding distance is written as ``null``; the
        bit generator's state keeps its (128-bit for PCG64) Python ints, which Python's json
        reads back exactly.
        """
        crowding = None
        if self.crowding is not None:
            crowding = [None if np.isinf(c) else float(c) for c in self.crowding.tolist()]
        return {
            "format": STATE_FORMAT,
            "generation": int(self.generation),
            "X": self.X.tolist(),
            "F": None if self.F is None else self.F.tolist(),
            "rank": None if self.rank is None else self.rank.tolist(),
            "crowding": crowding,
            "rng_state": _encode_state(self.rng_state),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> NSGA2State:
        """Inverse of :meth:`to_dict` (also accepts numpy arrays in place of lists)."""
        if data.get("format") != STATE_FORMAT:
            raise NSGA2Error(
                f"not an NSGA-II state: format {data.get('format')!r}, expected {STATE_FORMAT!r}"
            )
        X = np.asarray(data["X"], dtype=np.float64)
        F = None if data["F"] is None else np.asarray(data["F"], dtype=np.float64)
        rank = None if data["rank"] is None else np.asarray(data["rank"], dtype=np.intp)
        crowding = None
        if data["crowding"] is not None:
            crowding = np.array(
                [np.inf if c is None else float(c) for c in data["crowding"]], dtype=np.float64
            )
        n = X.shape[0] if X.ndim == 2 else -1
        if (
            n < 0
            or (F is not None and (F.ndim != 2 or F.shape[0] != n))
            or any(a is not None and a.shape != (n,) for a in (rank, crowding))
            or (F is None) != (rank is None)
            or (F is None) != (crowding is None)
        ):
            raise NSGA2Error("state arrays X, F, rank and crowding have inconsistent shapes")
        _generator(data["rng_state"])  # validate now, not at the next ask
        return cls(int(data["generation"]), X, F, rank, crowding, data["rng_state"])


def _make_rng(
    rng_or_seed: int | np.random.Generator | np.random.SeedSequence | None,
) -> np.random.Generator:
    if isinstance(rng_or_seed, np.random.Generator):
        # Copy, so the state is a value: the caller's generator is neither used nor advanced.
        return _generator(rng_or_seed.bit_generator.state)
    return np.random.default_rng(rng_or_seed)


def _check_population(X: ArrayLike, config: NSGA2Config, name: str) -> NDArray[np.float64]:
    arr = np.asarray(X, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != config.n_var:
        raise NSGA2Error(f"{name} must have shape (n, {config.n_var}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NSGA2Error(f"{name} must be finite")
    if np.any(arr < config.lower) or np.any(arr > config.upper):
        raise NSGA2Error(f"{name} has genes outside the bounds [xl, xu]")
    return arr


def initialize(
    config: NSGA2Config,
    rng_or_seed: int | np.random.Generator | np.random.SeedSequence | None,
    X0: ArrayLike | None = None,
) -> NSGA2State:
    """The state of a new run (generation 0, not yet evaluated).

    rng_or_seed: a seed (int or SeedSequence; ``numpy.random.default_rng`` builds a PCG64) or a
    Generator, whose state is copied (the caller's generator is not advanced).
    X0: optional seed genomes (k, n_var), k <= pop_size, within the bounds (the ancestors of a
    target stage); the remaining pop_size - k genomes are uniform random in the bounds, drawn
    as one ``rng.random((pop_size - k, n_var))``.
    """
    rng = _make_rng(rng_or_seed)
    if X0 is None:
        seeds = np.empty((0, config.n_var))
    else:
        seeds = _check_population(X0, config, "X0")
        if seeds.shape[0] > config.pop_size:
            raise NSGA2Error(
                f"X0 has {seeds.shape[0]} genomes, more than pop_size {config.pop_size}"
            )
    n_random = config.pop_size - seeds.shape[0]
    if n_random > 0:
        span = config.upper - config.lower
        randoms = config.lower + rng.random((n_random, config.n_var)) * span
        X = np.vstack([seeds, np.clip(randoms, config.lower, config.upper)])
    else:
        X = seeds
    return NSGA2State(0, X, None, None, None, rng.bit_generator.state)


def make_offspring(
    X: ArrayLike,
    rank: ArrayLike,
    crowding: ArrayLike,
    config: NSGA2Config,
    rng: np.random.Generator,
    F: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """pop_size children of a ranked population. X: (n, n_var), rank, crowding: (n,); F: (n,
    n_obj) minimised objectives, needed under ``config.tournament == "dominance"``.

    -> (pop_size, n_var). With P = ceil(pop_size / 2) pairs: 2P binary-tournament winners
    (:func:`~fb_evolution.survival.binary_tournament`), winners 2i and 2i+1 are crossed by SBX
    (:func:`~fb_evolution.operators.sbx`), the children are interleaved (a_0, b_0, a_1, b_1, ...),
    cut to pop_size and mutated (:func:`~fb_evolution.operators.polynomial_mutation`). The draws
    come from ``rng`` in exactly that order.
    """
    pop = np.asarray(X, dtype=np.float64)
    n_children = config.pop_size
    n_pairs = -(-n_children // 2)
    if config.tournament == "dominance" and F is None:
        raise NSGA2Error('the "dominance" tournament needs the objectives F')
    by_dominance = F if config.tournament == "dominance" else None
    winners = binary_tournament(rank, crowding, 2 * n_pairs, rng, by_dominance)
    child_a, child_b = sbx(
        pop[winners[0::2]],
        pop[winners[1::2]],
        config.lower,
        config.upper,
        config.eta_c,
        rng,
        p_crossover=config.p_crossover,
        p_var=config.p_var,
        p_swap=config.p_swap,
    )
    children = np.empty((2 * n_pairs, config.n_var))
    children[0::2] = child_a
    children[1::2] = child_b
    return polynomial_mutation(
        children[:n_children],
        config.lower,
        config.upper,
        config.eta_m,
        rng,
        p_gene=config.mutation_rate,
    )


def ask(state: NSGA2State, config: NSGA2Config) -> tuple[NDArray[np.float64], NSGA2State]:
    """Genomes to evaluate next, and the state to ``tell`` their objectives to.

    -> (X (n, n_var), state'). Before the first tell: the initial population and the same state.
    Afterwards: pop_size offspring of the current population (:func:`make_offspring`) and the
    state with the generator advanced. ``ask`` on the same state always gives the same genomes.
    """
    if state.F is None:
        return np.array(state.X), state
    # F, rank and crowding are None together (tell sets them together, from_dict checks it).
    assert state.rank is not None and state.crowding is not None
    rng = _generator(state.rng_state)
    children = make_offspring(state.X, state.rank, state.crowding, config, rng, state.F)
    return children, dataclasses.replace(state, rng_state=rng.bit_generator.state)


def _check_objectives(F: ArrayLike, n: int, config: NSGA2Config) -> NDArray[np.float64]:
    arr = np.asarray(F, dtype=np.float64)
    if arr.ndim == 1 and config.n_obj == 1:
        arr = arr[:, None]
    if arr.shape != (n, config.n_obj):
        raise NSGA2Error(f"F must have shape ({n}, {config.n_obj}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NSGA2Error("F must be finite (no NaN or inf)")
    return arr


def tell(state: NSGA2State, config: NSGA2Config, X: ArrayLike, F: ArrayLike) -> NSGA2State:
    """The next state, given the minimised objectives F (n, n_obj) of the genomes X (n, n_var).

    Before the first tell, X is the initial population (n = pop_size) and becomes the population.
    Afterwards, parents and offspring are merged (parents first) and the best pop_size by rank
    then crowding survive (stored best first), ties by ``config.ties``. ``generation`` goes up
    by one. For one objective F may be (n,).
    """
    genomes = _check_population(X, config, "X")
    objectives = _check_objectives(F, genomes.shape[0], config)
    rng = _generator(state.rng_state)
    if state.F is None:
        if genomes.shape[0] != config.pop_size:
            raise NSGA2Error(
                f"the initial population has {config.pop_size} genomes, got {genomes.shape[0]}"
            )
        _, rank, crowding = ranked_order(objectives, config.ties, rng)
        return dataclasses.replace(
            state,
            generation=state.generation + 1,
            X=genomes,
            F=objectives,
            rank=rank,
            crowding=crowding,
            rng_state=rng.bit_generator.state,
        )
    merged_X = np.vstack([state.X, genomes])
    merged_F = np.vstack([state.F, objectives])
    order, rank, crowding = survivors(merged_F, config.pop_size, config.ties, rng)
    return dataclasses.replace(
        state,
        generation=state.generation + 1,
        X=merged_X[order],
        F=merged_F[order],
        rank=rank[order],
        crowding=crowding[order],
        rng_state=rng.bit_generator.state,
    )


def non_dominated(state: NSGA2State) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The current rank-0 genomes and objectives: (X (k, n_var), F (k, n_obj))."""
    if state.F is None or state.rank is None:
        raise NSGA2Error("the population has not been evaluated yet")
    front = state.rank == 0
    return np.array(state.X[front]), np.array(state.F[front])


def minimize(
    fun: Callable[[NDArray[np.float64]], ArrayLike],
    config: NSGA2Config,
    generations: int,
    seed: int | np.random.Generator | np.random.SeedSequence | None,
    X0: ArrayLike | None = None,
    callback: Callable[[NSGA2State], None] | None = None,
) -> NSGA2State:
    """Run ``generations`` ask/tell rounds (the first evaluates the initial population).

    fun: batch objective, X (n, n_var) -> F (n, n_obj) to minimise. callback(state) is called
    after every tell. -> the final state (pop_size * generations evaluations in total).
    """
    if generations < 1:
        raise NSGA2Error(f"generations must be >= 1, got {generations}")
    state = initialize(config, seed, X0)
    for _ in range(generations):
        X, state = ask(state, config)
        state = tell(state, config, X, fun(X))
        if callback is not None:
            callback(state)
    return state
