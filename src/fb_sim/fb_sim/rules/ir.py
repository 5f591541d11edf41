"""IR sensing of one rover: each beam's activation (and its range). The rule: the package
README, "The rules", Sensors.

How it stays exact while doing less work: the oracle (fb_sim.reference) traces beam k along
(cos, sin)(theta + angle_k) against every wall; here only the walls of the rover's near-grid
cell (World.near_*) are candidates, and the directions are the heading's (cos, sin) rotated
(within ~1e-14 of the oracle's, a bound that grows with |theta|). A beam only tests the walls
whose line it meets within reach (a dot product with the wall's normal); each test is a proven
hit (distance within an interval), a proven miss, or undecided; the reading is kept when
nothing was undecided and both ends of the reading's interval round to the same float32,
otherwise the beam is traced the oracle's way (`exact_ray`; about 1 beam in 5,000).
exact_only=True traces every beam the oracle's way.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fb_common import detmath
from fb_sim.rules.crossing import wall_crossing
from fb_sim.rules.world import World, cell_of


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def ir_activation(t: float, radius: float, ir_range: float) -> float:  # pragma: no cover
    """The oracle's IR activation for the nearest hit at t (m from the centre; inf: none)."""
    gap = t - radius
    if gap <= ir_range:
        return np.float64(np.float32(min(max(1.0 - gap / ir_range, 0.0), 1.0)))
    return 0.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def exact_ray(
    x: float, y: float, angle: float, walls: np.ndarray, items: np.ndarray, lo: int, hi: int
) -> float:  # pragma: no cover - compiled
    """The oracle's ray trace: distance along `angle` to the nearest of walls items[lo:hi]."""
    dy, dx = detmath.sincos(angle)
    best = np.inf
    for j in range(lo, hi):
        crosses, t, u = wall_crossing(x, y, dx, dy, walls, items[j])
        if crosses and t >= 0.0 and u >= 0.0 and u <= 1.0 and t < best:
            best = t
    return best


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _bounded_hit(
    dx: float,
    dy: float,
    wx: float,
    wy: float,
    ex: float,
    ey: float,
    nt: float,
    e_d: float,
    e_u: float,
    reach_cut: float,
) -> tuple[int, float, float]:  # pragma: no cover
    """One beam against one wall, from an approximate unit direction (dx, dy) (each component
    within eta of the reference's): wx, wy = wall start - centre, (ex, ey) the wall, nt = t's
    numerator (direction-free: the reference's own number), e_d, e_u = (eta + 1e-15) times
    |ex| + |ey| and |wx| + |wy| (bounds on the errors of the denominator and of u's numerator).

    Returns (verdict, t, err): 0 a proven miss (or a hit beyond reach_cut), 1 a proven hit whose
    reference distance lies within t +- err, 2 too close to call."""
    denom = dx * ey - dy * ex
    nu = wx * dy - wy * dx
    d_abs = abs(denom)
    wide = (d_abs + e_d) * (1.0 + 1e-12)
    if d_abs <= 2.0 * e_d + 1e-300:  # the denominator's sign is not certain
        if abs(nu) - e_u > wide:
            return 0, 0.0, 0.0  # |u| > 1 whatever the sign
        return 2, 0.0, 0.0
    if denom > 0.0:
        nt_s = nt
        nu_s = nu
    else:
        nt_s = -nt
        nu_s = -nu
    if nt_s < -1e-300 or nt_s > wide * reach_cut:
        return 0, 0.0, 0.0  # behind the sensor, or beyond its range
    if nu_s + e_u < -1e-300 or nu_s - e_u > wide:
        return 0, 0.0, 0.0  # past an end of the wall
    if nt_s <= 1e-300 or nu_s - e_u < 0.0 or nu_s + e_u > d_abs - e_d:
        return 2, 0.0, 0.0  # too near an end of the wall (or the centre) to tell
    inv = 1.0 / d_abs
    t = nt_s * inv
    return 1, t, t * (2.0 * e_d * inv + 1e-14)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _bounded_reading(
    t_lo: float, t_hi: float, radius: float, ir_range: float, inv_range: float, reach_cut: float
) -> float:  # pragma: no cover
    """The oracle's IR activation for a distance in [t_lo, t_hi] (see _bounded_hit), or -1
    when that cannot decide it (at the edge of the range, or too near a float32 rounding
    boundary: activations are float32)."""
    if t_lo > reach_cut:
        return 0.0  # no wall within reach (t_lo is inf without hits)
    if t_hi > reach_cut:
        return -1.0
    s = 1e-14 * (t_hi + radius)
    g_lo = t_lo - radius - s
    g_hi = t_hi - radius + s
    if g_lo > ir_range:
        return 0.0
    if g_hi > ir_range:
        return -1.0
    a_lo = min(max(1.0 - g_hi * inv_range - 1e-14, 0.0), 1.0)
    a_hi = min(max(1.0 - g_lo * inv_range + 1e-14, 0.0), 1.0)
    f_lo = np.float64(np.float32(a_lo))
    if f_lo != np.float64(np.float32(a_hi)):
        return -1.0
    return f_lo


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def sense_ir(  # pragma: no cover - compiled
    w: World,
    x: float,
    y: float,
    th: float,
    c: float,
    s: float,
    exact_only: bool,
    out: np.ndarray,
    t_lo: np.ndarray,
    t_hi: np.ndarray,
    state: np.ndarray,
) -> float:
    """The IR activations of a rover at (x, y, th), (c, s) within ~1e-14 of (cos, sin)(th), into
    out (K,); t_lo, t_hi (K,) float and state (K,) int scratch. Returns the largest activation
    (f1's I)."""
    # w is read here only, before any branch: numba then drops its reference counts
    walls = w.walls
    near_items = w.near_items
    ir_angles = w.ir_angles
    ir_ca = w.ir_ca
    ir_sa = w.ir_sa
    radius = w.radius
    ir_range = w.ir_range
    cell = cell_of(x, y, w.gx0, w.gy0, w.inv_near, w.nx, w.ny)
    lo = w.near_start[cell]
    hi = w.near_start[cell + 1]
    inv_range = w.inv_ir_range
    reach_cut = w.reach_cut
    inv_reach = w.inv_reach
    n_ir = ir_ca.shape[0]
    best = 0.0
    if hi == lo:
        for k in range(n_ir):
            out[k] = 0.0
        return 0.0
    # per beam: 0 nothing within reach so far, 1 a proven hit in [t_lo, t_hi], 2 unsure
    for k in range(n_ir):
        state[k] = 2 if exact_only else 0
        t_lo[k] = np.inf
        t_hi[k] = np.inf
    if not exact_only:
        eta = 1e-14 + 1e-15 * abs(th)
        slack = eta + 1e-15
        for j in range(lo, hi):
            m = near_items[j]
            wx = walls[m, 0] - x
            wy = walls[m, 1] - y
            # the signed distance from the centre to the wall's line: a beam whose direction
            # makes too small a dot product with the normal towards the line meets it (if at
            # all) beyond the range
            n_x = walls[m, 5]
            n_y = walls[m, 6]
            h = wx * n_x + wy * n_y
            ah = abs(h)
            if ah > reach_cut * (1.0 + 1e-9):
                continue
            alpha = c * n_x + s * n_y
            beta = c * n_y - s * n_x
            if h < 0.0:
                alpha = -alpha
                beta = -beta
            tau = ah * inv_reach - 1e-9
            ex = walls[m, 2]
            ey = walls[m, 3]
            nt = wx * ey - wy * ex
            e_d = slack * (abs(ex) + abs(ey))
            e_u = slack * (abs(wx) + abs(wy))
            # a candidate beam points towards the line (denominator = -|e| dot(d, n), of sign
            # -sign(h)) and meets it at t > 0 within about the range: unless the centre is
            # almost on the line, only u's bounds remain to be decided
            general = tau <= 1e-6
            flip = -1.0 if h > 0.0 else 1.0
            nt_s = flip * nt
            for k in range(n_ir):
                if ir_ca[k] * alpha + ir_sa[k] * beta < tau:
                    continue
                dx = c * ir_ca[k] - s * ir_sa[k]
                dy = s * ir_ca[k] + c * ir_sa[k]
                if general:
                    verdict, t, err = _bounded_hit(dx, dy, wx, wy, ex, ey, nt, e_d, e_u, reach_cut)
                else:
                    d_abs = flip * (dx * ey - dy * ex)
                    nu_s = flip * (wx * dy - wy * dx)
                    if nu_s + e_u < -1e-300 or nu_s - e_u > (d_abs + e_d) * (1.0 + 1e-12):
                        continue  # u < 0 or u > 1: past an end of the wall
                    t = err = 0.0
                    if nu_s - e_u < 0.0 or nu_s + e_u > d_abs - e_d:
                        verdict = 2  # too near an end of the wall to tell
                    else:
                        verdict = 1
                        inv = 1.0 / d_abs
                        t = nt_s * inv
                        err = t * (2.0 * e_d * inv + 1e-14)
                if verdict == 1:
                    t_lo[k] = min(t_lo[k], t - err)
                    t_hi[k] = min(t_hi[k], t + err)
                    if state[k] == 0:
                        state[k] = 1
                elif verdict == 2:
                    state[k] = 2
    for k in range(n_ir):
        act = 0.0
        if state[k] == 1:
            act = _bounded_reading(t_lo[k], t_hi[k], radius, ir_range, inv_range, reach_cut)
        if state[k] == 2 or act < 0.0:
            t = exact_ray(x, y, th + ir_angles[k], walls, near_items, lo, hi)
            act = ir_activation(t, radius, ir_range)
        out[k] = act
        if act > best:
            best = act
    return best


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def ir_ranges(  # pragma: no cover - compiled
    w: World, x: float, y: float, th: float, ranges: np.ndarray
) -> None:
    """The IR ranges (for ir_scan) of a rover at (x, y, th) into ranges (K,): each beam's
    distance from the centre to the nearest wall, the oracle's way, +inf out of range."""
    walls = w.walls
    near_items = w.near_items
    ir_angles = w.ir_angles
    radius = w.radius
    ir_range = w.ir_range
    cell = cell_of(x, y, w.gx0, w.gy0, w.inv_near, w.nx, w.ny)
    lo = w.near_start[cell]
    hi = w.near_start[cell + 1]
    for k in range(ir_angles.shape[0]):
        t = exact_ray(x, y, th + ir_angles[k], walls, near_items, lo, hi)
        ranges[k] = t if t - radius <= ir_range else np.inf


__all__ = ["exact_ray", "ir_activation", "ir_ranges", "sense_ir"]
