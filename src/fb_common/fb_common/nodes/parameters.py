"""Node parameters a ROS user can type, validated in one place; one-line errors for executables.

Every fb node declares its parameters here, from a `ParameterSpec` each (default, description,
range or choices, read-only or not). What a user types is accepted as ROS users type it:
`-p rate:=20` and `ros2 param set /sim step_timeout 3` give an integer where a double is
declared; the integer is taken as that double (and an integral double such as `1e5` as an
integer). How, with rclpy's public API only:

- at declaration: the parameter is first declared with `dynamic_typing` (so an override of
  another type does not raise rclpy's InvalidParameterTypeException), its value is checked and
  converted here, then `set_descriptor` installs the real descriptor (the declared type, range,
  read_only, description) with the converted value;
- at run time: a pre-set callback converts integers for doubles (and integral doubles for
  integers) before rclpy checks the type; rclpy then enforces the type, the range and
  read_only, and an on-set callback applies the rules a descriptor cannot say (choices, checks
  such as "a task of this arena"), refusing with a reason.

Once a node has declared all its parameters, `refuse_undeclared(node)` refuses any parameter
given at start (`-p mdoe:=free`, a params file) that the node does not declare, naming the
closest declared one: rclpy itself would ignore it silently.

A value that is not allowed raises `ParameterError`, one line naming the parameter, the value
and what is allowed. `exit_on_user_error` turns it (and the errors of files a user named) into
that one line on stderr and an exit status — 2 for a parameter or option that is not allowed,
1 for an input file that cannot be read or is not valid — instead of a traceback, unless the
environment variable FB_DEBUG=1 asks for the traceback.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import rclpy
import rclpy.utilities
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from fb_common.cli import (
    RUNTIME_ERROR,
    USAGE_ERROR,
    OneLineParser,
    debugging,
    fail,
)

Value = bool | int | float | str

INPUT_ERROR = RUNTIME_ERROR
"""Exit status for an input file (genome, arena, rover, bag) that cannot be read or is wrong."""
ArgumentParser = OneLineParser
"""argparse with one-line errors (fb_common.cli.OneLineParser), for the nodes' options."""

KIND_NAMES = {bool: "a boolean", int: "an integer", float: "a number", str: "a string"}
PARAMETER_TYPES = {
    bool: Parameter.Type.BOOL,
    int: Parameter.Type.INTEGER,
    float: Parameter.Type.DOUBLE,
    str: Parameter.Type.STRING,
}


class ParameterError(ValueError):
    """A parameter value that is not allowed; the message names parameter, value and rule."""

    def __init__(self, name: str, value: Any, problem: str, allowed: str) -> None:
        self.name = name
        self.value = value
        self.problem = problem
        self.allowed = allowed
        super().__init__(f"parameter {name}:={shown(value)} {problem}; allowed: {allowed}")


class InputFileError(ValueError):
    """A file that a parameter or option names cannot be read or is not valid (exits 1, not 2):
    `InputFileError("parameter genome_file", error)`, `InputFileError("--rover-file", error)`."""

    def __init__(self, given_by: str, error: BaseException | str) -> None:
        self.given_by = given_by
        super().__init__(f"{given_by}: {error}")


def shown(value: Any) -> str:
    """A value as a user would recognise it on a command line (strings quoted, so '' shows)."""
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


TYPE_NAMES = {
    Parameter.Type.NOT_SET: "not set",
    Parameter.Type.BOOL: "a boolean",
    Parameter.Type.INTEGER: "an integer",
    Parameter.Type.DOUBLE: "a number",
    Parameter.Type.STRING: "a string",
    Parameter.Type.BYTE_ARRAY: "a list of bytes",
    Parameter.Type.BOOL_ARRAY: "a list of booleans",
    Parameter.Type.INTEGER_ARRAY: "a list of integers",
    Parameter.Type.DOUBLE_ARRAY: "a list of numbers",
    Parameter.Type.STRING_ARRAY: "a list of strings",
}


def kind_of(value: Any) -> str:
    """'an integer', 'a list of strings', ... for a value of any parameter type."""
    try:
        return TYPE_NAMES[Parameter.Type.from_parameter_value(value)]
    except TypeError:
        return f"a {type(value).__name__}"


