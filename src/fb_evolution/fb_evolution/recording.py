"""Best-path recordings as rosbag2 bags (MCAP, CDR, embedded ros2msg schemas): write, read, draw.

A pure library (no rclpy): the evolve driver captures a lockstep episode's topics as raw CDR bytes
and hands them to `write_bag`, which adds the `/tf` (odom -> base_link) and the `/path`
(nav_msgs/Path) that Foxglove needs to overlay the scans on the maze, records each topic's
offered QoS and puts the run's provenance (genome, seed, task, fitness ...) in the bag's
custom_data. The bags open in `ros2 bag play`, Foxglove, rosbags and mcap_ros2 alike.
"""

from __future__ import annotations

import functools
import os
import shutil
import tempfile
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import numpy.typing as npt
import yaml
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import (
    ConnectionExtRosbag2,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore

    from fb_sim.arena import Arena

ODOM_MSGTYPE = "nav_msgs/msg/Odometry"
TF_MSGTYPE = "tf2_msgs/msg/TFMessage"
PATH_MSGTYPE = "nav_msgs/msg/Path"
NANOSECONDS = 1_000_000_000


class RecordingError(ValueError):
    """A recording that cannot be written (bad input) or read (missing or invalid bag)."""


@dataclass(frozen=True)
class RecordedMessage:
    """One captured message: fully qualified topic, ROS 2 type name ("sensor_msgs/msg/LaserScan"),
    its CDR bytes as they went over the wire, and the time it was logged, ns."""

    topic: str
    msgtype: str
    data: bytes
    log_time_ns: int


RELIABILITIES = ("reliable", "best_effort", "system_default", "best_available")
DURABILITIES = ("volatile", "transient_local", "system_default", "best_available")
HISTORIES = ("keep_last", "keep_all", "system_default")


@dataclass(frozen=True)
class TopicQos:
    """The QoS a topic was offered with, in rosbag2's spelling (lower-case policy names)."""

    reliability: str = "reliable"
    durability: str = "volatile"
    depth: int = 10
    history: str = "keep_last"

    def __post_init__(self) -> None:
        for name, allowed in (
            ("reliability", RELIABILITIES),
            ("durability", DURABILITIES),
            ("history", HISTORIES),
        ):
            if getattr(self, name) not in allowed:
                raise RecordingError(
                    f"TopicQos.{name} is {getattr(self, name)!r}; allowed: {', '.join(allowed)}"
                )
        if not isinstance(self.depth, int) or self.depth < 0:
            raise RecordingError(f"TopicQos.depth is {self.depth!r}; allowed: an integer >= 0")


TF_QOS = TopicQos(depth=100)
"""What tf2's broadcasters offer on /tf."""
PATH_QOS = TopicQos(durability="transient_local", depth=1)
"""The path is written once: latched, so a late subscriber (Foxglove) still gets it."""


class BagTopic(NamedTuple):
    """A topic of a bag: its type, the QoS it was recorded with, and how many messages it has."""

    msgtype: str
    qos: TopicQos
    message_count: int


def fb_msgs_definition_dir() -> Path:
    """fb_msgs' .msg directory: from the ament index if there is one, else the nearest install
    (isolated or merged) or source tree above this file; RecordingError if none is found."""
    try:
        from ament_index_python.packages import get_package_share_directory

        candidate = Path(get_package_share_directory("fb_msgs")) / "msg"
        if candidate.is_dir():
            return candidate
    except (ImportError, LookupError, ValueError):
        pass
    for parent in Path(__file__).resolve().parents:
        for candidate in (
            parent / "fb_msgs" / "share" / "fb_msgs" / "msg",
            parent / "share" / "fb_msgs" / "msg",
            parent / "src" / "fb_msgs" / "msg",
            parent / "fb_msgs" / "msg",
        ):
            if any(candidate.glob("*.msg")):
                return candidate
    raise RecordingError(
        "cannot find fb_msgs' .msg files (no ament index entry for fb_msgs, "
        "no install or source tree above fb_evolution)"
    )


@functools.cache
def fb_typestore() -> Typestore:
    """ROS 2 Kilted's types plus fb_msgs' (from their .msg files), for schemas and /tf, /path."""
    typestore = get_typestore(Stores.ROS2_KILTED)
    types = {}
    for msg_file in sorted(fb_msgs_definition_dir().glob("*.msg")):
        types.update(get_types_from_msg(msg_file.read_text(), f"fb_msgs/msg/{msg_file.stem}"))
    typestore.register(types)
    return typestore


def _absolute(topic: str) -> str:
    return topic if topic.startswith("/") else "/" + topic


def _rosbags_qos(qos: TopicQos) -> Qos:
    zero = QosTime(0, 0)  # rmw's "unspecified": the policy's default (infinite)
    return Qos(
        QosHistory[qos.history.upper()],
        qos.depth,
        QosReliability[qos.reliability.upper()],
        QosDurability[qos.durability.upper()],
        zero,
        zero,
        QosLiveliness.AUTOMATIC,
        zero,
        False,
    )


def _topic_qos(profiles: Sequence[Qos]) -> TopicQos:
    if not profiles:
        return TopicQos()
    first = profiles[0]

    def name(value: object, allowed: tuple[str, ...]) -> str:
        spelled = getattr(value, "name", "").lower()
        return spelled if spelled in allowed else "system_default"

    return TopicQos(
        reliability=name(first.reliability, RELIABILITIES),
        durability=name(first.durability, DURABILITIES),
        depth=int(first.depth),
        history=name(first.history, HISTORIES),
    )


# A rosbags message (of a typestore, or deserialised from a bag) is an instance of a class made
# at run time from its schema: its fields are Any to a type checker.


def _header(typestore: Typestore, stamp: Any, frame_id: str) -> Any:
    types = typestore.types
    return types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=stamp.sec, nanosec=stamp.nanosec),
        frame_id=frame_id,
    )


