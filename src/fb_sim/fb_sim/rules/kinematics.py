"""The rover's motion in one step: the wheel limit, then the exact differential-drive arc (the
rule: the package README, "The rules", items 2 and 4), in the oracle's order of operations.
"""

from __future__ import annotations

import math

from numba import njit

from fb_common import detmath
from fb_common.drive import NETWORK_OUTPUT_UNIT


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def clamp_wheel_speed(speed: float, max_speed: float) -> float:  # pragma: no cover - compiled
    """A wheel speed (m/s) limited to [-max_speed, max_speed]."""
    return min(max(speed, -max_speed), max_speed)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def output_wheel_speed(output: float, max_speed: float) -> float:  # pragma: no cover - compiled
    """A network output (read as cm/s: fb_common.drive) as a clamped wheel speed, m/s."""
    return clamp_wheel_speed(output * NETWORK_OUTPUT_UNIT, max_speed)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def arc_move(  # pragma: no cover - compiled
    x: float, y: float, th: float, left: float, right: float, wheelbase: float, duration: float
) -> tuple[float, float, float, float, float]:
    """The pose after driving the wheels (left, right m/s) for `duration` s from (x, y, th):
    (x, y, th, c, s), with (c, s) within ~1e-14 of (cos, sin)(th) (from the cos and sin of the
    chord's heading the arc needs anyway, rotated by half the turn: the IR beams' and light
    cones' directions start from it)."""
    linear = (left + right) / 2.0
    turn = (right - left) / wheelbase * duration
    half = turn / 2.0
    if half == 0.0:
        sh = 0.0
        sinc = 1.0
    else:
        sh = detmath.sin(half)
        sinc = sh / half
    chord = linear * duration * sinc
    direction = th + half
    sd, cd = detmath.sincos(direction)
    if half == 0.0:
        c = cd
        s = sd
    else:
        ch = math.sqrt(1.0 - sh * sh) if abs(half) < 1.5 else detmath.cos(half)
        c = cd * ch - sd * sh
        s = sd * ch + cd * sh
    return x + chord * cd, y + chord * sd, th + turn, c, s


__all__ = ["arc_move", "clamp_wheel_speed", "output_wheel_speed"]
