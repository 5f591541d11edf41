"""fb_common.nodes.parameters: what users type is accepted as they mean it, what is not
allowed is refused with one line naming parameter, value and rule, at start and at run time,
and executables turn those errors into one line and an exit status."""

import math

import pytest
import rclpy
from rcl_interfaces.msg import ParameterType
from rclpy.context import Context
from rclpy.parameter import Parameter

from fb_common import cli
from fb_common.nodes import parameters
from fb_common.nodes.parameters import (
    InputFileError,
    NodeParameters,
    ParameterError,
    ParameterSpec,
    RosArgumentsError,
)

RATE = ParameterSpec("rate", 10.0, "steps per second", minimum=0.01, maximum=1000.0, unit="Hz")
BATCH = ParameterSpec(
    "max_batch", 100_000, "most genomes", minimum=1, maximum=10_000_000, dynamic=True
)
TIMEOUT = ParameterSpec(
    "step_timeout", 5.0, "seconds to wait", minimum=0.001, maximum=3600.0, dynamic=True
)
MODE = ParameterSpec("mode", "lockstep", "how steps happen", choices=("lockstep", "free"))
SPEED = ParameterSpec("speed", "slow", "how fast", choices=("slow", "fast"), dynamic=True)
FRAME = ParameterSpec("frame", "odom", "a frame id", check=parameters.non_empty, rule="not empty")
SPECS = (RATE, BATCH, TIMEOUT, MODE, SPEED, FRAME)


# --- ParameterSpec.validate ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("spec", "given", "taken"),
    [
        (RATE, 20, 20.0),
        (RATE, 0.5, 0.5),
        (RATE, 1000, 1000.0),
        (BATCH, 1e5, 100_000),
        (BATCH, 1, 1),
        (MODE, "free", "free"),
        (FRAME, "map", "map"),
    ],
)
def test_what_users_type_is_taken_as_the_declared_type(spec, given, taken):
    value = spec.validate(given)
    assert value == taken and type(value) is type(spec.default)


@pytest.mark.parametrize(
    ("spec", "given", "problem"),
    [
        (RATE, 0, "is out of range"),
        (RATE, 1000.5, "is out of range"),
        (RATE, "fast", "is a string"),
        (RATE, True, "is a boolean"),
        (RATE, math.nan, "is not finite"),
        (RATE, [1, 2], "is a list of integers"),
        (BATCH, 2.5, "is not a whole number"),
        (BATCH, 0, "is out of range"),
        (BATCH, "10", "is a string"),
        (MODE, "fre", "is not allowed"),
        (MODE, 3, "is an integer"),
        (FRAME, "", "is empty"),
    ],
)
def test_a_value_not_allowed_is_one_line_naming_parameter_value_and_rule(spec, given, problem):
    with pytest.raises(ParameterError) as caught:
        spec.validate(given)
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith(f"parameter {spec.name}:={parameters.shown(given)} {problem}; ")
    assert message.endswith(f"allowed: {spec.allowed}")
    assert caught.value.name == spec.name


def test_allowed_says_the_range_choices_and_rule():
    assert RATE.allowed == "a number from 0.01 to 1000 Hz"
    assert BATCH.allowed == "an integer from 1 to 10000000"
    assert MODE.allowed == "one of lockstep, free"
    assert FRAME.allowed == "a string (not empty)"


def test_a_spec_that_cannot_work_is_refused_when_written():
    with pytest.raises(TypeError):
        ParameterSpec("x", None, "no type")
    with pytest.raises(TypeError):
        ParameterSpec("x", "a", "a range on a string", minimum=0)
    with pytest.raises(TypeError):
        ParameterSpec("x", 1.0, "choices of a number", choices=("1",))


# --- on a node ------------------------------------------------------------------------------------


@pytest.fixture
def context():
    context = Context()
    rclpy.init(context=context)
    yield context
    rclpy.shutdown(context=context)


def make_node(context, *overrides):
    args = ["--ros-args", *[part for o in overrides for part in ("-p", o)]] if overrides else []
    node = rclpy.create_node(
        "parameters_test", context=context, cli_args=args, start_parameter_services=False
    )
    return node, NodeParameters(node)


