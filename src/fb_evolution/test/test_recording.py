"""Recordings: a synthetic lockstep episode of real messages (serialised by rclpy) written as a
rosbag2/MCAP bag reads back equal with rosbags and with mcap_ros2 (schemas embedded), with /tf,
/path, QoS and metadata; bad input and interrupted writes leave no bag behind."""

import json
import math
import warnings

import numpy as np
import pytest
import yaml
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import Marker, MarkerArray

from fb_evolution.recording import (
    RecordedMessage,
    RecordingError,
    TopicQos,
    read_bag_messages,
    read_bag_metadata,
    read_bag_poses,
    read_bag_topics,
    render_bag_path,
    write_bag,
)
from fb_msgs.msg import EpisodeState

with warnings.catch_warnings():  # mcap_ros2 0.6's reader imports a deprecated mcap_ros1 module
    warnings.simplefilter("ignore", DeprecationWarning)
    from mcap_ros2.reader import read_ros2_messages

STEPS = 20
STEP_NS = 5_000_000_000
START_NS = 1_000_000_000  # /clock is never 0
SCAN_QOS = TopicQos(reliability="reliable", durability="volatile", depth=50)
ARENA_QOS = TopicQos(reliability="reliable", durability="transient_local", depth=1)
TOPICS = ("/clock", "/ir_scan", "/light_scan", "/cmd_vel", "/odom", "/episode_state")


def stamp(ns):
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def arc_poses(steps=STEPS):
    """Poses (T, 3) along an arc of radius 0.3 m, turning left from heading pi (facing left)."""
    phi = 0.05 * np.arange(steps)
    x = 1.0 - 0.3 * np.sin(phi)
    y = 0.1 + 0.3 * (1.0 - np.cos(phi))
    return np.stack([x, y, math.pi - phi], axis=1)


def synthetic_episode(steps=STEPS):
    """(messages, qos, metadata, poses (T, 3), clock stamps ns (T,)) of a lockstep episode."""
    poses = arc_poses(steps)
    times = START_NS + STEP_NS * np.arange(steps, dtype=np.int64)
    messages = []

    def add(topic, msgtype, msg, log_time):
        messages.append(RecordedMessage(topic, msgtype, serialize_message(msg), int(log_time)))

    marker = Marker(
        ns="walls",
        id=0,
        type=Marker.LINE_LIST,
        action=Marker.ADD,
        points=[Point(x=0.0, y=0.0), Point(x=1.2, y=0.0)],
    )
    marker.header.frame_id = "odom"
    marker.scale.x = 0.005
    add("/arena", "visualization_msgs/msg/MarkerArray", MarkerArray(markers=[marker]), times[0])
    for k in range(steps):
        t = int(times[k])
        add("/clock", "rosgraph_msgs/msg/Clock", Clock(clock=stamp(t)), t)
        for topic in ("ir_scan", "light_scan"):
            scan = LaserScan(
                angle_increment=math.pi / 4,
                angle_max=7 * math.pi / 4,
                range_max=0.1,
                ranges=[0.05 + 0.001 * k] + [math.inf] * 7,
                intensities=[0.5] + [0.0] * 7,
            )
            scan.header.stamp, scan.header.frame_id = stamp(t), "base_link"
            add(f"/{topic}", "sensor_msgs/msg/LaserScan", scan, t)
        odom = Odometry(child_frame_id="base_link")
        odom.header.stamp, odom.header.frame_id = stamp(t), "odom"
        odom.pose.pose.position.x, odom.pose.pose.position.y = poses[k, :2]
        odom.pose.pose.orientation.z = math.sin(poses[k, 2] / 2)
        odom.pose.pose.orientation.w = math.cos(poses[k, 2] / 2)
        add("/odom", "nav_msgs/msg/Odometry", odom, t)
        command = TwistStamped()
        command.header.stamp, command.header.frame_id = stamp(t), "base_link"
        command.twist.linear.x, command.twist.angular.z = 0.004, 0.01 * k
        add("/cmd_vel", "geometry_msgs/msg/TwistStamped", command, t)
        state = EpisodeState(
            task="T1",
            seed=7,
            step=k,
            max_steps=200,
            step_duration=5.0,
            x=poses[k, 0],
            y=poses[k, 1],
            theta=poses[k, 2],
            lights_on=[k < 10, k >= 10],
            lights_reached=int(k >= 10),
        )
        state.header.stamp, state.header.frame_id = stamp(t), "odom"
        state.result.f1_obstacle_avoidance = 0.01 * k
        add("/episode_state", "fb_msgs/msg/EpisodeState", state, t)
    qos = {topic: SCAN_QOS for topic in TOPICS} | {"/arena": ARENA_QOS}
    metadata = {
        "genome": json.dumps([0.25] * 55),
        "seed": "7",
        "task": "T1",
        "ancestry": "EMO",
        "fitness": json.dumps({"target_time": 0.5}),
        "arena_sha256": "abc",
    }
    return messages, qos, metadata, poses, times


