"""The nodes' parameters as users type them, in real processes: each executable given a bad
parameter or option stops with exit status 2 and one line on stderr naming it (1 for an input
file that is not valid), no traceback unless FB_DEBUG=1; the README's free-running command runs;
and parameters set at run time over the parameter services (what `ros2 param set` calls) are
converted, validated, or refused as read-only."""

import json
import os
import subprocess
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_prefix
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient

from fb_common.cli import DEBUG_VARIABLE
from fb_msgs.msg import EpisodeState
from fb_msgs.srv import StepSimulation
from fb_system_tests.processes import REPO_ROOT, ChildProcess
from fb_system_tests.ros_client import RosTestClient

RUN_LIMIT = 120.0
"""Seconds a process that should exit at once may take before the test gives up (a deadline
against a hang, not a measurement: the sim compiles or loads its engine only on valid input)."""


def executable(package: str, name: str) -> str:
    """The installed entry point, as `ros2 run PACKAGE NAME` runs it."""
    return str(Path(get_package_prefix(package)) / "lib" / package / name)


def run(package: str, name: str, *args: str, debug: bool = False) -> subprocess.CompletedProcess:
    env = {key: value for key, value in os.environ.items() if key != DEBUG_VARIABLE}
    if debug:
        env[DEBUG_VARIABLE] = "1"
    return subprocess.run(
        [executable(package, name), *args],
        capture_output=True,
        text=True,
        timeout=RUN_LIMIT,
        env=env,
        stdin=subprocess.DEVNULL,
    )


def ros_parameters(*assignments: str) -> list[str]:
    return ["--ros-args", *[part for a in assignments for part in ("-p", a)]]


def assert_one_line(result: subprocess.CompletedProcess, status: int, *named: str) -> str:
    """Exit `status`, stderr exactly one line containing each of `named`; returns the line."""
    lines = result.stderr.splitlines()
    assert result.returncode == status, result.stderr
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for text in named:
        assert text in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def not_a_genome():
    return REPO_ROOT / "README.md"


BAD_SIM_PARAMETERS = [
    ("rate:=0", ["sim: error: parameter rate:=0 is out of range", "from 0.01 to 1000 Hz"]),
    ("rate:=fast", ["parameter rate:='fast' is a string", "allowed: a number"]),
    ("mode:=fre", ["parameter mode:='fre' is not allowed", "one of lockstep, free"]),
    ("task:=T9", ["parameter task:='T9' is not allowed", "one of source, T1"]),
    ("max_batch:=2.5", ["parameter max_batch:=2.5 is not a whole number", "an integer"]),
    ("step_timeout:=-1", ["parameter step_timeout:=-1 is out of range"]),
    # The engine is no longer chosen (there is one): an old command line's engine:= is refused
    # like any parameter the node does not have.
    ("engine:=numpy", ["parameter engine:='numpy' is not a parameter of node /sim", "task"]),
]


@pytest.mark.parametrize(("assignment", "named"), BAD_SIM_PARAMETERS)
def test_sim_with_a_bad_parameter_exits_2_with_one_line(assignment, named):
    assert_one_line(run("fb_sim", "sim", *ros_parameters(assignment)), 2, *named)


def test_sim_with_an_arena_file_that_is_not_an_arena_exits_1(not_a_genome):
    result = run("fb_sim", "sim", *ros_parameters(f"arena_file:={not_a_genome}"))
    assert_one_line(result, 1, "sim: error: parameter arena_file:", str(not_a_genome))


def test_controller_with_a_file_that_is_not_a_genome_exits_1_with_one_line(not_a_genome):
    result = run("fb_controller", "controller", *ros_parameters(f"genome_file:={not_a_genome}"))
    line = assert_one_line(
        result,
        1,
        "controller: error: parameter genome_file:",
        str(not_a_genome),
        "not a genome file: not valid YAML (line 3",
    )
    # FB_DEBUG=1 asks for the traceback instead.
    debug = run(
        "fb_controller", "controller", *ros_parameters(f"genome_file:={not_a_genome}"), debug=True
    )
    assert debug.returncode != 0
    assert "Traceback" in debug.stderr and line.split("error: ", 1)[1] in debug.stderr


def test_controller_with_a_bad_parameter_or_missing_file_exits_with_one_line(tmp_path):
    assert_one_line(
        run("fb_controller", "controller", *ros_parameters("base_frame:=''")),
        2,
        "parameter base_frame:='' is empty",
    )
    missing = tmp_path / "no_such_genome.json"
    assert_one_line(
        run("fb_controller", "controller", *ros_parameters(f"genome_file:={missing}")),
        1,
        f"parameter genome_file: {missing}: cannot read",
    )


def test_monitor_with_a_bad_option_or_rover_file_exits_with_one_line(not_a_genome):
    assert_one_line(
        run("fb_sim", "monitor", "--timeout", "-1"),
        2,
        "monitor: error: --timeout:",
        "-1",
    )
    assert_one_line(
        run("fb_sim", "monitor", "--rover-file", str(not_a_genome)),
        1,
        "monitor: error: --rover-file:",
        str(not_a_genome),
    )


def test_replay_with_a_bad_option_or_bag_exits_with_one_line(tmp_path):
    missing = tmp_path / "no_such_bag"
    assert_one_line(
        run("fb_evolution", "replay", str(missing)),
        1,
        f"replay: error: no rosbag2 bag at {missing}",
    )
    broken = tmp_path / "broken_bag"
    broken.mkdir()
    (broken / "metadata.yaml").write_text("rosbag2_bagfile_information: [\n")
    assert_one_line(
        run("fb_evolution", "replay", str(broken)),
        1,
        f"replay: error: {broken} is not a readable rosbag2 bag",
    )
    assert_one_line(
        run("fb_evolution", "replay", str(missing), "--rate", "-2"),
        2,
        "replay: error: --rate:",
        "-2",
    )


