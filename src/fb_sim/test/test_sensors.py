"""IR and light readings at hand-placed poses, occlusion, nearest-light choice."""

import math

import numpy as np
import pytest

from fb_controller.rover import load_rover
from fb_sim.geometry import (
    line_of_sight,
    point_segment_distances,
    ray_segment_distances,
    segments_cross,
)
from fb_sim.reference import reference_sense
from fb_sim.sensors import sense_ir, sense_light

ROVER = load_rover()
R = ROVER.radius
BOX = np.array([[0, 0, 2, 0], [2, 0, 2, 2], [2, 2, 0, 2], [0, 2, 0, 0]], dtype=float)


def test_geometry_primitives():
    walls = np.array([[1.0, -1.0, 1.0, 1.0]])
    d = ray_segment_distances(np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]]), walls)
    assert d.shape == (1, 1) and d[0, 0] == 1.0
    assert ray_segment_distances(np.array([0.0, 0.0]), np.array([-1.0, 0.0]), walls)[0] == np.inf
    assert ray_segment_distances(np.array([0.0, 0.0]), np.array([0.0, 1.0]), walls)[0] == np.inf
    assert point_segment_distances(np.array([[0.0, 0.0], [1.0, 3.0]]), walls).ravel() == (
        pytest.approx([1.0, 2.0])
    )
    assert segments_cross(np.array([0.0, 0.0]), np.array([2.0, 0.0]), walls)[0]
    assert not segments_cross(np.array([0.0, 0.0]), np.array([0.5, 0.0]), walls)[0]
    assert line_of_sight(np.array([[0.0, 2.0]]), np.array([[2.0, 2.0]]), walls)[0]


def test_ir_activation_at_hand_placed_pose():
    # facing +x, 5 cm between the body surface and the wall x = 2: front beam reads 1 - 5/7.5
    pose = np.array([[2.0 - R - 0.05, 1.0, 0.0]])
    activation, distance = sense_ir(pose, BOX, ROVER)
    assert activation.shape == (1, 8)
    assert activation[0, 0] == pytest.approx(1 - 0.05 / 0.075)
    assert distance[0, 0] == pytest.approx(R + 0.05)
    assert np.all(activation[0, 1:] == 0.0)  # 45 deg beam: hits at 7.07 cm + ... > range
    assert np.all(np.isinf(distance[0, 1:]))
    # heading +y (pi/2): the wall x = 2 is now to the right, sensor k = 6 (270 deg)
    pose = np.array([[2.0 - R - 0.03, 1.0, math.pi / 2]])
    activation, _ = sense_ir(pose, BOX, ROVER)
    assert activation[0, 6] == pytest.approx(1 - 0.03 / 0.075)
    assert activation[0, 0] == 0.0
    # the 45 deg diagonal beam toward the wall x = 2 from a corner-free spot
    pose = np.array([[2.0 - 0.06, 1.0, 0.0]])  # beam 7 (-45 deg) points along +x-y
    activation, distance = sense_ir(pose, BOX, ROVER)
    along = 0.06 * math.sqrt(2)
    assert distance[0, 7] == pytest.approx(along)
    assert activation[0, 7] == pytest.approx(1 - (along - R) / 0.075)


def test_ir_out_of_range_reads_zero_and_inf():
    pose = np.array([[1.0, 1.0, 0.3]])
    activation, distance = sense_ir(pose, BOX, ROVER)
    assert np.all(activation == 0) and np.all(np.isinf(distance))


LIGHTS = np.array([[1.5, 1.0], [1.0, 1.2]])


def light_reading(pose, lights=LIGHTS, on=(True, True), walls=BOX):
    lit = np.array([on])
    return sense_light(np.array([pose], dtype=float), lights, lit, walls, ROVER)


def test_light_ahead_is_seen_by_the_front_cone_only():
    activation, distance = light_reading((1.0, 1.0, 0.0), on=(True, False))
    assert activation[0, 0] == pytest.approx(0.5)
    assert distance[0, 0] == pytest.approx(0.5)
    assert np.all(activation[0, 1:] == 0) and np.all(np.isinf(distance[0, 1:]))


