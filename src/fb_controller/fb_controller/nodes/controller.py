"""The controller node: the genome-loaded network driving the rover from its scans.

Subscribes `ir_scan` and `light_scan` (sensor_msgs/LaserScan); for every pair of scans with the
same stamp it publishes exactly one `cmd_vel` (geometry_msgs/TwistStamped, stamped like the scans),
so a simulator in lockstep can wait for the command of the step it published. Serves
`load_genome` (fb_msgs/LoadGenome): a refused genome leaves the current one driving.

Parameters (all read-only: they are read at start; swap genomes with `load_genome`):
`genome_file`, `rover_file`, `base_frame` (PARAMETERS below). A value that is not allowed exits
2, a genome or rover file that cannot be read or is not valid exits 1, each with one line on
stderr (FB_DEBUG=1: the traceback).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rclpy
from geometry_msgs.msg import TwistStamped
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan

from fb_controller.config import ConfigError
from fb_controller.drive import clamp_wheel_speeds, network_output_to_wheel_speed
from fb_controller.genome import GenomeError
from fb_controller.genome_file import load_genome_file
from fb_controller.network import Network
from fb_controller.nodes import parameters
from fb_controller.nodes.conversions import scan_activations, time_nanoseconds, wheels_command
from fb_controller.nodes.parameters import InputFileError, NodeParameters, ParameterSpec
from fb_controller.rover import load_rover
from fb_msgs.srv import LoadGenome

# Reliable and deep enough that no scan of a lockstep episode is ever dropped.
SCAN_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
# Scans of at most this many distinct stamps wait for their partner.
PENDING_STAMPS = 16

PARAMETERS = (
    ParameterSpec("genome_file", "",
                  "the genome to start with: JSON or YAML, a list of 55 genes or a mapping with "
                  "a 'genes' list (evolve's best/<task>-<ancestry>.json); empty: none, zero "
                  "commands until load_genome gives one"),
    ParameterSpec("rover_file", "",
                  "rover YAML whose wheelbase and max wheel speed shape the Twist; empty: "
                  "fb_controller's config/rover.yaml"),
    ParameterSpec("base_frame", "base_link", "frame id of the cmd_vel commands",
                  check=parameters.non_empty, rule="not empty"),
)


class ControllerNode(Node):
    """Network in the loop: scans in, one wheel command out per scan pair."""

    def __init__(self) -> None:
        super().__init__("controller")
        try:
            self.params = NodeParameters(self).declare_all(PARAMETERS)
            parameters.refuse_undeclared(self)
            self.base_frame = self.params["base_frame"]
            try:
                self.rover = load_rover(self.params["rover_file"] or None)
            except ConfigError as error:
                raise InputFileError("parameter rover_file", error) from error
            self.network: Network | None = None
            if genome_file := self.params["genome_file"]:
                try:
                    self.network = Network(load_genome_file(Path(genome_file)))
                except GenomeError as error:
                    raise InputFileError("parameter genome_file", error) from error
                self.get_logger().info(f"driving with the genome of {genome_file}")
        except BaseException:
            self.destroy_node()
            raise
        self.pending: dict[int, dict[str, np.ndarray]] = {}
        self.commands_sent = 0
        self.cmd_pub = self.create_publisher(TwistStamped, "cmd_vel", SCAN_QOS)
        self.create_subscription(LaserScan, "ir_scan", self.on_ir_scan, SCAN_QOS)
        self.create_subscription(LaserScan, "light_scan", self.on_light_scan, SCAN_QOS)
        self.create_service(LoadGenome, "load_genome", self.on_load_genome)

    def on_ir_scan(self, msg: LaserScan) -> None:
        self.on_scan("ir", msg)

    def on_light_scan(self, msg: LaserScan) -> None:
        self.on_scan("light", msg)

    def on_scan(self, kind: str, msg: LaserScan) -> None:
        stamp = time_nanoseconds(msg.header.stamp)
        scans = self.pending.setdefault(stamp, {})
        scans[kind] = scan_activations(msg)
        if len(scans) == 2:
            del self.pending[stamp]
            self.publish_command(msg, scans["ir"], scans["light"])
        while len(self.pending) > PENDING_STAMPS:  # a partner that never came
            self.pending.pop(min(self.pending))

    def publish_command(self, msg: LaserScan, ir: np.ndarray, light: np.ndarray) -> None:
        if self.network is None:
            left = right = 0.0
            self.get_logger().warn("no genome loaded: commanding zero wheel speeds",
                                   throttle_duration_sec=5.0)
        else:
            outputs = self.network(np.concatenate([ir, light]))
            left, right = clamp_wheel_speeds(network_output_to_wheel_speed(outputs),
                                             self.rover.max_wheel_speed)
        self.cmd_pub.publish(wheels_command(msg.header.stamp, self.base_frame, left, right,
                                            self.rover.wheelbase))
        self.commands_sent += 1

    def on_load_genome(self, request: LoadGenome.Request,
                       response: LoadGenome.Response) -> LoadGenome.Response:
        try:
            network = Network(np.asarray(request.genome.genes, dtype=np.float64))
        except (GenomeError, ValueError) as error:
            response.success = False
            response.message = f"genome refused, the previous one keeps driving: {error}"
            return response
        self.network = network
        response.success = True
        response.message = f"loaded a genome of {len(request.genome.genes)} genes"
        return response


def main(args: list[str] | None = None) -> None:
    """Entry point of `ros2 run fb_controller controller`."""
    with parameters.exit_on_user_error("controller"):
        parameters.init(args)
        node = None
        try:
            node = ControllerNode()
            rclpy.spin(node)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()


if __name__ == "__main__":
    main()