def test_malformed_ros_arguments_are_one_line():
    assert_one_line(
        run("fb_sim", "sim", "--ros-args", "-p", "rate"),
        2,
        "sim: error: bad ROS arguments:",
        "'-p rate'",
    )
    assert_one_line(
        run("fb_controller", "controller", "--ros-args", "--bogus"),
        2,
        "controller: error: unknown ROS arguments:",
        "--bogus",
    )


# --- valid parameters, as users type them --------------------------------------------------------


def start(tmp_path, package, name, namespace, *assignments):
    return ChildProcess(
        [
            executable(package, name),
            "--ros-args",
            "-r",
            f"__ns:={namespace}",
            *[part for a in assignments for part in ("-p", a)],
        ],
        tmp_path / f"{name}.log",
    )


def test_the_readme_free_running_command_steps_by_itself(tmp_path):
    """`sim --ros-args -p mode:=free -p rate:=20`: an integer rate, stepping on its own."""
    sim = start(tmp_path, "fb_sim", "sim", "/free_test", "mode:=free", "rate:=20")
    try:
        with RosTestClient("free_test_client") as ros:
            states = ros.capture(EpisodeState, "/free_test/episode_state")
            ros.spin_until(
                lambda: len({s.step for s in states}) >= 3,
                60.0,
                f"three steps of the free-running sim (log: {sim.output()})",
            )
            steps = [s.step for s in states]
            assert steps == sorted(steps) and steps[-1] >= 2
    finally:
        assert sim.stop() == 0, sim.output()


def parameter_call(ros, future):
    ros.spin_until(future.done, 30.0, "a parameter service answer")
    return future.result()


def test_parameters_set_at_run_time_are_converted_validated_or_refused(tmp_path):
    genome = tmp_path / "genome.json"
    genome.write_text(json.dumps({"genes": [0.1] * 55}))
    sim = start(tmp_path, "fb_sim", "sim", "/param_test", "step_timeout:=2", "max_batch:=1e3")
    controller = start(
        tmp_path, "fb_controller", "controller", "/param_test", f"genome_file:={genome}"
    )
    try:
        with RosTestClient("param_test_client") as ros:
            client = AsyncParameterClient(ros.node, "/param_test/sim")
            assert client.wait_for_services(60.0), sim.output()
            values = parameter_call(ros, client.get_parameters(["step_timeout", "max_batch"]))
            assert [v.type for v in values.values] == [
                Parameter.Type.DOUBLE,
                Parameter.Type.INTEGER,
            ]
            assert (values.values[0].double_value, values.values[1].integer_value) == (2.0, 1000)
            # `ros2 param set /param_test/sim step_timeout 3`: an integer for a double.
            results = parameter_call(
                ros,
                client.set_parameters(
                    [
                        Parameter("step_timeout", value=3),
                        Parameter("max_batch", value=0),
                        Parameter("mode", value="free"),
                        Parameter("step_timeout", value="long"),
                    ]
                ),
            )
            ok, out_of_range, read_only, wrong_type = results.results
            assert ok.successful, ok.reason
            assert not out_of_range.successful and "max_batch" in out_of_range.reason
            assert not read_only.successful and "read-only" in read_only.reason
            assert not wrong_type.successful
            values = parameter_call(
                ros, client.get_parameters(["step_timeout", "max_batch", "mode"])
            )
            assert values.values[0].double_value == 3.0 and values.values[1].integer_value == 1000
            assert values.values[2].string_value == "lockstep"
            described = parameter_call(ros, client.describe_parameters(["rate", "task"]))
            rate, task = described.descriptors
            assert rate.read_only and rate.floating_point_range[0].to_value == 1000.0
            assert "steps per second" in rate.description
            assert "source" in task.additional_constraints

            controller_client = AsyncParameterClient(ros.node, "/param_test/controller")
            assert controller_client.wait_for_services(60.0), controller.output()
            [refused] = parameter_call(
                ros,
                controller_client.set_parameters([Parameter("genome_file", value="other.json")]),
            ).results
            assert not refused.successful and "read-only" in refused.reason
    finally:
        assert controller.stop() == 0, controller.output()
        assert sim.stop() == 0, sim.output()


def test_a_step_timeout_set_at_run_time_is_the_one_a_step_waits(tmp_path):
    """No controller runs: a lockstep step gives up after step_timeout, the value set at run time
    (an integer, taken as seconds) and no longer the start's."""
    sim = start(tmp_path, "fb_sim", "sim", "/timeout_test", "step_timeout:=30")
    try:
        with RosTestClient("timeout_test_client") as ros:
            client = AsyncParameterClient(ros.node, "/timeout_test/sim")
            assert client.wait_for_services(60.0), sim.output()
            [result] = parameter_call(
                ros, client.set_parameters([Parameter("step_timeout", value=1)])
            ).results
            assert result.successful, result.reason
            step = ros.call(
                StepSimulation,
                "/timeout_test/step_simulation",
                StepSimulation.Request(steps=1),
                timeout=60.0,
            )
            assert not step.success and step.steps_done == 0
            assert "arrived within 1.0 s" in step.message, step.message
    finally:
        assert sim.stop() == 0, sim.output()
