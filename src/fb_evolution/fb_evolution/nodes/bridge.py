"""The bridge node: the simulator's topics, live in Foxglove (its WebSocket protocol).

Subscribes to the topics a recorded bag holds (fb_evolution.nodes.lockstep.RECORDED_TOPICS:
ir_scan, light_scan, cmd_vel, odom, episode_state, arena, /clock; relative names resolve under
the node's namespace, so `-r __ns:=/w1` watches the simulator /w1) and serves them with
fb_evolution.live: the received CDR bytes with the ROS 2 message definitions as schemas, plus /tf
and the /path so far derived from odom as the bags derive them, on ws://127.0.0.1:8765 by
default. Open it in Foxglove (Open connection -> Foxglove WebSocket) with the layout
share/fb_evolution/foxglove/fb_layout.json, the same layout as for the recorded bags.

Parameters: `host`, `port` (PARAMETERS below; `--host`, `--port` set them too and win over
`-p`). A value that is not allowed exits 2, a port that cannot be served exits 1, each with one
line on stderr (FB_DEBUG=1: the traceback).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from fb_common.nodes import parameters
from fb_common.nodes.parameters import ParameterSpec
from fb_common.nodes.shutdown import ended_by_shutdown
from fb_evolution.live import (
    DEFAULT_HOST,
    DEFAULT_PORT,
    LiveFeed,
    LiveTopic,
    LiveView,
    LiveViewError,
    PortTaken,
    layout_path,
    port_hint,
)
from fb_evolution.nodes.lockstep import RECORDED_TOPICS
from fb_evolution.processes import ChildProcess, python_module

PARAMETERS = (
    ParameterSpec(
        "host",
        DEFAULT_HOST,
        "address the Foxglove WebSocket server binds to (keep 127.0.0.1 unless the "
        "viewer is on another host)",
        check=parameters.non_empty,
        rule="not empty",
    ),
    ParameterSpec(
        "port",
        DEFAULT_PORT,
        "port of the Foxglove WebSocket server; 0: any free port (the one taken is printed)",
        minimum=0,
        maximum=65535,
    ),
)
SERVING = "bridge: serving the live view on "
"""The line the bridge prints (stdout) once it serves, followed by its ws:// URL."""
SUBSCRIBED = "a Foxglove client subscribed to "
"""The bridge logs it, followed by the topic, whenever a client subscribes to a channel."""
SUBSCRIPTION_DEPTH = 100


def build_parser() -> argparse.ArgumentParser:
    parser = parameters.ArgumentParser(
        prog="bridge",
        description="Serve the simulator's topics (scans, odometry, arena, episode state, "
        "/clock, cmd_vel, and /tf and /path derived from odometry) to Foxglove over "
        "its WebSocket protocol. ROS arguments (--ros-args -r __ns:=/w1, "
        "-p port:=9000) apply.",
    )
    parser.add_argument("--host", help=f"address to bind (default: {DEFAULT_HOST}; parameter host)")
    parser.add_argument(
        "--port",
        type=int,
        help=f"port to serve on, 0 for any free one (default: {DEFAULT_PORT}; parameter port)",
    )
    return parser


class BridgeNode(Node):
    """One raw subscription per recorded topic, each message handed to the live view."""

    def __init__(self, overrides: Sequence[Parameter] = ()) -> None:
        super().__init__("bridge", parameter_overrides=list(overrides))
        try:
            self.params = parameters.NodeParameters(self)
            self.params.declare_all(PARAMETERS)
            parameters.refuse_undeclared(self)
            topics, profiles = [], {}
            for topic, (_, type_name, qos) in RECORDED_TOPICS.items():
                name = self.resolve_topic_name(topic)
                latched = qos.durability == "transient_local"
                topics.append(LiveTopic(name, type_name, latched))
                profiles[name] = QoSProfile(
                    depth=max(qos.depth, 1) if latched else SUBSCRIPTION_DEPTH,
                    reliability=ReliabilityPolicy.RELIABLE,
                    durability=(
                        DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE
                    ),
                )
            self.view = LiveView(
                LiveFeed(topics), self.params["host"], self.params["port"], on_client=self.on_client
            )
        except BaseException:
            self.destroy_node()
            raise
        for (msg_type, _, _), live in zip(RECORDED_TOPICS.values(), topics, strict=True):
            self.create_subscription(
                msg_type, live.name, self.forwarder(live.name), profiles[live.name], raw=True
            )

    def forwarder(self, topic: str) -> Callable[[bytes], None]:
        return lambda data: self.view.publish(topic, data)

    def on_client(self, client_id: int, topic: str, subscribed: bool) -> None:
        if subscribed:
            self.get_logger().info(f"{SUBSCRIBED}{topic} (client {client_id})")

    def destroy_node(self) -> None:
        if hasattr(self, "view"):
            self.view.close()
        super().destroy_node()


def main(args: Sequence[str] | None = None) -> None:
    """Entry point of `ros2 run fb_evolution bridge`."""
    with parameters.exit_on_user_error("bridge", (LiveViewError,)):
        argv = list(sys.argv if args is None else args)
        options = build_parser().parse_args(parameters.remove_ros_args(argv)[1:])
        overrides = [
            Parameter(name, value=value)
            for name, value in (("host", options.host), ("port", options.port))
            if value is not None
        ]
        parameters.init(argv)
        node = None
        try:
            try:
                node = BridgeNode(overrides)
            except PortTaken as error:
                raise LiveViewError(f"{error}; {port_hint('--port')}") from error
            print(f"{SERVING}{node.view.url}", flush=True)
            print(
                f"bridge: in Foxglove, Open connection -> Foxglove WebSocket -> "
                f"{node.view.url}, with the layout {layout_path()}",
                flush=True,
            )
            executor = SingleThreadedExecutor()
            executor.add_node(node)
            executor.spin()
        except BaseException as error:
            if not ended_by_shutdown(error):
                raise
        finally:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()


