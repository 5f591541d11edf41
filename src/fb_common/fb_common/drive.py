"""Differential drive: the one place where wheel speeds, twists and network outputs convert.

Wheel speeds are wheel surface speeds in m/s (left, right); a twist is (linear m/s, angular rad/s,
counter-clockwise positive) of the body centre. Every function takes floats or numpy arrays.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fb_common.units import CM

NETWORK_OUTPUT_UNIT = CM
"""Network outputs in (-0.5, 0.5) are wheel speeds in cm/s (docs/DESIGN.md): output * CM is m/s."""


def wheels_to_twist(left: Any, right: Any, wheelbase: float) -> tuple[Any, Any]:
    """(left, right) wheel speeds, m/s -> (linear m/s, angular rad/s)."""
    linear = (left + right) / 2.0
    angular = (right - left) / wheelbase
    return linear, angular


def twist_to_wheels(linear: Any, angular: Any, wheelbase: float) -> tuple[Any, Any]:
    """(linear m/s, angular rad/s) -> (left, right) wheel speeds, m/s (wheels_to_twist inverse)."""
    half_difference = angular * wheelbase / 2.0
    return linear - half_difference, linear + half_difference


def clamp_wheel_speeds(speeds: Any, max_speed: float) -> Any:
    """Wheel speeds limited to [-max_speed, max_speed], m/s; same shape as given."""
    return np.clip(speeds, -max_speed, max_speed)


def network_output_to_wheel_speed(output: Any) -> Any:
    """Network output (dimensionless, in (-0.5, 0.5), read as cm/s) -> wheel speed, m/s.

    Not clamped: clamp with `clamp_wheel_speeds` and the rover's max_wheel_speed.
    """
    return np.multiply(output, NETWORK_OUTPUT_UNIT)


def wheel_speed_to_network_output(speed: Any) -> Any:
    """Wheel speed, m/s -> the network output that commands it (inverse of the above)."""
    return np.divide(speed, NETWORK_OUTPUT_UNIT)
