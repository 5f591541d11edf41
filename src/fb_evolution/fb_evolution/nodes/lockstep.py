"""Drive a genome's episode through the real node graph in lockstep, capturing its topics.

The driver loads the genome into the controller node, resets the simulator for the task and asks
it to step the whole episode; the simulator publishes each step's scans, waits for the
controller's cmd_vel, moves the rover and publishes odometry, /clock and the episode state. Every
message of those topics is captured as it went over the wire (CDR bytes), ready for
fb_evolution.recording.write_bag.
"""

from __future__ import annotations

import struct
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from rclpy.client import Client
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.subscription import Subscription
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import MarkerArray

from fb_common.conversions import quaternion_yaw, time_nanoseconds
from fb_evolution.recording import RecordedMessage, TopicQos
from fb_msgs.msg import EpisodeState, Genome
from fb_msgs.srv import LoadGenome, ResetEpisode, StepSimulation


class LockstepError(RuntimeError):
    """The node graph did not answer (a node is missing, refused a request or timed out)."""


# topic (relative to the simulator's namespace) -> (type, type name, QoS it is offered with)
RECORDED_TOPICS = {
    "ir_scan": (LaserScan, "sensor_msgs/msg/LaserScan", TopicQos(depth=50)),
    "light_scan": (LaserScan, "sensor_msgs/msg/LaserScan", TopicQos(depth=50)),
    "cmd_vel": (TwistStamped, "geometry_msgs/msg/TwistStamped", TopicQos(depth=50)),
    "odom": (Odometry, "nav_msgs/msg/Odometry", TopicQos(depth=50)),
    "episode_state": (EpisodeState, "fb_msgs/msg/EpisodeState", TopicQos(depth=50)),
    "/clock": (Clock, "rosgraph_msgs/msg/Clock", TopicQos(depth=50)),
    "arena": (
        MarkerArray,
        "visualization_msgs/msg/MarkerArray",
        TopicQos(durability="transient_local", depth=1),
    ),
}


# Wall-clock seconds a lockstep step may take beyond the cmd_vel timeout (a step takes about
# 1 ms on a quiet machine, benchmarks/lockstep.py; the allowance covers a heavily loaded one).
STEP_ALLOWANCE = 0.05
# Wall-clock seconds the probe step of the first episode waits for its command before another.
PROBE_TIMEOUT = 1.0
# Per topic, more than an episode's messages (max steps + 1), so none is dropped before it is taken.
HISTORY_DEPTH = 5000


# Where a recorded message's stamp is in its CDR bytes, after the 4-byte encapsulation header:
# every type starts with its stamp (a std_msgs/Header's, or Clock's clock), except MarkerArray,
# whose stamp is its first marker's, after the sequence length (no stamp: 0).
_STAMP_OFFSET = {MarkerArray: 8}
# Plain CDR's encapsulation ids (what rmw writes) -> struct byte order.
_BYTE_ORDERS = {0x0000: ">", 0x0001: "<"}


def _stamp_ns(msg: Any) -> int:
    if isinstance(msg, Clock):
        return time_nanoseconds(msg.clock)
    if isinstance(msg, MarkerArray):
        return time_nanoseconds(msg.markers[0].header.stamp) if msg.markers else 0
    return time_nanoseconds(msg.header.stamp)


def cdr_stamp_ns(data: bytes, msg_type: type) -> int:
    """The stamp, ns, of a recorded message from its CDR bytes, read in place (equal to
    deserialising it: a step's messages are no longer deserialised only for their stamps)."""
    order = _BYTE_ORDERS.get(int.from_bytes(data[:2], "big"))
    if order is None:  # an encoding not seen from rmw: deserialise
        return _stamp_ns(deserialize_message(data, msg_type))
    offset = _STAMP_OFFSET.get(msg_type, 4)
    if msg_type is MarkerArray and struct.unpack_from(order + "I", data, 4)[0] == 0:
        return 0
    sec, nanosec = struct.unpack_from(order + "iI", data, offset)
    return sec * 1_000_000_000 + nanosec


@dataclass
class LockstepEpisode:
    """What one driven episode produced."""

    messages: list[RecordedMessage]
    qos: dict[str, TopicQos]
    final_state: EpisodeState
    poses: np.ndarray  # (steps + 1, 3) from odometry: x m, y m, yaw rad

    @property
    def steps(self) -> int:
        return int(self.final_state.step)


