"""Differential-drive conversions: hand values and round trips."""

import numpy as np
import pytest

from fb_common.drive import (
    clamp_wheel_speeds,
    network_output_to_wheel_speed,
    twist_to_wheels,
    wheel_speed_to_network_output,
    wheels_to_twist,
)

WHEELBASE = 0.055


def test_hand_values():
    assert wheels_to_twist(0.005, 0.005, WHEELBASE) == (0.005, 0.0)
    linear, angular = wheels_to_twist(-0.005, 0.005, WHEELBASE)
    assert linear == 0.0 and angular == pytest.approx(0.01 / 0.055)
    assert twist_to_wheels(0.0, 0.01 / 0.055, WHEELBASE) == pytest.approx((-0.005, 0.005))


def test_round_trip_on_arrays():
    rng = np.random.default_rng(0)
    left, right = rng.uniform(-0.005, 0.005, size=(2, 1000))
    linear, angular = wheels_to_twist(left, right, WHEELBASE)
    left2, right2 = twist_to_wheels(linear, angular, WHEELBASE)
    assert np.allclose(left2, left, rtol=0, atol=1e-18)
    assert np.allclose(right2, right, rtol=0, atol=1e-18)


def test_network_output_is_cm_per_second():
    assert network_output_to_wheel_speed(0.5) == pytest.approx(0.005)
    assert np.allclose(network_output_to_wheel_speed(np.array([-0.25, 0.1])), [-0.0025, 0.001])
    assert wheel_speed_to_network_output(0.005) == pytest.approx(0.5)


def test_clamp():
    speeds = np.array([[0.01, -0.01], [0.001, -0.002]])
    assert np.array_equal(
        clamp_wheel_speeds(speeds, 0.005), np.array([[0.005, -0.005], [0.001, -0.002]])
    )
    assert clamp_wheel_speeds(0.007, 0.005) == 0.005
