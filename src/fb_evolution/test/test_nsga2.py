"""NSGA-II ask/tell: determinism, checkpoint and resume, generation counting, ESO, validation."""

import dataclasses
import itertools
import json

import numpy as np
import pytest

from fb_evolution.nsga2 import (
    NSGA2Config,
    NSGA2Error,
    NSGA2State,
    ask,
    initialize,
    make_offspring,
    minimize,
    non_dominated,
    tell,
)
from fb_evolution.survival import ranked_order, select_best, survivors


def two_objectives(X):
    """A small bi-objective problem (Schaffer-like on the first gene, plus a distance term)."""
    g = 1.0 + np.sum(X[:, 1:] ** 2, axis=1)
    return np.column_stack([X[:, 0] ** 2 * g, (X[:, 0] - 2.0) ** 2 * g])


CONFIG = NSGA2Config(pop_size=14, xl=[-3.0] * 5, xu=[3.0] * 5, n_obj=2)


def same_state(a: NSGA2State, b: NSGA2State) -> bool:
    return (
        a.generation == b.generation
        and np.array_equal(a.X, b.X)
        and np.array_equal(a.F, b.F)
        and np.array_equal(a.rank, b.rank)
        and np.array_equal(a.crowding, b.crowding)
        and a.rng_state == b.rng_state
    )


def test_config_defaults_and_validation():
    c = NSGA2Config(56, [-1.0] * 55, [1.0] * 55, 2)
    assert (c.eta_c, c.eta_m, c.p_crossover, c.p_var, c.p_swap) == (15.0, 20.0, 1.0, 0.5, 0.5)
    assert c.n_var == 55 and c.mutation_rate == pytest.approx(1 / 55)
    assert NSGA2Config.from_dict(json.loads(json.dumps(c.to_dict()))) == c
    for bad in (
        dict(pop_size=1),
        dict(xl=[0.0], xu=[1.0, 2.0]),
        dict(xl=[2.0], xu=[1.0]),
        dict(n_obj=0),
        dict(eta_c=-1.0),
        dict(p_crossover=1.5),
        dict(p_mutation=-0.1),
        dict(xl=[np.inf], xu=[np.inf]),
    ):
        args = dict(pop_size=4, xl=[0.0], xu=[1.0], n_obj=1) | bad
        with pytest.raises(NSGA2Error):
            NSGA2Config(**args)
    with pytest.raises(NSGA2Error):
        NSGA2Config.from_dict({"pop_size": 4, "xl": [0], "xu": [1], "n_obj": 1, "etac": 3})


def test_initialize_random_and_seeded():
    s = initialize(CONFIG, 3)
    assert s.generation == 0 and s.F is None and s.X.shape == (14, 5)
    assert np.all(s.X >= -3) and np.all(s.X <= 3)
    X0 = np.zeros((4, 5))
    seeded = initialize(CONFIG, 3, X0)
    assert np.array_equal(seeded.X[:4], X0) and seeded.X.shape == (14, 5)
    full = initialize(CONFIG, 3, np.ones((14, 5)))
    assert np.array_equal(full.X, np.ones((14, 5)))
    with pytest.raises(NSGA2Error):
        initialize(CONFIG, 3, np.zeros((15, 5)))
    with pytest.raises(NSGA2Error):
        initialize(CONFIG, 3, np.full((2, 5), 4.0))  # outside the bounds
    # A Generator is copied, not advanced.
    g = np.random.default_rng(8)
    before = g.bit_generator.state
    a, b = initialize(CONFIG, g), initialize(CONFIG, g)
    assert g.bit_generator.state == before and np.array_equal(a.X, b.X)


def generator_at(rng_state) -> np.random.Generator:
    rng = np.random.default_rng()
    rng.bit_generator.state = rng_state
    return rng


