"""What a step scores, and the task's lights: f1's and f2's per-step terms, lights reached,
switched on and off, the end on the last light (the rules: the package README, "The rules",
items 3, 6, 7 and 8).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fb_common.units import CM


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def f1_obstacle_avoidance(  # pragma: no cover - compiled
    left: float, right: float, ir_max: float, max_speed: float
) -> float:
    """The paper's per-step f1 = V (1 - sqrt(dv)) (1 - I): wheel speeds m/s, I = ir_max."""
    return (
        abs(left + right)
        / (2.0 * max_speed)
        * (1.0 - math.sqrt(abs(left - right) / (2.0 * max_speed)))
        * (1.0 - ir_max)
    )


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def f2_closeness(closest: float) -> float:  # pragma: no cover - compiled
    """The per-step f2 of a step that reaches no light: 1 / (1 + d), d = closest (m) in cm."""
    return 1.0 / (1.0 + closest / CM)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def reach_lights(  # pragma: no cover - compiled
    lights: np.ndarray,
    radius: float,
    reach_q: float,
    is_source: bool,
    x: float,
    y: float,
    lit: np.ndarray,
    next_light: int,
) -> tuple[int, bool, int, float]:
    """The lights (L, 2) a rover of `radius` at (x, y) reaches (reach_q: World's, just beyond
    radius^2, which skips the sqrt of a light farther away): those of lit (L,) bool within
    the radius go off (lit is updated, and a target task's next light comes on). Returns (how
    many were reached, whether the episode is finished, the lit trail light's index (-1 on a
    source task and once finished), the squared distance (m^2) to the closest lit light not
    reached, inf if none)."""
    n_lights = lights.shape[0]
    # one pass over the lit lights: reached ones go off; the closest of the others by squared
    # distance (sqrt is monotonic: the sqrt of the least square is the least distance); sqrt
    # only where reaching is possible
    reached = 0
    closest_q = np.inf
    for i in range(n_lights):
        if lit[i]:
            ldx = lights[i, 0] - x
            ldy = lights[i, 1] - y
            q = ldx * ldx + ldy * ldy
            if q <= reach_q and math.sqrt(q) <= radius:
                lit[i] = False
                reached += 1
            elif q < closest_q:
                closest_q = q
    finished = False
    if reached > 0:
        if is_source:
            finished = True
            for i in range(n_lights):
                if lit[i]:
                    finished = False
                    break
        else:
            following = next_light + 1
            if following < n_lights:
                lit[following] = True
                next_light = following
            else:
                next_light = -1
                finished = True
    return reached, finished, next_light, closest_q


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def f2_light_reaching(  # pragma: no cover - compiled
    light_reward: float, reached: int, closest_q: float
) -> float:
    """The per-step f2 from reach_lights' count and squared distance."""
    if reached > 0:
        return light_reward
    return f2_closeness(math.sqrt(closest_q) if closest_q < np.inf else 0.0)


__all__ = ["f1_obstacle_avoidance", "f2_closeness", "f2_light_reaching", "reach_lights"]