def test_an_integer_override_of_a_double_is_declared_as_that_double(context):
    node, params = make_node(context, "rate:=20", "max_batch:=1000", "mode:=free")
    try:
        values = params.declare_all(SPECS)
        assert values["rate"] == 20.0 and type(values["rate"]) is float
        assert params["rate"] == 20.0 and type(params["rate"]) is float
        assert node.get_parameter("rate").type_ == Parameter.Type.DOUBLE
        assert values["max_batch"] == 1000 and values["mode"] == "free"
        assert params["step_timeout"] == 5.0  # the default
    finally:
        node.destroy_node()


def test_declared_descriptors_carry_type_range_description_and_read_only(context):
    node, params = make_node(context)
    try:
        params.declare_all(SPECS)
        rate = node.describe_parameter("rate")
        assert rate.type == ParameterType.PARAMETER_DOUBLE and rate.dynamic_typing is False
        assert rate.read_only is True
        assert rate.description == "steps per second (Hz)"
        assert (rate.floating_point_range[0].from_value, rate.floating_point_range[0].to_value) == (
            0.01,
            1000.0,
        )
        batch = node.describe_parameter("max_batch")
        assert batch.type == ParameterType.PARAMETER_INTEGER and batch.read_only is False
        assert (batch.integer_range[0].from_value, batch.integer_range[0].to_value) == (
            1,
            10_000_000,
        )
        assert node.describe_parameter("mode").additional_constraints == ("one of: lockstep, free")
    finally:
        node.destroy_node()


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        ("rate:=0", "parameter rate:=0 is out of range; allowed: a number from 0.01 to 1000 Hz"),
        ("rate:=abc", "parameter rate:='abc' is a string; allowed: a number from 0.01 to 1000 Hz"),
        ("mode:=fre", "parameter mode:='fre' is not allowed; allowed: one of lockstep, free"),
        (
            "max_batch:=2.5",
            "parameter max_batch:=2.5 is not a whole number; allowed: an integer "
            "from 1 to 10000000",
        ),
    ],
)
def test_a_bad_override_is_refused_at_declaration(context, override, expected):
    node, params = make_node(context, override)
    try:
        with pytest.raises(ParameterError) as caught:
            params.declare_all(SPECS)
        assert str(caught.value) == expected
    finally:
        node.destroy_node()


def test_run_time_sets_are_converted_validated_or_refused_as_read_only(context):
    node, params = make_node(context)
    try:
        params.declare_all(SPECS)
        # An integer for a double (ros2 param set /sim step_timeout 3): taken as 3.0.
        [result] = node.set_parameters([Parameter("step_timeout", value=3)])
        assert result.successful, result.reason
        assert params["step_timeout"] == 3.0 and type(params["step_timeout"]) is float
        [result] = node.set_parameters([Parameter("max_batch", value=500.0)])
        assert result.successful and params["max_batch"] == 500
        # Out of range, wrong type, not a choice: refused with a reason, the value stays.
        [result] = node.set_parameters([Parameter("max_batch", value=0)])
        assert not result.successful and "max_batch" in result.reason
        [result] = node.set_parameters([Parameter("step_timeout", value="long")])
        assert not result.successful and params["step_timeout"] == 3.0
        [result] = node.set_parameters([Parameter("speed", value="warp")])
        assert not result.successful
        assert result.reason == (
            "parameter speed:='warp' is not allowed; allowed: one of slow, fast"
        )
        assert params["speed"] == "slow" and params["max_batch"] == 500
        # Read at start only: read-only.
        [result] = node.set_parameters([Parameter("rate", value=5.0)])
        assert not result.successful and "read-only" in result.reason
        assert params["rate"] == 10.0
    finally:
        node.destroy_node()


