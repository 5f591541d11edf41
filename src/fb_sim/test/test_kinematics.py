"""Rover motion against hand-derived truth, and collisions."""

import math

import numpy as np
import pytest
from sim_fixtures import make_arena

from fb_sim.engine import BatchEpisode
from fb_sim.reference import reference_move
from fb_sim.rules.kinematics import arc_move, clamp_wheel_speed

VMAX = 0.005
WHEELBASE = 0.055
STEP = 5.0


def move(pose, left, right):
    x, y, th, c, s = arc_move(*pose, left, right, WHEELBASE, STEP)
    # the carried heading is within 1e-14 of the heading's cos and sin
    assert abs(c - math.cos(th)) < 1e-14 and abs(s - math.sin(th)) < 1e-14
    return x, y, th


def test_straight_line_at_full_speed_is_2_5_cm_per_step():
    for theta in (0.0, math.pi / 3, math.pi, -2.0):
        x, y, th = move((0.3, 0.4, theta), VMAX, VMAX)
        assert math.hypot(x - 0.3, y - 0.4) == pytest.approx(0.025, abs=1e-15)
        assert math.atan2(y - 0.4, x - 0.3) == pytest.approx(
            math.atan2(math.sin(theta), math.cos(theta))
        )
        assert th == theta


def test_spin_in_place_turns_without_moving():
    x, y, th = move((0.3, 0.4, 0.5), -VMAX, VMAX)
    assert (x, y) == (0.3, 0.4)
    assert th == pytest.approx(0.5 + (2 * VMAX / WHEELBASE) * STEP)  # 0.909 rad counter-clockwise
    x, y, th = move((0.3, 0.4, 0.5), VMAX, -VMAX)
    assert th == pytest.approx(0.5 - 0.01 / 0.055 * 5.0)


def test_arc_about_the_still_left_wheel():
    # left wheel still, right at full speed: the centre circles the left wheel at radius b/2
    phi = VMAX / WHEELBASE * STEP
    pivot = np.array([0.0, WHEELBASE / 2])  # the left wheel, heading +x
    expected = pivot + (WHEELBASE / 2) * np.array([math.sin(phi), -math.cos(phi)])
    x, y, th = move((0.0, 0.0, 0.0), 0.0, VMAX)
    assert (x, y) == pytest.approx(tuple(expected), abs=1e-15)
    assert th == pytest.approx(phi)


def test_general_arc_and_tiny_turns():
    # radius R = v / omega, turn phi: centre of the circle at R to the left
    left, right = 0.002, 0.0045
    v, omega = (left + right) / 2, (right - left) / WHEELBASE
    radius, phi = v / omega, omega * STEP
    theta = 0.7
    cx, cy = 0.5 - radius * math.sin(theta), 0.5 + radius * math.cos(theta)
    expected = (cx + radius * math.sin(theta + phi), cy - radius * math.cos(theta + phi))
    x, y, _ = move((0.5, 0.5, theta), left, right)
    assert (x, y) == pytest.approx(expected, abs=1e-15)
    # a turn so small that R (sin(theta + phi) - sin theta) would lose all digits
    x, y, th = move((0.0, 0.0, 0.0), VMAX, VMAX * (1 + 1e-13))
    assert x == pytest.approx(0.025, rel=1e-12) and abs(y) < 1e-14 and th > 0


def test_engine_and_reference_move_alike():
    rng = np.random.default_rng(0)
    for _ in range(100):
        pose = tuple(rng.uniform(-1, 1, 3))
        left, right = rng.uniform(-VMAX, VMAX, 2)
        assert tuple(move(pose, left, right)) == reference_move(pose, left, right, WHEELBASE, STEP)


def test_clamp_wheel_speed():
    assert clamp_wheel_speed(0.007, VMAX) == VMAX
    assert clamp_wheel_speed(-0.007, VMAX) == -VMAX
    assert clamp_wheel_speed(0.003, VMAX) == 0.003
    assert math.copysign(1.0, clamp_wheel_speed(-0.0, VMAX)) == -1.0


def test_wheel_speeds_are_clamped():
    arena = make_arena(start=(1.0, 1.0, 0.0))
    episode = BatchEpisode(arena, "source", 1)
    episode.advance(np.array([[1.0, 1.0]]))
    assert episode.wheel_speeds.tolist() == [[VMAX, VMAX]]
    assert episode.pose[0, 0] == pytest.approx(1.025)


def test_collision_ends_the_episode_and_the_rover_stops():
    # facing a wall at x = 2.0 from x = 1.9: the body (r = 2.75 cm) touches it when x >= 1.9725,
    # i.e. after 3 full-speed steps (x = 1.975)
    arena = make_arena(start=(1.9, 1.0, 0.0))
    episode = BatchEpisode(arena, "source", 1)
    for _ in range(2):
        episode.advance(np.array([[VMAX, VMAX]]))
    assert not episode.done[0]
    episode.advance(np.array([[VMAX, VMAX]]))
    assert episode.crashed[0] and episode.done[0]
    assert episode.pose[0, 0] == pytest.approx(1.975)  # the touching pose is kept
    frozen = episode.pose.copy()
    with pytest.raises(RuntimeError, match="ended"):
        episode.advance(np.array([[VMAX, VMAX]]))
    assert np.array_equal(episode.pose, frozen)
    results = episode.results()
    assert results.crashed[0] and results.steps_survived[0] == 2