class LockstepDriver:
    """Drives episodes on a simulator + controller pair (both under `namespace`)."""

    def __init__(
        self,
        node: Node,
        namespace: str = "/",
        timeout: float = 30.0,
        discovery_timeout: float = 60.0,
    ) -> None:
        """`timeout`: wall-clock seconds a node may take to answer within an episode;
        `discovery_timeout`: seconds the simulator and controller may take to appear."""
        self.node = node
        self.timeout = timeout
        self.discovery_timeout = discovery_timeout
        prefix = namespace.rstrip("/")
        self.names = {
            topic: topic if topic.startswith("/") else f"{prefix}/{topic}"
            for topic in RECORDED_TOPICS
        }
        # fb_msgs' services are untyped (rosidl-generated): their requests and responses are Any.
        self.load: Client[Any, Any] = node.create_client(LoadGenome, f"{prefix}/load_genome")
        self.reset: Client[Any, Any] = node.create_client(ResetEpisode, f"{prefix}/reset_episode")
        self.step: Client[Any, Any] = node.create_client(
            StepSimulation, f"{prefix}/step_simulation"
        )
        # The subscriptions live on a node of their own that no executor spins: DDS keeps the
        # messages (deep history) and they are taken after the last step, so the recorder takes
        # no CPU from the simulator and controller while they run. They are taken straight from
        # the subscriptions through a wait set, and their stamps read from the CDR bytes: an
        # executor round and a deserialisation per message took a fifth of an episode's time.
        self.recorder = rclpy.create_node(
            f"{node.get_name()}_recorder", context=node.context, start_parameter_services=False
        )
        self.matched = False  # the graph seen (wait_for_publishers without a task)
        self.probed = False  # and a probe step answered (with a task)
        self.captured: dict[str, list[bytes]] = {topic: [] for topic in RECORDED_TOPICS}
        self.subscriptions: dict[str, Subscription] = {}
        for topic, (msg_type, _, qos) in RECORDED_TOPICS.items():
            profile = QoSProfile(depth=HISTORY_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
            if qos.durability == "transient_local":
                profile.durability = DurabilityPolicy.TRANSIENT_LOCAL
            self.subscriptions[topic] = self.recorder.create_subscription(
                msg_type, self.names[topic], lambda msg: None, profile, raw=True
            )
        handle = node.context.handle
        assert handle is not None  # a running node's context is initialised
        self.wait_set = _rclpy.WaitSet(len(self.subscriptions), 0, 0, 0, 0, 0, handle)

    def call(self, client: Client[Any, Any], request: Any, timeout: float) -> Any:
        deadline = time.monotonic() + timeout
        while not client.wait_for_service(timeout_sec=0.1):
            if time.monotonic() > deadline:
                raise LockstepError(
                    f"service {client.srv_name} is not available (is the node running?)"
                )
        future = client.call_async(request)
        rclpy.spin_until_future_complete(
            self.node, future, timeout_sec=max(0.0, deadline - time.monotonic())
        )
        if not future.done():
            raise LockstepError(f"{client.srv_name} did not answer within {timeout} s")
        response: Any = future.result()  # done, so the answer (None only if cancelled)
        if not response.success:
            raise LockstepError(f"{client.srv_name} refused: {response.message}")
        return response

    def captured_count(self) -> int:
        return sum(len(queue) for queue in self.captured.values())

    def drain(self, timeout: float) -> int:
        """Take the recorded messages waiting (waiting up to `timeout` s for a first one);
        returns how many were taken."""
        self.wait_set.clear_entities()
        for subscription in self.subscriptions.values():
            self.wait_set.add_subscription(subscription.handle)
        self.wait_set.wait(max(0, int(timeout * 1e9)))
        ready = set(self.wait_set.get_ready_entities("subscription"))
        count = 0
        for topic, subscription in self.subscriptions.items():
            if subscription.handle.pointer not in ready:
                continue
            queue, msg_type = self.captured[topic], subscription.msg_type
            while (taken := subscription.handle.take_message(msg_type, True)) is not None:
                queue.append(taken[0])
                count += 1
        return count

    def wait_for_publishers(self, task: str | None = None) -> None:
        """Until every recorded topic is matched (messages before that would be lost) and the
        controller is on the graph; with `task`, until a probe step on it is answered too."""
        if self.probed or (self.matched and task is None):
            return
        deadline = time.monotonic() + self.discovery_timeout
        needed = [t for t in self.names if t != "cmd_vel"]
        while any(self.subscriptions[t].get_publisher_count() == 0 for t in needed):
            if time.monotonic() > deadline:
                missing = [
                    self.names[t]
                    for t in needed
                    if self.subscriptions[t].get_publisher_count() == 0
                ]
                raise LockstepError(
                    f"no publisher on {', '.join(missing)} (is the simulator running?)"
                )
            time.sleep(0.05)
        # The controller too: its scan subscriptions and its cmd_vel publisher on the graph (a
        # step whose scans reach no controller waits for a command that never comes).
        scans = [self.names["ir_scan"], self.names["light_scan"]]
        while (
            any(self.recorder.count_subscribers(name) < 2 for name in scans)
            or self.subscriptions["cmd_vel"].get_publisher_count() == 0
        ):
            if time.monotonic() > deadline:
                raise LockstepError(
                    f"no controller subscribed to {', '.join(scans)} and "
                    f"publishing {self.names['cmd_vel']} (is it running?)"
                )
            time.sleep(0.05)
        if task is None:
            if not self.matched:
                time.sleep(0.3)  # let the publishers' side match the new subscriptions
        else:
            self.probe(task, deadline)
            self.probed = True
        self.matched = True

    def probe(self, task: str, deadline: float) -> None:
        """Reset and step once until the step is answered: the graph above is what this process
        sees, and a scan or command sent before the simulator and controller have matched each
        other is lost (the step would wait for it to the end of its timeout)."""
        while True:
            self.call(self.reset, ResetEpisode.Request(task=task), 10.0)
            request = StepSimulation.Request(steps=1, timeout=PROBE_TIMEOUT)
            try:
                self.call(self.step, request, self.timeout + PROBE_TIMEOUT)
            except LockstepError as error:
                if "no cmd_vel stamped" not in str(error) or time.monotonic() > deadline:
                    raise
            else:
                return

    def drive(
        self, genome: np.ndarray, task: str, seed: int = 0, steps: int | None = None
    ) -> LockstepEpisode:
        """One episode of `genome` on `task`, to its end (or `steps` steps)."""
        self.wait_for_publishers(task)
        self.call(
            self.load, LoadGenome.Request(genome=Genome(genes=np.asarray(genome, float))), 10.0
        )
        while self.drain(0.0):  # whatever an earlier episode left
            pass
        for queue in self.captured.values():
            queue.clear()
        reset = self.call(self.reset, ResetEpisode.Request(task=task, seed=seed), 10.0)
        max_steps = int(steps or reset.state.max_steps)
        step = self.call(
            self.step,
            StepSimulation.Request(steps=max_steps, timeout=self.timeout),
            self.timeout + STEP_ALLOWANCE * max_steps,
        )
        done = int(step.steps_done)
        expected = {
            "ir_scan": done,
            "light_scan": done,
            "cmd_vel": done,
            "odom": done + 1,
            "episode_state": done + 1,
            "/clock": done + 1,
        }
        deadline = time.monotonic() + self.timeout
        while (
            any(len(self.captured[t]) < n for t, n in expected.items())
            or not self.captured["arena"]
        ):
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                counts = {t: len(q) for t, q in self.captured.items()}
                raise LockstepError(
                    f"messages of the episode missing after {self.timeout} s: "
                    f"got {counts}, expected {expected}"
                )
            self.drain(remaining)
        messages = []
        poses = []
        for topic, queue in self.captured.items():
            msg_type, type_name, _ = RECORDED_TOPICS[topic]
            name = self.names[topic]
            for data in queue:
                messages.append(
                    RecordedMessage(name, type_name, bytes(data), cdr_stamp_ns(data, msg_type))
                )
                if topic == "odom":
                    msg = deserialize_message(data, msg_type)
                    poses.append(
                        (
                            msg.pose.pose.position.x,
                            msg.pose.pose.position.y,
                            quaternion_yaw(msg.pose.pose.orientation),
                        )
                    )
        messages.sort(key=lambda m: m.log_time_ns)
        qos = {self.names[t]: q for t, (_, _, q) in RECORDED_TOPICS.items()}
        return LockstepEpisode(messages, qos, step.state, np.array(poses))

    def destroy(self) -> None:
        self.wait_set.destroy_when_not_in_use()
        self.recorder.destroy_node()