class BridgeProcess:
    """A bridge in a child process (what `replay --live` starts; fb_evolution.processes), its
    output in `log_path`; `ros_args` are its ROS arguments (e.g. ["-r", "__ns:=/w1"])."""

    def __init__(
        self,
        log_path: Path,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        ros_args: Sequence[str] = (),
        env: dict[str, str] | None = None,
        pass_fds: Sequence[int] = (),
        port_option: str = "--live-port",
    ) -> None:
        """`port_option`: the option of the program that starts it (evolve's and replay's
        --live-port) that its error for a taken port names."""
        self.port_option = port_option
        argv = ["--host", host, "--port", str(port)]
        if ros_args:
            argv += ["--ros-args", *ros_args]
        self.process = ChildProcess(
            python_module("fb_evolution.nodes.bridge", *argv), log_path, env=env, pass_fds=pass_fds
        )
        self.temporary: Path | None = None  # removed by stop() (start_beside's log directory)

    def _failure(self, what: str) -> LiveViewError:
        lines = [line for line in self.process.output().splitlines() if line.strip()]
        last = lines[-1] if lines else "no output"
        hint = port_hint("--port")
        if hint in last:  # the bridge's own words name its option, not this program's
            last = last.replace(f"; {hint}", "")
            return PortTaken(
                f"the bridge {what} ({last}; log: {self.process.log_path}); "
                f"{port_hint(self.port_option)}"
            )
        return LiveViewError(f"the bridge {what} ({last}; log: {self.process.log_path})")

    def wait_until_serving(self, timeout: float = 60.0) -> str:
        """The URL it serves, once it does; LiveViewError if it exits or `timeout` s pass."""
        deadline = time.monotonic() + timeout
        while (found := re.search(re.escape(SERVING) + r"(\S+)", self.process.output())) is None:
            if not self.process.alive():
                raise self._failure(f"exited with status {self.process.popen.returncode}")
            if time.monotonic() > deadline:
                raise self._failure(f"did not start serving within {timeout} s")
            time.sleep(0.05)
        return found.group(1)

    def client_subscribed(self) -> bool:
        """Whether a Foxglove client has subscribed to one of its channels."""
        return SUBSCRIBED in self.process.output()

    def wait_for_client(self, stopped: Callable[[], bool] = lambda: False) -> bool:
        """Until a Foxglove client subscribes (True) or `stopped()` (False); LiveViewError if
        the bridge exits."""
        while not self.client_subscribed():
            if not self.process.alive():
                raise self._failure(f"exited with status {self.process.popen.returncode}")
            if stopped():
                return False
            time.sleep(0.05)
        return True

    def stop(self) -> int | None:
        status = self.process.stop()
        if self.temporary is not None:
            shutil.rmtree(self.temporary, ignore_errors=True)
        return status


def bridge_topics() -> set[str]:
    """The topics a bridge in the root namespace subscribes to (fully qualified)."""
    return {topic if topic.startswith("/") else "/" + topic for topic in RECORDED_TOPICS}


def start_beside(
    node: Node,
    publishers: Mapping[str, Publisher],
    port: int = DEFAULT_PORT,
    stopped: Callable[[], bool] = lambda: False,
    announce: Callable[[str], None] = print,
) -> BridgeProcess | None:
    """A bridge beside `node`, which publishes `publishers` (topic -> publisher; `replay
    --live`): started (its log in a temporary directory), serving on `port`, subscribed to
    those of its topics over DDS, and a Foxglove client subscribed to it; None if `stopped()`
    first. `announce` gets the lines telling the user where to connect."""
    temporary = Path(tempfile.mkdtemp(prefix="fb-bridge-"))
    # A name of its own: other subscribers of the topics (a controller, another bridge) must
    # not pass for it.
    name = f"bridge_{os.getpid()}"
    bridge = BridgeProcess(temporary / "bridge.log", port=port, ros_args=["-r", f"__node:={name}"])
    bridge.temporary = temporary

    def matched(topic: str, publisher: Publisher) -> bool:
        subscriptions = node.get_subscriptions_info_by_topic(topic)
        return any(
            info.node_name == name for info in subscriptions
        ) and publisher.get_subscription_count() >= len(subscriptions)

    try:
        url = bridge.wait_until_serving()
        served = {t: p for t, p in publishers.items() if t in bridge_topics()}
        deadline = time.monotonic() + 60.0
        while not all(matched(topic, publisher) for topic, publisher in served.items()):
            if not bridge.process.alive() or time.monotonic() > deadline:
                raise bridge._failure("did not subscribe to the topics within 60 s")
            if stopped():
                bridge.stop()
                return None
            time.sleep(0.05)
        announce(
            f"live view on {url}: in Foxglove, Open connection -> Foxglove WebSocket -> "
            f"{url}, with the layout {layout_path()}"
        )
        announce("waiting for a Foxglove client to subscribe (Ctrl-C to stop)")
        if not bridge.wait_for_client(stopped):
            bridge.stop()
            return None
    except BaseException:
        bridge.stop()
        raise
    return bridge


if __name__ == "__main__":
    main()