def odometry_tf_and_pose(typestore: Typestore, odom: Any) -> tuple[Any, Any]:
    """What one nav_msgs/Odometry (a `typestore` message) gives Foxglove: the tf2_msgs/TFMessage
    odom -> base_link at its stamp, and its pose as a geometry_msgs/PoseStamped for a Path."""
    types = typestore.types
    frame, pose = odom.header.frame_id or "odom", odom.pose.pose
    transform = types["geometry_msgs/msg/TransformStamped"](
        header=_header(typestore, odom.header.stamp, frame),
        child_frame_id=odom.child_frame_id or "base_link",
        transform=types["geometry_msgs/msg/Transform"](
            translation=types["geometry_msgs/msg/Vector3"](
                x=pose.position.x, y=pose.position.y, z=pose.position.z
            ),
            rotation=pose.orientation,
        ),
    )
    tf = types[TF_MSGTYPE](transforms=[transform])
    return tf, types["geometry_msgs/msg/PoseStamped"](
        header=_header(typestore, odom.header.stamp, frame), pose=pose
    )


def odometry_path(typestore: Typestore, poses: Sequence[Any], last: Any) -> Any:
    """The nav_msgs/Path of `poses` (PoseStamped, from odometry_tf_and_pose), stamped and framed
    as `last`, a message with a header: the odometry of its last pose, or that pose."""
    header = _header(typestore, last.header.stamp, last.header.frame_id or "odom")
    return typestore.types[PATH_MSGTYPE](header=header, poses=list(poses))


def _derived_tf_and_path(
    typestore: Typestore,
    odometry: list[RecordedMessage],
    end_time_ns: int,
    tf_topic: str,
    path_topic: str,
) -> list[RecordedMessage]:
    """/tf at every odom message (odom -> base_link) and one nav_msgs/Path of them all."""
    derived, poses = [], []
    for message in odometry:
        odom = typestore.deserialize_cdr(message.data, ODOM_MSGTYPE)
        tf, pose = odometry_tf_and_pose(typestore, odom)
        derived.append(
            RecordedMessage(
                tf_topic,
                TF_MSGTYPE,
                bytes(typestore.serialize_cdr(tf, TF_MSGTYPE)),
                message.log_time_ns,
            )
        )
        poses.append(pose)
    path = odometry_path(typestore, poses, odom)
    derived.append(
        RecordedMessage(
            path_topic,
            PATH_MSGTYPE,
            bytes(typestore.serialize_cdr(path, PATH_MSGTYPE)),
            end_time_ns,
        )
    )
    return derived


