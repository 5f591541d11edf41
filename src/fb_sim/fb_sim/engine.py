"""The engine: N rovers on one task, by the rules of fb_sim.rules (compiled, one rover at a
time), in two schedules.

- `evaluate_genomes`: one episode per genome with the paper's network, run to its end in
  compiled code, in parallel (fb_sim.fast). This is the one evaluation function: evolution, the
  studies, the simulator node's evaluate_batch and the acceptance checks all run it. With
  `cut="finish"` it stops target episodes that provably cannot finish (fb_sim.finish_cut):
  for the batches evolution reads only the target time from.
- `BatchEpisode`: N episodes stepped from Python, one call per step (`observe`, then `advance`
  with wheel speeds from any policy): the simulator node's lockstep and free modes, the wall
  follower, `run_episodes`. Each call runs the same compiled rule functions over its rows, so
  an episode stepped here equals the same genome's episode in evaluate_genomes bit for bit.

The rules themselves (what one step does) are described once, in fb_sim.rules (and the
package README); fb_sim.reference is the independent oracle both schedules are tested against.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

from fb_common.drive import network_output_to_wheel_speed
from fb_controller.genome import GENOME_LENGTH, INPUT_COUNT, validate_genomes
from fb_controller.rover import RoverSpec
from fb_sim import fast
from fb_sim.arena import Arena, Task
from fb_sim.finish_cut import validate_cut
from fb_sim.rules.ir import ir_ranges, sense_ir
from fb_sim.rules.light import sense_light
from fb_sim.rules.step import Rovers, heading, move_rover, new_scratch, settle_rover
from fb_sim.rules.world import World, default_rover, world_for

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


@dataclass(frozen=True)
class Observation:
    """Sensor readings of N rovers. ir, light: activations (N, K), (N, C) in [0, 1] (float32
    values); ir_range, light_range: m from the rover centre, inf where nothing is sensed."""

    ir: np.ndarray
    light: np.ndarray
    ir_range: np.ndarray
    light_range: np.ndarray

    @property
    def inputs(self) -> np.ndarray:
        """Network inputs (N, K + C): the IR activations, then the light activations."""
        return np.concatenate([self.ir, self.light], axis=1)


# --------------------------------------------------------------------------- stepping


@njit(cache=True, nogil=True, error_model="numpy")
def _sense_rows(  # pragma: no cover - compiled
    w: World,
    rows: np.ndarray,
    pose: np.ndarray,
    lights_on: np.ndarray,
    ir: np.ndarray,
    light: np.ndarray,
    ir_range: np.ndarray,
    light_range: np.ndarray,
) -> None:
    """The readings of rovers `rows` (M,) into ir, ir_range (M, K) and light, light_range (M, C)."""
    scratch = new_scratch(w)
    for j in range(rows.shape[0]):
        i = rows[j]
        x = pose[i, 0]
        y = pose[i, 1]
        th = pose[i, 2]
        c, s = heading(th)
        sense_ir(w, x, y, th, c, s, False, ir[j], scratch.t_lo, scratch.t_hi, scratch.state)
        ir_ranges(w, x, y, th, ir_range[j])
        sense_light(
            w,
            x,
            y,
            th,
            c,
            s,
            lights_on[i],
            False,
            light[j],
            light_range[j],
            scratch.order,
            scratch.cand,
        )


@njit(cache=True, nogil=True, error_model="numpy")
def _advance_rows(  # pragma: no cover - compiled
    w: World,
    rows: np.ndarray,
    speeds: np.ndarray,
    ir_max: np.ndarray,
    r: Rovers,
) -> None:
    """One step of rovers `rows` (M,) with wheel speeds (M, 2) m/s and ir_max (M,)."""
    for j in range(rows.shape[0]):
        _, _, f1 = move_rover(w, r, rows[j], speeds[j, 0], speeds[j, 1], ir_max[j])
        settle_rover(w, r, rows[j], f1)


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
        self.rover = default_rover() if rover is None else rover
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
        self._world = world_for(arena, task, self.rover)
        self._observation: Observation | None = None

    @property
    def all_done(self) -> bool:
        return bool(self.done.all())

    def active(self) -> np.ndarray:
        """Indices of the episodes still running, (M,) int."""
        return np.flatnonzero(~self.done)

    def sense(self, rows: np.ndarray) -> Observation:
        """Sensor readings of the episodes `rows` (M,) at their current poses, (M, K) and (M, C)."""
        rows = np.ascontiguousarray(rows, dtype=np.intp).reshape(-1)
        m = rows.shape[0]
        k, c = self.rover.ir.count, self.rover.light.count
        ir, ir_range = np.empty((m, k)), np.empty((m, k))
        light, light_range = np.empty((m, c)), np.empty((m, c))
        _sense_rows(self._world, rows, self.pose, self.lights_on, ir, light, ir_range, light_range)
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
        rows = np.ascontiguousarray(rows, dtype=np.intp).reshape(-1)
        speeds = np.ascontiguousarray(wheel_speeds, dtype=np.float64).reshape(-1, 2)
        ir_max = np.ascontiguousarray(ir_max, dtype=np.float64).reshape(-1)
        state = Rovers(
            self.pose,
            self.lights_on,
            self.next_light,
            self.steps,
            self.done,
            self.crashed,
            self.finished,
            self.lights_reached,
            self.f1_sum,
            self.f2_sum,
            self.finish_step,
            self.wheel_speeds,
        )
        _advance_rows(self._world, rows, speeds, ir_max, state)
        self.step += 1
        self._observation = None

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


# --------------------------------------------------------------------------- evaluation


def _evaluate(
    arena: Arena,
    task: Task | str,
    genomes: np.ndarray,
    record_trajectories: bool,
    rover: RoverSpec | None,
    exact_only: bool,
    cut: str | None = None,
) -> tuple[EpisodeResults, np.ndarray]:
    """evaluate_genomes' work, plus the steps each episode computed (N,) int (an episode at rest
    repeats its last step without computing it). exact_only: no IR or cone shortcut, every beam
    and cone the oracle's way (for tests)."""
    results, counts = _evaluate_counts(
        arena, task, genomes, record_trajectories, rover, exact_only, cut
    )
    return results, counts[:, 0].copy()


