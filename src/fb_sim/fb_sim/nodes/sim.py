"""The simulator node: the rover in the maze on ROS 2 topics, and batch evaluation as a service.

Topics (relative names; REP-103/105 units and frames):
  out  ir_scan, light_scan   sensor_msgs/LaserScan, one beam per sensor, activations in intensities
  out  odom                  nav_msgs/Odometry, odom -> base_link
  out  /clock                rosgraph_msgs/Clock, at every step and reset, never 0
  out  arena                 visualization_msgs/MarkerArray, transient local: walls, lights lit/off
  out  episode_state         fb_msgs/EpisodeState after every step and reset
  in   cmd_vel               geometry_msgs/TwistStamped, the wheel command for the stamped scans
Services: reset_episode (fb_msgs/ResetEpisode), step_simulation (fb_msgs/StepSimulation),
evaluate_batch (fb_msgs/EvaluateBatch). Every request is validated; a refused one gets
success=false and a message, and the node goes on serving.

Modes: `lockstep` (default): a step happens inside step_simulation, after the controller's
cmd_vel for that step's scans arrives (wall-clock timeout). `free`: steps at `rate` Hz with the
latest command.
"""

from __future__ import annotations

import math
import threading

import numpy as np
import rclpy
from geometry_msgs.msg import Point, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from fb_controller.genome import GENOME_LENGTH, GenomeError, validate_genomes
from fb_controller.nodes.conversions import (
    command_wheels,
    odometry_message,
    scan_message,
    time_message,
    time_nanoseconds,
)
from fb_msgs.msg import EpisodeResult, EpisodeState
from fb_msgs.srv import EvaluateBatch, ResetEpisode, StepSimulation
from fb_sim.arena import UnknownTaskError, load_arena
from fb_sim.engine import BatchEpisode, evaluate_genomes

RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


