"""Drive a genome's episode through the real node graph in lockstep, capturing its topics.

The driver loads the genome into the controller node, resets the simulator for the task and asks
it to step the whole episode; the simulator publishes each step's scans, waits for the
controller's cmd_vel, moves the rover and publishes odometry, /clock and the episode state. Every
message of those topics is captured as it went over the wire (CDR bytes), ready for
fb_evolution.recording.write_bag.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import rclpy
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import MarkerArray

from fb_controller.nodes.conversions import quaternion_yaw, time_nanoseconds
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
    "arena": (MarkerArray, "visualization_msgs/msg/MarkerArray",
              TopicQos(durability="transient_local", depth=1)),
}


# Wall-clock seconds a lockstep step may take beyond the cmd_vel timeout (a step takes ~3 ms).
STEP_ALLOWANCE = 0.05
# Per topic, more than an episode's messages (max steps + 1), so none is dropped before it is taken.
HISTORY_DEPTH = 5000


def _stamp_ns(msg: object) -> int:
    if isinstance(msg, Clock):
        return time_nanoseconds(msg.clock)
    if isinstance(msg, MarkerArray):
        return time_nanoseconds(msg.markers[0].header.stamp) if msg.markers else 0
    return time_nanoseconds(msg.header.stamp)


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

    def __init__(self, node: Node, namespace: str = "/", timeout: float = 30.0,
                 discovery_timeout: float = 60.0) -> None:
        """`timeout`: wall-clock seconds a node may take to answer within an episode;
        `discovery_timeout`: seconds the simulator and controller may take to appear."""
        self.node = node
        self.timeout = timeout
        self.discovery_timeout = discovery_timeout
        prefix = namespace.rstrip("/")
        self.names = {topic: topic if topic.startswith("/") else f"{prefix}/{topic}"
                      for topic in RECORDED_TOPICS}
        self.load = node.create_client(LoadGenome, f"{prefix}/load_genome")
        self.reset = node.create_client(ResetEpisode, f"{prefix}/reset_episode")
        self.step = node.create_client(StepSimulation, f"{prefix}/step_simulation")
        # The subscriptions live on a node of their own that is not spun during the episode:
        # DDS keeps the messages (deep history) and they are taken after the last step, so the
        # recorder takes no CPU from the simulator and controller while they run.
        self.recorder = rclpy.create_node(f"{node.get_name()}_recorder", context=node.context)
        self.executor = SingleThreadedExecutor(context=node.context)
        self.executor.add_node(self.recorder)
        self.matched = False
        self.captured: dict[str, list[bytes]] = {topic: [] for topic in RECORDED_TOPICS}
        for topic, (msg_type, _, qos) in RECORDED_TOPICS.items():
            profile = QoSProfile(depth=HISTORY_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
            if qos.durability == "transient_local":
                profile.durability = DurabilityPolicy.TRANSIENT_LOCAL
            self.recorder.create_subscription(msg_type, self.names[topic],
                                              self.captured[topic].append, profile, raw=True)

    def call(self, client: object, request: object, timeout: float) -> object:
        deadline = time.monotonic() + timeout
        while not client.wait_for_service(timeout_sec=0.1):
            if time.monotonic() > deadline:
                raise LockstepError(f"service {client.srv_name} is not available "
                                    f"(is the node running?)")
        future = client.call_async(request)
        rclpy.spin_until_future_complete(self.node, future,
                                         timeout_sec=max(0.0, deadline - time.monotonic()))
        if not future.done():
            raise LockstepError(f"{client.srv_name} did not answer within {timeout} s")
        response = future.result()
        if not response.success:
            raise LockstepError(f"{client.srv_name} refused: {response.message}")
        return response

    def captured_count(self) -> int:
        return sum(len(queue) for queue in self.captured.values())

    def drain(self, timeout: float) -> int:
        """Take the recorded messages waiting (waiting up to `timeout` s for a first one);
        returns how many were taken."""
        before = self.captured_count()
        self.executor.spin_once(timeout_sec=timeout)
        count = before
        while self.captured_count() != count:
            count = self.captured_count()
            self.executor.spin_once(timeout_sec=0.0)
        return count - before

    def wait_for_publishers(self) -> None:
        """Until every recorded topic is matched (messages before that would be lost) and the
        controller is on the graph."""
        if self.matched:
            return
        deadline = time.monotonic() + self.discovery_timeout
        needed = [n for t, n in self.names.items() if t not in ("cmd_vel",)]
        while any(self.recorder.count_publishers(name) == 0 for name in needed):
            if time.monotonic() > deadline:
                missing = [n for n in needed if self.recorder.count_publishers(n) == 0]
                raise LockstepError(f"no publisher on {', '.join(missing)} (is the simulator "
                                    f"running?)")
            self.executor.spin_once(timeout_sec=0.05)
        # The controller too: its scan subscriptions and its cmd_vel publisher on the graph (a
        # step whose scans reach no controller waits for a command that never comes).
        scans = [self.names["ir_scan"], self.names["light_scan"]]
        while (any(self.recorder.count_subscribers(name) < 2 for name in scans)
               or self.recorder.count_publishers(self.names["cmd_vel"]) == 0):
            if time.monotonic() > deadline:
                raise LockstepError(f"no controller subscribed to {', '.join(scans)} and "
                                    f"publishing {self.names['cmd_vel']} (is it running?)")
            self.executor.spin_once(timeout_sec=0.05)
        end = time.monotonic() + 0.3  # let the publishers' side match the new subscriptions
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)
        self.matched = True

    def drive(self, genome: np.ndarray, task: str, seed: int = 0,
              steps: int | None = None) -> LockstepEpisode:
        """One episode of `genome` on `task`, to its end (or `steps` steps)."""
        self.wait_for_publishers()
        self.call(self.load, LoadGenome.Request(genome=Genome(genes=np.asarray(genome,
                                                                               float))), 10.0)
        while self.drain(0.0):  # whatever an earlier episode left
            pass
        for queue in self.captured.values():
            queue.clear()
        reset = self.call(self.reset, ResetEpisode.Request(task=task, seed=seed), 10.0)
        max_steps = int(steps or reset.state.max_steps)
        step = self.call(self.step, StepSimulation.Request(steps=max_steps,
                                                           timeout=self.timeout),
                         self.timeout + STEP_ALLOWANCE * max_steps)
        done = int(step.steps_done)
        expected = {"ir_scan": done, "light_scan": done, "cmd_vel": done, "odom": done + 1,
                    "episode_state": done + 1, "/clock": done + 1}
        deadline = time.monotonic() + self.timeout
        while any(len(self.captured[t]) < n for t, n in expected.items()) or \
                not self.captured["arena"]:
            if time.monotonic() > deadline:
                counts = {t: len(q) for t, q in self.captured.items()}
                raise LockstepError(f"messages of the episode missing after {self.timeout} s: "
                                    f"got {counts}, expected {expected}")
            self.drain(0.02)
        messages = []
        poses = []
        for topic, queue in self.captured.items():
            msg_type, type_name, _ = RECORDED_TOPICS[topic]
            for data in queue:
                msg = deserialize_message(data, msg_type)
                messages.append(RecordedMessage(self.names[topic], type_name, bytes(data),
                                                _stamp_ns(msg)))
                if topic == "odom":
                    poses.append((msg.pose.pose.position.x, msg.pose.pose.position.y,
                                  quaternion_yaw(msg.pose.pose.orientation)))
        messages.sort(key=lambda m: m.log_time_ns)
        qos = {self.names[t]: q for t, (_, _, q) in RECORDED_TOPICS.items()}
        return LockstepEpisode(messages, qos, step.state, np.array(poses))

    def destroy(self) -> None:
        self.executor.shutdown()
        self.recorder.destroy_node()
