"""The batched engine: N rovers on one task, stepped together with numpy.

One step of a running episode (the rules, decided in the README):
  1. sense at the current pose (fb_sim.sensors) -> the policy -> wheel speeds, clamped to
     +-max_wheel_speed;
  2. f1 = V (1 - sqrt(dv)) (1 - I) from this step's wheel speeds and IR readings;
  3. move: exact arc integration over step_duration (straight when the wheels are equal);
  4. collision: the body touching a wall (centre-to-wall distance <= radius) at the new pose ends
     the episode; that step scores nothing and is not survived; the pose stays the touching pose;
  5. lights: every lit light within the body radius of the centre goes off (target: the next
     trail light comes on); f2 = H if a light was reached, else 1 / (1 + d), d in cm to the
     closest lit light (0 if none is lit);
  6. the episode ends on the last trail light, on the last source light, or at max_steps.
Ended episodes stop changing. F1 = sum f1 / max_steps and F2 = sum f2 / max_steps.

The per-step work lives in small array functions (`integrate_arc`, `touching_walls`, ...) so that
a compiled engine can replace them one by one and be checked against this one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fb_controller.drive import clamp_wheel_speeds, network_output_to_wheel_speed
from fb_controller.genome import GENOME_LENGTH, validate_genomes
from fb_controller.network import BatchedNetwork
from fb_controller.rover import RoverSpec, load_rover
from fb_controller.units import CM
from fb_sim.arena import Arena, Task
from fb_sim.geometry import norm, point_segment_distances
from fb_sim.sensors import Observation, sense_ir, sense_light

Policy = Callable[[np.ndarray], np.ndarray]
"""Network inputs (N, 16) -> network outputs (N, 2) in (-0.5, 0.5), read as wheel speeds in cm/s."""


class EpisodeOverError(RuntimeError):
    """advance() was called when every episode of the batch had already ended."""


@dataclass(frozen=True)
class EpisodeResults:
    """Outcome of N episodes.

    f1, f2: (N,) the paper's F1 and F2; target_time: (N,) steps to light the last trail light /
    max_steps, 1 if never (always 1 on a source task); lights_reached, steps_survived: (N,) int;
    crashed: (N,) bool; trajectories: (N, max_steps + 1, 3) poses [x, y, theta] after each step
    (pose 0 is the start, poses after the end repeat the last), or None.
    """

    f1: np.ndarray
    f2: np.ndarray
    target_time: np.ndarray
    lights_reached: np.ndarray
    steps_survived: np.ndarray
    crashed: np.ndarray
    trajectories: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.f1.shape[0])


def integrate_arc(
    poses: np.ndarray, left: np.ndarray, right: np.ndarray, wheelbase: float, duration: float
) -> np.ndarray:
    """Poses after driving the wheels for `duration` s: poses (N, 3), left, right (N,) m/s
    -> (N, 3). Exact for constant wheel speeds; theta is not wrapped.

    The centre moves along a circular arc of turn phi = omega * duration; its chord has length
    v * duration * sin(phi/2) / (phi/2) at heading theta + phi/2 (a straight line when phi = 0),
    which stays accurate for tiny phi, unlike R (sin(theta + phi) - sin(theta)).
    """
    linear = (left + right) / 2.0
    angular = (right - left) / wheelbase
    turn = angular * duration
    half = turn / 2.0
    straight = half == 0.0
    sinc = np.where(straight, 1.0, np.sin(half) / np.where(straight, 1.0, half))
    chord = linear * duration * sinc
    direction = poses[:, 2] + half
    out = np.empty_like(poses)
    out[:, 0] = poses[:, 0] + chord * np.cos(direction)
    out[:, 1] = poses[:, 1] + chord * np.sin(direction)
    out[:, 2] = poses[:, 2] + turn
    return out


def touching_walls(points: np.ndarray, walls: np.ndarray, radius: float) -> np.ndarray:
    """Whether a body of `radius` at each point touches a wall: points (N, 2) -> bool (N,)."""
    return (point_segment_distances(points, walls) <= radius).any(axis=1)


def f1_obstacle_avoidance(
    left: np.ndarray, right: np.ndarray, ir_max: np.ndarray, max_speed: float
) -> np.ndarray:
    """The paper's per-step f1 = V (1 - sqrt(dv)) (1 - I): wheel speeds (N,) m/s, ir_max (N,)."""
    speed = np.abs(left + right) / (2.0 * max_speed)
    turning = np.abs(left - right) / (2.0 * max_speed)
    return speed * (1.0 - np.sqrt(turning)) * (1.0 - ir_max)


def closest_lit_distance(
    points: np.ndarray, lights: np.ndarray, lights_on: np.ndarray
) -> np.ndarray:
    """Distance (m) from each point to its closest lit light, 0 where none is lit:
    points (N, 2), lights (L, 2), lights_on bool (N, L) -> (N,)."""
    distance = norm(
        lights[np.newaxis, :, 0] - points[:, 0:1], lights[np.newaxis, :, 1] - points[:, 1:2]
    )
    closest = np.where(lights_on, distance, np.inf).min(axis=1)
    return np.where(np.isfinite(closest), closest, 0.0)


