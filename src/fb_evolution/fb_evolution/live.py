"""The live view: the node graph's topics served to Foxglove over its WebSocket protocol.

A pure library (no rclpy; the `bridge` node feeds it what it receives). `LiveFeed` decides what
is logged for each message, as the recorded bags hold it (fb_evolution.recording): the message's
own CDR bytes at its stamp (simulated time), and, derived from odometry with recording's own
functions, `/tf` (odom -> base_link) at every odometry message and the `/path` of the episode so
far (a bag holds the whole path once, at its end). `LiveView` serves the feed with Foxglove's
Python SDK (PyPI `foxglove-sdk`): one channel per topic, schema encoding `ros2msg` (the ROS 2
message definitions, as embedded in the bags) and message encoding `cdr`; the server's time is
the graph's `/clock`; a client that subscribes late to a latched topic (the arena markers, the
path) is sent its latest message at once, as a transient-local subscriber would be.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import foxglove
from foxglove.websocket import Capability, ChannelView, Client, ServerListener

from fb_evolution.recording import (
    ODOM_MSGTYPE,
    PATH_MSGTYPE,
    TF_MSGTYPE,
    RecordedMessage,
    fb_typestore,
    odometry_path,
    odometry_tf_and_pose,
)

CLOCK_MSGTYPE = "rosgraph_msgs/msg/Clock"
STATE_MSGTYPE = "fb_msgs/msg/EpisodeState"
DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
NANOSECONDS = 1_000_000_000
LAYOUT = "fb_layout.json"
MAX_PATH_POSES = 10_000
"""The path keeps the last poses only, should no episode start ever come (an episode has
max_steps + 1 poses, 201 in the paper)."""


class LiveViewError(OSError):
    """The live view cannot be served: its port is taken, its bridge process died (an OSError:
    the system's trouble, not the user's input), or it was given topics it cannot serve."""


class PortTaken(LiveViewError):
    """The live view's port is in use (another bridge or program serves on it)."""


def port_hint(option: str) -> str:
    """What to do about a taken port, in the words of the program's option (`--port` of the
    bridge, `--live-port` of evolve and replay)."""
    return (
        f"the port is taken (another bridge or program serves on it): choose another "
        f"with {option} PORT, or {option} 0 for any free one"
    )


@dataclass(frozen=True)
class LiveTopic:
    """A topic of the live view: fully qualified name, ROS 2 type name, and whether it is
    latched (transient local: the last message stays valid, e.g. the arena markers)."""

    name: str
    msgtype: str
    latched: bool = False


def _stamp_ns(message: Any) -> int | None:
    """The simulated time a message is about, ns: its header's stamp, a Clock's clock, the
    first marker's stamp; None if it has none."""
    if hasattr(message, "header"):
        stamp = message.header.stamp
    elif hasattr(message, "clock"):
        stamp = message.clock
    elif getattr(message, "markers", None):
        stamp = message.markers[0].header.stamp
    else:
        return None
    return int(stamp.sec) * NANOSECONDS + int(stamp.nanosec)


