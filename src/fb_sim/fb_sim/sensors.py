"""The rover's sensors for N rovers at once: 8 IR beams (walls) and 8 light cones (lights).

IR sensor k looks along heading + k 45 deg; its one ray from the centre finds the nearest wall at
distance t; d = t - radius is the gap from the body surface; activation 1 - d / range (clipped to
[0, 1]) when d <= range (7.5 cm), else 0. Reported range: t from the centre, inf when out of range.

Activations are rounded to float32, the precision of sensor_msgs/LaserScan's intensities.

Light: of the lit lights within range (100 cm) of the centre and in line of sight (no wall crosses
the segment centre -> light), the single nearest one is sensed (ties: lowest index). Cone k, centred
on heading + k 45 deg with half-width fov / 2 = 15 deg (inclusive), sees it when its bearing lies in
the cone; activation 1 - dist / range, reported range dist; other cones 0 and inf.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fb_controller.rover import RoverSpec
from fb_sim.geometry import line_of_sight, norm, point_segment_distances, ray_segment_distances

TWO_PI = 2.0 * math.pi


def as_float32(activation: np.ndarray) -> np.ndarray:
    """Activations rounded to float32 (kept as float64 arrays): the sensors deliver what a
    LaserScan's float32 intensities carry, so a controller node reading the scans gets exactly
    the numbers the batched engine feeds its network, and the two trajectories agree."""
    return activation.astype(np.float32).astype(np.float64)


@dataclass(frozen=True)
class Observation:
    """Sensor readings of N rovers. ir, light: activations (N, 8) in [0, 1]; ir_range,
    light_range: (N, 8) m from the rover centre, inf where nothing is sensed."""

    ir: np.ndarray
    light: np.ndarray
    ir_range: np.ndarray
    light_range: np.ndarray

    @property
    def inputs(self) -> np.ndarray:
        """Network inputs (N, 16): the 8 IR activations, then the 8 light activations."""
        return np.concatenate([self.ir, self.light], axis=1)


def sense_ir(
    poses: np.ndarray, walls: np.ndarray, rover: RoverSpec
) -> tuple[np.ndarray, np.ndarray]:
    """IR readings: poses (N, 3) [x, y, theta], walls (W, 4) -> (activation, range), each (N, K).

    Only walls within radius + range of a rover can give it a reading, so each rover's beams are
    traced against its own few near walls (padded to the batch's largest count with far walls,
    which cannot read in range either): the same numbers as tracing every wall, less work.
    """
    n, count = poses.shape[0], rover.ir.count
    reach = rover.radius + rover.ir.range
    near = point_segment_distances(poses[:, :2], walls) <= reach + 1e-9
    width = int(near.sum(axis=1).max()) if n else 0
    if width == 0:
        return np.zeros((n, count)), np.full((n, count), np.inf)
    nearest_first = np.argsort(~near, axis=1, kind="stable")[:, :width]
    own_walls = walls[nearest_first][:, np.newaxis, :, :]  # (N, 1, width, 4)
    angles = poses[:, 2:3] + rover.ir.angles[np.newaxis, :]
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    origins = poses[:, np.newaxis, :2]
    distance = ray_segment_distances(origins, directions, own_walls).min(axis=-1)
    gap = distance - rover.radius
    in_range = gap <= rover.ir.range
    activation = np.where(in_range, np.clip(1.0 - gap / rover.ir.range, 0.0, 1.0), 0.0)
    return as_float32(activation), np.where(in_range, distance, np.inf)


def nearest_visible_light(
    poses: np.ndarray,
    lights: np.ndarray,
    lights_on: np.ndarray,
    walls: np.ndarray,
    max_range: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The light each rover senses: poses (N, 3), lights (L, 2), lights_on bool (N, L), walls (W, 4)
    -> (index (N,) int, -1 if none; distance (N,) m, inf if none; bearing (N,) rad world frame).

    L >= 1 (every task has lights). Candidates (lit, in range) are tried nearest first (ties:
    lowest index), and each rover stops at its first one in line of sight.
    """
    n = poses.shape[0]
    dx = lights[np.newaxis, :, 0] - poses[:, 0:1]
    dy = lights[np.newaxis, :, 1] - poses[:, 1:2]
    distance = norm(dx, dy)
    candidate_distance = np.where(lights_on & (distance <= max_range), distance, np.inf)
    order = np.argsort(candidate_distance, axis=1, kind="stable")
    index = np.full(n, -1, dtype=np.intp)
    looking = np.flatnonzero(np.isfinite(candidate_distance[np.arange(n), order[:, 0]]))
    for rank in range(lights.shape[0]):
        if looking.size == 0:
            break
        light = order[looking, rank]
        visible = line_of_sight(poses[looking, :2], lights[light], walls)
        index[looking[visible]] = light[visible]
        looking = looking[~visible]
        if rank + 1 < lights.shape[0]:
            following = order[looking, rank + 1]
            looking = looking[np.isfinite(candidate_distance[looking, following])]
    seen = index >= 0
    every = np.arange(n)
    chosen = np.where(seen, index, 0)
    nearest = np.where(seen, distance[every, chosen], np.inf)
    bearing = np.arctan2(dy[every, chosen], dx[every, chosen])
    return index, nearest, bearing


def sense_light(
    poses: np.ndarray,
    lights: np.ndarray,
    lights_on: np.ndarray,
    walls: np.ndarray,
    rover: RoverSpec,
) -> tuple[np.ndarray, np.ndarray]:
    """Light readings: poses (N, 3), lights (L, 2), lights_on bool (N, L), walls (W, 4)
    -> (activation, range), each (N, K)."""
    index, distance, bearing = nearest_visible_light(
        poses, lights, lights_on, walls, rover.light.range
    )
    seen = index >= 0
    relative = bearing - poses[:, 2]
    offset = np.mod(relative[:, np.newaxis] - rover.light.angles[np.newaxis, :] + math.pi, TWO_PI)
    offset = offset - math.pi
    in_cone = seen[:, np.newaxis] & (np.abs(offset) <= rover.light.fov / 2.0)
    activation = np.where(in_cone, 1.0 - distance[:, np.newaxis] / rover.light.range, 0.0)
    return as_float32(activation), np.where(in_cone, distance[:, np.newaxis], np.inf)


def observe(
    poses: np.ndarray,
    lights: np.ndarray,
    lights_on: np.ndarray,
    walls: np.ndarray,
    rover: RoverSpec,
) -> Observation:
    """All sensor readings: poses (N, 3), lights (L, 2), lights_on (N, L), walls (W, 4)."""
    ir, ir_range = sense_ir(poses, walls, rover)
    light, light_range = sense_light(poses, lights, lights_on, walls, rover)
    return Observation(ir=ir, light=light, ir_range=ir_range, light_range=light_range)
