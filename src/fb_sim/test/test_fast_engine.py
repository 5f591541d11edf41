"""The compiled engine (fb_sim.engine.evaluate_genomes, run by fb_sim.fast) gives the oracle's
(fb_sim.reference) results bit for bit: on every task of the shipped arena, on slanted walls, an
open arena and other rover layouts, with its shortcuts and without (exact_only); and it rejects
bad input."""

import math
import time

import numba
import numpy as np
import pytest
from sim_fixtures import box

from fb_controller.genome import GENOME_LENGTH, GenomeError, random_genomes, validate_genomes
from fb_controller.rover import load_rover
from fb_sim import engine
from fb_sim.arena import UnknownTaskError, load_arena, parse_arena
from fb_sim.engine import evaluate_genomes
from fb_sim.fast import warm_up
from fb_sim.reference import reference_evaluate_genome

FIELDS = ("f1", "f2", "target_time", "lights_reached", "steps_survived", "crashed")
SHIPPED_TASKS = load_arena().task_names


def assert_identical(expected, actual, rows=None):
    """Every field (and the trajectories, if both have them) equal bit for bit."""
    for name in (*FIELDS, "trajectories"):
        want = getattr(expected, name)
        got = getattr(actual, name)
        if name == "trajectories" and (want is None or got is None):
            assert want is None and got is None
            continue
        if rows is not None:
            got = got[rows]
        assert got.dtype == want.dtype, name
        assert got.shape == want.shape, name
        assert np.array_equal(got, want), f"{name} differs"


def assert_matches_reference(arena, task, genome, result, row, rover=None):
    ref = reference_evaluate_genome(arena, task, genome, rover)
    path = np.array(ref.trajectory)
    assert np.array_equal(path, result.trajectories[row])  # bit for bit
    assert ref.f1 == result.f1[row]
    assert ref.f2 == result.f2[row]
    assert ref.target_time == result.target_time[row]
    assert ref.lights_reached == result.lights_reached[row]
    assert ref.steps_survived == result.steps_survived[row]
    assert ref.crashed == result.crashed[row]
    return ref


def evaluate_both_ways(arena, task, genomes, rover=None):
    """The engine with its shortcuts and exact_only, which must agree bit for bit."""
    quick, _ = engine._evaluate(arena, task, genomes, True, rover, exact_only=False)
    exact, _ = engine._evaluate(arena, task, genomes, True, rover, exact_only=True)
    assert_identical(exact, quick)
    return quick


def telling_rows(result, n_far=4, n_crash=2):
    """The rows that go farthest (most lights, then longest alive; finishers first) and a few
    that crash."""
    order = np.lexsort((-result.steps_survived, -result.lights_reached, result.target_time))
    crashers = np.flatnonzero(result.crashed)[:n_crash]
    return np.concatenate([order[:n_far], crashers])


def hand_made(walls, tasks, start, max_steps=200):
    data = {
        "name": "hand-made",
        "walls": walls,
        "start": {"x": start[0], "y": start[1], "theta": start[2]},
        "episode": {"step_duration": 5.0, "max_steps": max_steps, "light_reward": 50.0},
        "tasks": tasks,
    }
    return parse_arena(data, "hand-made.yaml", load_rover())


def genome(links, slope=5.0):
    """A genome from {(input, output): weight} through hidden node 0 (weight 1 in, `weight` out)
    and hidden node 1 for the other sign; everything else 0."""
    genes = np.zeros(GENOME_LENGTH)
    for (i, k), weight in links.items():
        j = 0 if weight > 0 else 1
        genes[3 * i + j] = 1.0
        genes[48 + 2 * j + k] = abs(weight) if j == 0 else -abs(weight)
    genes[54] = slope
    return genes


@pytest.fixture(scope="module")
def arena():
    warm_up()  # compiled once (numba's cache makes it quick after the first run)
    return load_arena()


def test_warm_up_returns_the_seconds_it_took():
    started = time.perf_counter()
    seconds = warm_up()
    elapsed = time.perf_counter() - started
    assert isinstance(seconds, float) and 0.0 <= seconds <= elapsed


@pytest.mark.parametrize("task", SHIPPED_TASKS)
def test_shipped_tasks_equal_reference(arena, task):
    """Random genomes both ways; those that go farthest (light switching) and some that crash
    against the oracle; the plain run equals the recorded one."""
    pool = random_genomes(3000, np.random.default_rng(12))
    screen = evaluate_genomes(arena, task, pool)
    rows = telling_rows(screen)
    chosen = pool[rows]
    actual = evaluate_both_ways(arena, task, chosen)
    assert actual.lights_reached[0] >= 1  # light switching is covered
    assert actual.crashed[-2:].all()
    for row in range(len(rows)):
        assert_matches_reference(arena, task, chosen[row], actual, row)
    genomes = random_genomes(300, np.random.default_rng(11))
    recorded = evaluate_genomes(arena, task, genomes, record_trajectories=True)
    plain = evaluate_genomes(arena, task, genomes)
    assert plain.trajectories is None
    for name in FIELDS:
        assert np.array_equal(getattr(plain, name), getattr(recorded, name))
    assert recorded.crashed.any() and (~recorded.crashed).any()
    for row in range(6):  # arbitrary ones too
        assert_matches_reference(arena, task, genomes[row], recorded, row)


