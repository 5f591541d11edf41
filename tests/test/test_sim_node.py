"""The simulator node in its own process: batch evaluation over DDS equals the in-process engine,
and every bad request is refused with a reason while the node keeps serving."""

import numpy as np
import pytest

from fb_controller.genome import random_genomes
from fb_msgs.srv import EvaluateBatch, ResetEpisode, StepSimulation
from fb_sim.arena import load_arena
from fb_sim.engine import evaluate_genomes
from fb_system_tests.processes import ChildProcess, python_module
from fb_system_tests.ros_client import RosTestClient


@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    log = tmp_path_factory.mktemp("sim") / "sim.log"
    process = ChildProcess(
        python_module(
            "fb_sim.nodes.sim", "--ros-args", "-p", "max_batch:=1000", "-p", "step_timeout:=0.5"
        ),
        log,
    )
    yield process
    assert process.stop() == 0, process.output()


def evaluate(ros, task, genomes, length=55, trajectories=False, cut=""):
    request = EvaluateBatch.Request(
        task=task,
        genome_length=length,
        genomes=np.asarray(genomes, dtype=float).reshape(-1),
        return_trajectories=trajectories,
        cut=cut,
    )
    return ros.call(EvaluateBatch, "evaluate_batch", request)


def test_evaluate_batch_over_dds_equals_the_engine(sim):
    arena = load_arena()
    genomes = random_genomes(40, np.random.default_rng(3))
    with RosTestClient() as ros:
        for task in ("source", "T1"):
            response = evaluate(ros, task, genomes, trajectories=True)
            assert response.success, response.message
            expected = evaluate_genomes(arena, task, genomes, record_trajectories=True)
            np.testing.assert_array_equal(response.f1_obstacle_avoidance, expected.f1)
            np.testing.assert_array_equal(response.f2_light_reaching, expected.f2)
            np.testing.assert_array_equal(response.target_time, expected.target_time)
            np.testing.assert_array_equal(response.lights_reached, expected.lights_reached)
            np.testing.assert_array_equal(response.steps_survived, expected.steps_survived)
            np.testing.assert_array_equal(response.crashed, expected.crashed)
            assert response.trajectory_steps == arena.max_steps + 1
            np.testing.assert_array_equal(
                np.reshape(response.trajectories, expected.trajectories.shape),
                expected.trajectories,
            )
        # the request's cut (fb_sim.finish_cut): the engine's cut episodes, the same target times
        cut = evaluate(ros, "T1", genomes, cut="finish")
        assert cut.success, cut.message
        expected = evaluate_genomes(arena, "T1", genomes, cut="finish")
        np.testing.assert_array_equal(cut.target_time, expected.target_time)
        np.testing.assert_array_equal(cut.steps_survived, expected.steps_survived)
        np.testing.assert_array_equal(cut.target_time, response.target_time)
        assert (np.asarray(cut.steps_survived) < np.asarray(response.steps_survived)).any()


BAD_BATCHES = [
    ("unknown task", dict(task="T99"), "unknown task"),
    ("wrong genome length", dict(length=54), "genome_length must be 55"),
    ("ragged genes", dict(genes=np.zeros(56)), "whole number of genomes"),
    ("NaN gene", dict(genes=np.r_[np.zeros(54), np.nan]), "not finite"),
    ("infinite gene", dict(genes=np.r_[np.inf, np.zeros(54)]), "not finite"),
    ("empty batch", dict(genes=np.zeros(0)), "empty batch"),
    ("too big a batch", dict(genes=np.zeros(55 * 1001)), "exceeds max_batch"),
    ("unknown cut", dict(cut="fast"), "cut must be None or one of finish, next-light"),
]


def test_bad_requests_are_refused_and_the_node_goes_on(sim):
    good = random_genomes(3, np.random.default_rng(4))
    with RosTestClient() as ros:
        for what, bad, reason in BAD_BATCHES:
            response = evaluate(
                ros,
                bad.get("task", "T1"),
                bad.get("genes", good),
                length=bad.get("length", 55),
                cut=bad.get("cut", ""),
            )
            assert response.success is False, what
            assert reason in response.message, (what, response.message)
            assert len(response.f1_obstacle_avoidance) == 0
            follow_up = evaluate(ros, "T2", good)
            assert follow_up.success and len(follow_up.f1_obstacle_avoidance) == 3, what
        reset = ros.call(ResetEpisode, "reset_episode", ResetEpisode.Request(task="nope"))
        assert reset.success is False and "unknown task" in reset.message
        step = ros.call(StepSimulation, "step_simulation", StepSimulation.Request(steps=0))
        assert step.success is False and "steps must be >= 1" in step.message
        # No controller is running: a step times out with a clear error instead of hanging.
        reset = ros.call(ResetEpisode, "reset_episode", ResetEpisode.Request(task="T3", seed=5))
        assert reset.success and reset.state.task == "T3" and reset.state.seed == 5
        step = ros.call(StepSimulation, "step_simulation", StepSimulation.Request(steps=3))
        assert step.success is False and "no cmd_vel" in step.message
        assert step.steps_done == 0
        assert evaluate(ros, "source", good).success