class BatchEpisode:
    """N episodes of one task, stepped together; the state is public arrays.

    pose (N, 3) [x m, y m, theta rad]; lights_on bool (N, L) in the task's light order;
    next_light (N,) int: index of the lit trail light (target tasks; -1 once finished, and always
    -1 on a source task); steps (N,) int: steps taken by each episode (a crashing step included);
    step: steps taken by the batch; done, crashed, finished (N,) bool; lights_reached (N,) int;
    f1_sum, f2_sum (N,); finish_step (N,) int: the step that lit the last trail light, 0 if none;
    wheel_speeds (N, 2): the (left, right) m/s applied in the last step.
    """

    def __init__(self, arena: Arena, task: Task | str, n: int, rover: RoverSpec | None = None):
        if isinstance(task, str):
            task = arena.task(task)
        if n < 1:
            raise ValueError(f"a batch needs at least one episode, got n={n}")
        self.arena = arena
        self.task = task
        self.rover = load_rover() if rover is None else rover
        self.n = n
        self.walls = np.asarray(arena.walls, dtype=np.float64)
        self.lights = np.asarray(task.lights, dtype=np.float64)
        self.pose = np.tile(np.asarray(arena.start, dtype=np.float64), (n, 1))
        self.lights_on = np.tile(task.initial_lights_on(), (n, 1))
        self.next_light = np.full(n, -1 if task.is_source else 0, dtype=np.intp)
        self.step = 0
        self.steps = np.zeros(n, dtype=np.intp)
        self.done = np.zeros(n, dtype=bool)
        self.crashed = np.zeros(n, dtype=bool)
        self.finished = np.zeros(n, dtype=bool)
        self.lights_reached = np.zeros(n, dtype=np.intp)
        self.f1_sum = np.zeros(n)
        self.f2_sum = np.zeros(n)
        self.finish_step = np.zeros(n, dtype=np.intp)
        self.wheel_speeds = np.zeros((n, 2))
        self._observation: Observation | None = None

    @property
    def all_done(self) -> bool:
        return bool(self.done.all())

    def active(self) -> np.ndarray:
        """Indices of the episodes still running, (M,) int."""
        return np.flatnonzero(~self.done)

    def sense(self, rows: np.ndarray) -> Observation:
        """Sensor readings of the episodes `rows` (M,) at their current poses, (M, 8) each."""
        poses = self.pose[rows]
        ir, ir_range = sense_ir(poses, self.walls, self.rover)
        light, light_range = sense_light(
            poses, self.lights, self.lights_on[rows], self.walls, self.rover
        )
        return Observation(ir=ir, light=light, ir_range=ir_range, light_range=light_range)

    def observe(self) -> Observation:
        """Sensor readings of all N episodes at their current poses (what the policy sees)."""
        if self._observation is None:
            self._observation = self.sense(np.arange(self.n))
        return self._observation

    def advance(self, wheel_speeds: np.ndarray) -> None:
        """One step with wheel speeds (N, 2) (left, right) m/s, clamped to +-max_wheel_speed.

        Rows of ended episodes are ignored. Raises EpisodeOverError if all have ended."""
        speeds = np.asarray(wheel_speeds, dtype=np.float64)
        if speeds.shape != (self.n, 2):
            raise ValueError(f"wheel_speeds must have shape ({self.n}, 2), got {speeds.shape}")
        if not np.isfinite(speeds).all():
            raise ValueError("wheel_speeds must be finite")
        rows = self.active()
        if rows.size == 0:
            raise EpisodeOverError("every episode of this batch has ended; reset to go on")
        ir_max = self.observe().ir[rows].max(axis=1)
        self.advance_rows(rows, speeds[rows], ir_max)

    def advance_rows(self, rows: np.ndarray, wheel_speeds: np.ndarray, ir_max: np.ndarray) -> None:
        """One step of the running episodes `rows` (M,): wheel_speeds (M, 2) m/s (clamped here),
        ir_max (M,) the largest IR activation each sensed before this step."""
        rover = self.rover
        speeds = clamp_wheel_speeds(wheel_speeds, rover.max_wheel_speed)
        left, right = speeds[:, 0], speeds[:, 1]
        self.wheel_speeds[rows] = speeds
        f1 = f1_obstacle_avoidance(left, right, ir_max, rover.max_wheel_speed)

        poses = integrate_arc(
            self.pose[rows], left, right, rover.wheelbase, self.arena.step_duration
        )
        self.pose[rows] = poses
        self.steps[rows] += 1
        self.step += 1
        self._observation = None

        hit = touching_walls(poses[:, :2], self.walls, rover.radius)
        self.crashed[rows[hit]] = True
        self.done[rows[hit]] = True

        safe = ~hit
        ok = rows[safe]
        points = poses[safe, :2]
        lit = self.lights_on[ok]
        gap = norm(
            self.lights[np.newaxis, :, 0] - points[:, 0:1],
            self.lights[np.newaxis, :, 1] - points[:, 1:2],
        )
        reached = lit & (gap <= rover.radius)
        any_reached = reached.any(axis=1)
        lit &= ~reached
        self.lights_reached[ok] += reached.sum(axis=1)
        if self.task.is_source:
            finished = ~lit.any(axis=1)
        else:
            advanced = ok[any_reached]
            following = self.next_light[advanced] + 1
            more = following < self.task.light_count
            lit[np.flatnonzero(any_reached)[more], following[more]] = True
            self.next_light[advanced] = np.where(more, following, -1)
            finished = any_reached & (self.next_light[ok] == -1)
        self.lights_on[ok] = lit

        d_cm = closest_lit_distance(points, self.lights, lit) / CM
        f2 = np.where(any_reached, self.arena.light_reward, 1.0 / (1.0 + d_cm))
        self.f1_sum[ok] += f1[safe]
        self.f2_sum[ok] += f2

        done_now = ok[finished]
        self.finished[done_now] = True
        self.finish_step[done_now] = self.steps[done_now]
        self.done[done_now] = True
        self.done[rows[self.steps[rows] >= self.arena.max_steps]] = True

    def results(self, trajectories: np.ndarray | None = None) -> EpisodeResults:
        """The episodes' outcome so far (final once all are done)."""
        max_steps = self.arena.max_steps
        if self.task.is_source:
            target_time = np.ones(self.n)
        else:
            target_time = np.where(self.finished, self.finish_step / max_steps, 1.0)
        return EpisodeResults(
            f1=self.f1_sum / max_steps,
            f2=self.f2_sum / max_steps,
            target_time=target_time,
            lights_reached=self.lights_reached.copy(),
            steps_survived=self.steps - self.crashed,
            crashed=self.crashed.copy(),
            trajectories=trajectories,
        )