def test_shortcuts_equal_reference_arithmetic_on_many_episodes(arena):
    """The error-bounded IR and cone decisions against the oracle's arithmetic everywhere (the
    engine's exact-only mode), over ~1.5 million rover-steps."""
    genomes = random_genomes(8000, np.random.default_rng(13))
    for task in ("source", SHIPPED_TASKS[-1]):
        quick, computed = engine._evaluate(arena, task, genomes, True, None, exact_only=False)
        exact, _ = engine._evaluate(arena, task, genomes, True, None, exact_only=True)
        assert_identical(exact, quick)
        lived = quick.steps_survived + quick.crashed
        assert (computed <= lived).all() and (computed < lived).any()  # rovers at rest skip


def test_results_do_not_depend_on_batch_or_threads(arena):
    genomes = random_genomes(120, np.random.default_rng(14))
    full = evaluate_genomes(arena, "T1", genomes, record_trajectories=True)
    part = evaluate_genomes(arena, "T1", genomes[40:47], record_trajectories=True)
    assert_identical(part, full, rows=slice(40, 47))
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        single = evaluate_genomes(arena, "T1", genomes, record_trajectories=True)
    finally:
        numba.set_num_threads(threads)
    assert_identical(single, full)


def test_straight_drive_into_a_wall_equals_reference():
    """Start 8 cm from a wall, facing it; the front IR beam drives both wheels: straight on
    (no turn: the arc's straight branch) until the body touches the wall."""
    arena = hand_made(
        box(0.0, 0.0, 1.0, 1.0),
        {"source": {"kind": "source", "lights": [[0.2, 0.8]]}},
        start=(0.92, 0.5, 0.0),
    )
    seeker = genome({(0, 0): 1.0, (0, 1): 1.0})
    result = evaluate_both_ways(arena, "source", seeker[np.newaxis])
    assert result.crashed[0]
    assert 1 <= result.steps_survived[0] < 20
    assert_matches_reference(arena, "source", seeker, result, 0)
    path = result.trajectories[0]
    assert np.all(path[:, 1] == 0.5) and np.all(path[:, 2] == 0.0)


def test_light_trail_finished_equals_reference():
    """Lights in a row ahead of the start: the front light cone drives both wheels, the rover
    reaches each light in turn and finishes (target) or clears all lights (source)."""
    lights = [[0.3, 0.5], [0.5, 0.5], [0.7, 0.5], [0.9, 0.5]]
    arena = hand_made(
        box(0.0, 0.0, 1.2, 1.0),
        {"trail": {"kind": "target", "trail": lights}, "all": {"kind": "source", "lights": lights}},
        start=(0.1, 0.5, 0.0),
    )
    seeker = genome({(8, 0): 1.0, (8, 1): 1.0})
    for task in ("trail", "all"):
        result = evaluate_both_ways(arena, task, seeker[np.newaxis])
        assert result.lights_reached[0] == 4
        assert not result.crashed[0]
        if task == "trail":
            assert result.target_time[0] < 1.0
        assert_matches_reference(arena, task, seeker, result, 0)


def test_rover_at_rest_equals_reference(arena):
    """A network of zero weights never moves: the engine completes the episode by repeating the
    step (computing it once), with the oracle's sums and path."""
    still = np.zeros((2, GENOME_LENGTH))
    still[1, 54] = 3.0
    actual, computed = engine._evaluate(arena, "source", still, True, None, exact_only=False)
    assert (actual.steps_survived == arena.max_steps).all()
    assert (computed == 1).all()
    for row in range(2):
        assert_matches_reference(arena, "source", still[row], actual, row)


SLANTED = [
    *box(0.0, 0.0, 1.2, 1.0),
    [0.2, 0.2, 0.5, 0.45],
    [0.7, 0.1, 0.9, 0.6],
    [0.3, 0.7, 0.8, 0.75],
    [1.0, 0.2, 1.1, 0.9],
]


