"""One step of one rover, composed from the rules, over the state of a set of rovers.

`Rovers` holds the state of N rovers as arrays (engine.BatchEpisode's, and the batched
evaluation's lanes); `start_rover` sets row i, and a step of it is `move_rover` then
`settle_rover` (two halves, so that the batched evaluation can interleave its lanes between),
after the schedule has sensed (rules.ir, rules.light) and asked its policy for wheel speeds.
The order within a step is the package README's ("The rules"): move_rover does the wheel limit,
f1 and the move; settle_rover the collision, lights, f2 and the episode's end.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from fb_common import detmath
from fb_sim.rules.collision import touches_wall
from fb_sim.rules.kinematics import arc_move, clamp_wheel_speed
from fb_sim.rules.scoring import f1_obstacle_avoidance, f2_light_reaching, reach_lights
from fb_sim.rules.world import World, cell_of


class Rovers(NamedTuple):
    """The state of N rovers on one task (engine.BatchEpisode's arrays, the same meaning).

    pose (N, 3) [x m, y m, theta rad]; lights_on (N, L) bool; next_light (N,) int (the lit
    trail light, -1 on a source task and once finished); steps (N,) int (a crashing step
    included); done, crashed, finished (N,) bool; lights_reached (N,) int; f1_sum, f2_sum (N,);
    finish_step (N,) int (the step that lit the last light, 0 if none); wheel_speeds (N, 2) m/s.
    """

    pose: np.ndarray
    lights_on: np.ndarray
    next_light: np.ndarray
    steps: np.ndarray
    done: np.ndarray
    crashed: np.ndarray
    finished: np.ndarray
    lights_reached: np.ndarray
    f1_sum: np.ndarray
    f2_sum: np.ndarray
    finish_step: np.ndarray
    wheel_speeds: np.ndarray


class Scratch(NamedTuple):
    """Work arrays of the sensors (one set per thread): t_lo, t_hi (K,), state (K,) int for
    rules.ir.sense_ir, order (L,) int, cand (L,) for rules.light.sense_light."""

    t_lo: np.ndarray
    t_hi: np.ndarray
    state: np.ndarray
    order: np.ndarray
    cand: np.ndarray


@njit(cache=True, nogil=True, error_model="numpy")
def new_rovers(w: World, n: int) -> Rovers:  # pragma: no cover - compiled
    """The state of n rovers, each at the start of an episode."""
    r = Rovers(
        np.empty((n, 3)),
        np.empty((n, w.lights.shape[0]), dtype=np.bool_),
        np.empty(n, dtype=np.int64),
        np.empty(n, dtype=np.int64),
        np.empty(n, dtype=np.bool_),
        np.empty(n, dtype=np.bool_),
        np.empty(n, dtype=np.bool_),
        np.empty(n, dtype=np.int64),
        np.empty(n),
        np.empty(n),
        np.empty(n, dtype=np.int64),
        np.empty((n, 2)),
    )
    for i in range(n):
        start_rover(w, r, i)
    return r


@njit(cache=True, nogil=True, error_model="numpy")
def new_scratch(w: World) -> Scratch:  # pragma: no cover - compiled
    """Work arrays for the sensors of `w`."""
    n_ir = w.ir_angles.shape[0]
    n_lights = w.lights.shape[0]
    return Scratch(
        np.empty(n_ir),
        np.empty(n_ir),
        np.empty(n_ir, dtype=np.int64),
        np.empty(n_lights, dtype=np.int64),
        np.empty(n_lights),
    )


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def start_rover(w: World, r: Rovers, i: int) -> None:  # pragma: no cover - compiled
    """Rover i at the start of an episode: the start pose, the task's first lights lit."""
    r.pose[i, 0] = w.x0
    r.pose[i, 1] = w.y0
    r.pose[i, 2] = w.theta0
    for light in range(r.lights_on.shape[1]):
        r.lights_on[i, light] = w.is_source or light == 0
    r.next_light[i] = -1 if w.is_source else 0
    r.steps[i] = 0
    r.done[i] = False
    r.crashed[i] = False
    r.finished[i] = False
    r.lights_reached[i] = 0
    r.f1_sum[i] = 0.0
    r.f2_sum[i] = 0.0
    r.finish_step[i] = 0
    r.wheel_speeds[i, 0] = 0.0
    r.wheel_speeds[i, 1] = 0.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def move_rover(  # pragma: no cover - compiled
    w: World, r: Rovers, i: int, left: float, right: float, ir_max: float
) -> tuple[float, float, float]:
    """The first half of a step of running rover i: wheel speeds (left, right) m/s clamped,
    the step's f1 (ir_max: the largest IR activation it sensed before the step), the move.
    Returns (c, s, f1): the new heading's (cos, sin) within ~1e-14, and f1 (not yet added:
    settle_rover adds it unless the rover crashed)."""
    # w and r are read here only, before any branch (numba then drops their reference counts)
    vmax = w.max_wheel_speed
    wheelbase = w.wheelbase
    step_duration = w.step_duration
    pose = r.pose
    wheel_speeds = r.wheel_speeds
    steps = r.steps
    left = clamp_wheel_speed(left, vmax)
    right = clamp_wheel_speed(right, vmax)
    wheel_speeds[i, 0] = left
    wheel_speeds[i, 1] = right
    f1 = f1_obstacle_avoidance(left, right, ir_max, vmax)
    x, y, th, c, s = arc_move(
        pose[i, 0], pose[i, 1], pose[i, 2], left, right, wheelbase, step_duration
    )
    pose[i, 0] = x
    pose[i, 1] = y
    pose[i, 2] = th
    steps[i] += 1
    return c, s, f1


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def settle_rover(  # pragma: no cover - compiled
    w: World, r: Rovers, i: int, f1: float
) -> tuple[float, bool]:
    """The second half of a step of rover i, at its new pose: collision, lights, the scores
    (f1 from move_rover), the episode's end. Returns (f2, reached): the step's f2 term (0 on a
    crash) and whether it reached a light."""
    # w and r are read here only, before any branch (numba then drops their reference counts)
    max_steps = w.max_steps
    walls = w.walls
    col_start = w.col_start
    col_items = w.col_items
    lights = w.lights
    radius = w.radius
    reach_q = w.reach_q
    is_source = w.is_source
    light_reward = w.light_reward
    cell = cell_of(r.pose[i, 0], r.pose[i, 1], w.gx0, w.gy0, w.inv_near, w.nx, w.ny)
    x = r.pose[i, 0]
    y = r.pose[i, 1]
    step = r.steps[i]
    lights_on = r.lights_on
    next_lights = r.next_light
    done = r.done
    crashed = r.crashed
    finished_ = r.finished
    lights_reached = r.lights_reached
    f1_sum = r.f1_sum
    f2_sum = r.f2_sum
    finish_step = r.finish_step
    if touches_wall(walls, col_start, col_items, cell, radius, x, y):
        crashed[i] = True
        done[i] = True
        return 0.0, False
    reached, finished, next_light, closest_q = reach_lights(
        lights, radius, reach_q, is_source, x, y, lights_on[i], next_lights[i]
    )
    next_lights[i] = next_light
    lights_reached[i] += reached
    f2 = f2_light_reaching(light_reward, reached, closest_q)
    f1_sum[i] += f1
    f2_sum[i] += f2
    if finished:
        finished_[i] = True
        finish_step[i] = step
        done[i] = True
    if step >= max_steps:
        done[i] = True
    return f2, reached > 0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def heading(th: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """(cos, sin)(th), for sensing a rover whose carried heading is not at hand."""
    s, c = detmath.sincos(th)
    return c, s


__all__ = [
    "Rovers",
    "Scratch",
    "heading",
    "move_rover",
    "new_rovers",
    "new_scratch",
    "settle_rover",
    "start_rover",
]