def write_bag(
    path: Path,
    messages: Sequence[RecordedMessage],
    qos: Mapping[str, TopicQos],
    metadata: Mapping[str, str],
    odom_topic: str | None = None,
    tf_topic: str = "/tf",
    path_topic: str = "/path",
) -> Path:
    """Write a rosbag2 directory at `path` (metadata.yaml + MCAP) of `messages` in log-time order,
    plus /tf and /path derived from the `odom_topic` messages (default: the one
    nav_msgs/msg/Odometry topic, namespaced or not; none if there is no such topic); returns `path`.

    `qos` maps topics (relative names count as absolute) to their offered QoS (default:
    TopicQos()); `metadata` goes into custom_data, every value a string. The bag is written under
    a hidden name beside `path` and renamed when complete, so an interrupted write leaves nothing
    under `path`. RecordingError for an existing `path`, a type unknown to fb_typestore(), a topic
    with two types, an `odom_topic` without Odometry messages (or several candidates and no
    `odom_topic`), or non-string metadata.
    """
    path = Path(path)
    if path.exists():
        raise RecordingError(f"{path} exists already; a recording is never overwritten")
    for key, value in metadata.items():
        if not isinstance(key, str) or not isinstance(value, str):
            raise RecordingError(
                f"metadata {key!r}: {value!r} is not a string; bag custom_data "
                "holds strings only (JSON-encode lists and numbers)"
            )
    typestore = fb_typestore()
    recorded = [
        RecordedMessage(_absolute(m.topic), m.msgtype, m.data, int(m.log_time_ns)) for m in messages
    ]
    tf_topic, path_topic = _absolute(tf_topic), _absolute(path_topic)
    topic_types: dict[str, str] = {}
    for message in recorded:
        if topic_types.setdefault(message.topic, message.msgtype) != message.msgtype:
            raise RecordingError(
                f"topic {message.topic} has two types: "
                f"{topic_types[message.topic]} and {message.msgtype}"
            )
        if message.msgtype not in typestore.types:
            raise RecordingError(
                f"unknown message type {message.msgtype} on {message.topic} "
                "(neither ROS 2 Kilted's nor fb_msgs')"
            )
    odom_topic = _odometry_topic(topic_types, odom_topic, "the messages")
    if odom_topic is not None:
        odometry = [m for m in recorded if m.topic == odom_topic]
        for derived_topic in (tf_topic, path_topic):
            if derived_topic in topic_types:
                raise RecordingError(
                    f"{derived_topic} is derived from {odom_topic}; do not record it too"
                )
        end_time = max(m.log_time_ns for m in recorded)
        recorded += _derived_tf_and_path(typestore, odometry, end_time, tf_topic, path_topic)
        topic_types |= {tf_topic: TF_MSGTYPE, path_topic: PATH_MSGTYPE}
    topic_qos = {_absolute(topic): value for topic, value in qos.items()}
    topic_qos.setdefault(tf_topic, TF_QOS)
    topic_qos.setdefault(path_topic, PATH_QOS)
    recorded.sort(key=lambda m: m.log_time_ns)

    path.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent))
    try:
        # The MCAP file is named after its directory, so it is written under the final name.
        with Writer(staging / path.name, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
            for key, value in metadata.items():
                writer.set_custom_data(key, value)
            connections = {
                topic: writer.add_connection(
                    topic,
                    msgtype,
                    typestore=typestore,
                    serialization_format="cdr",
                    offered_qos_profiles=[_rosbags_qos(topic_qos.get(topic, TopicQos()))],
                )
                for topic, msgtype in topic_types.items()
            }
            for message in recorded:
                writer.write(connections[message.topic], message.log_time_ns, message.data)
        os.rename(staging / path.name, path)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return path


def _odometry_topic(topic_types: Mapping[str, str], topic: str | None, where: str) -> str | None:
    """`topic` checked to carry Odometry, or the one Odometry topic if `topic` is None."""
    if topic is not None:
        topic = _absolute(topic)
        if topic_types.get(topic) != ODOM_MSGTYPE:
            raise RecordingError(f"no {ODOM_MSGTYPE} messages on {topic} in {where}")
        return topic
    candidates = [t for t, msgtype in topic_types.items() if msgtype == ODOM_MSGTYPE]
    if len(candidates) > 1:
        raise RecordingError(
            f"several odometry topics in {where} ({', '.join(candidates)}): name the one to use"
        )
    return candidates[0] if candidates else None


def _open_reader(path: Path) -> AnyReader:
    path = Path(path)
    if not (path / "metadata.yaml").is_file():
        raise RecordingError(f"no rosbag2 bag at {path} (expected a directory with metadata.yaml)")
    reader = AnyReader([path])
    try:
        reader.open()
    except (AnyReaderError, OSError, KeyError, ValueError) as error:
        raise RecordingError(f"{path} is not a readable rosbag2 bag: {error}") from None
    return reader


def read_bag_topics(path: Path) -> dict[str, BagTopic]:
    """The bag's topics: type, recorded QoS (the first offered profile) and message count."""
    reader = _open_reader(path)
    try:
        topics: dict[str, BagTopic] = {}
        for connection in reader.connections:
            profiles = (
                connection.ext.offered_qos_profiles
                if isinstance(connection.ext, ConnectionExtRosbag2)
                else []
            )
            known = topics.get(connection.topic)
            count = connection.msgcount + (known.message_count if known else 0)
            topics[connection.topic] = BagTopic(connection.msgtype, _topic_qos(profiles), count)
        return topics
    finally:
        reader.close()


def iter_bag_records(path: Path, topics: Iterable[str] | None = None) -> Iterator[RecordedMessage]:
    """The bag's messages (CDR bytes) in log-time order, of `topics` only if given."""
    wanted = None if topics is None else {_absolute(topic) for topic in topics}
    reader = _open_reader(path)
    try:
        connections = [c for c in reader.connections if wanted is None or c.topic in wanted]
        if connections:
            for connection, log_time, data in reader.messages(connections=connections):
                yield RecordedMessage(connection.topic, connection.msgtype, bytes(data), log_time)
    finally:
        reader.close()


def read_bag_messages(
    path: Path, topics: Iterable[str] | None = None
) -> list[tuple[str, str, int, Any]]:
    """(topic, msgtype, log_time_ns, message) of every message in log-time order, deserialised
    with the schemas embedded in the bag (rosbags message classes)."""
    reader = _open_reader(path)
    wanted = None if topics is None else {_absolute(topic) for topic in topics}
    try:
        connections = [c for c in reader.connections if wanted is None or c.topic in wanted]
        if not connections:
            return []
        return [
            (c.topic, c.msgtype, log_time, reader.deserialize(data, c.msgtype))
            for c, log_time, data in reader.messages(connections=connections)
        ]
    finally:
        reader.close()


def read_bag_poses(path: Path, topic: str | None = None) -> npt.NDArray[np.float64]:
    """The recorded odometry poses (T, 3): x m, y m, yaw rad (counter-clockwise, in (-pi, pi]),
    of `topic` (default: the bag's one nav_msgs/msg/Odometry topic)."""
    types = {name: info.msgtype for name, info in read_bag_topics(path).items()}
    topic = _odometry_topic(types, topic, str(path))
    if topic is None:
        raise RecordingError(f"{path} has no {ODOM_MSGTYPE} topic")
    poses = []
    for _, _, _, odom in read_bag_messages(path, [topic]):
        pose = odom.pose.pose
        q = pose.orientation
        yaw = np.arctan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        poses.append((pose.position.x, pose.position.y, yaw))
    return np.asarray(poses, dtype=np.float64).reshape(-1, 3)


def read_bag_metadata(path: Path) -> dict[str, str]:
    """The bag's custom_data (the run's provenance), {} if it has none."""
    meta_file = Path(path) / "metadata.yaml"
    try:
        information = yaml.safe_load(meta_file.read_text())["rosbag2_bagfile_information"]
    except FileNotFoundError:
        raise RecordingError(
            f"no rosbag2 bag at {path} (expected a directory with metadata.yaml)"
        ) from None
    except (OSError, yaml.YAMLError, KeyError, TypeError) as error:
        raise RecordingError(f"{meta_file} is not rosbag2 metadata: {error}") from None
    return {str(k): str(v) for k, v in (information.get("custom_data") or {}).items()}


def render_bag_path(bag_path: Path, png_path: Path, arena: Arena | None = None) -> Path:
    """Draw the bag's odometry path on the arena (default: fb_sim's shipped one) with the lights
    of the recorded task, titled by its metadata; returns `png_path`."""
    from matplotlib.figure import Figure

    from fb_sim.arena import load_arena
    from fb_sim.draw import draw_arena, draw_paths

    poses = read_bag_poses(bag_path)
    if len(poses) == 0:
        raise RecordingError(f"{bag_path} has no odometry messages to draw")
    metadata = read_bag_metadata(bag_path)
    arena = load_arena() if arena is None else arena
    task = metadata.get("task")
    title = " ".join(filter(None, (task, metadata.get("ancestry"), Path(bag_path).name)))
    recorded_hash = metadata.get("arena_sha256")
    if recorded_hash and arena.sha256 and recorded_hash != arena.sha256:
        title += " (recorded on another arena file)"
    xmin, ymin, xmax, ymax = arena.bounds
    figure = Figure(figsize=(6.0, 6.0 * (ymax - ymin) / (xmax - xmin) + 0.5))
    ax = figure.add_subplot()
    draw_arena(ax, arena, task if task in arena.tasks else None, title=title)
    draw_paths(ax, poses)
    figure.tight_layout()
    png_path = Path(png_path)
    png_path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(png_path, dpi=120)
    return png_path
