"""Light sensing of one rover: the nearest lit light in range and in sight, seen by the cones
around its bearing. The rule: the package README, "The rules", Sensors.

How it stays exact while doing less work: line of sight is looked up in the world's table
(World.los_*) and only undecided (cell, light) pairs get the oracle's crossing test, against
their few listed walls. A light is in cone k iff its angle to the cone's axis is within half
the cone width; a dot product with the rotated axis decides that unless the light is within
~1e-13 rad of a cone edge, where the oracle's atan2 and modulo do (never seen to happen).
exact_only=True always takes the oracle's way.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fb_common import detmath
from fb_sim.rules.crossing import wall_crossing
from fb_sim.rules.world import BLOCKED, UNDECIDED, World, cell_of

PI = math.pi
TWO_PI = 2.0 * math.pi


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def nearest_visible_light(  # pragma: no cover - compiled
    lights: np.ndarray,
    walls: np.ndarray,
    los_status: np.ndarray,
    los_start: np.ndarray,
    los_items: np.ndarray,
    lcell: int,
    light_range: float,
    x: float,
    y: float,
    lit: np.ndarray,
    order: np.ndarray,
    cand: np.ndarray,
) -> tuple[int, float]:
    """The light a rover at (x, y) senses, lit (L,) bool: (index, distance m), (-1, 0.0) if
    none. lights, walls, los_* are World's, lcell the rover's cell of the line-of-sight grid;
    order (L,) int and cand (L,) float scratch."""
    n_lights = lights.shape[0]
    # the candidates, nearest first (an insertion sort; ties keep the lower index first)
    n_cand = 0
    for i in range(n_lights):
        if lit[i] and los_status[lcell * n_lights + i] != BLOCKED:
            ldx = lights[i, 0] - x
            ldy = lights[i, 1] - y
            d = math.sqrt(ldx * ldx + ldy * ldy)
            if d <= light_range:
                p = n_cand
                while p > 0 and cand[p - 1] > d:
                    cand[p] = cand[p - 1]
                    order[p] = order[p - 1]
                    p -= 1
                cand[p] = d
                order[p] = i
                n_cand += 1
    for q in range(n_cand):
        i = order[q]
        row = lcell * n_lights + i
        visible = True
        if los_status[row] == UNDECIDED:
            sdx = lights[i, 0] - x
            sdy = lights[i, 1] - y
            for j in range(los_start[row], los_start[row + 1]):
                crosses, t, u = wall_crossing(x, y, sdx, sdy, walls, los_items[j])
                if crosses and t >= 0.0 and t <= 1.0 and u >= 0.0 and u <= 1.0:
                    visible = False
                    break
        if visible:
            return i, cand[q]
    return -1, 0.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def sense_light(  # pragma: no cover - compiled
    w: World,
    x: float,
    y: float,
    th: float,
    c: float,
    s: float,
    lit: np.ndarray,
    exact_only: bool,
    out: np.ndarray,
    ranges: np.ndarray,
    order: np.ndarray,
    cand: np.ndarray,
) -> None:
    """The light activations of a rover at (x, y, th), (c, s) within ~1e-14 of (cos, sin)(th),
    lit (L,) bool, into out (C,); the ranges (m, inf where nothing is sensed) into ranges (C,)
    unless it is empty (0,); order (L,) int and cand (L,) float scratch."""
    # w is read here only, before any branch: numba then drops its reference counts
    lights = w.lights
    li_ca = w.li_ca
    li_sa = w.li_sa
    light_angles = w.light_angles
    light_range = w.light_range
    half_fov = w.half_fov
    cos_hf = w.cos_hf
    sin_hf = w.sin_hf
    cone_dot = w.cone_dot
    seen, seen_d = nearest_visible_light(
        lights,
        w.walls,
        w.los_status,
        w.los_start,
        w.los_items,
        cell_of(x, y, w.gx0, w.gy0, w.inv_los, w.lnx, w.lny),
        light_range,
        x,
        y,
        lit,
        order,
        cand,
    )
    n_light = out.shape[0]
    want_ranges = ranges.shape[0] > 0
    for k in range(n_light):
        out[k] = 0.0
        if want_ranges:
            ranges[k] = np.inf
    if seen < 0:
        return
    act = np.float64(np.float32(1.0 - seen_d / light_range))
    ldx = lights[seen, 0] - x
    ldy = lights[seen, 1] - y
    decided = False
    if cone_dot and not exact_only:
        # bounds on the oracle's error in the cone offset (atan2, the subtractions and the
        # modulo: they grow with |theta|) and on the axes'
        eta = 1e-14 + 1e-15 * abs(th)
        e_ref = 2e-14 + 2e-15 * abs(th)
        margin = seen_d * (2.0 * e_ref * sin_hf + 2.0 * eta + 1e-14)
        threshold = seen_d * cos_hf
        decided = True
        for k in range(n_light):
            axx = c * li_ca[k] - s * li_sa[k]
            axy = s * li_ca[k] + c * li_sa[k]
            dot = ldx * axx + ldy * axy
            if dot >= threshold + margin:
                out[k] = act
                if want_ranges:
                    ranges[k] = seen_d
            elif dot > threshold - margin:
                decided = False
                break
    if not decided:
        relative = detmath.atan2(ldy, ldx) - th
        for k in range(n_light):
            off = (relative - light_angles[k] + PI) % TWO_PI - PI
            inside = abs(off) <= half_fov
            out[k] = act if inside else 0.0
            if want_ranges:
                ranges[k] = seen_d if inside else np.inf
    return


__all__ = ["nearest_visible_light", "sense_light"]
