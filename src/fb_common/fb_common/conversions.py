"""ROS message <-> array conversions shared by every fb node (sim, controller, monitor, recorder).

No rclpy here: only message types, so the conversions are testable without a running graph.
Conventions: REP-103 (SI units, counter-clockwise yaw), REP-105 (`odom` -> `base_link`); scans
are sensor_msgs/LaserScan with one beam per sensor, 45 degrees apart from the heading, ranges in m
from the rover centre (+inf where nothing is sensed) and activations in `intensities`.
"""

from __future__ import annotations

import math
from array import array

import numpy as np
import numpy.typing as npt
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Quaternion, TwistStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan

from fb_common.drive import twist_to_wheels, wheels_to_twist

NANOSECONDS = 1_000_000_000


def time_message(nanoseconds: int) -> Time:
    """Integer nanoseconds -> builtin_interfaces/Time (exact)."""
    sec, nanosec = divmod(int(nanoseconds), NANOSECONDS)
    return Time(sec=sec, nanosec=nanosec)


def time_nanoseconds(stamp: Time) -> int:
    """builtin_interfaces/Time -> integer nanoseconds (exact)."""
    return int(stamp.sec) * NANOSECONDS + int(stamp.nanosec)


def scan_message(
    stamp: Time,
    frame_id: str,
    ranges: npt.NDArray[np.float64],
    activations: npt.NDArray[np.float64],
    range_min: float,
    range_max: float,
    scan_time: float,
) -> LaserScan:
    """One ring of sensors as a LaserScan: ranges (k,) m or +inf, activations (k,) in [0, 1]."""
    count = len(ranges)
    msg = LaserScan()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.angle_min = 0.0
    msg.angle_increment = 2.0 * math.pi / count
    msg.angle_max = msg.angle_increment * (count - 1)
    msg.time_increment = 0.0
    msg.scan_time = float(scan_time)
    msg.range_min = float(range_min)
    msg.range_max = float(range_max)
    # array.array from raw bytes: rclpy takes it without a per-element check.
    msg.ranges = array("f", np.asarray(ranges, dtype=np.float32).tobytes())
    msg.intensities = array("f", np.asarray(activations, dtype=np.float32).tobytes())
    return msg


def scan_activations(msg: LaserScan) -> npt.NDArray[np.float64]:
    """The activations (k,) float64 of a scan (its intensities)."""
    return np.asarray(msg.intensities, dtype=np.float64)


def wheels_command(
    stamp: Time, frame_id: str, left: float, right: float, wheelbase: float
) -> TwistStamped:
    """Wheel speeds (m/s) -> the TwistStamped on cmd_vel (linear.x m/s, angular.z rad/s)."""
    linear, angular = wheels_to_twist(float(left), float(right), wheelbase)
    msg = TwistStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.twist.linear.x = float(linear)
    msg.twist.angular.z = float(angular)
    return msg


def command_wheels(msg: TwistStamped, wheelbase: float) -> tuple[float, float]:
    """The TwistStamped on cmd_vel -> (left, right) wheel speeds, m/s."""
    return twist_to_wheels(msg.twist.linear.x, msg.twist.angular.z, wheelbase)


def yaw_quaternion(yaw: float) -> Quaternion:
    """A rotation of `yaw` rad about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def quaternion_yaw(q: Quaternion) -> float:
    """The yaw, rad in (-pi, pi], of a rotation about z."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def odometry_message(
    stamp: Time,
    frame_id: str,
    child_frame_id: str,
    pose: npt.NDArray[np.float64],
    linear: float,
    angular: float,
) -> Odometry:
    """Pose (x m, y m, theta rad) and body twist -> nav_msgs/Odometry (exact, noise-free)."""
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    msg.pose.pose.position.x = float(pose[0])
    msg.pose.pose.position.y = float(pose[1])
    msg.pose.pose.orientation = yaw_quaternion(float(pose[2]))
    msg.twist.twist.linear.x = float(linear)
    msg.twist.twist.angular.z = float(angular)
    return msg
