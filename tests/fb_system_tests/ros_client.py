"""A test-side rclpy node: service calls with deadlines and topic capture; and `serve`, the
main loop of the test's own stand-in nodes."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

RELIABLE = QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE)


class RosTestClient:
    """Owns rclpy's context for one test: create with `with RosTestClient() as ros:`."""

    def __init__(self, name: str = "fb_test_client") -> None:
        self.name = name

    def __enter__(self) -> RosTestClient:
        rclpy.init()
        self.node: Node = rclpy.create_node(self.name)
        self.clients: dict[str, Any] = {}
        return self

    def __exit__(self, *exc: object) -> None:
        self.node.destroy_node()
        rclpy.shutdown()

    def client(self, srv_type: type, name: str, timeout: float = 60.0):
        """A service client, once the service is there (fails after `timeout`)."""
        if name not in self.clients:
            client = self.node.create_client(srv_type, name)
            deadline = time.monotonic() + timeout
            while not client.wait_for_service(timeout_sec=0.1):
                if time.monotonic() > deadline:
                    raise TimeoutError(f"service {name} not available after {timeout} s")
            self.clients[name] = client
        return self.clients[name]

    def call(self, srv_type: type, name: str, request: Any, timeout: float = 30.0) -> Any:
        """Call a service and return its response (fails if none within `timeout`)."""
        future = self.client(srv_type, name).call_async(request)
        rclpy.spin_until_future_complete(self.node, future, timeout_sec=timeout)
        if not future.done():
            raise TimeoutError(f"no response from {name} within {timeout} s")
        return future.result()

    def capture(self, msg_type: type, topic: str) -> list:
        """Every message received on `topic` from now on (appended while spinning)."""
        received: list = []
        self.node.create_subscription(msg_type, topic, received.append, RELIABLE)
        return received

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            rclpy.spin_once(self.node, timeout_sec=0.02)

    def spin_until(self, condition: Any, timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                raise TimeoutError(f"timed out after {timeout} s waiting for {what}")
            rclpy.spin_once(self.node, timeout_sec=0.02)


def serve(make_node: Callable[[], Node]) -> None:
    """Run the node `make_node()` makes until SIGINT or shutdown (a stand-in node's main)."""
    rclpy.init()
    node = make_node()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
