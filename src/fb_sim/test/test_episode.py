"""Episode rules: light switching, F1 and F2 by hand, results, the lockstep (N = 1) path."""

import math

import numpy as np
import pytest
from sim_fixtures import make_arena

from fb_common.drive import network_output_to_wheel_speed
from fb_controller.genome import random_genomes
from fb_controller.network import BatchedNetwork, Network
from fb_controller.rover import load_rover
from fb_sim.arena import load_arena
from fb_sim.engine import BatchEpisode, evaluate_genomes, run_episodes, surviving_genomes
from fb_sim.reference import reference_episode, reference_move, reference_network

R = 0.0275
ROW = [[0.3, 1.0], [0.4, 1.0], [0.5, 1.0], [0.6, 1.0]]


def full_speed(inputs):
    return np.full((inputs.shape[0], 2), 0.5)


def trail_arena(max_steps=20):
    return make_arena(
        start=(0.2, 1.0, 0.0),
        max_steps=max_steps,
        tasks={
            "row": {"kind": "target", "trail": ROW},
            "all": {"kind": "source", "lights": ROW[:2]},
        },
    )


def test_target_lights_come_on_one_at_a_time_in_order():
    arena = trail_arena()
    episode = BatchEpisode(arena, "row", 1)
    seen = []
    while not episode.all_done:
        episode.advance(np.full((1, 2), 0.005))
        seen.append((episode.step, episode.lights_on[0].tolist(), int(episode.next_light[0])))
    # x = 0.2 + 0.025 k; a light at x_l is reached when x_l - x <= r = 2.75 cm: k = 3, 7, 11, 15
    assert seen[1] == (2, [True, False, False, False], 0)
    assert seen[2] == (3, [False, True, False, False], 1)
    assert seen[6] == (7, [False, False, True, False], 2)
    assert seen[10] == (11, [False, False, False, True], 3)
    assert seen[-1] == (15, [False, False, False, False], -1)
    assert episode.finished[0] and episode.finish_step[0] == 15


def test_f1_f2_and_time_of_a_hand_computed_episode():
    results = run_episodes(trail_arena(), "row", full_speed, 1, record_trajectories=True)
    # 15 straight full-speed steps with no wall within IR range: f1 = 1 each
    assert results.f1[0] == pytest.approx(15 / 20)
    # f2: H = 50 at steps 3, 7, 11, 15; else 1 / (1 + d), d in cm to the lit light
    expected = 4 * 50 + 1 / 8.5 + 1 / 6 + 3 * (1 / 11 + 1 / 8.5 + 1 / 6)
    assert results.f2[0] == pytest.approx(expected / 20)
    assert results.target_time[0] == pytest.approx(15 / 20)
    assert results.lights_reached[0] == 4
    assert results.steps_survived[0] == 15 and not results.crashed[0]
    trajectory = results.trajectories[0]
    assert trajectory.shape == (21, 3)
    assert trajectory[0].tolist() == [0.2, 1.0, 0.0]
    assert trajectory[15, 0] == pytest.approx(0.575)
    assert np.array_equal(trajectory[16:], np.repeat(trajectory[15:16], 5, axis=0))


def test_unfinished_trail_scores_time_one():
    results = run_episodes(trail_arena(max_steps=10), "row", full_speed, 1)
    assert results.lights_reached[0] == 2 and results.target_time[0] == 1.0
    assert results.steps_survived[0] == 10


def test_source_lights_go_off_when_reached_and_the_last_ends_the_episode():
    arena = trail_arena()
    episode = BatchEpisode(arena, "all", 1)
    assert episode.lights_on[0].tolist() == [True, True]
    for _ in range(3):
        episode.advance(np.full((1, 2), 0.005))
    assert episode.lights_on[0].tolist() == [False, True]
    results = run_episodes(arena, "all", full_speed, 1)
    assert results.lights_reached[0] == 2 and results.steps_survived[0] == 7
    assert results.target_time[0] == 1.0  # no target time on a source task


def test_f1_with_a_turn_near_a_wall():
    # wall y = 2 on the left, 3 cm from the body: IR sensor 2 reads I = 1 - 3 / 7.5 = 0.6
    start = (1.0, 2.0 - R - 0.03, 0.0)
    arena = make_arena(start=start, max_steps=200)
    episode = BatchEpisode(arena, "source", 1)
    assert episode.observe().ir[0].max() == pytest.approx(0.6)
    episode.advance(np.array([[0.0025, 0.005]]))
    # V = 0.0075 / 0.01 = 0.75, dv = 0.0025 / 0.01 = 0.25: f1 = 0.75 * (1 - 0.5) * (1 - 0.6)
    assert episode.f1_sum[0] == pytest.approx(0.15)
    x, y, _ = reference_move(start, 0.0025, 0.005, 0.055, 5.0)
    d_cm = math.dist((x, y), (1.5, 1.5)) / 0.01
    assert episode.f2_sum[0] == pytest.approx(1 / (1 + d_cm))
    results = episode.results()
    assert results.f1[0] == pytest.approx(0.15 / 200)


