"""The replay executable as a real process: it publishes a recorded bag's /odom and /clock to a
subscriber in this process with the recorded poses and stamps, draws the path to a PNG, skips
types that are not installed, and refuses a missing bag with a clear message."""

import math
import subprocess
import threading

import numpy as np
import pytest
import rclpy
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

from fb_evolution.recording import RecordedMessage, TopicQos, write_bag
from fb_system_tests.processes import ChildProcess, python_module, wait_for

STEPS = 20
STEP_NS = 5_000_000_000
START_NS = 1_000_000_000
REPLAY = "fb_evolution.nodes.replay"


def stamp_of(ns):
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


@pytest.fixture(scope="module")
def episode_bag(tmp_path_factory):
    """A recorded 20-step episode (poses along an arc, 5 s per step): (bag, poses, clock ns)."""
    phi = 0.05 * np.arange(STEPS)
    poses = np.stack([1.0 - 0.3 * np.sin(phi), 0.1 + 0.3 * (1 - np.cos(phi)), math.pi - phi], 1)
    times = [START_NS + STEP_NS * k for k in range(STEPS)]
    messages = []
    for k, t in enumerate(times):
        messages.append(
            RecordedMessage(
                "/clock", "rosgraph_msgs/msg/Clock", serialize_message(Clock(clock=stamp_of(t))), t
            )
        )
        scan = LaserScan(ranges=[math.inf] * 8, intensities=[0.0] * 8)
        scan.header.stamp, scan.header.frame_id = stamp_of(t), "base_link"
        messages.append(
            RecordedMessage("/ir_scan", "sensor_msgs/msg/LaserScan", serialize_message(scan), t)
        )
        odom = Odometry(child_frame_id="base_link")
        odom.header.stamp, odom.header.frame_id = stamp_of(t), "odom"
        odom.pose.pose.position.x, odom.pose.pose.position.y = poses[k, :2]
        odom.pose.pose.orientation.z = math.sin(poses[k, 2] / 2)
        odom.pose.pose.orientation.w = math.cos(poses[k, 2] / 2)
        messages.append(
            RecordedMessage("/odom", "nav_msgs/msg/Odometry", serialize_message(odom), t)
        )
    qos = {topic: TopicQos(depth=50) for topic in ("/clock", "/ir_scan", "/odom")}
    bag = write_bag(
        tmp_path_factory.mktemp("replay") / "best_T1_EMO",
        messages,
        qos,
        {"task": "T1", "ancestry": "EMO", "seed": "3"},
    )
    return bag, poses, times


def test_replay_publishes_the_recorded_odometry_and_clock(episode_bag, tmp_path):
    bag, poses, times = episode_bag
    received = {"/odom": [], "/clock": []}
    rclpy.init()
    node = rclpy.create_node("replay_test_listener")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(Odometry, "/odom", received["/odom"].append, qos)
    node.create_subscription(Clock, "/clock", received["/clock"].append, qos)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    # 95 s of recording at rate 200: about half a second of playing.
    replay = ChildProcess(
        python_module(
            REPLAY,
            str(bag),
            "--rate",
            "200",
            "--topics",
            "/odom",
            "clock",
            "--wait-for-subscribers",
            "15",
        ),
        tmp_path / "replay.log",
    )
    try:
        wait_for(lambda: not replay.alive(), 30.0, f"replay to finish (log: {replay.output()})")
        wait_for(
            lambda: len(received["/odom"]) == STEPS and len(received["/clock"]) == STEPS,
            5.0,
            f"{STEPS} odom and clock messages (got {len(received['/odom'])}, "
            f"{len(received['/clock'])})",
        )
    finally:
        code = replay.stop()
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown()
        spinner.join(5.0)
    assert code == 0, replay.output()
    assert f"played {2 * STEPS} messages" in replay.output()
    odom = received["/odom"]
    got = np.array(
        [
            (
                m.pose.pose.position.x,
                m.pose.pose.position.y,
                2 * math.atan2(m.pose.pose.orientation.z, m.pose.pose.orientation.w),
            )
            for m in odom
        ]
    )
    np.testing.assert_array_equal(got[:, :2], poses[:, :2])
    np.testing.assert_allclose(got[:, 2], poses[:, 2], atol=1e-12)
    assert [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in odom] == times
    assert [m.clock.sec * 10**9 + m.clock.nanosec for m in received["/clock"]] == times


def test_replay_plays_every_topic_and_skips_types_not_installed(episode_bag, tmp_path):
    bag, _, _ = episode_bag
    run = subprocess.run(
        python_module(REPLAY, str(bag), "--rate", "0"), capture_output=True, text=True, timeout=30
    )
    assert run.returncode == 0, run.stdout + run.stderr
    try:
        import tf2_msgs.msg  # noqa: F401  (a full ROS 2 install)

        played = 3 * STEPS + STEPS + 1
    except ImportError:
        assert "skipping /tf: tf2_msgs/msg/TFMessage is not installed" in run.stderr
        played = 3 * STEPS + 1  # /clock, /ir_scan, /odom and the /path
    assert f"played {played} messages" in run.stdout


def test_replay_draws_the_path_without_playing(episode_bag, tmp_path):
    bag, _, _ = episode_bag
    png = tmp_path / "path.png"
    run = subprocess.run(
        python_module(REPLAY, str(bag), "--png", str(png), "--no-play"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "played" not in run.stdout


def test_replay_refuses_a_missing_bag(tmp_path):
    run = subprocess.run(
        python_module(REPLAY, str(tmp_path / "no_such_bag")),
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert run.returncode != 0
    assert f"replay: error: no rosbag2 bag at {tmp_path / 'no_such_bag'}" in run.stderr
    assert "Traceback" not in run.stderr


def test_ctrl_c_stops_playing_cleanly(episode_bag, tmp_path):
    bag, _, _ = episode_bag
    replay = ChildProcess(python_module(REPLAY, str(bag), "--rate", "1"), tmp_path / "replay.log")
    wait_for(
        lambda: "playing" in replay.output() or not replay.alive(),
        20.0,
        f"replay to start playing (log: {replay.output()})",
    )
    code = replay.stop()
    assert code == 0, replay.output()
    assert "interrupted, played" in replay.output() and "Traceback" not in replay.output()