def run_episodes(
    arena: Arena,
    task: Task | str,
    policy: Policy,
    n: int,
    record_trajectories: bool = False,
    rover: RoverSpec | None = None,
) -> EpisodeResults:
    """Run N episodes of a task to their ends with a batched policy.

    policy: inputs (N, 16) (8 IR then 8 light activations) -> network outputs (N, 2) in
    (-0.5, 0.5) (left, right wheel speeds in cm/s); rows of ended episodes get zero inputs and
    their outputs are ignored.
    """
    episode = BatchEpisode(arena, task, n, rover)
    max_steps = arena.max_steps
    trajectories = None
    if record_trajectories:
        trajectories = np.empty((n, max_steps + 1, 3))
        trajectories[:, 0] = episode.pose
    inputs = np.zeros((n, episode.rover.input_count))
    while not episode.all_done:
        rows = episode.active()
        observation = episode.sense(rows)
        inputs[:] = 0.0
        inputs[rows] = observation.inputs
        outputs = np.asarray(policy(inputs), dtype=np.float64)
        if outputs.shape != (n, 2):
            raise ValueError(f"the policy must return shape ({n}, 2), got {outputs.shape}")
        speeds = network_output_to_wheel_speed(outputs[rows])
        episode.advance_rows(rows, speeds, observation.ir.max(axis=1))
        if trajectories is not None:
            trajectories[:, episode.step] = episode.pose
    if trajectories is not None and episode.step < max_steps:
        trajectories[:, episode.step + 1 :] = episode.pose[:, np.newaxis, :]
    return episode.results(trajectories)


def evaluate_genomes(
    arena: Arena,
    task: Task | str,
    genomes: np.ndarray,
    record_trajectories: bool = False,
    rover: RoverSpec | None = None,
) -> EpisodeResults:
    """One episode per genome (N, 55) on a task with the paper's network (fb_controller.network).

    Raises GenomeError for malformed genomes, UnknownTaskError for an unknown task name."""
    array = validate_genomes(genomes, GENOME_LENGTH)
    if isinstance(task, str):
        task = arena.task(task)
    rover = load_rover() if rover is None else rover
    if rover.input_count != 16:
        raise ValueError(f"the paper's network needs 16 inputs, the rover has {rover.input_count}")
    network = BatchedNetwork(array)
    return run_episodes(arena, task, network, array.shape[0], record_trajectories, rover)


def surviving_genomes(
    arena: Arena,
    task: Task | str,
    genomes: np.ndarray,
    evaluate: Callable[[Arena, Task | str, np.ndarray], EpisodeResults] | None = None,
) -> np.ndarray:
    """The genomes (N, 55) whose episode on `task` lasts all max_steps steps, in their order,
    (K, 55): long-lived rovers for benchmarks and tests. `evaluate` defaults to
    evaluate_genomes (fb_sim.fast.evaluate_genomes_fast gives the same)."""
    results = (evaluate_genomes if evaluate is None else evaluate)(arena, task, genomes)
    return genomes[results.steps_survived == arena.max_steps]


__all__ = [
    "BatchEpisode",
    "EpisodeOverError",
    "EpisodeResults",
    "Observation",
    "Policy",
    "closest_lit_distance",
    "evaluate_genomes",
    "f1_obstacle_avoidance",
    "integrate_arc",
    "run_episodes",
    "surviving_genomes",
    "touching_walls",
]
