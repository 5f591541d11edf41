"""The monitor: a simulator's live topics in the terminal, for set-ups without ros2cli.

Subscribes (relative names, so `--ros-args -r __ns:=/x` watches the simulator in /x) `ir_scan` and
`light_scan` (sensor_msgs/LaserScan), `cmd_vel` (geometry_msgs/TwistStamped), `odom`
(nav_msgs/Odometry), `episode_state` (fb_msgs/EpisodeState) and `/clock` (rosgraph_msgs/Clock),
and redraws step, sim time, pose, sensor bars, wheel speeds, fitness so far and topic rates a few
times a second. The view is fb_sim.monitor_view; this module only adapts messages to it.

    ros2 run fb_sim monitor [--once] [--plain] [--duration S] [--ros-args ...]

The monitor has no ROS parameters: its settings are the options above. An option that is not
allowed exits 2, a rover file that cannot be read or is not valid exits 1, each with one line
on stderr (FB_DEBUG=1: the traceback).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any, TextIO

import rclpy
import rclpy.utilities
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

from fb_common.config import ConfigError
from fb_common.conversions import (
    NANOSECONDS,
    command_wheels,
    quaternion_yaw,
    time_nanoseconds,
)
from fb_common.nodes import parameters
from fb_common.nodes.shutdown import ended_by_shutdown
from fb_controller.rover import load_rover
from fb_msgs.msg import EpisodeState
from fb_sim.monitor_view import (
    EpisodeView,
    Pose,
    RateEstimator,
    ScanView,
    Snapshot,
    TopicStatus,
    render,
)

# Best effort matches reliable and best-effort publishers alike, and a slow terminal never holds
# back a simulator in lockstep: the monitor may miss a message, the simulator never waits for it.
MONITOR_QOS = qos_profile_sensor_data

# Under --once, wait this long after the first message so discovery finds every publisher before
# "each available topic has sent one" is decided.
DISCOVERY_SETTLE = 0.5

# ANSI: cursor home, erase to end of line, erase below, hide and show the cursor, clear screen.
HOME, ERASE_LINE, ERASE_BELOW = "\x1b[H", "\x1b[K", "\x1b[J"
HIDE_CURSOR, SHOW_CURSOR, CLEAR = "\x1b[?25l", "\x1b[?25h", "\x1b[2J"
PLAIN_SEPARATOR = "-" * 72


def scan_view(msg: LaserScan) -> ScanView:
    """A LaserScan -> its beams' angles (rad), activations (intensities) and ranges (m)."""
    count = max(len(msg.intensities), len(msg.ranges))

    def padded(values: Sequence[float]) -> tuple[float, ...]:
        return tuple(float(v) for v in values) + (math.nan,) * (count - len(values))

    angles = tuple(msg.angle_min + k * msg.angle_increment for k in range(count))
    return ScanView(angles, padded(msg.intensities), padded(msg.ranges))


def episode_view(msg: EpisodeState) -> EpisodeView:
    """An fb_msgs/EpisodeState -> the fields the monitor shows."""
    return EpisodeView(
        task=msg.task,
        step=msg.step,
        max_steps=msg.max_steps,
        x=msg.x,
        y=msg.y,
        theta=msg.theta,
        left_wheel_speed=msg.left_wheel_speed,
        right_wheel_speed=msg.right_wheel_speed,
        lights_on=tuple(bool(b) for b in msg.lights_on),
        lights_reached=msg.lights_reached,
        crashed=msg.crashed,
        done=msg.done,
        f1_obstacle_avoidance=msg.result.f1_obstacle_avoidance,
        f2_light_reaching=msg.result.f2_light_reaching,
        target_time=msg.result.target_time,
    )


