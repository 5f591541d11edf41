"""Property tests of every service: random and adversarial requests to the simulator and the
controller in their own processes. Every request gets an answer, a refused one says why, and the
nodes keep serving good requests afterwards."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fb_controller.genome import random_genomes
from fb_msgs.msg import Genome
from fb_msgs.srv import EvaluateBatch, LoadGenome, ResetEpisode, StepSimulation
from fb_system_tests.processes import ChildProcess, python_module
from fb_system_tests.ros_client import RosTestClient

TASKS = ["source", "T1", "T2", "T3", "T4", "T5", "T6"]
GOOD = random_genomes(2, np.random.default_rng(0))
FUZZ = settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

genes = st.floats(allow_nan=True, allow_infinity=True, width=64) | st.floats(-1, 1)
task_names = st.sampled_from(TASKS) | st.text(max_size=40) | st.just("T1" * 500)


@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    logs = tmp_path_factory.mktemp("fuzz")
    sim = ChildProcess(
        python_module(
            "fb_sim.nodes.sim", "--ros-args", "-p", "max_batch:=50", "-p", "step_timeout:=0.05"
        ),
        logs / "sim.log",
    )
    controller = ChildProcess(
        python_module("fb_controller.nodes.controller"), logs / "controller.log"
    )
    with RosTestClient("fuzz_client") as client:
        yield client
    assert controller.stop() == 0, controller.output()
    assert sim.stop() == 0, sim.output()


def still_serving(ros):
    response = ros.call(
        EvaluateBatch,
        "evaluate_batch",
        EvaluateBatch.Request(task="T1", genome_length=55, genomes=GOOD.reshape(-1)),
    )
    assert response.success and len(response.f1_obstacle_avoidance) == 2
    assert ros.call(
        LoadGenome, "load_genome", LoadGenome.Request(genome=Genome(genes=GOOD[0]))
    ).success


def check(response, ok_expected=None):
    assert response is not None
    if not response.success:
        assert response.message.strip(), "a refusal must say why"
    if ok_expected is not None:
        assert response.success == ok_expected, response.message


@FUZZ
@given(
    task=task_names,
    length=st.integers(0, 120),
    values=st.lists(genes, max_size=55 * 3 + 7)
    | st.integers(0, 60).map(lambda n: [0.1] * (55 * n)),
)
def test_evaluate_batch(ros, task, length, values):
    response = ros.call(
        EvaluateBatch,
        "evaluate_batch",
        EvaluateBatch.Request(task=task, genome_length=length, genomes=values),
    )
    n = len(values) // 55 if length == 55 else 0
    valid = (
        task in TASKS
        and length == 55
        and values
        and len(values) % 55 == 0
        and n <= 50
        and all(math.isfinite(v) and abs(v) <= 1e6 for v in values)
    )
    check(response, bool(valid))
    if response.success:
        assert len(response.target_time) == n
        assert np.all(
            (np.asarray(response.target_time) > 0) & (np.asarray(response.target_time) <= 1)
        )
    else:
        assert len(response.f1_obstacle_avoidance) == 0
    still_serving(ros)


@FUZZ
@given(values=st.lists(genes, max_size=70))
def test_load_genome(ros, values):
    response = ros.call(LoadGenome, "load_genome", LoadGenome.Request(genome=Genome(genes=values)))
    valid = len(values) == 55 and all(math.isfinite(v) and abs(v) <= 1e6 for v in values)
    check(response, valid)
    still_serving(ros)


@FUZZ
@given(
    calls=st.lists(
        st.tuples(
            st.sampled_from(["reset", "step"]),
            task_names,
            st.integers(0, 2**64 - 1),
            st.integers(0, 250),
            st.floats(0.0, 0.1),
        ),
        min_size=1,
        max_size=6,
    )
)
def test_reset_and_step_in_any_order(ros, calls):
    """Steps (the controller answers with its genome), resets, bad tasks, over-long and zero
    step counts, steps after the episode ended: answered, and the node goes on."""
    for kind, task, seed, steps, timeout in calls:
        if kind == "reset":
            response = ros.call(
                ResetEpisode, "reset_episode", ResetEpisode.Request(task=task, seed=seed)
            )
            check(response, task in TASKS)
            if response.success:
                assert response.state.task == task and response.state.seed == seed
                assert response.state.step == 0
        else:
            response = ros.call(
                StepSimulation,
                "step_simulation",
                StepSimulation.Request(steps=steps, timeout=timeout),
                timeout=60.0,
            )
            check(response)
            if steps == 0:
                assert not response.success
            assert response.steps_done <= steps
            assert response.state.step <= response.state.max_steps
    reset = ros.call(ResetEpisode, "reset_episode", ResetEpisode.Request(task="T2"))
    assert reset.success
    step = ros.call(StepSimulation, "step_simulation", StepSimulation.Request(steps=3, timeout=2.0))
    assert step.success and step.steps_done == 3, step.message
    still_serving(ros)