class LiveFeed:
    """What the live view logs for each message of the graph (no server: testable alone).

    `topics` are the graph's topics received; /tf and /path are derived from the one
    nav_msgs/Odometry topic among them (if any). The path restarts at every episode start
    (an fb_msgs/EpisodeState at step 0) and never takes odometry older than that start, however
    the topics' messages interleave; when /clock goes back, everything starts afresh (a new
    `timeline`). Messages are logged at their stamp; one without a stamp at the latest /clock.
    """

    def __init__(
        self, topics: Sequence[LiveTopic], tf_topic: str = "/tf", path_topic: str = "/path"
    ) -> None:
        self.typestore = fb_typestore()
        self.topics = {topic.name: topic for topic in topics}
        for topic in topics:
            if topic.msgtype not in self.typestore.types:
                raise LiveViewError(
                    f"unknown message type {topic.msgtype} on {topic.name} "
                    "(neither ROS 2 Kilted's nor fb_msgs')"
                )
        odometry = [t.name for t in topics if t.msgtype == ODOM_MSGTYPE]
        if len(odometry) > 1:
            raise LiveViewError(f"several odometry topics ({', '.join(odometry)}): give one")
        self.odom_topic = odometry[0] if odometry else None
        if self.odom_topic is not None:
            for name, msgtype, latched in (
                (tf_topic, TF_MSGTYPE, False),
                (path_topic, PATH_MSGTYPE, True),
            ):
                if name in self.topics:
                    raise LiveViewError(
                        f"{name} is derived from {self.odom_topic}; do not subscribe to it too"
                    )
                self.topics[name] = LiveTopic(name, msgtype, latched)
        self.tf_topic, self.path_topic = tf_topic, path_topic
        self.clock_ns = 0
        self.timeline = 0  # counts the times /clock went back
        self.episode_start_ns = -1
        self.path_poses: list[tuple[int, Any]] = []  # (stamp ns, PoseStamped)
        self.latest: dict[str, RecordedMessage] = {}  # latched topic -> its last message

    def schema(self, topic: str) -> str:
        """The topic's type with its dependencies, as the bags embed it (ros2msg)."""
        definition, _ = self.typestore.generate_msgdef(self.topics[topic].msgtype, ros_version=2)
        return definition

    def receive(self, topic: str, data: bytes) -> list[RecordedMessage]:
        """The messages to log for `data` (CDR) received on `topic`: itself, then what it
        derives (/tf and /path for odometry, the shortened /path at an episode start).
        LiveViewError for a topic it does not know."""
        if topic not in self.topics:
            raise LiveViewError(f"{topic} is not a topic of the live view")
        msgtype = self.topics[topic].msgtype
        # A message class made at run time from its schema (recording): its fields are Any.
        message: Any = self.typestore.deserialize_cdr(data, msgtype)
        stamp = _stamp_ns(message)
        if msgtype == CLOCK_MSGTYPE:
            assert stamp is not None  # a Clock's stamp is its clock
            if stamp < self.clock_ns:
                self._restart_time(stamp)
            self.clock_ns = stamp
        log_time = stamp or self.clock_ns  # no stamp, or an unset one (0)
        logged = [RecordedMessage(topic, msgtype, bytes(data), log_time)]
        if topic == self.odom_topic:
            logged += self._odometry(message, log_time)
        elif msgtype == STATE_MSGTYPE and message.step == 0 and log_time > self.episode_start_ns:
            self.episode_start_ns = log_time
            kept = [(t, pose) for t, pose in self.path_poses if t >= log_time]
            if len(kept) < len(self.path_poses):
                self.path_poses = kept
                if kept:  # the new episode's odometry came first: the path is its alone now
                    logged.append(self._path(log_time))
        for entry in logged:
            if self.topics[entry.topic].latched:
                self.latest[entry.topic] = entry
        return logged

    def _restart_time(self, clock_ns: int) -> None:
        """/clock went back (a new simulator, another replay): a new timeline, whose episode
        and path start afresh; latched messages of the old one (later than `clock_ns`) go."""
        self.timeline += 1
        self.episode_start_ns = -1
        self.path_poses = []
        self.latest = {
            t: m
            for t, m in self.latest.items()
            if m.log_time_ns <= clock_ns and t != self.path_topic
        }

    def _odometry(self, odom: Any, log_time: int) -> list[RecordedMessage]:
        tf, pose = odometry_tf_and_pose(self.typestore, odom)
        derived = [
            RecordedMessage(
                self.tf_topic,
                TF_MSGTYPE,
                bytes(self.typestore.serialize_cdr(tf, TF_MSGTYPE)),
                log_time,
            )
        ]
        if log_time >= self.episode_start_ns:
            self.path_poses.append((log_time, pose))
            del self.path_poses[:-MAX_PATH_POSES]
            derived.append(self._path(log_time))
        return derived

    def _path(self, log_time: int) -> RecordedMessage:
        """The path so far, stamped as its last pose."""
        poses = [pose for _, pose in self.path_poses]
        path = odometry_path(self.typestore, poses, poses[-1])
        return RecordedMessage(
            self.path_topic,
            PATH_MSGTYPE,
            bytes(self.typestore.serialize_cdr(path, PATH_MSGTYPE)),
            log_time,
        )


