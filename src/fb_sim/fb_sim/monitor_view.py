"""The monitor's terminal view: a snapshot of a simulator's topics rendered as text (no rclpy).

The monitor node (fb_sim.nodes.monitor) fills a `Snapshot` from the latest message of each
topic and the arrival times it measured; everything here is plain values and pure functions, so the
view is tested without a ROS graph. Units shown: pose in m and degrees, sensor ranges in cm and
wheel speeds in cm/s (the paper's units for a 5.5 cm rover), rates in Hz of wall-clock arrivals.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

from fb_common.units import CM

BAR_WIDTH = 10
"""Characters of one activation bar (an activation of 1 fills them all)."""

# Eighth blocks: a bar resolves an activation to 1/(8 * width).
_PARTIAL_BLOCKS = " ▏▎▍▌▋▊▉"
_FULL_BLOCK = "█"

NO_MESSAGES = "no messages yet"


class RateEstimator:
    """Message rate of one topic over a sliding window of arrival times (seconds, monotonic).

    The rate is (n - 1) / (last - first) over the n arrivals within `window` seconds of `now`:
    the mean inter-arrival rate, exact for a steady publisher, and None with fewer than two.
    """

    def __init__(self, window: float = 2.0) -> None:
        if not window > 0.0:
            raise ValueError(f"rate window must be positive, got {window}")
        self.window = float(window)
        self.count = 0
        self.last: float | None = None
        self._arrivals: deque[float] = deque()

    def add(self, arrival: float) -> None:
        """Record one message that arrived at `arrival` (s)."""
        self.count += 1
        self.last = arrival
        self._arrivals.append(arrival)
        self._forget_before(arrival - self.window)

    def rate(self, now: float) -> float | None:
        """Messages per second over the window ending at `now`, or None with < 2 arrivals."""
        self._forget_before(now - self.window)
        if len(self._arrivals) < 2:
            return None
        span = self._arrivals[-1] - self._arrivals[0]
        return (len(self._arrivals) - 1) / span if span > 0.0 else None

    def _forget_before(self, start: float) -> None:
        while self._arrivals and self._arrivals[0] < start:
            self._arrivals.popleft()


@dataclass(frozen=True)
class TopicStatus:
    """Arrivals on one topic: resolved name, messages so far, rate (Hz), last arrival age (s)."""

    name: str
    count: int = 0
    rate_hz: float | None = None
    age: float | None = None


@dataclass(frozen=True)
class ScanView:
    """One ring of sensors: beam angles (rad, from the heading), activations, ranges (m or +inf)."""

    angles: tuple[float, ...]
    activations: tuple[float, ...]
    ranges: tuple[float, ...]


@dataclass(frozen=True)
class EpisodeView:
    """The fields of fb_msgs/EpisodeState the monitor shows (SI units, as in the message)."""

    task: str
    step: int
    max_steps: int
    x: float
    y: float
    theta: float
    left_wheel_speed: float
    right_wheel_speed: float
    lights_on: tuple[bool, ...]
    lights_reached: int
    crashed: bool
    done: bool
    f1_obstacle_avoidance: float
    f2_light_reaching: float
    target_time: float


@dataclass(frozen=True)
class Pose:
    """Rover pose in the odometry frame: x, y in m, heading in rad (counter-clockwise)."""

    x: float
    y: float
    theta: float


@dataclass(frozen=True)
class Snapshot:
    """Everything one frame of the monitor shows; None where no message has come yet."""

    sim_time: float | None = None
    episode: EpisodeView | None = None
    pose: Pose | None = None
    ir: ScanView | None = None
    light: ScanView | None = None
    command_wheels: tuple[float, float] | None = None
    topics: tuple[TopicStatus, ...] = ()
    elapsed: float = 0.0
    note: str = ""


def activation_bar(value: float, width: int = BAR_WIDTH) -> str:
    """`value` in [0, 1] as a bar of exactly `width` characters (clamped; blank if not finite)."""
    if not math.isfinite(value):
        return " " * width
    eighths = round(min(max(value, 0.0), 1.0) * width * 8)
    full, partial = divmod(eighths, 8)
    bar = _FULL_BLOCK * full + (_PARTIAL_BLOCKS[partial] if partial else "")
    return bar.ljust(width)


def format_range(distance: float) -> str:
    """A sensed distance (m) in cm, or "none" for +inf (nothing sensed within range)."""
    if math.isinf(distance) and distance > 0.0:
        return "none"
    if not math.isfinite(distance):
        return "?"
    return f"{distance / CM:.1f} cm"


def format_rate(status: TopicStatus, window: float) -> str:
    """One topic's arrivals: "20.0 Hz", "1 msg", "silent 3.1 s" or "no messages yet"."""
    if status.count == 0:
        return NO_MESSAGES
    if status.age is not None and status.age > window:
        return f"silent {status.age:.1f} s ({status.count} msgs)"
    if status.rate_hz is None:
        return f"{status.count} msg" + ("s" if status.count != 1 else "")
    return f"{status.rate_hz:.1f} Hz ({status.count} msgs)"


