"""The monitor executable against live topics: this process plays a namespaced simulator at 20 Hz,
a real `monitor --once` process prints a snapshot of what it saw."""

import math
import re
import signal
import time

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

from fb_common.conversions import (
    odometry_message,
    scan_message,
    time_message,
    wheels_command,
)
from fb_controller.rover import load_rover
from fb_msgs.msg import EpisodeState
from fb_system_tests.processes import ChildProcess, python_module, wait_for

NAMESPACE = "/monitor_test"
PERIOD = 0.05  # 20 Hz
STEP, STEP_DURATION = 7, 5.0
POSE = (0.1234, -0.5678, math.pi / 2)
WHEELS = (0.004, 0.002)  # m/s: shown as L +0.400 R +0.200 cm/s
IR = np.array([0.0, 0.625, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
LIGHT = np.array([0.0, 0.0, 0.0, 0.0, 0.875, 0.0, 0.0, 0.0])


class FakeSimulator:
    """Publishes a simulator's topics, all stamped at one step, on a 20 Hz timer."""

    def __init__(self) -> None:
        self.node = rclpy.create_node("fake_simulator", namespace=NAMESPACE)
        self.wheelbase = load_rover().wheelbase
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.ir = self.node.create_publisher(LaserScan, "ir_scan", reliable)
        self.light = self.node.create_publisher(LaserScan, "light_scan", reliable)
        self.cmd = self.node.create_publisher(TwistStamped, "cmd_vel", reliable)
        self.odom = self.node.create_publisher(Odometry, "odom", reliable)
        self.state = self.node.create_publisher(EpisodeState, "episode_state", reliable)
        self.clock = self.node.create_publisher(Clock, "/clock", reliable)
        self.node.create_timer(PERIOD, self.publish)

    def publish(self) -> None:
        stamp = time_message(int(STEP * STEP_DURATION * 1e9))
        ir_ranges = np.where(IR > 0.0, 0.0275 + (1.0 - IR) * 0.075, np.inf)
        light_ranges = np.where(LIGHT > 0.0, 1.0 - LIGHT, np.inf)
        self.ir.publish(scan_message(stamp, "base_link", ir_ranges, IR, 0.0, 0.1025, 5.0))
        self.light.publish(scan_message(stamp, "base_link", light_ranges, LIGHT, 0.0, 1.0, 5.0))
        self.cmd.publish(wheels_command(stamp, "base_link", *WHEELS, self.wheelbase))
        self.odom.publish(odometry_message(stamp, "odom", "base_link", np.array(POSE), 0.003, 0.0))
        state = EpisodeState(
            task="T1",
            step=STEP,
            max_steps=200,
            step_duration=STEP_DURATION,
            x=POSE[0],
            y=POSE[1],
            theta=POSE[2],
            lights_on=[False, True],
            lights_reached=1,
            left_wheel_speed=WHEELS[0],
            right_wheel_speed=WHEELS[1],
        )
        state.header.stamp = stamp
        state.result.f1_obstacle_avoidance = 0.3125
        state.result.f2_light_reaching = 7.5
        self.state.publish(state)
        self.clock.publish(Clock(clock=stamp))


@pytest.fixture
def simulator():
    rclpy.init()
    fake = FakeSimulator()
    yield fake
    fake.node.destroy_node()
    rclpy.shutdown()


def spin_while(fake: FakeSimulator, process: ChildProcess, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while process.alive() and time.monotonic() < deadline:
        rclpy.spin_once(fake.node, timeout_sec=0.01)


def test_once_prints_a_snapshot_of_the_published_topics(simulator, tmp_path):
    monitor = ChildProcess(
        python_module(
            "fb_sim.nodes.monitor",
            "--once",
            "--timeout",
            "10",
            "--plain",
            "--ros-args",
            "-r",
            f"__ns:={NAMESPACE}",
        ),
        tmp_path / "monitor.log",
    )
    spin_while(simulator, monitor, timeout=12.0)
    alive = monitor.alive()
    code = monitor.stop()
    text = monitor.log_path.read_text()  # output() needs the log open; stop() closed it
    assert not alive and code == 0, text
    assert "timed out" not in text, text
    assert f"fb monitor  {NAMESPACE}" in text
    assert "step 7/200" in text and "sim time 35.000 s" in text and "task T1" in text
    assert "x +0.1234 m" in text and "y -0.5678 m" in text and "heading  +90.0°" in text
    assert "commanded (cmd_vel) L +0.400  R +0.200 cm/s" in text
    assert "lights reached 1" in text and "F1 0.3125" in text and "F2 7.5000" in text
    assert "0.625" in text and "0.875" in text
    rows = [line for line in text.splitlines() if "│" in line]
    assert rows[2].split("│")[0].count("█") == 6  # 0.625 of 10 blocks: 6 full and a partial
    rates = dict(re.findall(r"^\s+(/\S+)\s+(.*)$", text, flags=re.MULTILINE))
    assert set(rates) == {
        f"{NAMESPACE}/{name}"
        for name in ("ir_scan", "light_scan", "cmd_vel", "odom", "episode_state")
    } | {"/clock"}, text
    hz = re.match(r"([0-9.]+) Hz", rates[f"{NAMESPACE}/ir_scan"])
    assert hz is not None, text
    assert 10.0 < float(hz.group(1)) < 30.0, text


def test_once_without_publishers_times_out_with_exit_zero(tmp_path):
    monitor = ChildProcess(
        python_module(
            "fb_sim.nodes.monitor",
            "--once",
            "--timeout",
            "1",
            "--ros-args",
            "-r",
            "__ns:=/nobody_here",
        ),
        tmp_path / "monitor.log",
    )
    wait_for(lambda: not monitor.alive(), 10.0, "the monitor to give up")
    assert monitor.stop() == 0
    text = monitor.log_path.read_text()
    assert "timed out after 1 s" in text and "no messages yet" in text, text
    assert "\x1b[" not in text  # stdout is a file, not a terminal: plain output


def test_ctrl_c_ends_a_running_monitor_cleanly(tmp_path):
    monitor = ChildProcess(
        python_module(
            "fb_sim.nodes.monitor",
            "--interval",
            "0.1",
            "--ros-args",
            "-r",
            "__ns:=/nobody_here",
        ),
        tmp_path / "monitor.log",
    )
    wait_for(lambda: "topics (rate" in monitor.output(), 10.0, "a first frame")
    monitor.popen.send_signal(signal.SIGINT)
    wait_for(lambda: not monitor.alive(), 5.0, "the monitor to exit on SIGINT")
    code = monitor.stop()
    text = monitor.log_path.read_text()
    assert code == 0 and "Traceback" not in text, text