def layout_path() -> Path:
    """The Foxglove layout of the live view and the bags (share/fb_evolution/foxglove/), from
    the ament index if there is one, else beside this package's source."""
    try:
        from ament_index_python.packages import get_package_share_directory

        installed = Path(get_package_share_directory("fb_evolution")) / "foxglove" / LAYOUT
        if installed.is_file():
            return installed
    except (ImportError, LookupError, ValueError):
        pass
    return Path(__file__).resolve().parents[1] / "foxglove" / LAYOUT


class _Listener(ServerListener):
    def __init__(self, view: LiveView) -> None:
        self.view = view

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self.view.on_subscribe(client.id, channel.topic)

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        self.view.on_unsubscribe(client.id, channel.topic)


class LiveView:
    """A Foxglove WebSocket server of a LiveFeed's topics on `host`:`port` (0: a free port).

    `publish(topic, data)` is called with every message received (from any thread);
    `on_client(client_id, topic, subscribed)` is called when a client subscribes or
    unsubscribes (from the server's thread). LiveViewError if the server cannot start.
    """

    def __init__(
        self,
        feed: LiveFeed,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        name: str = "fb",
        on_client: Callable[[int, str, bool], None] | None = None,
    ) -> None:
        self.feed = feed
        self.lock = threading.Lock()
        self.on_client = on_client
        self.context = foxglove.Context()
        self.channels = {
            topic: foxglove.Channel(
                topic,
                message_encoding="cdr",
                context=self.context,
                schema=foxglove.Schema(
                    name=info.msgtype, encoding="ros2msg", data=feed.schema(topic).encode()
                ),
            )
            for topic, info in feed.topics.items()
        }
        try:
            self.server = foxglove.start_server(
                name=name,
                host=host,
                port=port,
                capabilities=[Capability.Time],
                server_listener=_Listener(self),
                context=self.context,
            )
        except RuntimeError as error:
            problem = str(error).removeprefix("FoxgloveError: ")
            taken = "in use" in problem  # EADDRINUSE, "Address already in use (os error 98)"
            raise (PortTaken if taken else LiveViewError)(
                f"cannot serve the live view on {host}:{port}: {problem}"
            ) from error
        self.host = host

    @property
    def port(self) -> int:
        return self.server.port

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def publish(self, topic: str, data: bytes) -> None:
        with self.lock:
            timeline = self.feed.timeline
            logged = self.feed.receive(topic, data)
            if self.feed.timeline != timeline:
                # Time went back: clients drop what they have, then get the latched messages
                # of the new timeline again.
                self.server.clear_session()
                logged = [*(m for m in self.feed.latest.values() if m not in logged), *logged]
            for message in logged:
                self.channels[message.topic].log(message.data, log_time=message.log_time_ns)
            if self.feed.topics[topic].msgtype == CLOCK_MSGTYPE:
                self.server.broadcast_time(self.feed.clock_ns)

    def on_subscribe(self, client_id: int, topic: str) -> None:
        # The SDK registers the subscription before it calls back, so this reaches the new
        # client (and again those already subscribed: a latched message repeated is harmless).
        with self.lock:
            latched = self.feed.latest.get(topic)
            if latched is not None:
                self.channels[topic].log(latched.data, log_time=latched.log_time_ns)
        if self.on_client is not None:
            self.on_client(client_id, topic, True)

    def on_unsubscribe(self, client_id: int, topic: str) -> None:
        if self.on_client is not None:
            self.on_client(client_id, topic, False)

    def close(self) -> None:
        self.server.stop()
        for channel in self.channels.values():
            channel.close()