def heading_degrees(theta: float) -> float:
    """A heading in rad -> degrees in (-180, 180]."""
    degrees = math.degrees(math.atan2(math.sin(theta), math.cos(theta)))
    return 180.0 if degrees == -180.0 else degrees


def _flag(value: bool) -> str:
    return "YES" if value else "no"


def _scan_cells(scan: ScanView | None, count: int) -> list[str]:
    """Rows of one sensor column: `angle bar activation range` each, padded to `count` rows."""
    cell_width = 5 + 1 + BAR_WIDTH + 1 + 5 + 1 + 8
    if scan is None:
        return [NO_MESSAGES.ljust(cell_width)] + [" " * cell_width] * (count - 1)
    cells = []
    for angle, activation, distance in zip(
        scan.angles, scan.activations, scan.ranges, strict=False
    ):
        cells.append(
            f"{math.degrees(angle):4.0f}° {activation_bar(activation)} "
            f"{activation:5.3f} {format_range(distance):>8}"
        )
    return cells + [" " * cell_width] * (count - len(cells))


def _sensor_table(ir: ScanView | None, light: ScanView | None) -> list[str]:
    count = max(len(ir.activations) if ir else 0, len(light.activations) if light else 0, 1)
    ir_cells, light_cells = _scan_cells(ir, count), _scan_cells(light, count)
    header = f"{'IR (activation, range)':<{len(ir_cells[0])}}  │ light (activation, range)"
    return [header] + [f"{a}  │ {b}".rstrip() for a, b in zip(ir_cells, light_cells, strict=True)]


def _episode_lines(snapshot: Snapshot) -> list[str]:
    episode = snapshot.episode
    sim_time = "—" if snapshot.sim_time is None else f"{snapshot.sim_time:.3f} s"
    if episode is None:
        return [f"step —   sim time {sim_time}   task —   (episode_state: {NO_MESSAGES})"]
    lit = sum(episode.lights_on)
    return [
        f"step {episode.step}/{episode.max_steps}   sim time {sim_time}   task {episode.task}",
        f"lights reached {episode.lights_reached}   lit {lit}/{len(episode.lights_on)}   "
        f"F1 {episode.f1_obstacle_avoidance:.4f}   F2 {episode.f2_light_reaching:.4f}   "
        f"target time {episode.target_time:.4f}",
        f"crashed {_flag(episode.crashed)}   done {_flag(episode.done)}",
    ]


def _pose_line(snapshot: Snapshot) -> str:
    pose, source = snapshot.pose, "odom"
    if pose is None and snapshot.episode is not None:
        episode = snapshot.episode
        pose, source = Pose(episode.x, episode.y, episode.theta), "episode_state"
    if pose is None:
        return f"pose  ({NO_MESSAGES})"
    return (
        f"pose  x {pose.x:+.4f} m   y {pose.y:+.4f} m   "
        f"heading {heading_degrees(pose.theta):+6.1f}°   ({source})"
    )


def _wheel_line(snapshot: Snapshot) -> str:
    def pair(wheels: Sequence[float]) -> str:
        return f"L {wheels[0] / CM:+.3f}  R {wheels[1] / CM:+.3f} cm/s"

    commanded = NO_MESSAGES if snapshot.command_wheels is None else pair(snapshot.command_wheels)
    line = f"wheels  commanded (cmd_vel) {commanded}"
    if snapshot.episode is not None:
        episode = snapshot.episode
        line += f"   applied {pair((episode.left_wheel_speed, episode.right_wheel_speed))}"
    return line


def _topic_lines(topics: Sequence[TopicStatus], window: float) -> list[str]:
    if not topics:
        return []
    width = max(len(status.name) for status in topics)
    lines = [f"topics (rate over {window:g} s)"]
    lines += [f"  {status.name:<{width}}  {format_rate(status, window)}" for status in topics]
    return lines


def render(snapshot: Snapshot, window: float = 2.0, title: str = "fb monitor") -> str:
    """One frame of the monitor as text lines joined by newlines (no trailing newline)."""
    lines = [f"{title}   (running {snapshot.elapsed:.1f} s)"]
    lines += _episode_lines(snapshot)
    lines.append(_pose_line(snapshot))
    lines.append(_wheel_line(snapshot))
    lines += _sensor_table(snapshot.ir, snapshot.light)
    lines += _topic_lines(snapshot.topics, window)
    if snapshot.note:
        lines.append(snapshot.note)
    return "\n".join(lines)
