"""The replay node: plays a recorded best path (a rosbag2 bag) back onto its topics.

Publishes every recorded topic with its recorded QoS, the recorded CDR bytes in log-time order,
paced by the bag's time divided by `--rate` (0: as fast as possible). `/clock` is in the bag, so
nodes with use_sim_time follow the replayed time. Topics whose message package is not installed
are skipped (tf2_msgs is not on PyPI: /tf plays only on a full ROS 2 install, where
`ros2 bag play BAG_DIR` works as well). `--png` draws the bag's path on the arena. `--live`
starts the Foxglove bridge beside it (fb_evolution.nodes.bridge) and plays once a client looks.

No ROS parameters: the settings are the options. An option that is not allowed exits 2, a bag
that is missing or cannot be read exits 1, each with one line on stderr (FB_DEBUG=1: the
traceback).
"""

from __future__ import annotations

import argparse
import importlib
import math
import signal
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rosbags.highlevel import AnyReaderError
from rosbags.rosbag2 import ReaderError

from fb_common.nodes import parameters
from fb_evolution.live import DEFAULT_PORT
from fb_evolution.nodes.bridge import start_beside
from fb_evolution.recording import (
    BagTopic,
    RecordedMessage,
    RecordingError,
    TopicQos,
    iter_bag_records,
    read_bag_topics,
    render_bag_path,
)

ACK_TIMEOUT = 0.5
"""Seconds to wait at the end for reliable subscribers to acknowledge the last messages (the data
is already sent; Fast DDS may only collect the acknowledgements at its next heartbeat)."""


def non_negative(text: str) -> float:
    """An option's number >= 0 (finite)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}") from None
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = parameters.ArgumentParser(
        prog="replay",
        description="Play a recorded fb episode (a rosbag2 directory: metadata.yaml + .mcap)\n"
        "back onto its topics with the recorded QoS, /clock included, paced by\n"
        "the recorded time; and/or draw its path on the arena. ROS arguments\n"
        "(--ros-args -r /odom:=/other ...) apply.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
        "  replay BAG_DIR --rate 10                  play ten times as fast\n"
        "  replay BAG_DIR --png path.png --no-play   only draw the path\n"
        "  replay BAG_DIR --topics /odom /clock      play two topics only\n"
        "on a full ROS 2 install, `ros2 bag play BAG_DIR` plays the bag too.",
    )
    parser.add_argument("bag", help="the bag directory (the one holding metadata.yaml)")
    parser.add_argument(
        "--rate",
        type=non_negative,
        default=1.0,
        help="speed-up over the recorded time (10: ten times as fast); 0 plays "
        "as fast as possible (default: 1.0, the recording's own pace)",
    )
    parser.add_argument(
        "--topics",
        nargs="+",
        metavar="TOPIC",
        help="play only these topics (default: every recorded topic)",
    )
    parser.add_argument("--png", metavar="OUT.png", help="draw the recorded path on the arena")
    parser.add_argument(
        "--no-play", action="store_true", help="do not publish (with --png: draw and exit)"
    )
    parser.add_argument(
        "--wait-for-subscribers",
        type=non_negative,
        default=0.0,
        metavar="SECONDS",
        help="before playing, wait up to SECONDS until every played topic has a "
        "subscriber (default: 0, start at once)",
    )
    parser.add_argument(
        "--live",
        action="store_true",
        help="start the Foxglove bridge beside the replay: play once a "
        "Foxglove client subscribes, keep serving after the end until "
        "Ctrl-C",
    )
    parser.add_argument(
        "--live-port",
        type=port_number,
        default=DEFAULT_PORT,
        metavar="PORT",
        help=f"the bridge's port with --live (default: {DEFAULT_PORT}; 0: any free port)",
    )
    return parser


def port_number(text: str) -> int:
    """An option's TCP port, 0 to 65535."""
    if not text.isdigit() or int(text) > 65535:
        raise argparse.ArgumentTypeError(f"expected a port from 0 to 65535, got {text!r}")
    return int(text)


def message_class(msgtype: str) -> type | None:
    """The installed Python class of "pkg/msg/Name", or None if the package is not installed."""
    package, kind, name = msgtype.split("/")
    try:
        return getattr(importlib.import_module(f"{package}.{kind}"), name)
    except (ImportError, AttributeError):
        return None


def bag_records(bag: str, topics: Iterable[str]) -> Iterator[RecordedMessage]:
    """iter_bag_records, with a bag found broken while reading (a damaged chunk) reported as a
    RecordingError naming the bag, like one that cannot be opened."""
    try:
        yield from iter_bag_records(Path(bag), topics)
    except (ReaderError, AnyReaderError) as error:
        raise RecordingError(f"{bag} is not a readable rosbag2 bag: {error}") from error


