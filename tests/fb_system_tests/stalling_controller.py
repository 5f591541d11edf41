"""A controller that stops answering at a chosen step, for the stall tests.

It answers each ir_scan's stamp with a zero wheel command (the rover stays where it is, so the
episode cannot end before the stall) and accepts any genome on load_genome. After --answers N
commands it stops answering: with --stop-pid PID it first stops that process (SIGSTOP: the
simulator, then waiting for step N+1's command), otherwise it just goes silent. Either way the
node that stops answering stops mid-episode at a step the test fixes, not at a moment that
depends on the machine's speed.

    python -m fb_system_tests.stalling_controller --answers 20 [--stop-pid PID]
"""

from __future__ import annotations

import argparse
import os
import signal

from geometry_msgs.msg import TwistStamped
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan

from fb_msgs.srv import LoadGenome
from fb_system_tests.ros_client import serve

SCAN_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)  # the controller's


class StallingController(Node):
    def __init__(self, answers: int, stop_pid: int | None) -> None:
        super().__init__("controller")
        self.answers = answers
        self.stop_pid = stop_pid
        self.sent = 0
        self.cmd_pub = self.create_publisher(TwistStamped, "cmd_vel", SCAN_QOS)
        self.create_subscription(LaserScan, "ir_scan", self.on_scan, SCAN_QOS)
        self.create_subscription(LaserScan, "light_scan", lambda msg: None, SCAN_QOS)
        self.create_service(LoadGenome, "load_genome", self.on_load_genome)

    def on_scan(self, msg: LaserScan) -> None:
        if self.sent == self.answers:
            if self.stop_pid is not None:
                os.kill(self.stop_pid, signal.SIGSTOP)
                self.get_logger().info(f"stopped process {self.stop_pid}")
            else:
                self.get_logger().info("silent from now on")
            self.sent += 1
        if self.sent > self.answers:
            return
        command = TwistStamped()
        command.header.stamp = msg.header.stamp
        command.header.frame_id = "base_link"
        self.cmd_pub.publish(command)
        self.sent += 1

    def on_load_genome(
        self, request: LoadGenome.Request, response: LoadGenome.Response
    ) -> LoadGenome.Response:
        response.success, response.message = True, "any genome: every command is zero"
        return response


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--answers", type=int, required=True)
    parser.add_argument("--stop-pid", type=int)
    args = parser.parse_args()
    serve(lambda: StallingController(args.answers, args.stop_pid))


if __name__ == "__main__":
    main()