def other_arenas():
    """Walls at angles (the line-of-sight and IR tables are general), and an open arena where
    rovers leave the tables' grid."""
    return [
        hand_made(
            SLANTED,
            {
                "source": {"kind": "source", "lights": [[0.1, 0.9], [0.6, 0.5], [1.15, 0.1]]},
                "trail": {
                    "kind": "target",
                    "trail": [[0.6, 0.5], [0.1, 0.9], [1.15, 0.1], [0.95, 0.85]],
                },
            },
            start=(0.1, 0.1, 0.7),
        ),
        hand_made(
            [[0.0, 0.0, 1.0, 0.0], [0.5, 0.2, 0.5, 0.6]],
            {"source": {"kind": "source", "lights": [[0.8, 0.3], [0.2, 0.4]]}},
            start=(0.3, 0.3, 0.0),
        ),
    ]


def test_slanted_walls_and_an_open_arena_equal_reference():
    genomes = random_genomes(300, np.random.default_rng(15))
    for arena in other_arenas():
        for task in arena.task_names:
            result = evaluate_both_ways(arena, task, genomes)
            rows = np.concatenate([telling_rows(result, 3, 1), [0, 1]])
            for row in rows:
                assert_matches_reference(arena, task, genomes[row], result, row)


def test_rover_leaving_the_grid_equals_reference():
    """A light behind the start drives the rover straight ahead (the back cone to both wheels)
    until the light is out of range, 1 m away: beyond the tables' grid, whose 'everywhere'
    cell lists every wall."""
    arena = hand_made(
        [[0.0, 0.0, 1.0, 0.0], [0.5, 0.2, 0.5, 0.6], [0.0, 0.9, 0.05, 0.9]],
        {"source": {"kind": "source", "lights": [[0.2, 0.7]]}},
        start=(0.3, 0.7, 0.0),
    )
    runner = genome({(12, 0): 1.0, (12, 1): 1.0})
    result = evaluate_both_ways(arena, "source", runner[np.newaxis])
    assert_matches_reference(arena, "source", runner, result, 0)
    assert result.trajectories[0, -1, 0] > 1.15  # the grid ends 0.11 m beyond x = 1.0


BAD_GENOMES = [
    np.zeros((0, GENOME_LENGTH)),
    np.zeros((3, GENOME_LENGTH - 1)),
    np.zeros((2, 3, GENOME_LENGTH)),
    np.full((2, GENOME_LENGTH), np.nan),
    np.full((1, GENOME_LENGTH), np.inf),
    np.full((1, GENOME_LENGTH), 1e7),
    [["a"] * GENOME_LENGTH],
]


@pytest.mark.parametrize("bad", BAD_GENOMES, ids=lambda b: str(np.shape(b)))
def test_bad_genomes_raise_the_codec_error(arena, bad):
    with pytest.raises(GenomeError) as expected:
        validate_genomes(bad, GENOME_LENGTH)
    with pytest.raises(GenomeError) as actual:
        evaluate_genomes(arena, "T1", bad)
    assert str(actual.value) == str(expected.value)


def test_unknown_task_and_wrong_rover_raise(arena):
    genomes = np.zeros((1, GENOME_LENGTH))
    with pytest.raises(UnknownTaskError) as expected:
        arena.task("T99")
    with pytest.raises(UnknownTaskError) as actual:
        evaluate_genomes(arena, "T99", genomes)
    assert str(actual.value) == str(expected.value)
    rover = load_rover()
    odd = type(rover)(
        rover.body_diameter,
        rover.wheel_diameter,
        rover.wheelbase,
        rover.max_wheel_speed,
        type(rover.ir)(6, rover.ir.range, rover.ir.fov),
        rover.light,
    )
    with pytest.raises(ValueError, match="needs 16 inputs, the rover has 14"):
        evaluate_genomes(arena, "T1", genomes, rover=odd)


def test_single_genome_and_other_rover_layout(arena):
    """A 1-D genome is a batch of one; a rover with 6 IR beams and 10 wider light cones (still
    16 inputs) runs the same rules, as the oracle does."""
    rover = load_rover()
    other = type(rover)(
        rover.body_diameter,
        rover.wheel_diameter,
        rover.wheelbase,
        rover.max_wheel_speed,
        type(rover.ir)(6, rover.ir.range, rover.ir.fov),
        type(rover.light)(10, 0.6, math.radians(50.0)),
    )
    genomes = random_genomes(200, np.random.default_rng(16))
    for task in ("source", "T1"):
        result = evaluate_both_ways(arena, task, genomes, rover=other)
        for row in np.concatenate([telling_rows(result, 2, 1), [0]]):
            assert_matches_reference(arena, task, genomes[row], result, row, rover=other)
        default = evaluate_genomes(arena, task, genomes, record_trajectories=True)
        assert not np.array_equal(default.trajectories, result.trajectories)
    one = evaluate_genomes(arena, "T1", genomes[3])
    assert len(one) == 1
    assert one.f2[0] == evaluate_genomes(arena, "T1", genomes).f2[3]