@pytest.mark.parametrize(
    ("bearing_deg", "cones"),
    [
        (0, [0]),
        (14.9, [0]),
        (-14.9, [0]),
        (20, []),
        (30, []),
        (35, [1]),
        (50, [1]),
        (90, [2]),
        (180, [4]),
        (-45, [7]),
        (-100, [6]),
        (-115, []),
    ],
)
def test_cones_are_30_degrees_with_15_degree_gaps(bearing_deg, cones):
    heading = 0.4
    bearing = heading + math.radians(bearing_deg)
    light = np.array([[1.0 + 0.3 * math.cos(bearing), 1.0 + 0.3 * math.sin(bearing)]])
    activation, _ = light_reading((1.0, 1.0, heading), lights=light, on=(True,))
    assert sorted(np.flatnonzero(activation[0])) == cones
    assert np.all(activation[0, cones] == pytest.approx(0.7))


def test_cone_edge_is_inclusive():
    # the bearing lands exactly on the edge when light and heading are axis-aligned by symmetry:
    # compare with the rule itself rather than with floating noise: 15 deg +- 1e-9 rad
    for delta, seen in ((-1e-9, True), (1e-9, False)):
        bearing = math.radians(15) + delta
        light = np.array([[1.0 + 0.3 * math.cos(bearing), 1.0 + 0.3 * math.sin(bearing)]])
        activation, _ = light_reading((1.0, 1.0, 0.0), lights=light, on=(True,))
        assert (activation[0, 0] > 0) == seen


def test_nearest_lit_light_in_sight_is_the_one_sensed():
    # both lit: the nearer (0.2 m, at 90 deg) wins
    activation, _ = light_reading((1.0, 1.0, 0.0))
    assert activation[0, 2] == pytest.approx(0.8) and activation[0, 0] == 0
    # nearer one off: the other is sensed
    activation, _ = light_reading((1.0, 1.0, 0.0), on=(True, False))
    assert activation[0, 0] == pytest.approx(0.5) and activation[0, 2] == 0
    # nearer one occluded by a wall: the farther one is sensed
    walls = np.vstack([BOX, [[0.9, 1.1, 1.1, 1.1]]])
    activation, _ = light_reading((1.0, 1.0, 0.0), walls=walls)
    assert activation[0, 0] == pytest.approx(0.5) and activation[0, 2] == 0


def test_walls_occlude_and_range_limits():
    walls = np.vstack([BOX, [[1.25, 0.5, 1.25, 1.5]]])
    activation, distance = light_reading((1.0, 1.0, 0.0), on=(True, False), walls=walls)
    assert np.all(activation == 0) and np.all(np.isinf(distance))
    light = np.array([[1.5, 1.0]])
    for x, seen in ((0.5, True), (0.49, False)):  # exactly 1 m away: seen (reading 0); 1.01 m: not
        activation, distance = light_reading((x, 1.0, 0.0), lights=light, on=(True,))
        assert activation[0, 0] == 0.0
        assert np.isfinite(distance[0, 0]) == seen
        assert distance[0, 0] == 1.0 if seen else np.isinf(distance[0]).all()


def test_batched_sensors_equal_the_reference():
    rng = np.random.default_rng(1)
    walls = np.vstack([BOX, [[0.5, 0.5, 1.5, 0.6], [1.2, 0.2, 1.2, 1.8]]])
    lights = rng.uniform(0.1, 1.9, size=(5, 2))
    poses = np.column_stack([rng.uniform(0.05, 1.95, (400, 2)), rng.uniform(-7, 7, 400)])
    lit = rng.uniform(size=(400, 5)) < 0.6
    ir, _ = sense_ir(poses, walls, ROVER)
    light, _ = sense_light(poses, lights, lit, walls, ROVER)
    for n in range(400):
        expected = reference_sense(
            tuple(poses[n]), walls.tolist(), lights.tolist(), lit[n].tolist(), ROVER
        )
        assert np.array_equal(np.concatenate([ir[n], light[n]]), expected)
    assert (light > 0).any() and (ir > 0).any()