class SimNode(Node):
    """One rover episode on topics (lockstep or free-running) plus batched evaluation."""

    def __init__(self) -> None:
        super().__init__("sim")
        self.declare_parameter("arena_file", "")
        self.declare_parameter("task", "source")
        self.declare_parameter("mode", "lockstep")
        self.declare_parameter("rate", 10.0)
        self.declare_parameter("step_timeout", 5.0)
        self.declare_parameter("max_batch", 100_000)
        self.declare_parameter("odom_frame", "odom")
        self.declare_parameter("base_frame", "base_link")
        self.arena = load_arena(self.get_parameter("arena_file").value or None)
        self.mode = self.get_parameter("mode").value
        if self.mode not in ("lockstep", "free"):
            raise ValueError(f"parameter mode must be 'lockstep' or 'free', got {self.mode!r}")
        self.step_timeout = float(self.get_parameter("step_timeout").value)
        self.max_batch = int(self.get_parameter("max_batch").value)
        self.odom_frame = self.get_parameter("odom_frame").value
        self.base_frame = self.get_parameter("base_frame").value
        self.step_ns = int(round(self.arena.step_duration * 1e9))
        self.clock_ns = 0  # advanced before every publication: never 0 on /clock

        self.episode: BatchEpisode | None = None
        self.seed = 0
        self.command_lock = threading.Condition()
        self.command: tuple[int, float, float] | None = None  # (stamp ns, left, right)

        self.ir_pub = self.create_publisher(LaserScan, "ir_scan", RELIABLE)
        self.light_pub = self.create_publisher(LaserScan, "light_scan", RELIABLE)
        self.odom_pub = self.create_publisher(Odometry, "odom", RELIABLE)
        self.clock_pub = self.create_publisher(Clock, "/clock", RELIABLE)
        self.arena_pub = self.create_publisher(MarkerArray, "arena", LATCHED)
        self.state_pub = self.create_publisher(EpisodeState, "episode_state", RELIABLE)
        commands = MutuallyExclusiveCallbackGroup()
        services = MutuallyExclusiveCallbackGroup()
        self.create_subscription(TwistStamped, "cmd_vel", self.on_cmd_vel, RELIABLE,
                                 callback_group=commands)
        self.create_service(ResetEpisode, "reset_episode", self.on_reset, callback_group=services)
        self.create_service(StepSimulation, "step_simulation", self.on_step,
                            callback_group=services)
        self.create_service(EvaluateBatch, "evaluate_batch", self.on_evaluate,
                            callback_group=services)
        self.reset(self.get_parameter("task").value, 0)
        if self.mode == "free":
            rate = float(self.get_parameter("rate").value)
            if not rate > 0.0:
                raise ValueError(f"parameter rate must be > 0 Hz, got {rate}")
            self.create_timer(1.0 / rate, self.on_free_step, callback_group=services)
            self.publish_scans()

    # --- episode ---------------------------------------------------------------------------

    def reset(self, task: str, seed: int) -> None:
        self.episode = BatchEpisode(self.arena, task, 1)
        self.seed = seed
        with self.command_lock:
            self.command = None
        self.clock_ns += self.step_ns
        self.publish_state()
        self.publish_arena()

    def now_stamp(self):  # noqa: ANN201 (builtin_interfaces/Time)
        return time_message(self.clock_ns)

    def publish_scans(self) -> int:
        """The scans of the current pose, stamped now; returns the stamp, ns."""
        observation = self.episode.observe()
        rover = self.episode.rover
        stamp = self.now_stamp()
        duration = self.arena.step_duration
        self.ir_pub.publish(scan_message(
            stamp, self.base_frame, observation.ir_range[0], observation.ir[0],
            rover.radius, rover.radius + rover.ir.range, duration))
        self.light_pub.publish(scan_message(
            stamp, self.base_frame, observation.light_range[0], observation.light[0],
            0.0, rover.light.range, duration))
        return self.clock_ns

    def advance(self, left: float, right: float) -> None:
        lights_before = self.episode.lights_on.copy()
        self.episode.advance(np.array([[left, right]]))
        self.clock_ns += self.step_ns
        self.publish_state()
        if not np.array_equal(lights_before, self.episode.lights_on):
            self.publish_arena()

    def publish_state(self) -> None:
        episode = self.episode
        stamp = self.now_stamp()
        self.clock_pub.publish(Clock(clock=stamp))
        left, right = episode.wheel_speeds[0]
        linear = (left + right) / 2.0
        angular = (right - left) / episode.rover.wheelbase
        self.odom_pub.publish(odometry_message(stamp, self.odom_frame, self.base_frame,
                                               episode.pose[0], linear, angular))
        self.state_pub.publish(self.state_message())

    def state_message(self) -> EpisodeState:
        episode = self.episode
        results = episode.results()
        state = EpisodeState()
        state.header.stamp = self.now_stamp()
        state.header.frame_id = self.odom_frame
        state.task = episode.task.name
        state.seed = self.seed
        state.step = int(episode.step)
        state.max_steps = int(self.arena.max_steps)
        state.step_duration = float(self.arena.step_duration)
        state.x, state.y, state.theta = (float(v) for v in episode.pose[0])
        state.left_wheel_speed, state.right_wheel_speed = (float(v)
                                                           for v in episode.wheel_speeds[0])
        state.lights_on = [bool(v) for v in episode.lights_on[0]]
        state.lights_reached = int(episode.lights_reached[0])
        state.crashed = bool(episode.crashed[0])
        state.done = bool(episode.done[0])
        state.result = EpisodeResult(
            f1_obstacle_avoidance=float(results.f1[0]), f2_light_reaching=float(results.f2[0]),
            target_time=float(results.target_time[0]),
            lights_reached=int(results.lights_reached[0]),
            steps_survived=int(results.steps_survived[0]), crashed=bool(results.crashed[0]))
        return state

    def publish_arena(self) -> None:
        stamp = self.now_stamp()
        walls = Marker(type=Marker.LINE_LIST, ns="walls", id=0, action=Marker.ADD)
        walls.header.stamp, walls.header.frame_id = stamp, self.odom_frame
        walls.pose.orientation.w = 1.0
        walls.scale.x = 0.005
        walls.color = ColorRGBA(r=0.1, g=0.1, b=0.1, a=1.0)
        for x1, y1, x2, y2 in self.arena.walls:
            walls.points += [Point(x=float(x1), y=float(y1)), Point(x=float(x2), y=float(y2))]
        markers = [walls]
        lit = self.episode.lights_on[0]
        diameter = 2.0 * self.episode.rover.radius
        for index, (x, y) in enumerate(self.episode.lights):
            light = Marker(type=Marker.CYLINDER, ns="lights", id=index, action=Marker.ADD)
            light.header.stamp, light.header.frame_id = stamp, self.odom_frame
            light.pose.position = Point(x=float(x), y=float(y), z=0.0)
            light.pose.orientation.w = 1.0
            light.scale.x = light.scale.y = diameter
            light.scale.z = 0.002
            light.color = (ColorRGBA(r=1.0, g=0.85, b=0.0, a=1.0) if lit[index]
                           else ColorRGBA(r=0.5, g=0.5, b=0.5, a=0.6))
            markers.append(light)
        self.arena_pub.publish(MarkerArray(markers=markers))

    # --- callbacks -------------------------------------------------------------------------

    def on_cmd_vel(self, msg: TwistStamped) -> None:
        left, right = command_wheels(msg, self.episode.rover.wheelbase)
        if not (math.isfinite(left) and math.isfinite(right)):
            self.get_logger().warn("ignored a cmd_vel with a non-finite velocity",
                                   throttle_duration_sec=5.0)
            return
        with self.command_lock:
            self.command = (time_nanoseconds(msg.header.stamp), left, right)
            self.command_lock.notify_all()

    def on_reset(self, request: ResetEpisode.Request,
                 response: ResetEpisode.Response) -> ResetEpisode.Response:
        try:
            self.reset(request.task, int(request.seed))
        except UnknownTaskError as error:
            response.success, response.message = False, str(error)
        else:
            response.success = True
            response.message = f"episode of task {request.task!r} reset"
        response.state = self.state_message()
        return response

    def on_step(self, request: StepSimulation.Request,
                response: StepSimulation.Response) -> StepSimulation.Response:
        response.steps_done = 0
        if self.mode != "lockstep":
            response.success = False
            response.message = "the node is free-running (mode:=free): it steps by itself"
        elif request.steps < 1:
            response.success, response.message = False, "steps must be >= 1"
        elif self.episode.done[0]:
            response.success = False
            response.message = "the episode has ended: call reset_episode first"
        else:
            timeout = request.timeout if request.timeout > 0.0 else self.step_timeout
            response.success, response.message = True, ""
            while response.steps_done < request.steps and not self.episode.done[0]:
                stamp = self.publish_scans()
                command = self.wait_for_command(stamp, timeout)
                if command is None:
                    response.success = False
                    response.message = (
                        f"no cmd_vel stamped {stamp / 1e9:.3f} s arrived within {timeout} s "
                        f"(is a controller subscribed to ir_scan and light_scan?)")
                    break
                self.advance(*command)
                response.steps_done += 1
            if response.success:
                response.message = f"{response.steps_done} step(s) done"
        response.state = self.state_message()
        return response

    def wait_for_command(self, stamp: int, timeout: float) -> tuple[float, float] | None:
        with self.command_lock:
            arrived = self.command_lock.wait_for(
                lambda: self.command is not None and self.command[0] == stamp, timeout)
            return self.command[1:] if arrived else None

    def on_free_step(self) -> None:
        if self.episode.done[0]:
            return
        with self.command_lock:
            left, right = (0.0, 0.0) if self.command is None else self.command[1:]
        self.advance(left, right)
        if not self.episode.done[0]:
            self.publish_scans()

    def on_evaluate(self, request: EvaluateBatch.Request,
                    response: EvaluateBatch.Response) -> EvaluateBatch.Response:
        response.trajectory_steps = 0
        try:
            genomes = self.batch_genomes(request)
            task = self.arena.task(request.task)
            results = evaluate_genomes(self.arena, task, genomes,
                                       record_trajectories=request.return_trajectories)
        except (GenomeError, UnknownTaskError, ValueError) as error:
            response.success, response.message = False, str(error)
            return response
        response.success = True
        response.message = f"evaluated {len(results)} genome(s) on {request.task}"
        response.f1_obstacle_avoidance = results.f1
        response.f2_light_reaching = results.f2
        response.target_time = results.target_time
        response.lights_reached = results.lights_reached.astype(np.uint32)
        response.steps_survived = results.steps_survived.astype(np.uint32)
        response.crashed = [bool(c) for c in results.crashed]
        if results.trajectories is not None:
            response.trajectory_steps = int(results.trajectories.shape[1])
            response.trajectories = results.trajectories.reshape(-1)
        return response

    def batch_genomes(self, request: EvaluateBatch.Request) -> np.ndarray:
        length = int(request.genome_length)
        if length != GENOME_LENGTH:
            raise GenomeError(f"genome_length must be {GENOME_LENGTH} (the paper's network), "
                              f"got {length}")
        flat = np.asarray(request.genomes, dtype=np.float64)
        if flat.size == 0:
            raise GenomeError("empty batch: no genomes given")
        if flat.size % length:
            raise GenomeError(f"{flat.size} genes is not a whole number of genomes of {length}")
        n = flat.size // length
        if n > self.max_batch:
            raise GenomeError(f"batch of {n} genomes exceeds max_batch={self.max_batch}; "
                              f"split it")
        return validate_genomes(flat.reshape(n, length))


def main(args: list[str] | None = None) -> None:
    """Entry point of `ros2 run fb_sim sim`."""
    rclpy.init(args=args)
    node = None
    try:
        node = SimNode()
        executor = MultiThreadedExecutor(num_threads=3)
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