@pytest.fixture(scope="module")
def episode():
    return synthetic_episode()


@pytest.fixture(scope="module")
def bag(episode, tmp_path_factory):
    messages, qos, metadata, _, _ = episode
    return write_bag(tmp_path_factory.mktemp("bags") / "best_T1_EMO", messages, qos, metadata)


def test_rosbags_reads_every_topic_with_the_written_values(bag, episode):
    _, _, _, poses, times = episode
    read = read_bag_messages(bag)
    by_topic = {}
    for topic, msgtype, log_time, msg in read:
        by_topic.setdefault(topic, []).append((msgtype, log_time, msg))
    assert set(by_topic) == {*TOPICS, "/arena", "/tf", "/path"}
    assert {t: len(v) for t, v in by_topic.items()} == {
        **{t: STEPS for t in TOPICS},
        "/arena": 1,
        "/tf": STEPS,
        "/path": 1,
    }
    log_times = [log_time for _, _, log_time, _ in read]
    assert log_times == sorted(log_times)

    np.testing.assert_array_equal(read_bag_poses(bag)[:, :2], poses[:, :2])
    np.testing.assert_allclose(read_bag_poses(bag)[:, 2], poses[:, 2], atol=1e-12)
    clock = [(m.clock.sec * 10**9 + m.clock.nanosec, t) for _, t, m in by_topic["/clock"]]
    assert clock == [(int(t), int(t)) for t in times]
    scan = by_topic["/ir_scan"][3][2]
    assert scan.ranges[0] == np.float32(0.053) and np.isinf(scan.ranges[1:]).all()
    assert scan.intensities.tolist() == [0.5] + [0.0] * 7 and scan.header.frame_id == "base_link"
    assert by_topic["/cmd_vel"][4][2].twist.angular.z == 0.04
    state = by_topic["/episode_state"][12][2]
    assert (state.task, state.step, state.seed, state.lights_reached) == ("T1", 12, 7, 1)
    assert state.lights_on.tolist() == [False, True] and state.result.f1_obstacle_avoidance == 0.12
    marker = by_topic["/arena"][0][2].markers[0]
    assert marker.type == Marker.LINE_LIST and marker.points[1].x == 1.2

    for (msgtype, log_time, tf), (_, odom_time, odom) in zip(
        by_topic["/tf"], by_topic["/odom"], strict=True
    ):
        (transform,) = tf.transforms
        assert msgtype == "tf2_msgs/msg/TFMessage" and log_time == odom_time
        assert (transform.header.frame_id, transform.child_frame_id) == ("odom", "base_link")
        assert transform.header.stamp == odom.header.stamp
        assert transform.transform.translation.x == odom.pose.pose.position.x
        assert transform.transform.rotation.z == odom.pose.pose.orientation.z
    _, path_time, path = by_topic["/path"][0]
    assert path_time == log_times[-1] and path.header.frame_id == "odom"
    assert [(p.pose.position.x, p.pose.position.y) for p in path.poses] == [
        tuple(xy) for xy in poses[:, :2]
    ]


def test_metadata_and_qos_recorded(bag, episode):
    _, qos, metadata, _, _ = episode
    assert read_bag_metadata(bag) == metadata
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["storage_identifier"] == "mcap" and info["version"] == 9
    assert info["relative_file_paths"] == ["best_T1_EMO.mcap"]
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    arena = topics["/arena"]["topic_metadata"]
    assert arena["serialization_format"] == "cdr"
    assert arena["offered_qos_profiles"][0]["durability"] == "transient_local"
    assert arena["offered_qos_profiles"][0]["reliability"] == "reliable"
    assert topics["/odom"]["topic_metadata"]["offered_qos_profiles"][0]["depth"] == 50
    assert topics["/path"]["topic_metadata"]["offered_qos_profiles"][0]["durability"] == (
        "transient_local"
    )
    assert all(
        t["topic_metadata"]["type_description_hash"].startswith("RIHS01_") for t in topics.values()
    )
    read_back = read_bag_topics(bag)
    assert {t: read_back[t].qos for t in qos} == qos
    assert read_back["/odom"] == ("nav_msgs/msg/Odometry", SCAN_QOS, STEPS)


