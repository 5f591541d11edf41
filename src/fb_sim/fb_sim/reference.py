"""A scalar reference simulation of one rover, in plain Python, written to be read.

It follows the rules (fb_sim.rules, the package README) step by step with loops, the math
module's exact operations (sqrt) and fb_common.detmath's elementary functions (sin, cos, tanh,
atan2: IEEE arithmetic only, the same bits on every CPU), sharing no code with the compiled rules
(fb_sim.rules) or the network (fb_controller.network), only the constants they are defined by
(the genome layout, the units) and those elementary functions (tested on their own),
so that the two can check each other: the engine matches it bit for bit on every pose, F1, F2
and time (the tests).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from fb_common import detmath
from fb_common.drive import NETWORK_OUTPUT_UNIT
from fb_common.units import CM
from fb_controller.genome import (
    GENOME_LENGTH,
    HIDDEN_COUNT,
    INPUT_COUNT,
    INPUT_HIDDEN_GENES,
    OUTPUT_COUNT,
    SLOPE_GENE,
)
from fb_controller.rover import RoverSpec, load_rover
from fb_sim.arena import Arena, Task

ScalarController = Callable[[list[float]], tuple[float, float]]
"""16 inputs (8 IR, 8 light activations) -> (left, right) network outputs in (-0.5, 0.5)."""

Pose = tuple[float, float, float]


@dataclass
class ReferenceResult:
    """One episode's outcome (fb_sim.engine.EpisodeResults gives the meaning)."""

    f1: float
    f2: float
    target_time: float
    lights_reached: int
    steps_survived: int
    crashed: bool
    trajectory: list[Pose] = field(default_factory=list)
    """Poses after each step, the start first: max_steps + 1 entries (the end pose repeated)."""


def reference_network(genome: Sequence[float]) -> ScalarController:
    """The paper's 16-3-2 network from 55 genes (the layout of fb_controller.genome), as loops."""
    genes = [float(g) for g in genome]
    if len(genes) != GENOME_LENGTH:
        raise ValueError(f"a genome has {GENOME_LENGTH} genes, got {len(genes)}")
    slope = genes[SLOPE_GENE]

    def controller(inputs: list[float]) -> tuple[float, float]:
        hidden = []
        for j in range(HIDDEN_COUNT):
            total = inputs[0] * genes[0 * HIDDEN_COUNT + j]
            for i in range(1, INPUT_COUNT):
                total = total + inputs[i] * genes[i * HIDDEN_COUNT + j]
            hidden.append(total)
        outputs = []
        for k in range(OUTPUT_COUNT):
            total = hidden[0] * genes[INPUT_HIDDEN_GENES + 0 * OUTPUT_COUNT + k]
            for j in range(1, HIDDEN_COUNT):
                total = total + hidden[j] * genes[INPUT_HIDDEN_GENES + j * OUTPUT_COUNT + k]
            # sigmoid(slope * total) - 0.5, written as tanh to avoid overflow
            outputs.append(0.5 * detmath.tanh(0.5 * (slope * total)))
        return outputs[0], outputs[1]

    return controller


def _length(dx: float, dy: float) -> float:
    return math.sqrt(dx * dx + dy * dy)


def _ray_hit(x: float, y: float, angle: float, wall: Sequence[float]) -> float:
    """Distance from (x, y) along `angle` to the wall segment, or inf."""
    dx, dy = detmath.cos(angle), detmath.sin(angle)
    x1, y1, x2, y2 = wall
    ex, ey = x2 - x1, y2 - y1
    denom = dx * ey - dy * ex
    if denom == 0.0:
        return math.inf
    wx, wy = x1 - x, y1 - y
    t = (wx * ey - wy * ex) / denom
    u = (wx * dy - wy * dx) / denom
    if t >= 0.0 and 0.0 <= u <= 1.0:
        return t
    return math.inf


def _blocks(ax: float, ay: float, bx: float, by: float, wall: Sequence[float]) -> bool:
    """Whether the wall segment meets the segment a -> b (touching counts)."""
    dx, dy = bx - ax, by - ay
    x1, y1, x2, y2 = wall
    ex, ey = x2 - x1, y2 - y1
    denom = dx * ey - dy * ex
    if denom == 0.0:
        return False
    wx, wy = x1 - ax, y1 - ay
    t = (wx * ey - wy * ex) / denom
    u = (wx * dy - wy * dx) / denom
    return 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0


def _distance_to_wall(x: float, y: float, wall: Sequence[float]) -> float:
    x1, y1, x2, y2 = wall
    ex, ey = x2 - x1, y2 - y1
    s = ((x - x1) * ex + (y - y1) * ey) / (ex * ex + ey * ey)
    s = min(max(s, 0.0), 1.0)
    return _length(x - (x1 + s * ex), y - (y1 + s * ey))


def _float32(value: float) -> float:
    """The nearest float32 (sensor activations travel as LaserScan's float32 intensities)."""
    rounded: float = struct.unpack("f", struct.pack("f", value))[0]
    return rounded