@pytest.mark.parametrize("ties", ["parents", "random"])
def test_ask_tell_generation_zero_and_values(ties):
    config = NSGA2Config(pop_size=14, xl=[-3.0] * 5, xu=[3.0] * 5, n_obj=2, ties=ties)
    s0 = initialize(config, 1)
    X, s0b = ask(s0, config)
    assert s0b is s0 and np.array_equal(X, s0.X)
    s1 = tell(s0, config, X, two_objectives(X))
    assert s1.generation == 1 and s0.F is None  # the old state is untouched
    _, rank, crowding = ranked_order(two_objectives(X), ties, generator_at(s0.rng_state))
    assert np.array_equal(s1.rank, rank) and np.array_equal(s1.crowding, crowding)
    # tell draws nothing under parents, one permutation under random
    assert (s1.rng_state == s0.rng_state) == (ties == "parents")
    # State arrays are read-only.
    with pytest.raises(ValueError):
        s1.X[0, 0] = 1.0
    # ask is pure: same state, same offspring, same new rng state.
    Y1, t1 = ask(s1, config)
    Y2, t2 = ask(s1, config)
    assert np.array_equal(Y1, Y2) and t1.rng_state == t2.rng_state != s1.rng_state
    assert Y1.shape == (14, 5) and np.all(np.abs(Y1) <= 3.0)
    # tell: merged survival by rank then crowding, survivors best first.
    s2 = tell(t1, config, Y1, two_objectives(Y1))
    merged_X = np.vstack([s1.X, Y1])
    keep, _, _ = survivors(two_objectives(merged_X), 14, ties, generator_at(t1.rng_state))
    assert np.array_equal(s2.X, merged_X[keep]) and s2.generation == 2
    if ties == "parents":  # today's rule: survival is select_best, ties to the lower index
        assert np.array_equal(keep, select_best(two_objectives(merged_X), 14))


def test_make_offspring_draw_order():
    s1 = tell(
        initialize(CONFIG, 2),
        CONFIG,
        initialize(CONFIG, 2).X,
        two_objectives(initialize(CONFIG, 2).X),
    )
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = s1.rng_state
    Y, s = ask(s1, CONFIG)
    assert np.array_equal(Y, make_offspring(s1.X, s1.rank, s1.crowding, CONFIG, rng))
    assert rng.bit_generator.state == s.rng_state


def test_the_dominance_tournament_uses_the_objectives_and_the_same_draws():
    by_dominance = dataclasses.replace(CONFIG, tournament="dominance")
    s1 = tell(
        initialize(CONFIG, 2),
        CONFIG,
        initialize(CONFIG, 2).X,
        two_objectives(initialize(CONFIG, 2).X),
    )
    Y_rank, t_rank = ask(s1, CONFIG)
    Y_dom, t_dom = ask(s1, by_dominance)
    assert t_rank.rng_state == t_dom.rng_state  # the same draws, whatever the rule
    assert not np.array_equal(Y_rank, Y_dom)  # the rule decides other tournaments here
    rng = generator_at(s1.rng_state)
    assert np.array_equal(
        Y_dom, make_offspring(s1.X, s1.rank, s1.crowding, by_dominance, rng, s1.F)
    )
    with pytest.raises(NSGA2Error, match="needs the objectives"):
        make_offspring(s1.X, s1.rank, s1.crowding, by_dominance, generator_at(s1.rng_state))
    with pytest.raises(NSGA2Error, match="tournament must be one of rank, dominance"):
        dataclasses.replace(CONFIG, tournament="pareto")


def test_same_seed_same_run_different_seed_different_run():
    a = minimize(two_objectives, CONFIG, 15, seed=42)
    b = minimize(two_objectives, CONFIG, 15, seed=42)
    c = minimize(two_objectives, CONFIG, 15, seed=43)
    assert same_state(a, b)
    assert not np.array_equal(a.X, c.X)


@pytest.mark.parametrize("ties", ["random", "parents"])
@pytest.mark.parametrize("pop_size", [14, 15])  # odd sizes drop the last child
def test_checkpoint_resume_is_bit_identical(pop_size, ties):
    config = NSGA2Config(pop_size, [-3.0] * 5, [3.0] * 5, 2, p_crossover=0.9, ties=ties)
    uninterrupted = minimize(two_objectives, config, 20, seed=7)

    state = initialize(config, 7)
    for generation in range(20):
        X, state = ask(state, config)
        if generation in (5, 11):
            # Checkpoint between ask and tell: through strict JSON and back.
            text = json.dumps(state.to_dict(), allow_nan=False)
            state = NSGA2State.from_dict(json.loads(text))
        state = tell(state, config, X, two_objectives(X))
        if generation in (0, 8):
            text = json.dumps(state.to_dict(), allow_nan=False)
            state = NSGA2State.from_dict(json.loads(text))
    assert same_state(state, uninterrupted)
    assert np.isinf(state.crowding).any()  # the null <-> inf encoding was exercised


