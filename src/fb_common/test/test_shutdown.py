"""fb_common.nodes.shutdown: which errors out of a spin are a clean stop."""

import rclpy
from rclpy.executors import ExternalShutdownException

from fb_common.nodes.shutdown import RCLError, ended_by_shutdown


def test_ctrl_c_and_external_shutdown_are_clean_stops_other_errors_are_not():
    assert ended_by_shutdown(KeyboardInterrupt())
    assert ended_by_shutdown(ExternalShutdownException())
    assert not ended_by_shutdown(ValueError("a bug"))
    assert not ended_by_shutdown(SystemExit(2))


def test_an_rcl_error_is_a_clean_stop_only_once_the_context_is_shut_down():
    rclpy.init()
    try:
        assert not ended_by_shutdown(RCLError("failed to initialize wait set"))
    finally:
        rclpy.shutdown()
    assert ended_by_shutdown(RCLError("failed to initialize wait set"))
