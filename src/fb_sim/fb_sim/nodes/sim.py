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

Parameters: PARAMETERS below, then `task` (one of the arena's tasks). `step_timeout` and
`max_batch` may be set at run time (`ros2 param set`), the others are read-only (read at start).
A value that is not allowed exits 2, an arena file that cannot be read or is not valid exits 1,
each with one line on stderr (FB_DEBUG=1: the traceback).
"""

from __future__ import annotations

import math
import time

import numpy as np
import rclpy
from geometry_msgs.msg import Point, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from fb_common.config import ConfigError
from fb_common.conversions import (
    command_wheels,
    odometry_message,
    scan_message,
    time_message,
    time_nanoseconds,
)
from fb_common.drive import wheels_to_twist
from fb_common.nodes import parameters
from fb_common.nodes.parameters import InputFileError, NodeParameters, ParameterSpec
from fb_common.nodes.shutdown import ended_by_shutdown
from fb_controller.genome import GENOME_LENGTH, GenomeError, validate_genomes
from fb_controller.rover import load_rover
from fb_msgs.msg import EpisodeResult, EpisodeState
from fb_msgs.srv import EvaluateBatch, ResetEpisode, StepSimulation
from fb_sim.arena import Arena, UnknownTaskError, load_arena
from fb_sim.engine import BatchEpisode, evaluate_genomes
from fb_sim.fast import warm_up

RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
MODES = ("lockstep", "free")

PARAMETERS = (
    ParameterSpec(
        "arena_file",
        "",
        "the arena and its tasks (YAML, e.g. a family file of `families generate`); "
        "empty: fb_sim's config/arena.yaml",
    ),
    ParameterSpec(
        "mode",
        "lockstep",
        "lockstep: steps happen in step_simulation, each after the controller's "
        "cmd_vel for its scans; free: steps at `rate` with the latest cmd_vel",
        choices=MODES,
    ),
    ParameterSpec(
        "rate", 10.0, "steps per second in free mode", minimum=0.01, maximum=1000.0, unit="Hz"
    ),
    ParameterSpec(
        "step_timeout",
        5.0,
        "wall-clock time to wait for each step's cmd_vel in lockstep, when the "
        "step_simulation request gives none",
        minimum=0.001,
        maximum=3600.0,
        unit="s",
        dynamic=True,
    ),
    ParameterSpec(
        "max_batch",
        100_000,
        "most genomes in one evaluate_batch request",
        minimum=1,
        maximum=10_000_000,
        dynamic=True,
    ),
    ParameterSpec(
        "odom_frame",
        "odom",
        "frame id of odom, the arena markers and episode_state",
        check=parameters.non_empty,
        rule="not empty",
    ),
    ParameterSpec(
        "base_frame",
        "base_link",
        "frame id of the rover (odom's child, the scans)",
        check=parameters.non_empty,
        rule="not empty",
    ),
)


def task_parameter(arena: Arena) -> ParameterSpec:
    """`task`, whose choices are the loaded arena's tasks."""
    return ParameterSpec(
        "task",
        "source",
        "the task of the first episode (later ones: reset_episode)",
        choices=arena.task_names,
        rule=f"the tasks of {arena.source_file}",
    )


class CommandInbox:
    """cmd_vel, read straight from its subscription through a wait set.

    The lockstep loop waits for one message per step; going through an executor (a callback on
    another thread, then a condition variable) cost about 1.5 ms a step, half the loop's time.
    The subscription lives on a hidden helper node that no executor spins, so only this inbox
    takes its messages (the pattern of rclpy.wait_for_message, kept open).
    """

    def __init__(self, node: Node, wheelbase: float) -> None:
        self.wheelbase = wheelbase
        self.helper = rclpy.create_node(
            "_sim_cmd_vel", namespace=node.get_namespace(), context=node.context
        )
        self.subscription = self.helper.create_subscription(
            TwistStamped, "cmd_vel", lambda msg: None, RELIABLE
        )
        handle = node.context.handle
        assert handle is not None  # a running node's context is initialised
        self.wait_set = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, handle)
        self.latest: tuple[int, float, float] | None = None  # (stamp ns, left, right) m/s

    def take(self, timeout: float) -> bool:
        """Take one message if one arrives within `timeout` s (0: only if one is waiting)."""
        self.wait_set.clear_entities()
        self.wait_set.add_subscription(self.subscription.handle)
        self.wait_set.wait(max(0, int(timeout * 1e9)))
        if self.subscription.handle.pointer not in self.wait_set.get_ready_entities("subscription"):
            return False
        taken = self.subscription.handle.take_message(TwistStamped, False)
        if taken is None:
            return False
        msg = taken[0]
        left, right = command_wheels(msg, self.wheelbase)
        if math.isfinite(left) and math.isfinite(right):
            self.latest = (time_nanoseconds(msg.header.stamp), left, right)
        return True

    def wait_for(self, stamp: int, timeout: float) -> tuple[float, float] | None:
        """The wheel speeds of the command stamped `stamp`, or None after `timeout` s."""
        deadline = time.monotonic() + timeout
        while self.latest is None or self.latest[0] != stamp:
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                return None
            self.take(remaining)
        return self.latest[1], self.latest[2]

    def drain(self) -> tuple[float, float]:
        """The latest command's wheel speeds (free-running mode), zero before any."""
        while self.take(0.0):
            pass
        return (0.0, 0.0) if self.latest is None else (self.latest[1], self.latest[2])

    def destroy(self) -> None:
        self.helper.destroy_node()


