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

import threading
from collections.abc import Callable
from pathlib import Path

import numpy as np
import rclpy
from geometry_msgs.msg import TwistStamped
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan

from fb_common.config import ConfigError
from fb_common.conversions import scan_activations, time_nanoseconds, wheels_command
from fb_common.drive import clamp_wheel_speeds, network_output_to_wheel_speed
from fb_common.nodes import parameters
from fb_common.nodes.parameters import InputFileError, NodeParameters, ParameterSpec
from fb_common.nodes.shutdown import ended_by_shutdown
from fb_controller.genome import GenomeError
from fb_controller.genome_file import load_genome_file
from fb_controller.network import Network
from fb_controller.rover import load_rover
from fb_msgs.srv import LoadGenome

# Reliable and deep enough that no scan of a lockstep episode is ever dropped.
SCAN_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
# Scans of at most this many distinct stamps wait for their partner.
PENDING_STAMPS = 16

PARAMETERS = (
    ParameterSpec(
        "genome_file",
        "",
        "the genome to start with: JSON or YAML, a list of 55 genes or a mapping with "
        "a 'genes' list (evolve's best/<task>-<ancestry>.json); empty: none, zero "
        "commands until load_genome gives one",
    ),
    ParameterSpec(
        "rover_file",
        "",
        "rover YAML whose wheelbase and max wheel speed shape the Twist; empty: "
        "fb_controller's config/rover.yaml",
    ),
    ParameterSpec(
        "base_frame",
        "base_link",
        "frame id of the cmd_vel commands",
        check=parameters.non_empty,
        rule="not empty",
    ),
)


class ScanInbox:
    """ir_scan and light_scan, read straight from their subscriptions through a wait set, on a
    thread of their own that hands each scan to `on_scan` as it arrives.

    Through the executor every scan cost a round of its bookkeeping over all the node's entities
    (its parameter services among them), about a third of a lockstep step; the executor now
    serves only the services. The subscriptions live on a hidden helper node that no executor
    spins (as the simulator's cmd_vel inbox); a guard condition wakes the thread to stop.
    """

    KINDS = ("ir", "light")

    def __init__(self, node: Node, on_scan: Callable[[str, LaserScan], None]) -> None:
        self.on_scan = on_scan
        self.logger = node.get_logger()
        self.helper = rclpy.create_node(
            "_controller_scans",
            namespace=node.get_namespace(),
            context=node.context,
            start_parameter_services=False,
        )
        self.subscriptions = [
            self.helper.create_subscription(LaserScan, f"{kind}_scan", lambda msg: None, SCAN_QOS)
            for kind in self.KINDS
        ]
        handle = node.context.handle
        assert handle is not None  # a running node's context is initialised
        self.wake = _rclpy.GuardCondition(handle)
        self.wait_set = _rclpy.WaitSet(len(self.subscriptions), 1, 0, 0, 0, 0, handle)
        self.stopping = False
        self.error: BaseException | None = None
        self.context = node.context
        self.thread = threading.Thread(target=self.run, name="scan_inbox", daemon=True)
        self.thread.start()

    def run(self) -> None:
        try:
            while not self.stopping:
                self.wait_set.clear_entities()
                for subscription in self.subscriptions:
                    self.wait_set.add_subscription(subscription.handle)
                self.wait_set.add_guard_condition(self.wake)
                self.wait_set.wait(-1)
                if self.stopping:
                    return
                ready = self.wait_set.get_ready_entities("subscription")
                for kind, subscription in zip(self.KINDS, self.subscriptions, strict=True):
                    if subscription.handle.pointer in ready:
                        taken = subscription.handle.take_message(LaserScan, False)
                        if taken is not None:
                            self.on_scan(kind, taken[0])
        except BaseException as error:  # a real bug: end the node (main re-raises it)
            if not self.stopping:
                self.error = error
                self.context.try_shutdown()

    def destroy(self) -> None:
        self.stopping = True
        self.wake.trigger_guard_condition()
        self.thread.join()
        self.wait_set.destroy_when_not_in_use()
        self.wake.destroy_when_not_in_use()
        self.helper.destroy_node()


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
        # The scan subscriptions before the service: whoever sees load_genome finds them too.
        self.scans = ScanInbox(self, self.on_scan)
        self.create_service(LoadGenome, "load_genome", self.on_load_genome)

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
            self.get_logger().warn(
                "no genome loaded: commanding zero wheel speeds", throttle_duration_sec=5.0
            )
        else:
            outputs = self.network(np.concatenate([ir, light]))
            left, right = clamp_wheel_speeds(
                network_output_to_wheel_speed(outputs), self.rover.max_wheel_speed
            )
        self.cmd_pub.publish(
            wheels_command(msg.header.stamp, self.base_frame, left, right, self.rover.wheelbase)
        )
        self.commands_sent += 1

    def on_load_genome(
        self, request: LoadGenome.Request, response: LoadGenome.Response
    ) -> LoadGenome.Response:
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
        except BaseException as error:
            if not ended_by_shutdown(error):
                raise
        finally:
            if node is not None:
                node.scans.destroy()
                node.destroy_node()
            rclpy.try_shutdown()
        if node is not None and node.scans.error is not None:
            raise node.scans.error


if __name__ == "__main__":
    main()