def test_a_parameter_the_node_does_not_declare_is_refused_with_the_closest_name(context, tmp_path):
    node, params = make_node(context, "rate:=20", "mdoe:=free")
    try:
        params.declare_all(SPECS)
        with pytest.raises(ParameterError) as caught:
            parameters.refuse_undeclared(node)
        assert str(caught.value) == (
            "parameter mdoe:='free' is not a parameter of node /parameters_test (did you mean "
            "mode?); allowed: frame, max_batch, mode, rate, speed, "
            "start_type_description_service, step_timeout, use_sim_time"
        )
    finally:
        node.destroy_node()
    params_file = tmp_path / "params.yaml"  # a params file: the same
    params_file.write_text("parameters_test:\n  ros__parameters:\n    frame: map\n    xyz: 3\n")
    node = rclpy.create_node(
        "parameters_test",
        context=context,
        start_parameter_services=False,
        cli_args=["--ros-args", "--params-file", str(params_file)],
    )
    try:
        NodeParameters(node).declare_all(SPECS)
        with pytest.raises(
            ParameterError,
            match=r"^parameter xyz:=3 is not a parameter of node "
            r"/parameters_test; allowed: frame, ",
        ):
            parameters.refuse_undeclared(node)
    finally:
        node.destroy_node()
    node, params = make_node(context, "rate:=20", "mode:=free", "use_sim_time:=true")
    try:
        params.declare_all(SPECS)
        parameters.refuse_undeclared(node)  # every one declared (use_sim_time by rclpy)
    finally:
        node.destroy_node()


def exit_status(capsys, error, input_errors=()):
    with pytest.raises(SystemExit) as caught, parameters.exit_on_user_error("prog", input_errors):
        raise error
    return caught.value.code, capsys.readouterr().err


def test_a_parameter_error_exits_2_with_one_line(capsys, monkeypatch):
    monkeypatch.delenv(cli.DEBUG_VARIABLE, raising=False)
    status, err = exit_status(capsys, ParameterError("rate", 0, "is out of range", "> 0"))
    assert status == 2
    assert err == "prog: error: parameter rate:=0 is out of range; allowed: > 0\n"


def test_a_bad_input_file_exits_1_with_one_line(capsys, monkeypatch):
    monkeypatch.delenv(cli.DEBUG_VARIABLE, raising=False)
    status, err = exit_status(
        capsys, InputFileError("parameter genome_file", "x.yaml: not valid\n  at line 3")
    )
    assert (status, err) == (1, "prog: error: parameter genome_file: x.yaml: not valid at line 3\n")
    status, err = exit_status(capsys, KeyError("no such bag"), (KeyError,))
    assert (status, err) == (1, "prog: error: 'no such bag'\n")


def test_other_errors_and_fb_debug_keep_the_traceback(capsys, monkeypatch):
    monkeypatch.delenv(cli.DEBUG_VARIABLE, raising=False)
    with pytest.raises(ZeroDivisionError), parameters.exit_on_user_error("prog"):
        raise ZeroDivisionError("a bug")
    monkeypatch.setenv(cli.DEBUG_VARIABLE, "1")
    with pytest.raises(ParameterError), parameters.exit_on_user_error("prog"):
        raise ParameterError("rate", 0, "is out of range", "> 0")
    monkeypatch.setenv(cli.DEBUG_VARIABLE, "0")
    assert exit_status(capsys, InputFileError("--rover-file", "bad"))[0] == 1


def test_bad_ros_arguments_are_one_line(capsys):
    with pytest.raises(RosArgumentsError) as caught:
        parameters.init(["prog", "--ros-args", "-p", "rate"], context=Context())
    message = str(caught.value)
    assert message.startswith("bad ROS arguments: ") and "'-p rate'" in message
    assert "\n" not in message and ".c:" not in message
    with pytest.raises(RosArgumentsError, match=r"unknown ROS arguments: .*--bogus"):
        parameters.remove_ros_args(["prog", "--ros-args", "--bogus"])
    assert parameters.remove_ros_args(["prog", "x", "--ros-args", "-p", "a:=1"]) == ["prog", "x"]


def test_argument_parser_errors_are_one_line(capsys):
    parser = parameters.ArgumentParser(prog="tool")
    parser.add_argument("--rate", type=float)
    with pytest.raises(SystemExit) as caught:
        parser.parse_args(["--rate", "fast"])
    assert caught.value.code == 2
    assert capsys.readouterr().err == (
        "tool: error: --rate: invalid float value: 'fast' (see `tool --help`)\n"
    )