class MonitorNode(Node):
    """Keeps the latest message of each watched topic and its arrival rate."""

    def __init__(
        self, wheelbase: float, window: float, clock: Callable[[], float] = time.monotonic
    ) -> None:
        super().__init__("monitor")
        self.wheelbase = wheelbase
        self.window = window
        self.now = clock
        self.started = clock()
        self.first_arrival: float | None = None
        self.latest: dict[str, Any] = {}
        self.rates: dict[str, RateEstimator] = {}
        self.subscriptions_by_key: dict[str, Any] = {}
        for key, msg_type, topic in (
            ("ir_scan", LaserScan, "ir_scan"),
            ("light_scan", LaserScan, "light_scan"),
            ("cmd_vel", TwistStamped, "cmd_vel"),
            ("odom", Odometry, "odom"),
            ("episode_state", EpisodeState, "episode_state"),
            ("clock", Clock, "/clock"),
        ):
            self.rates[key] = RateEstimator(window)
            self.subscriptions_by_key[key] = self.create_subscription(
                msg_type, topic, self.receiver(key), MONITOR_QOS
            )

    def receiver(self, key: str) -> Callable[[Any], None]:
        def on_message(msg: Any) -> None:
            arrival = self.now()
            if self.first_arrival is None:
                self.first_arrival = arrival
            self.latest[key] = msg
            self.rates[key].add(arrival)

        return on_message

    def missing_topics(self) -> list[str]:
        """Resolved names of topics with a publisher but no message yet."""
        return [
            sub.topic_name
            for key, sub in self.subscriptions_by_key.items()
            if key not in self.latest and self.count_publishers(sub.topic_name) > 0
        ]

    def silence(self) -> str:
        """Why --once is still waiting, in words."""
        missing = self.missing_topics()
        if missing:
            return "published but silent: " + ", ".join(missing)
        if self.first_arrival is None:
            return (
                "no publisher on any topic; is the simulator running, in this namespace "
                "and ROS domain?"
            )
        return "every published topic has sent"

    def complete(self) -> bool:
        """--once may print: a message came, discovery settled, every published topic has sent."""
        if self.first_arrival is None or self.now() - self.first_arrival < DISCOVERY_SETTLE:
            return False
        return not self.missing_topics()

    def snapshot(self, note: str = "") -> Snapshot:
        now, latest = self.now(), self.latest
        topics = tuple(
            TopicStatus(
                name=self.subscriptions_by_key[key].topic_name,
                count=rate.count,
                rate_hz=rate.rate(now),
                age=None if rate.last is None else now - rate.last,
            )
            for key, rate in self.rates.items()
        )
        odom = latest.get("odom")
        pose = (
            None
            if odom is None
            else Pose(
                odom.pose.pose.position.x,
                odom.pose.pose.position.y,
                quaternion_yaw(odom.pose.pose.orientation),
            )
        )
        clock = latest.get("clock")
        command = latest.get("cmd_vel")
        return Snapshot(
            sim_time=None if clock is None else time_nanoseconds(clock.clock) / NANOSECONDS,
            episode=None
            if "episode_state" not in latest
            else episode_view(latest["episode_state"]),
            pose=pose,
            ir=None if "ir_scan" not in latest else scan_view(latest["ir_scan"]),
            light=None if "light_scan" not in latest else scan_view(latest["light_scan"]),
            command_wheels=None if command is None else command_wheels(command, self.wheelbase),
            topics=topics,
            elapsed=now - self.started,
            note=note,
        )

    def title(self) -> str:
        namespace = self.get_namespace()
        return f"fb monitor  {namespace}" if namespace != "/" else "fb monitor"


class Screen:
    """Where frames go: redrawn in place on a terminal, or appended with separators (--plain)."""

    def __init__(self, out: TextIO, plain: bool) -> None:
        self.out = out
        self.plain = plain
        self.frames = 0

    def show(self, text: str) -> None:
        if self.plain:
            if self.frames:
                self.out.write(PLAIN_SEPARATOR + "\n")
            self.out.write(text + "\n")
        else:
            if not self.frames:
                self.out.write(HIDE_CURSOR + CLEAR)
            body = "".join(line + ERASE_LINE + "\n" for line in text.split("\n"))
            self.out.write(HOME + body + ERASE_BELOW)
        self.out.flush()
        self.frames += 1

    def close(self) -> None:
        if not self.plain and self.frames:
            self.out.write(SHOW_CURSOR)
            self.out.flush()


def positive_seconds(text: str) -> float:
    value = float(text)
    if not value > 0.0 or not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text}")
    return value


