"""The rover's sensors for N poses at once, as arrays: thin wrappers over the compiled rules
(fb_sim.rules.ir, fb_sim.rules.light, where the sensors are described), for tools and tests
that have poses rather than an episode (an episode senses with BatchEpisode.sense)."""

from __future__ import annotations

import numpy as np
from numba import njit

from fb_controller.rover import RoverSpec
from fb_sim.rules.ir import ir_ranges as _ir_ranges
from fb_sim.rules.ir import sense_ir as _sense_ir
from fb_sim.rules.light import sense_light as _sense_light
from fb_sim.rules.step import heading, new_scratch
from fb_sim.rules.world import World, sensor_world


@njit(cache=True, nogil=True, error_model="numpy")
def _sense_poses(  # pragma: no cover - compiled
    w: World,
    poses: np.ndarray,
    lit: np.ndarray,
    with_light: bool,
    ir: np.ndarray,
    ir_range: np.ndarray,
    light: np.ndarray,
    light_range: np.ndarray,
) -> None:
    scratch = new_scratch(w)
    for n in range(poses.shape[0]):
        x = poses[n, 0]
        y = poses[n, 1]
        th = poses[n, 2]
        c, s = heading(th)
        _sense_ir(w, x, y, th, c, s, False, ir[n], scratch.t_lo, scratch.t_hi, scratch.state)
        _ir_ranges(w, x, y, th, ir_range[n])
        if with_light:
            _sense_light(
                w,
                x,
                y,
                th,
                c,
                s,
                lit[n],
                False,
                light[n],
                light_range[n],
                scratch.order,
                scratch.cand,
            )


def _sense(
    poses: np.ndarray, walls: np.ndarray, lights: np.ndarray, lit: np.ndarray, rover: RoverSpec
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    poses = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 3)
    n = poses.shape[0]
    with_light = lit.shape[1] > 0
    world = sensor_world(walls, lights if with_light else np.zeros((1, 2)), rover)
    k, c = rover.ir.count, rover.light.count
    ir, ir_range = np.empty((n, k)), np.empty((n, k))
    light, light_range = np.empty((n, c)), np.empty((n, c))
    _sense_poses(world, poses, lit, with_light, ir, ir_range, light, light_range)
    return ir, ir_range, light, light_range


def sense_ir(
    poses: np.ndarray, walls: np.ndarray, rover: RoverSpec
) -> tuple[np.ndarray, np.ndarray]:
    """IR readings: poses (N, 3) [x, y, theta], walls (W, 4) -> (activation, range), each (N, K)."""
    ir, ir_range, _, _ = _sense(poses, walls, np.zeros((0, 2)), np.zeros((1, 0), bool), rover)
    return ir, ir_range


def sense_light(
    poses: np.ndarray,
    lights: np.ndarray,
    lights_on: np.ndarray,
    walls: np.ndarray,
    rover: RoverSpec,
) -> tuple[np.ndarray, np.ndarray]:
    """Light readings: poses (N, 3), lights (L, 2), lights_on bool (N, L), walls (W, 4)
    -> (activation, range), each (N, C)."""
    lit = np.ascontiguousarray(lights_on, dtype=np.bool_)
    _, _, light, light_range = _sense(poses, walls, lights, lit, rover)
    return light, light_range


__all__ = ["sense_ir", "sense_light"]