@dataclass(frozen=True)
class ParameterSpec:
    """One node parameter: its type is the default's (bool, int, float or str).

    `minimum`/`maximum` (inclusive) become the descriptor's range; `choices` the allowed strings;
    `check(value)` returns a reason if a value breaks a rule of its own (or None); `unit` goes
    into the description; `dynamic` parameters may be set at run time (the node reads them when
    it uses them), all others are read_only.
    """

    name: str
    default: Value
    description: str
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] = ()
    check: Callable[[Any], str | None] | None = None
    rule: str = ""
    unit: str = ""
    dynamic: bool = False

    def __post_init__(self) -> None:
        if type(self.default) not in KIND_NAMES:
            raise TypeError(
                f"parameter {self.name}: the default must be a bool, int, float or "
                f"str, not {type(self.default).__name__}"
            )
        if (self.minimum is not None or self.maximum is not None) and self.kind not in (int, float):
            raise TypeError(f"parameter {self.name}: a range needs a number")
        if self.choices and self.kind is not str:
            raise TypeError(f"parameter {self.name}: choices need a string")

    @property
    def kind(self) -> type[Any]:
        """The default's type: bool, int, float or str."""
        return type(self.default)

    @property
    def allowed(self) -> str:
        """What the parameter takes, in words."""
        if self.choices:
            text = "one of " + ", ".join(self.choices)
        else:
            text = KIND_NAMES[self.kind]
            low, high = self.bound(self.minimum), self.bound(self.maximum)
            if low is not None and high is not None:
                text += f" from {low} to {high}"
            elif low is not None:
                text += f" >= {low}"
            elif high is not None:
                text += f" <= {high}"
            if self.unit:
                text += f" {self.unit}"
        return f"{text} ({self.rule})" if self.rule else text

    def bound(self, limit: float | None) -> str | None:
        """A range limit as the parameter's type writes it (100000, not 1e+05)."""
        if limit is None:
            return None
        return str(int(limit)) if self.kind is int else f"{float(limit):g}"

    def converted(self, value: Any) -> Any:
        """`value` as the declared type if it is one a user means by it, else unchanged."""
        if self.kind is float and type(value) is int:
            return float(value)
        if (
            self.kind is int
            and type(value) is float
            and math.isfinite(value)
            and value == int(value)
        ):
            return int(value)
        return value

    def validate(self, given: Any) -> Value:
        """The value converted to the declared type; ParameterError (showing the value as
        given) if it is not allowed."""
        value = self.converted(given)

        def refused(problem: str) -> ParameterError:
            return ParameterError(self.name, given, problem, self.allowed)

        if self.kind is int and type(value) is float:
            raise refused("is not a whole number")
        if type(value) is not self.kind:
            raise refused(f"is {kind_of(value)}")
        if self.kind is float and not math.isfinite(value):
            raise refused("is not finite")
        if (self.minimum is not None and value < self.minimum) or (
            self.maximum is not None and value > self.maximum
        ):
            raise refused("is out of range")
        if self.choices and value not in self.choices:
            raise refused("is not allowed")
        if self.check is not None and (reason := self.check(value)):
            raise refused(reason)
        return value

    def descriptor(self) -> ParameterDescriptor:
        """The descriptor `ros2 param describe` shows: type, description, range, read_only."""
        description = self.description + (f" ({self.unit})" if self.unit else "")
        descriptor = ParameterDescriptor(
            name=self.name,
            type=PARAMETER_TYPES[self.kind].value,
            description=description,
            read_only=not self.dynamic,
        )
        constraints = []
        if self.choices:
            constraints.append("one of: " + ", ".join(self.choices))
        if self.rule:
            constraints.append(self.rule)
        descriptor.additional_constraints = "; ".join(constraints)
        if self.kind is float and (self.minimum is not None or self.maximum is not None):
            descriptor.floating_point_range = [
                FloatingPointRange(
                    from_value=-math.inf if self.minimum is None else float(self.minimum),
                    to_value=math.inf if self.maximum is None else float(self.maximum),
                    step=0.0,
                )
            ]
        if self.kind is int and (self.minimum is not None or self.maximum is not None):
            descriptor.integer_range = [
                IntegerRange(
                    from_value=-(2**63) if self.minimum is None else int(self.minimum),
                    to_value=2**63 - 1 if self.maximum is None else int(self.maximum),
                    step=1,
                )
            ]
        return descriptor


def non_empty(value: str) -> str | None:
    """A `check`: refuses the empty string."""
    return "is empty" if not value else None


