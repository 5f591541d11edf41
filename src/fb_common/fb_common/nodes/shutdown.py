"""How a node's spin ends without a traceback: Ctrl-C, SIGTERM, or rclpy shut down under it.

rclpy's signal handler shuts the context down from the signal; if that lands while the executor
is between its check of the context and building its wait set, spin raises RCLError ("the given
context is not valid") instead of ExternalShutdownException. That is the same clean stop, and
every node's main treats it so through `ended_by_shutdown`.
"""

from __future__ import annotations

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation

RCLError = rclpy_implementation.RCLError
"""rclpy's error type (its C extension's; rclpy raises it from the executor)."""


def ended_by_shutdown(error: BaseException) -> bool:
    """True if `error`, raised out of a node's spin, is a clean stop: Ctrl-C, an external
    shutdown, or an rclpy error raised because the context had already been shut down."""
    if isinstance(error, KeyboardInterrupt | ExternalShutdownException):
        return True
    return isinstance(error, RCLError) and not rclpy.ok()


__all__ = ["ended_by_shutdown"]