def _evaluate_counts(
    arena: Arena,
    task: Task | str,
    genomes: np.ndarray,
    record_trajectories: bool,
    rover: RoverSpec | None,
    exact_only: bool,
    cut: str | None,
) -> tuple[EpisodeResults, np.ndarray]:
    """evaluate_genomes' work, plus per episode (N, 2) int: the steps it computed, and the step
    after which the cut ended it (0: not cut)."""
    validate_cut(cut)
    array = np.ascontiguousarray(validate_genomes(genomes, GENOME_LENGTH))
    if isinstance(task, str):
        task = arena.task(task)
    rover = default_rover() if rover is None else rover
    if rover.input_count != INPUT_COUNT:
        raise ValueError(
            f"the paper's network needs {INPUT_COUNT} inputs, the rover has {rover.input_count}"
        )
    out_f, out_i, traj = fast.run_batch(
        world_for(arena, task, rover), array, record_trajectories, exact_only, cut
    )
    results = EpisodeResults(
        f1=out_f[:, 0].copy(),
        f2=out_f[:, 1].copy(),
        target_time=out_f[:, 2].copy(),
        lights_reached=out_i[:, 0].astype(np.intp),
        steps_survived=out_i[:, 1].astype(np.intp),
        crashed=out_i[:, 2].astype(bool),
        trajectories=traj,
    )
    return results, out_i[:, 3:5].copy()


def evaluate_genomes(
    arena: Arena,
    task: Task | str,
    genomes: np.ndarray,
    record_trajectories: bool = False,
    rover: RoverSpec | None = None,
    *,
    cut: str | None = None,
) -> EpisodeResults:
    """One episode per genome (N, 55) (or one genome (55,)) on a task with the paper's network.

    cut (fb_sim.finish_cut): None (the default) runs every episode to its end. "finish" ends a
    target episode as soon as its rover provably cannot light the trail's last light within
    max_steps: target_time is the same, but f1, f2, lights_reached and steps_survived of those
    episodes are cut short, so only a caller that reads target_time alone may ask for it.
    "next-light" ends it once the lit light cannot be reached in time: target_time and
    lights_reached are the same. Nothing is cut on a source task. Trajectories of a cut
    episode repeat its last pose.

    Raises GenomeError for malformed genomes, UnknownTaskError for an unknown task name,
    ValueError for a rover without 16 inputs or an unknown cut."""
    return _evaluate(arena, task, genomes, record_trajectories, rover, exact_only=False, cut=cut)[0]


def surviving_genomes(arena: Arena, task: Task | str, genomes: np.ndarray) -> np.ndarray:
    """The genomes (N, 55) whose episode on `task` lasts all max_steps steps, in their order,
    (K, 55): long-lived rovers for benchmarks and tests."""
    results = evaluate_genomes(arena, task, genomes)
    surviving: np.ndarray = genomes[results.steps_survived == arena.max_steps]
    return surviving


__all__ = [
    "BatchEpisode",
    "EpisodeOverError",
    "EpisodeResults",
    "Observation",
    "Policy",
    "evaluate_genomes",
    "run_episodes",
    "surviving_genomes",
]