class NodeParameters:
    """A node's declared parameters: `declare(spec)` each (in order; a later spec may depend on
    an earlier value), then `params[name]` reads the current, validated value."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self.specs: dict[str, ParameterSpec] = {}
        node.add_pre_set_parameters_callback(self._convert)
        node.add_on_set_parameters_callback(self._validate)

    def declare(self, spec: ParameterSpec) -> Any:
        """Declare `spec` with the value given at start (or its default), checked and converted;
        ParameterError if it is not allowed."""
        raw: Any = self.node.declare_parameter(
            spec.name,
            spec.default,
            ParameterDescriptor(dynamic_typing=True, description=spec.description),
        ).value
        value = spec.validate(raw)
        self.node.set_descriptor(
            spec.name, spec.descriptor(), Parameter(spec.name, value=value).get_parameter_value()
        )
        self.specs[spec.name] = spec
        return value

    def declare_all(self, specs: Sequence[ParameterSpec]) -> dict[str, Any]:
        return {spec.name: self.declare(spec) for spec in specs}

    def __getitem__(self, name: str) -> Any:
        return self.node.get_parameter(name).value

    def _convert(self, parameters: list[Parameter]) -> list[Parameter]:
        """Pre-set callback: an integer for a double becomes that double (and so on)."""
        converted = []
        for parameter in parameters:
            spec = self.specs.get(parameter.name)
            if spec is not None:
                value = spec.converted(parameter.value)
                if type(value) is not type(parameter.value):
                    parameter = Parameter(parameter.name, value=value)
            converted.append(parameter)
        return converted

    def _validate(self, parameters: list[Parameter]) -> SetParametersResult:
        """On-set callback: refuses (with the one-line reason) what `validate` refuses."""
        for parameter in parameters:
            spec = self.specs.get(parameter.name)
            if spec is None:
                continue
            try:
                spec.validate(parameter.value)
            except ParameterError as error:
                return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)


def refuse_undeclared(node: Node) -> None:
    """After `node` has declared all its parameters: ParameterError for a parameter given at
    start (command line, params file, `parameter_overrides`) that it did not declare, naming
    the closest declared name. rclpy keeps those overrides (`Node._parameter_overrides`, the
    values `declare_parameter` takes; rclpy has no public accessor) and otherwise ignores the
    ones never declared."""
    overrides: dict[str, Parameter] = getattr(node, "_parameter_overrides", {})
    undeclared = sorted(name for name in overrides if not node.has_parameter(name))
    if not undeclared:
        return
    name = undeclared[0]
    declared = sorted(node.list_parameters([], 0).names)
    close = difflib.get_close_matches(name, declared, n=1)
    guess = f" (did you mean {close[0]}?)" if close else ""
    raise ParameterError(
        name,
        overrides[name].value,
        f"is not a parameter of node {node.get_fully_qualified_name()}{guess}",
        ", ".join(declared),
    )


# --- one line instead of a traceback -----------------------------------------------------------


@contextmanager
def exit_on_user_error(
    prog: str, input_errors: tuple[type[BaseException], ...] = ()
) -> Iterator[None]:
    """Run an executable's body so that a user's mistake ends it with one line on stderr:
    a ParameterError or bad ROS arguments (see `init`) exit 2; an InputFileError or one of
    `input_errors` (a file that cannot be read or is not valid) exit 1. Every other exception
    is a bug and keeps its traceback; FB_DEBUG=1 keeps every traceback."""
    file_errors: tuple[type[BaseException], ...] = (InputFileError, *input_errors)
    try:
        yield
    except (ParameterError, RosArgumentsError) as error:
        if debugging():
            raise
        fail(prog, str(error), USAGE_ERROR)
    except file_errors as error:
        if debugging():
            raise
        fail(prog, str(error), INPUT_ERROR)


class RosArgumentsError(ValueError):
    """rclpy could not start from the command line's ROS arguments (unknown, or unparsable)."""


@contextmanager
def _ros_arguments() -> Iterator[None]:
    """rclpy's errors for the command line's ROS arguments -> RosArgumentsError (one line)."""
    try:
        yield
    except _rclpy.UnknownROSArgsError as error:
        raise RosArgumentsError(f"unknown ROS arguments: {error}") from error
    except _rclpy.RCLError as error:
        # rcl's message ends with the C source locations: ", at /path/arguments.c:352, ..."
        raise RosArgumentsError(
            "bad ROS arguments: " + re.sub(r"(, at \S+:\d+)+", "", str(error))
        ) from error


def init(args: Sequence[str] | None = None, **kwargs: Any) -> None:
    """rclpy.init, once the ROS arguments are known to parse (RosArgumentsError if not; rcl_init
    would also log a line of its own before raising)."""
    with _ros_arguments():
        rclpy.utilities.remove_ros_args(args=None if args is None else list(args))
    rclpy.init(args=None if args is None else list(args), **kwargs)


def remove_ros_args(args: Sequence[str]) -> list[str]:
    """rclpy.utilities.remove_ros_args; RosArgumentsError as `init`."""
    with _ros_arguments():
        return rclpy.utilities.remove_ros_args(args=list(args))