class SimNode(Node):
    """One rover episode on topics (lockstep or free-running) plus batched evaluation."""

    def __init__(self) -> None:
        super().__init__("sim")
        try:
            self.params = NodeParameters(self)
            self.params.declare_all(PARAMETERS)
            try:
                self.arena = load_arena(self.params["arena_file"] or None)
            except ConfigError as error:
                raise InputFileError("parameter arena_file", error) from error
            self.params.declare(task_parameter(self.arena))
            parameters.refuse_undeclared(self)
        except BaseException:
            self.destroy_node()
            raise
        self.mode = self.params["mode"]
        seconds = warm_up()  # evaluate_batch's engine, fb_sim.engine.evaluate_genomes
        self.get_logger().info(f"engine ready ({seconds:.1f} s to compile or load)")
        self.odom_frame = self.params["odom_frame"]
        self.base_frame = self.params["base_frame"]
        self.step_ns = round(self.arena.step_duration * 1e9)
        self.clock_ns = 0  # advanced before every publication: never 0 on /clock

        self.episode: BatchEpisode  # set by self.reset below, before any callback runs
        self.seed = 0

        self.ir_pub = self.create_publisher(LaserScan, "ir_scan", RELIABLE)
        self.light_pub = self.create_publisher(LaserScan, "light_scan", RELIABLE)
        self.odom_pub = self.create_publisher(Odometry, "odom", RELIABLE)
        self.clock_pub = self.create_publisher(Clock, "/clock", RELIABLE)
        self.arena_pub = self.create_publisher(MarkerArray, "arena", LATCHED)
        self.state_pub = self.create_publisher(EpisodeState, "episode_state", RELIABLE)
        self.rover = load_rover()
        self.commands = CommandInbox(self, self.rover.wheelbase)
        self.create_service(ResetEpisode, "reset_episode", self.on_reset)
        self.create_service(StepSimulation, "step_simulation", self.on_step)
        self.create_service(EvaluateBatch, "evaluate_batch", self.on_evaluate)
        self.reset(self.params["task"], 0)
        if self.mode == "free":
            self.create_timer(1.0 / self.params["rate"], self.on_free_step)
            self.publish_scans()

    @property
    def step_timeout(self) -> float:
        """Seconds, settable at run time."""
        return self.params["step_timeout"]

    @property
    def max_batch(self) -> int:
        """Settable at run time."""
        return self.params["max_batch"]

    # --- episode ---------------------------------------------------------------------------

    def reset(self, task: str, seed: int) -> None:
        self.episode = BatchEpisode(self.arena, task, 1, self.rover)
        self.seed = seed
        self.commands.latest = None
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
        self.ir_pub.publish(
            scan_message(
                stamp,
                self.base_frame,
                observation.ir_range[0],
                observation.ir[0],
                rover.radius,
                rover.radius + rover.ir.range,
                duration,
            )
        )
        self.light_pub.publish(
            scan_message(
                stamp,
                self.base_frame,
                observation.light_range[0],
                observation.light[0],
                0.0,
                rover.light.range,
                duration,
            )
        )
        return self.clock_ns

    def advance(self, left: float, right: float, scans: bool = False) -> int | None:
        """One step with these wheel speeds. `scans` (lockstep, more steps to go): the next
        step's scans go out first, so the controller works on them while the step's state goes
        out; returns their stamp, ns (None: none published, the episode has ended)."""
        lights_before = self.episode.lights_on.copy()
        self.episode.advance(np.array([[left, right]]))
        self.clock_ns += self.step_ns
        stamp = self.publish_scans() if scans and not self.episode.done[0] else None
        self.publish_state()
        if not np.array_equal(lights_before, self.episode.lights_on):
            self.publish_arena()
        return stamp

    def publish_state(self) -> None:
        episode = self.episode
        stamp = self.now_stamp()
        self.clock_pub.publish(Clock(clock=stamp))
        left, right = episode.wheel_speeds[0]
        linear, angular = wheels_to_twist(left, right, episode.rover.wheelbase)
        self.odom_pub.publish(
            odometry_message(
                stamp, self.odom_frame, self.base_frame, episode.pose[0], linear, angular
            )
        )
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
        state.left_wheel_speed, state.right_wheel_speed = (
            float(v) for v in episode.wheel_speeds[0]
        )
        state.lights_on = [bool(v) for v in episode.lights_on[0]]
        state.lights_reached = int(episode.lights_reached[0])
        state.crashed = bool(episode.crashed[0])
        state.done = bool(episode.done[0])
        state.result = EpisodeResult(
            f1_obstacle_avoidance=float(results.f1[0]),
            f2_light_reaching=float(results.f2[0]),
            target_time=float(results.target_time[0]),
            lights_reached=int(results.lights_reached[0]),
            steps_survived=int(results.steps_survived[0]),
            crashed=bool(results.crashed[0]),
        )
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
            light.color = (
                ColorRGBA(r=1.0, g=0.85, b=0.0, a=1.0)
                if lit[index]
                else ColorRGBA(r=0.5, g=0.5, b=0.5, a=0.6)
            )
            markers.append(light)
        self.arena_pub.publish(MarkerArray(markers=markers))

    # --- callbacks -------------------------------------------------------------------------

    def on_reset(
        self, request: ResetEpisode.Request, response: ResetEpisode.Response
    ) -> ResetEpisode.Response:
        try:
            self.reset(request.task, int(request.seed))
        except UnknownTaskError as error:
            response.success, response.message = False, str(error)
        else:
            response.success = True
            response.message = f"episode of task {request.task!r} reset"
        response.state = self.state_message()
        return response

    def on_step(
        self, request: StepSimulation.Request, response: StepSimulation.Response
    ) -> StepSimulation.Response:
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
            stamp: int | None = self.publish_scans()
            while stamp is not None:
                command = self.commands.wait_for(stamp, timeout)
                if command is None:
                    response.success = False
                    response.message = (
                        f"no cmd_vel stamped {stamp / 1e9:.3f} s arrived within {timeout} s "
                        f"(is a controller subscribed to ir_scan and light_scan?)"
                    )
                    break
                response.steps_done += 1
                stamp = self.advance(*command, scans=response.steps_done < request.steps)
            if response.success:
                response.message = f"{response.steps_done} step(s) done"
        response.state = self.state_message()
        return response

    def on_free_step(self) -> None:
        if self.episode.done[0]:
            return
        self.advance(*self.commands.drain())
        if not self.episode.done[0]:
            self.publish_scans()

    def on_evaluate(
        self, request: EvaluateBatch.Request, response: EvaluateBatch.Response
    ) -> EvaluateBatch.Response:
        response.trajectory_steps = 0
        try:
            genomes = self.batch_genomes(request)
            task = self.arena.task(request.task)
            results = evaluate_genomes(
                self.arena,
                task,
                genomes,
                record_trajectories=request.return_trajectories,
                cut=request.cut or None,
            )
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
            raise GenomeError(
                f"genome_length must be {GENOME_LENGTH} (the paper's network), got {length}"
            )
        flat = np.asarray(request.genomes, dtype=np.float64)
        if flat.size == 0:
            raise GenomeError("empty batch: no genomes given")
        if flat.size % length:
            raise GenomeError(f"{flat.size} genes is not a whole number of genomes of {length}")
        n = flat.size // length
        if n > self.max_batch:
            raise GenomeError(f"batch of {n} genomes exceeds max_batch={self.max_batch}; split it")
        return validate_genomes(flat.reshape(n, length))


def main(args: list[str] | None = None) -> None:
    """Entry point of `ros2 run fb_sim sim`."""
    with parameters.exit_on_user_error("sim"):
        parameters.init(args)
        node = None
        try:
            node = SimNode()
            executor = SingleThreadedExecutor()
            executor.add_node(node)
            executor.spin()
        except BaseException as error:
            if not ended_by_shutdown(error):
                raise
        finally:
            if node is not None:
                node.commands.destroy()
                node.destroy_node()
            rclpy.try_shutdown()


if __name__ == "__main__":
    main()
