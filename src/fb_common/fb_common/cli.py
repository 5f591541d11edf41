"""What every command line of fb shares (the front ends `acceptance`, `families`, `library`,
`report`, and through fb_common.nodes.parameters the nodes' `evolve`, `study`, `replay`,
`monitor`, `bridge`): argparse types whose errors read naturally, a parser whose errors are one
line, and the rule for the project's own errors: one line on stderr and an exit status (2 bad
usage or input, 1 a failure at run time), the traceback only when the environment variable
FB_DEBUG=1 asks for it. No rclpy."""

from __future__ import annotations

import argparse
import os
import shlex
import sys
from typing import NoReturn

USAGE_ERROR = 2
"""Exit status for bad usage or bad input (as argparse exits)."""
RUNTIME_ERROR = 1
"""Exit status for a failure at run time."""
DEBUG_VARIABLE = "FB_DEBUG"
LAUNCHER_VARIABLE = "FB_RUN"
"""Set by the workspace's ./run to the way it was invoked (e.g. `./run`): the commands fb prints
for the user to type (`user_command`) start with it, so that they work as printed."""


def debugging() -> bool:
    """FB_DEBUG=1 (or any value but empty and 0): tracebacks instead of one-line errors."""
    return os.environ.get(DEBUG_VARIABLE, "") not in ("", "0")


def fail(prog: str, message: str, status: int) -> NoReturn:
    """Print `prog: error: message` as one line on stderr and exit with `status`."""
    print(f"{prog}: error: {one_line(message)}", file=sys.stderr, flush=True)
    raise SystemExit(status)


def user_command(program: str, *args: str, package: str = "fb_evolution") -> str:
    """The command line that runs `program` with `args` here, as the user types it (quoted for a
    POSIX shell): `./run evolve --resume runs/x` on the pip set-up (./run sets FB_RUN),
    `ros2 run fb_evolution evolve --resume runs/x` on a ROS 2 install."""
    launcher = os.environ.get(LAUNCHER_VARIABLE, "")
    head = [launcher, program] if launcher else ["ros2", "run", package, program]
    return shlex.join([*head, *args])


def one_line(text: str) -> str:
    """A message on one line (YAML's and other libraries' errors span several)."""
    return " ".join(text.split())


def report_error(prog: str, error: BaseException | str, status: int) -> int:
    """Print `prog: error: message` as one line on stderr and return `status`; with FB_DEBUG=1
    an exception is raised again instead (its traceback shows)."""
    if isinstance(error, BaseException) and debugging():
        raise error
    print(f"{prog}: error: {one_line(str(error))}", file=sys.stderr, flush=True)
    return status


class OneLineParser(argparse.ArgumentParser):
    """argparse whose errors (of every subcommand: subparsers take the parent's class) are one
    line, `prog: error: --trails: expected a positive integer, got 'x' (see `prog generate
    --help`)`, exit 2, instead of the usage text followed by the error."""

    def error(self, message: str) -> NoReturn:
        prog = self.prog.split()[0]
        message = message.removeprefix("argument ")
        self.exit(USAGE_ERROR, f"{prog}: error: {one_line(message)} (see `{self.prog} --help`)\n")


def _number(text: str, convert: type[int] | type[float], expected: str) -> int | float:
    try:
        value: int | float = convert(text)
        return value
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    value = _number(text, int, "a positive integer")
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return int(value)


def positive_seconds(text: str) -> float:
    """argparse type: a positive number of seconds."""
    value = _number(text, float, "a positive number of seconds")
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return float(value)


def seed_value(text: str) -> int:
    """argparse type: a seed, an integer >= 0."""
    value = _number(text, int, "a seed (an integer >= 0)")
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a seed (an integer >= 0), got {text!r}")
    return int(value)


def fraction(text: str) -> float:
    """argparse type: a fraction in [0, 1]."""
    value = _number(text, float, "a fraction in [0, 1]")
    if not 0 <= value <= 1:
        raise argparse.ArgumentTypeError(f"expected a fraction in [0, 1], got {text!r}")
    return float(value)


def length(text: str) -> float:
    """argparse type: a positive length in m."""
    value = _number(text, float, "a positive length in m")
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive length in m, got {text!r}")
    return float(value)