def test_mcap_ros2_decodes_from_the_embedded_schemas(bag, episode):
    _, _, _, poses, _ = episode
    decoded = list(read_ros2_messages(str(bag / "best_T1_EMO.mcap")))
    assert {m.channel.topic for m in decoded} == {*TOPICS, "/arena", "/tf", "/path"}
    assert {m.schema.encoding for m in decoded} == {"ros2msg"}
    assert {m.channel.message_encoding for m in decoded} == {"cdr"}
    odom = [m.ros_msg.pose.pose for m in decoded if m.channel.topic == "/odom"]
    assert [(p.position.x, p.position.y) for p in odom] == [tuple(xy) for xy in poses[:, :2]]
    yaw = [2 * math.atan2(p.orientation.z, p.orientation.w) for p in odom]
    np.testing.assert_allclose(yaw, poses[:, 2], atol=1e-12)
    states = [m.ros_msg for m in decoded if m.channel.topic == "/episode_state"]
    assert [s.step for s in states] == list(range(STEPS)) and states[0].task == "T1"


def test_a_namespaced_odometry_topic_is_found(tmp_path, episode):
    messages, _, metadata, poses, _ = episode
    renamed = [
        RecordedMessage(
            m.topic if m.topic == "/clock" else "/fb_sim_0" + m.topic,
            m.msgtype,
            m.data,
            m.log_time_ns,
        )
        for m in messages
    ]
    bag = write_bag(tmp_path / "bag", renamed, {}, metadata)
    topics = read_bag_topics(bag)
    assert topics["/tf"].message_count == STEPS and topics["/path"].message_count == 1
    assert topics["/fb_sim_0/odom"].qos == TopicQos()  # not in `qos`: the default
    np.testing.assert_array_equal(read_bag_poses(bag)[:, :2], poses[:, :2])
    with pytest.raises(RecordingError, match="no nav_msgs/msg/Odometry messages on /odom"):
        read_bag_poses(bag, "/odom")
    with pytest.raises(RecordingError, match="several odometry topics"):
        write_bag(tmp_path / "two", [*messages, *renamed], {}, metadata)


def test_interrupted_write_leaves_no_bag(tmp_path, episode, monkeypatch):
    messages, qos, metadata, _, _ = episode
    written = []

    def failing_write(self, connection, timestamp, data):
        if len(written) == 30:
            raise KeyboardInterrupt
        written.append(timestamp)

    monkeypatch.setattr("fb_evolution.recording.Writer.write", failing_write)
    with pytest.raises(KeyboardInterrupt):
        write_bag(tmp_path / "bag", messages, qos, metadata)
    assert len(written) == 30
    assert list(tmp_path.iterdir()) == []


def test_bad_input_is_refused_and_leaves_no_bag(tmp_path, episode, bag):
    messages, qos, metadata, _, _ = episode
    with pytest.raises(RecordingError, match="not a string"):
        write_bag(tmp_path / "a", messages, qos, {**metadata, "seed": 7})
    with pytest.raises(RecordingError, match="unknown message type foo_msgs/msg/Bar"):
        write_bag(
            tmp_path / "b",
            [*messages, RecordedMessage("/x", "foo_msgs/msg/Bar", b"", 1)],
            qos,
            metadata,
        )
    with pytest.raises(RecordingError, match="two types"):
        write_bag(
            tmp_path / "c",
            [*messages, RecordedMessage("/odom", messages[1].msgtype, messages[1].data, 1)],
            qos,
            metadata,
        )
    with pytest.raises(RecordingError, match="reliability"):
        TopicQos(reliability="sometimes")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(RecordingError, match="exists already"):
        write_bag(bag, messages, qos, metadata)


def test_missing_or_invalid_bag_raises_a_clear_error(tmp_path):
    with pytest.raises(RecordingError, match="no rosbag2 bag at"):
        read_bag_topics(tmp_path / "nothing")
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    with pytest.raises(RecordingError, match="not a readable rosbag2 bag"):
        read_bag_messages(tmp_path / "broken")


def test_render_bag_path_writes_a_png(bag, tmp_path):
    png = render_bag_path(bag, tmp_path / "figures" / "path.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
