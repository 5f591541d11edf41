"""An episode through the real node graph: simulator and controller in separate processes, the
test drives reset + 200 lockstep steps; the trajectory equals the batched engine's."""

import numpy as np
import pytest
from nav_msgs.msg import Odometry

from fb_common.conversions import quaternion_yaw
from fb_controller.genome import random_genomes
from fb_msgs.msg import Genome
from fb_msgs.srv import LoadGenome, ResetEpisode, StepSimulation
from fb_sim.arena import load_arena
from fb_sim.engine import evaluate_genomes
from fb_system_tests.processes import ChildProcess, python_module
from fb_system_tests.ros_client import RosTestClient


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    logs = tmp_path_factory.mktemp("graph")
    sim = ChildProcess(python_module("fb_sim.nodes.sim"), logs / "sim.log")
    controller = ChildProcess(
        python_module("fb_controller.nodes.controller"), logs / "controller.log"
    )
    with RosTestClient() as ros:
        answered(ros)
    yield sim, controller
    assert controller.stop() == 0, controller.output()
    assert sim.stop() == 0, sim.output()


def answered(ros, deadline=60.0):
    """Until a reset and one lockstep step are answered: the simulator and the controller have
    found each other (a scan published before they matched is lost, and that first step would
    wait for a command that never comes), as LockstepDriver.probe does before its first
    episode. Nothing here is timed: the deadline only guards against a hang."""
    import time

    genome = random_genomes(1, np.random.default_rng(0))[0]
    ros.call(LoadGenome, "load_genome", LoadGenome.Request(genome=Genome(genes=genome)))
    until = time.monotonic() + deadline
    while time.monotonic() < until:
        ros.call(ResetEpisode, "reset_episode", ResetEpisode.Request(task="source"))
        step = ros.call(
            StepSimulation, "step_simulation", StepSimulation.Request(steps=1, timeout=1.0)
        )
        if step.success:
            return
    raise AssertionError(f"no lockstep step answered within {deadline} s")


def drive(ros, odom, task, genome, steps=200):
    """Load, reset, step; returns the odometry poses (T, 3) of the episode and the last state."""
    loaded = ros.call(LoadGenome, "load_genome", LoadGenome.Request(genome=Genome(genes=genome)))
    assert loaded.success, loaded.message
    odom.clear()
    reset = ros.call(ResetEpisode, "reset_episode", ResetEpisode.Request(task=task, seed=1))
    assert reset.success, reset.message
    step = ros.call(
        StepSimulation, "step_simulation", StepSimulation.Request(steps=steps), timeout=120.0
    )
    assert step.success, step.message
    expected = step.steps_done + 1  # the reset's odometry, then one per step
    ros.spin_until(lambda: len(odom) >= expected, 10.0, f"{expected} odometry messages")
    poses = np.array(
        [
            [
                m.pose.pose.position.x,
                m.pose.pose.position.y,
                quaternion_yaw(m.pose.pose.orientation),
            ]
            for m in odom[-expected:]
        ]
    )
    return poses, step


def pick(task, want_crash, rng):
    """A random genome that crashes (or survives the whole episode) on the task."""
    arena = load_arena()
    genomes = random_genomes(400, rng)
    results = evaluate_genomes(arena, task, genomes, record_trajectories=True)
    ok = results.crashed if want_crash else (~results.crashed & (results.steps_survived > 150))
    index = int(np.flatnonzero(ok)[0])
    return genomes[index], results.trajectories[index], results, index


def wrap(angle):
    return (angle + np.pi) % (2 * np.pi) - np.pi


@pytest.mark.parametrize(("task", "crash"), [("T1", True), ("source", False), ("T4", False)])
def test_lockstep_trajectory_equals_the_batched_engine(graph, task, crash):
    genome, trajectory, results, index = pick(task, crash, np.random.default_rng(11))
    with RosTestClient() as ros:
        odom = ros.capture(Odometry, "odom")
        poses, step = drive(ros, odom, task, genome)
    n = step.steps_done + 1
    assert step.state.crashed == bool(results.crashed[index]) == crash
    assert step.state.step == results.steps_survived[index] + results.crashed[index]
    np.testing.assert_allclose(poses[:, :2], trajectory[:n, :2], rtol=0, atol=1e-9)
    np.testing.assert_allclose(wrap(poses[:, 2] - trajectory[:n, 2]), 0.0, atol=1e-9)
    assert step.state.result.f1_obstacle_avoidance == pytest.approx(results.f1[index], abs=1e-9)
    assert step.state.result.f2_light_reaching == pytest.approx(results.f2[index], abs=1e-9)
    assert step.state.result.target_time == results.target_time[index]


def test_a_bad_genome_is_refused_and_the_previous_one_keeps_driving(graph):
    genome, trajectory, _, _ = pick("source", False, np.random.default_rng(12))
    with RosTestClient() as ros:
        odom = ros.capture(Odometry, "odom")
        for bad, reason in (
            ([0.1] * 54, "55 genes"),
            ([float("nan")] * 55, "not finite"),
            ([], ""),
        ):
            ros.call(LoadGenome, "load_genome", LoadGenome.Request(genome=Genome(genes=genome)))
            refused = ros.call(
                LoadGenome, "load_genome", LoadGenome.Request(genome=Genome(genes=bad))
            )
            assert refused.success is False and reason in refused.message
        assert ros.call(ResetEpisode, "reset_episode", ResetEpisode.Request(task="source")).success
        # the reset's own odometry (the start pose) may arrive after the service's answer:
        # wait for it, so that it is not taken for the first step's
        ros.spin_until(lambda: len(odom) >= 1, 10.0, "the reset's odometry")
        odom.clear()
        step = ros.call(StepSimulation, "step_simulation", StepSimulation.Request(steps=20))
        assert step.success, step.message
        ros.spin_until(lambda: len(odom) >= 20, 10.0, "20 odometry messages")
        xy = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for m in odom[:20]])
        np.testing.assert_allclose(xy, trajectory[1:21, :2], atol=1e-9)