def reference_sense(
    pose: Pose,
    walls: list[list[float]],
    lights: list[list[float]],
    lit: list[bool],
    rover: RoverSpec,
) -> list[float]:
    """The 16 network inputs at `pose`: 8 IR activations, then 8 light activations."""
    x, y, theta = pose
    radius = rover.radius
    inputs = []
    for k in range(rover.ir.count):
        angle = theta + k * (2.0 * math.pi / rover.ir.count)
        nearest = min(_ray_hit(x, y, angle, wall) for wall in walls)
        gap = nearest - radius
        if gap <= rover.ir.range:
            inputs.append(_float32(min(max(1.0 - gap / rover.ir.range, 0.0), 1.0)))
        else:
            inputs.append(0.0)

    best = -1
    best_distance = math.inf
    for i, (lx, ly) in enumerate(lights):
        if not lit[i]:
            continue
        distance = _length(lx - x, ly - y)
        if distance > rover.light.range or distance >= best_distance:
            continue
        if any(_blocks(x, y, lx, ly, wall) for wall in walls):
            continue
        best, best_distance = i, distance
    for k in range(rover.light.count):
        value = 0.0
        if best >= 0:
            lx, ly = lights[best]
            bearing = detmath.atan2(ly - y, lx - x) - theta
            centre = k * (2.0 * math.pi / rover.light.count)
            offset = (bearing - centre + math.pi) % (2.0 * math.pi) - math.pi
            if abs(offset) <= rover.light.fov / 2.0:
                value = _float32(1.0 - best_distance / rover.light.range)
        inputs.append(value)
    return inputs


def reference_move(
    pose: Pose, left: float, right: float, wheelbase: float, duration: float
) -> Pose:
    """Exact differential-drive motion with constant wheel speeds (m/s) for `duration` s."""
    x, y, theta = pose
    v = (left + right) / 2.0
    omega = (right - left) / wheelbase
    phi = omega * duration  # the turn during the step
    half = phi / 2.0
    # the chord of the arc: length 2 R sin(phi/2) = v T sin(phi/2) / (phi/2), at theta + phi/2
    shrink = 1.0 if half == 0.0 else detmath.sin(half) / half
    chord = v * duration * shrink
    return (
        x + chord * detmath.cos(theta + half),
        y + chord * detmath.sin(theta + half),
        theta + phi,
    )


def reference_episode(
    arena: Arena, task: Task | str, controller: ScalarController, rover: RoverSpec | None = None
) -> ReferenceResult:
    """Run one episode of `task` with a scalar controller (network outputs, cm/s)."""
    rover = load_rover() if rover is None else rover
    task = arena.task(task) if isinstance(task, str) else task
    walls = [[float(v) for v in wall] for wall in arena.walls]
    lights = [[float(v) for v in light] for light in task.lights]
    source = task.is_source
    lit = [True] * len(lights) if source else [i == 0 for i in range(len(lights))]
    current = 0  # the lit trail light (target tasks)
    vmax = rover.max_wheel_speed
    pose: Pose = tuple(float(v) for v in arena.start)  # type: ignore[assignment]
    trajectory = [pose]
    f1_total = f2_total = 0.0
    reached_count = 0
    steps = 0
    crashed = False
    finish_step = 0

    while steps < arena.max_steps:
        inputs = reference_sense(pose, walls, lights, lit, rover)
        out_left, out_right = controller(inputs)
        # network output in cm/s -> m/s, then the wheel limit
        left = min(max(out_left * NETWORK_OUTPUT_UNIT, -vmax), vmax)
        right = min(max(out_right * NETWORK_OUTPUT_UNIT, -vmax), vmax)
        speed = abs(left + right) / (2.0 * vmax)
        turning = abs(left - right) / (2.0 * vmax)
        f1 = speed * (1.0 - math.sqrt(turning)) * (1.0 - max(inputs[: rover.ir.count]))

        pose = reference_move(pose, left, right, rover.wheelbase, arena.step_duration)
        steps += 1
        trajectory.append(pose)
        if any(_distance_to_wall(pose[0], pose[1], wall) <= rover.radius for wall in walls):
            crashed = True
            break

        reached_now = False
        for i, (lx, ly) in enumerate(lights):
            if lit[i] and _length(lx - pose[0], ly - pose[1]) <= rover.radius:
                lit[i] = False
                reached_now = True
                reached_count += 1
        finished = False
        if reached_now:
            if source:
                finished = not any(lit)
            else:
                current += 1
                if current < len(lights):
                    lit[current] = True
                else:
                    finished = True
        if reached_now:
            f2 = arena.light_reward
        else:
            distances = [
                _length(lx - pose[0], ly - pose[1])
                for (lx, ly), on in zip(lights, lit, strict=True)
                if on
            ]
            d_cm = min(distances) / CM if distances else 0.0
            f2 = 1.0 / (1.0 + d_cm)
        f1_total += f1
        f2_total += f2
        if finished:
            finish_step = steps
            break

    while len(trajectory) < arena.max_steps + 1:
        trajectory.append(pose)
    target_time = 1.0
    if not source and finish_step > 0:
        target_time = finish_step / arena.max_steps
    return ReferenceResult(
        f1=f1_total / arena.max_steps,
        f2=f2_total / arena.max_steps,
        target_time=target_time,
        lights_reached=reached_count,
        steps_survived=steps - (1 if crashed else 0),
        crashed=crashed,
        trajectory=trajectory,
    )


def reference_evaluate_genome(
    arena: Arena, task: Task | str, genome: Sequence[float], rover: RoverSpec | None = None
) -> ReferenceResult:
    """One episode of the paper's network from `genome` (55 genes) on `task`."""
    return reference_episode(arena, task, reference_network(genome), rover)