def qos_profile(qos: TopicQos) -> QoSProfile:
    """The rclpy profile of a recorded QoS."""
    return QoSProfile(
        history=HistoryPolicy[qos.history.upper()],
        depth=max(qos.depth, 1),
        reliability=ReliabilityPolicy[qos.reliability.upper()],
        durability=DurabilityPolicy[qos.durability.upper()],
    )


class ReplayNode(Node):
    """One publisher per playable recorded topic; `play` publishes the recorded bytes."""

    def __init__(self, topics: Mapping[str, BagTopic]) -> None:
        super().__init__("replay")
        self.played = 0
        self.total = 0
        self.publishers_by_topic: dict[str, Publisher[Any]] = {}
        for topic, info in topics.items():
            msg_class = message_class(info.msgtype)
            if msg_class is None:
                self.get_logger().info(
                    f"skipping {topic}: {info.msgtype} is not installed "
                    "(it plays on a full ROS 2 install)"
                )
                continue
            self.publishers_by_topic[topic] = self.create_publisher(
                msg_class, topic, qos_profile(info.qos)
            )
            self.total += info.message_count

    def wait_for_subscribers(self, timeout: float) -> bool:
        """True once every publisher has a subscriber, False after `timeout` seconds."""
        deadline = time.monotonic() + timeout
        while any(p.get_subscription_count() == 0 for p in self.publishers_by_topic.values()):
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.02)
        return True

    def play(
        self,
        messages: Iterable[RecordedMessage],
        rate: float,
        stopped: Callable[[], bool] = lambda: False,
    ) -> bool:
        """Publish in order, message i at (log time i - log time 0) / rate after the start;
        False if `stopped()` became true first (checked between messages and while waiting)."""
        start, first = time.monotonic(), None
        for message in messages:
            publisher = self.publishers_by_topic.get(message.topic)
            if publisher is None:
                continue
            if rate > 0:
                first = message.log_time_ns if first is None else first
                due = start + (message.log_time_ns - first) * 1e-9 / rate
                while (delay := due - time.monotonic()) > 0 and not stopped():
                    time.sleep(min(delay, 0.05))
            if stopped():
                return False
            publisher.publish(message.data)
            self.played += 1
        return True

    def wait_for_acks(self, timeout: float = ACK_TIMEOUT) -> None:
        deadline = time.monotonic() + timeout
        for publisher in self.publishers_by_topic.values():
            remaining = max(deadline - time.monotonic(), 0.0)
            publisher.wait_for_all_acked(Duration(nanoseconds=int(remaining * 1e9)))


def main(args: Sequence[str] | None = None) -> None:
    """Entry point of `ros2 run fb_evolution replay`; exits 1 for a missing or invalid bag, 2
    for an option that is not allowed."""
    with parameters.exit_on_user_error("replay", (RecordingError, OSError)):
        replay(list(sys.argv if args is None else args))


def replay(argv: list[str]) -> None:
    options = build_parser().parse_args(parameters.remove_ros_args(argv)[1:])
    topics = read_bag_topics(options.bag)
    if options.topics:
        wanted = [t if t.startswith("/") else "/" + t for t in options.topics]
        if unknown := [t for t in wanted if t not in topics]:
            raise RecordingError(
                f"{', '.join(unknown)} not in the bag; it has: {', '.join(topics)}"
            )
        topics = {t: topics[t] for t in wanted}
    if options.png:
        print(f"replay: drew the path to {render_bag_path(options.bag, options.png)}", flush=True)
    if options.no_play:
        return

    # Ctrl-C and SIGTERM are ours to handle: a flag, checked between messages and while waiting
    # (an exception raised from the handler could surface anywhere, even during shutdown).
    signals: list[int] = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda number, frame: signals.append(number))
    parameters.init(argv, signal_handler_options=SignalHandlerOptions.NO)
    node = live = None
    try:
        node = ReplayNode(topics)
        if options.live:
            live = start_beside(
                node,
                node.publishers_by_topic,
                options.live_port,
                lambda: bool(signals),
                lambda line: print(f"replay: {line}", flush=True),
            )
            if live is None:
                raise KeyboardInterrupt
        if options.wait_for_subscribers > 0 and not node.wait_for_subscribers(
            options.wait_for_subscribers
        ):
            node.get_logger().warning("not every topic has a subscriber; playing anyway")
        pace = f"at rate {options.rate:g}" if options.rate > 0 else "as fast as possible"
        node.get_logger().info(
            f"playing {options.bag}: {len(node.publishers_by_topic)} topics, {pace}"
        )
        if not node.play(
            bag_records(options.bag, node.publishers_by_topic), options.rate, lambda: bool(signals)
        ):
            raise KeyboardInterrupt
        node.wait_for_acks()
        print(f"replay: played {node.played} messages", flush=True)
        if live is not None:
            print("replay: the live view stays up until Ctrl-C", flush=True)
            while not signals:
                time.sleep(0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        played, total = (node.played, node.total) if node is not None else (0, 0)
        print(f"replay: interrupted, played {played} of {total} messages", flush=True)
    finally:
        if live is not None:
            live.stop()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