def parse_arguments(argv: Sequence[str]) -> argparse.Namespace:
    """The monitor's own options (ROS arguments already removed)."""
    parser = parameters.ArgumentParser(
        prog="monitor",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Show a running fb simulator's topics live in the terminal: step, sim time,\n"
        "task, pose, IR and light activations as bars, wheel speeds, lights reached,\n"
        "F1/F2 so far and the rate of each topic (ir_scan, light_scan, cmd_vel, odom,\n"
        "episode_state, /clock). Names are relative: a namespaced simulator is watched\n"
        "with --ros-args -r __ns:=/NAME. Ctrl-C exits.",
        epilog="examples:\n"
        "  ros2 run fb_sim monitor\n"
        "  ros2 run fb_sim monitor --once --timeout 5 --plain > snapshot.txt\n"
        "  ros2 run fb_sim monitor --ros-args -r __ns:=/worker1\n"
        "  (without ros2cli: install/fb_sim/lib/fb_sim/monitor ...)",
    )
    parser.add_argument(
        "--once",
        action="store_true",
        help="print one snapshot once every published topic has sent a message "
        "(or after --timeout), then exit 0; for scripts and tests",
    )
    parser.add_argument(
        "--timeout",
        type=positive_seconds,
        default=10.0,
        metavar="S",
        help="with --once: print what has come after S seconds (default: 10)",
    )
    parser.add_argument(
        "--duration",
        type=positive_seconds,
        default=None,
        metavar="S",
        help="exit 0 after S seconds (default: run until Ctrl-C)",
    )
    parser.add_argument(
        "--plain",
        action="store_true",
        help="no screen redrawing: print snapshots one after another, separated "
        "by a line (for logs; automatic when stdout is not a terminal)",
    )
    parser.add_argument(
        "--interval",
        type=positive_seconds,
        default=None,
        metavar="S",
        help="seconds between frames (default: 0.25 on a terminal, 1 with --plain)",
    )
    parser.add_argument(
        "--window",
        type=positive_seconds,
        default=2.0,
        metavar="S",
        help="sliding window of the topic rates, s (default: 2)",
    )
    parser.add_argument(
        "--rover-file",
        default=None,
        metavar="PATH",
        help="rover YAML whose wheelbase converts cmd_vel to wheel speeds "
        "(default: fb_controller's rover.yaml)",
    )
    return parser.parse_args(list(argv))


def run(node: MonitorNode, options: argparse.Namespace, screen: Screen) -> None:
    """Spin and draw until --once is satisfied, --duration passes, or the context shuts down."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    interval = options.interval or (1.0 if screen.plain else 0.25)
    next_frame = node.now()
    end = node.started + options.duration if options.duration else math.inf
    if options.once:
        end = min(end, node.started + options.timeout)
    while node.context.ok():
        try:
            executor.spin_once(timeout_sec=min(0.05, interval))
        except RuntimeError as error:
            # rclpy's take can fail to convert a taken message to Python (seen once in CI, at the
            # monitor's first messages; compare ros2/rclpy#848). A viewer skips that message and
            # says so on stderr instead of ending; any other RuntimeError is a bug.
            if "Unable to convert call argument" not in str(error):
                raise
            print(f"monitor: warning: a message was skipped: {error}", file=sys.stderr, flush=True)
        now = node.now()
        if options.once:
            if node.complete():
                screen.show(render(node.snapshot(), node.window, node.title()))
                return
            if now >= end:
                note = f"(timed out after {options.timeout:g} s: {node.silence()})"
                screen.show(render(node.snapshot(note), node.window, node.title()))
                return
            continue
        if now >= next_frame:
            screen.show(render(node.snapshot(), node.window, node.title()))
            next_frame = now + interval
        if now >= end:
            return


def main(args: list[str] | None = None) -> None:
    """Entry point of `ros2 run fb_sim monitor`."""
    argv = sys.argv if args is None else args
    with parameters.exit_on_user_error("monitor"):
        options = parse_arguments(parameters.remove_ros_args(argv)[1:])
        try:
            rover = load_rover(options.rover_file)
        except ConfigError as error:
            raise parameters.InputFileError("--rover-file", error) from error
        screen = Screen(sys.stdout, plain=options.plain or not sys.stdout.isatty())
        parameters.init(argv)
        node = None
        try:
            node = MonitorNode(rover.wheelbase, options.window)
            run(node, options, screen)
        except BaseException as error:
            if not ended_by_shutdown(error):
                raise
        finally:
            screen.close()
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()


if __name__ == "__main__":
    main()
