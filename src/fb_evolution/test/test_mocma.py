"""MO-CMA-ES (DEAP's strategy behind fb_evolution.mocma): determinism, resume, budget, bounds,
the global numpy generator untouched, and progress on a bi-objective problem."""

import copy
import pickle

import numpy as np
import pytest

pytest.importorskip("deap")
from fb_evolution import mocma
from fb_evolution.stats import hypervolume_2d

CONFIG = mocma.MOCMAConfig(12, [-2.0] * 6, [2.0] * 6)


def schaffer(X):
    """Two objectives, front at x0 in [0, 2] with the other genes 0 (inside the bounds)."""
    g = 1.0 + np.sum(X[:, 1:] ** 2, axis=1)
    return np.column_stack([X[:, 0] ** 2 * g, (X[:, 0] - 2.0) ** 2 * g])


def run(generations, seed, stop_at=None):
    state = mocma.initialize(CONFIG, seed)
    asked = 0
    for generation in range(generations):
        X, state = mocma.ask(state, CONFIG)
        asked += len(X)
        assert np.all(X >= CONFIG.lower) and np.all(X <= CONFIG.upper)
        if generation == stop_at:  # a checkpoint between ask and tell, through pickle
            state = pickle.loads(pickle.dumps(copy.deepcopy(state)))
        state = mocma.tell(state, CONFIG, X, schaffer(X))
    return state, asked


def test_same_seed_same_run_resume_identical_and_budget():
    a, asked = run(15, 3)
    b, _ = run(15, 3, stop_at=7)
    c, _ = run(15, 4)
    assert a.generation == 15 and asked == 12 * 15  # pop_size x generations evaluations
    assert np.array_equal(a.X, b.X) and np.array_equal(a.F, b.F)
    assert not np.array_equal(a.X, c.X)


def test_the_global_numpy_generator_is_neither_read_nor_moved():
    np.random.seed(123)  # noqa: NPY002 (the legacy global generator is the subject)
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    a, _ = run(5, 3)
    assert np.array_equal(np.random.get_state()[1], before)  # noqa: NPY002
    np.random.seed(999)  # noqa: NPY002 (another global state: the same run)
    b, _ = run(5, 3)
    assert np.array_equal(a.X, b.X)


def test_progress_towards_the_front():
    first, _ = run(1, 5)
    last, _ = run(60, 5)
    ref = np.array([5.0, 5.0])
    assert hypervolume_2d(last.F, ref) > hypervolume_2d(first.F, ref) + 1.0
    # the distance genes went towards 0
    assert np.abs(last.X[:, 1:]).mean() < 0.5 * np.abs(first.X[:, 1:]).mean()


def test_tell_checks_its_input():
    state = mocma.initialize(CONFIG, 1)
    X, state = mocma.ask(state, CONFIG)
    with pytest.raises(ValueError, match="F must be finite"):
        mocma.tell(state, CONFIG, X, np.full((12, 2), np.nan))
    state = mocma.tell(state, CONFIG, X, schaffer(X))
    Y, asked = mocma.ask(state, CONFIG)
    with pytest.raises(ValueError, match="not the population the last ask gave"):
        mocma.tell(asked, CONFIG, Y + 0.01 * (Y < 1.9), schaffer(Y))
    with pytest.raises(ValueError, match="two EMO objectives"):
        mocma.MOCMAConfig(12, [0.0], [1.0], n_obj=1)