def test_crash_step_scores_nothing():
    arena = make_arena(start=(1.9, 1.0, 0.0), max_steps=200)
    results = run_episodes(arena, "source", full_speed, 1)
    f2_steps = [1 / (1 + math.dist((1.9 + 0.025 * k, 1.0), (1.5, 1.5)) / 0.01) for k in (1, 2)]
    assert results.crashed[0] and results.steps_survived[0] == 2
    # f1 of the two survived steps: the front IR sees the wall 7.25 cm, then 4.75 cm away
    ir = [1 - (2.0 - x - R) / 0.075 for x in (1.9, 1.925)]
    assert results.f1[0] == pytest.approx(((1 - ir[0]) + (1 - ir[1])) / 200)
    assert results.f2[0] == pytest.approx(sum(f2_steps) / 200)


def test_lockstep_single_rover_path_equals_the_batched_run(shipped_arena):
    """What the simulator node does (N = 1, observe -> network -> advance) gives the batched
    engine's numbers bit for bit."""
    genomes = random_genomes(400, np.random.default_rng(11))
    for task in ("source", "T1"):
        batched = evaluate_genomes(shipped_arena, task, genomes, record_trajectories=True)
        movers = np.argsort(-batched.steps_survived - 100 * batched.lights_reached)[:4]
        for i in movers:
            network = Network(genomes[i])
            episode = BatchEpisode(shipped_arena, task, 1)
            path = [episode.pose[0].copy()]
            while not episode.all_done:
                outputs = network(episode.observe().inputs[0])
                episode.advance(network_output_to_wheel_speed(outputs)[np.newaxis, :])
                path.append(episode.pose[0].copy())
            path += [path[-1]] * (shipped_arena.max_steps + 1 - len(path))
            assert np.array_equal(np.array(path), batched.trajectories[i])
            single = episode.results()
            assert single.f1[0] == batched.f1[i] and single.f2[0] == batched.f2[i]
            assert single.lights_reached[0] == batched.lights_reached[i]


def test_batch_episode_input_errors(shipped_arena):
    episode = BatchEpisode(shipped_arena, "T2", 2)
    with pytest.raises(ValueError, match=r"\(2, 2\)"):
        episode.advance(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="finite"):
        episode.advance(np.array([[np.nan, 0.0], [0.0, 0.0]]))
    with pytest.raises(ValueError):
        BatchEpisode(shipped_arena, "T2", 0)


def test_surviving_genomes_keeps_exactly_the_full_episodes_in_order():
    arena = load_arena()
    pool = random_genomes(300, np.random.default_rng(1))
    lived = evaluate_genomes(arena, "source", pool).steps_survived
    kept = surviving_genomes(arena, "source", pool)
    assert 0 < len(kept) < len(pool)
    np.testing.assert_array_equal(kept, pool[lived == arena.max_steps])


RESULT_FIELDS = ("f1", "f2", "target_time", "lights_reached", "steps_survived", "crashed")


@pytest.mark.parametrize("task", ["source", "T1", "T4"])
def test_stepping_a_batch_equals_the_batch_evaluation_step_by_step(shipped_arena, task):
    """BatchEpisode of 300 rovers, stepped with the network: every pose after every step and
    every result equal evaluate_genomes' bit for bit (the same compiled rules, scheduled apart)."""
    genomes = random_genomes(300, np.random.default_rng(21))
    batched = evaluate_genomes(shipped_arena, task, genomes, record_trajectories=True)
    network = BatchedNetwork(genomes)
    results = run_episodes(shipped_arena, task, network, len(genomes), record_trajectories=True)
    for name in RESULT_FIELDS:
        got, want = getattr(results, name), getattr(batched, name)
        assert got.dtype == want.dtype and np.array_equal(got, want), name
    assert np.array_equal(results.trajectories, batched.trajectories)
    assert batched.lights_reached.max() >= 1 and batched.crashed.any()


def test_stepping_one_rover_equals_the_reference_step_by_step(shipped_arena):
    """The inputs the reference's network sees at each step equal BatchEpisode's observation,
    and the poses are the reference's, bit for bit; the ranges are those of the readings."""
    rover = load_rover()
    genomes = random_genomes(400, np.random.default_rng(22))
    for task in ("source", "T2"):
        batched = evaluate_genomes(shipped_arena, task, genomes)
        movers = np.argsort(-batched.steps_survived - 100 * batched.lights_reached)[:3]
        for i in movers:
            seen = []
            network = reference_network(genomes[i])

            def recording(inputs, network=network, seen=seen):
                seen.append(list(inputs))
                return network(inputs)

            ref = reference_episode(shipped_arena, task, recording, rover)
            episode = BatchEpisode(shipped_arena, task, 1)
            single = Network(genomes[i])
            for step, inputs in enumerate(seen):
                observation = episode.observe()
                assert observation.inputs[0].tolist() == inputs, step
                ir, ir_range = observation.ir[0], observation.ir_range[0]
                assert np.array_equal(np.isfinite(ir_range), ir > 0)
                reading = 1.0 - (ir_range[ir > 0] - rover.radius) / rover.ir.range
                assert np.array_equal(reading.astype(np.float32), ir[ir > 0])
                light, light_range = observation.light[0], observation.light_range[0]
                assert np.array_equal(np.isfinite(light_range), light > 0)
                outputs = single(observation.inputs[0])
                episode.advance(network_output_to_wheel_speed(outputs)[np.newaxis, :])
                assert tuple(episode.pose[0]) == ref.trajectory[step + 1], step
            assert episode.all_done
            assert episode.results().f1[0] == ref.f1 and episode.results().f2[0] == ref.f2