def test_generations_count_tells_and_evaluations():
    calls = []

    def counted(X):
        calls.append(X.shape[0])
        return two_objectives(X)

    seen = []
    s = minimize(counted, CONFIG, 6, seed=0, callback=lambda st: seen.append(st.generation))
    assert s.generation == 6 and calls == [14] * 6 and seen == [1, 2, 3, 4, 5, 6]
    X, F = non_dominated(s)
    assert X.shape[0] == F.shape[0] == int(np.sum(s.rank == 0)) > 0


def test_eso_one_objective_improves():
    config = NSGA2Config(20, [-5.0] * 10, [5.0] * 10, 1)

    def sphere(X):
        return np.sum((X - 1.0) ** 2, axis=1)  # (n,), accepted for one objective

    first = minimize(sphere, config, 1, seed=5)
    last = minimize(sphere, config, 80, seed=5)
    assert last.F.shape == (20, 1)
    assert last.F.min() < 0.05 * first.F.min()
    assert np.all(np.diff(last.F[:, 0]) >= 0)  # one objective: survivors sorted by value


def test_elitism_best_never_lost():
    best = []
    config = NSGA2Config(10, [-3.0] * 3, [3.0] * 3, 1)
    minimize(
        lambda X: two_objectives(X).sum(axis=1),
        config,
        25,
        seed=1,
        callback=lambda st: best.append(float(st.F.min())),
    )
    assert all(b2 <= b1 for b1, b2 in itertools.pairwise(best))
    assert best[-1] < best[0]


def test_tell_validation():
    s = initialize(CONFIG, 0)
    X, _ = ask(s, CONFIG)
    with pytest.raises(NSGA2Error):
        tell(s, CONFIG, X, np.zeros((14, 3)))
    with pytest.raises(NSGA2Error):
        tell(s, CONFIG, X, np.full((14, 2), np.nan))
    with pytest.raises(NSGA2Error):
        tell(s, CONFIG, X[:5], two_objectives(X[:5]))  # initial population must be complete
    with pytest.raises(NSGA2Error):
        tell(s, CONFIG, np.zeros((14, 4)), np.zeros((14, 2)))
    with pytest.raises(NSGA2Error):
        NSGA2State.from_dict({"format": "something else"})
    with pytest.raises(NSGA2Error):
        non_dominated(s)
    with pytest.raises(NSGA2Error):
        minimize(two_objectives, CONFIG, 0, seed=0)


@pytest.mark.parametrize("bit_generator", ["MT19937", "Philox", "SFC64", "PCG64DXSM"])
def test_checkpoint_with_other_bit_generators(bit_generator):
    def rng():
        return np.random.Generator(getattr(np.random, bit_generator)(3))

    uninterrupted = minimize(two_objectives, CONFIG, 6, seed=rng())
    state = initialize(CONFIG, rng())
    for _ in range(6):
        X, state = ask(state, CONFIG)
        state = NSGA2State.from_dict(json.loads(json.dumps(state.to_dict(), allow_nan=False)))
        state = tell(state, CONFIG, X, two_objectives(X))
    assert same_state(state, uninterrupted)


def surviving_ancestors(ties: str, generations: int, seed: int) -> int:
    """How many of 86 distinct seeded genomes are still in the population after `generations`
    of a flat fitness (every genome 1, as a target task before any rover finishes)."""
    config = NSGA2Config(86, [-1.0] * 55, [1.0] * 55, 1, ties=ties)
    ancestors = np.random.default_rng(seed).uniform(-1.0, 1.0, (86, 55))
    state = minimize(lambda X: np.ones(len(X)), config, generations + 1, seed, X0=ancestors)
    return int((state.X[:, None, :] == ancestors[None]).all(axis=2).any(axis=1).sum())


def test_flat_fitness_ties_parents_keep_the_population_random_replace_half():
    # parents: only crowding's boundary point among the offspring enters (one per generation)
    assert [surviving_ancestors("parents", g, 3) for g in (1, 2, 5)] == [85, 84, 81]
    # random: survivors are a random half of parents + offspring (hypergeometric, mean 43,
    # sd 3.3); after 5 generations about 86 / 2^5 are left
    once = [surviving_ancestors("random", 1, seed) for seed in range(8)]
    assert all(30 <= n <= 56 for n in once) and 38 <= np.mean(once) <= 48
    assert all(surviving_ancestors("random", 5, seed) <= 12 for seed in range(4))
