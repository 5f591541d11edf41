"""The fast engine: the numpy engine's rules (fb_sim.engine) compiled with numba.

    evaluate_genomes_fast(arena, task, genomes, record_trajectories=False, rover=None)

takes and returns what `fb_sim.engine.evaluate_genomes` does (EpisodeResults; GenomeError,
UnknownTaskError, ValueError for a rover without 16 inputs) and its numbers are the numpy engine's
bit for bit: F1, F2, target times, lights, steps, crashes and every pose (test/test_fast_engine.py
checks it on every task of the shipped arena, on slanted walls, an open arena and other rover
layouts). The numpy engine stays the reference. `warm_up()` compiles the kernels, or loads them
from numba's on-disk cache (__pycache__ beside this file, or numba's user cache directory when
that is read-only): about 10 s the first time, 0.4 s after.

How it runs: one episode per genome, every step in compiled code. The genomes are shared out to
the threads (prange over numba's threads, one shared atomic counter, so the threads finish
together however unequal the episodes); each thread runs LANES episodes interleaved, stage by
stage (IR, light, network, move, collision and lights), because one episode alone is one long
chain of dependent operations and the CPU can overlap independent lanes. An episode that ends
(crash, finish, max_steps) frees its lane at once; a rover that has come to rest (the same pose
after a step, no light reached: every later step is the same step) has its episode completed by
adding that step's F1 and F2 terms once per remaining step, as the reference's sums do.

How it stays exact while doing less work: every shortcut decides only what it can prove with an
error bound, and hands everything else to the reference's own arithmetic.
- Near walls: a grid over the arena lists per cell the walls within the body radius (collision
  candidates) and within radius + IR range (IR candidates) of any point of the cell, plus a
  margin; a wall left out cannot touch the body or give an IR reading.
- Line of sight: a coarser grid marks each (cell, light) visible from every point of the cell,
  blocked from every point (a wall crosses every segment cell -> light well inside both), or
  undecided, with the few walls that need the reference's crossing test.
- IR beams: the reference traces beam k along (cos, sin)(theta + k 360/K deg); those sin/cos
  pairs were most of a step's cost. The heading's (cos, sin) is carried from the arc integration
  (which computes cos/sin(theta + phi/2) anyway) and rotated: within ~1e-14 (a bound that grows
  with |theta|) of the reference's directions. A beam only tests the walls whose line it meets
  within reach (a dot product with the wall's normal); each test is a proven hit (distance
  within an interval), a proven miss, or undecided; the reading is kept when nothing was
  undecided and both ends of the reading's interval round to the same float32 (activations are
  float32), otherwise the beam is traced the reference's way (about 1 beam in 5,000).
- Light cones: the sensed light is in cone k iff its angle to the cone's axis is within half the
  cone width; a dot product decides that unless the light is within ~1e-13 rad of a cone edge,
  where the reference's atan2 and modulo do (never seen to happen; there this engine's libm
  atan2 can differ from numpy's arctan2 in the last bit, the one place the two could part).
- Everything else (the network's sums in the reference's order and libm tanh, clamping, the
  arc, collision distances, lights, F1, F2) is the reference's arithmetic in its order of
  operations; fastmath is off, so LLVM neither reassociates nor fuses.
`_run(..., exact_only=True)` turns the IR and cone shortcuts off (the tests compare both ways).

Per-(arena, task, rover) tables are built once (~0.05 s for the shipped arena) and cached by
content; the default rover is read once (its file is read again only if it changes).
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.extending import intrinsic

from fb_controller.genome import GENOME_LENGTH, validate_genomes
from fb_controller.rover import RoverSpec, default_rover_path, load_rover
from fb_sim.arena import Arena, Task, parse_arena
from fb_sim.engine import EpisodeResults

TWO_PI = 2.0 * math.pi
PI = math.pi

NEAR_CELL = 0.01
"""Cell size (m) of the grid that lists each cell's near walls (at most MAX_CELLS cells)."""
LOS_CELL = 0.02
"""Cell size (m) of the line-of-sight grid (at most MAX_CELLS cells)."""
MAX_CELLS = 40_000
LOS_WORK = 20_000_000
"""At most this many (cell, light, wall) classifications for the line-of-sight table (~0.5 s)."""
LANES = 4
"""Episodes run interleaved in each thread."""
GRID_PAD = 1e-6
"""Cells are classified as rectangles grown by this much (m), so that rounding in the lookup of a
point's cell can never put it outside the rectangle its cell was classified for."""
LIST_MARGIN = 1e-6
"""Walls listed near a cell: within the distance of interest plus this margin (m)."""
LOS_EPS = 1e-6
"""A wall blocks a whole cell only if every corner's crossing parameters are this far inside."""

VISIBLE = 0
BLOCKED = 1
UNDECIDED = 2

# indices of the float parameters
P_RADIUS, P_IR_RANGE, P_LIGHT_RANGE, P_HALF_FOV, P_VMAX, P_WHEELBASE, P_DURATION = range(7)
P_REWARD, P_X0, P_Y0, P_TH0, P_GX0, P_GY0, P_INV_NEAR, P_INV_LOS, P_COS_HF, P_SIN_HF = range(7, 17)
# indices of the integer parameters
I_MAX_STEPS, I_SOURCE, I_RECORD, I_NX, I_NY, I_LNX, I_LNY, I_EXACT, I_CONE_DOT = range(9)


# --------------------------------------------------------------------------- per-arena data


@njit(cache=True)
def _segments_meet(
    ax: float, ay: float, bx: float, by: float, cx: float, cy: float, dx: float, dy: float
):  # pragma: no cover - compiled
    """Whether segments ab and cd meet (touching counts), in exact-enough float arithmetic for
    the conservative classification below (only used with margins)."""
    rx = bx - ax
    ry = by - ay
    sx = dx - cx
    sy = dy - cy
    denom = rx * sy - ry * sx
    if denom == 0.0:
        return False
    qx = cx - ax
    qy = cy - ay
    t = (qx * sy - qy * sx) / denom
    u = (qx * ry - qy * rx) / denom
    return 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0


@njit(cache=True)
def _point_segment(
    px: float, py: float, ax: float, ay: float, bx: float, by: float
):  # pragma: no cover - compiled
    ex = bx - ax
    ey = by - ay
    s = ((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey)
    s = min(max(s, 0.0), 1.0)
    qx = px - (ax + s * ex)
    qy = py - (ay + s * ey)
    return math.sqrt(qx * qx + qy * qy)


@njit(cache=True)
def _segment_rect_distance(
    ax: float, ay: float, bx: float, by: float, x0: float, y0: float, x1: float, y1: float
):  # pragma: no cover - compiled
    """Euclidean distance between segment ab and the rectangle [x0, x1] x [y0, y1]."""
    for px, py in ((ax, ay), (bx, by)):
        if x0 <= px <= x1 and y0 <= py <= y1:
            return 0.0
    corners = ((x0, y0), (x1, y0), (x1, y1), (x0, y1))
    for k in range(4):
        cx, cy = corners[k]
        dx, dy = corners[(k + 1) % 4]
        if _segments_meet(ax, ay, bx, by, cx, cy, dx, dy):
            return 0.0
    best = np.inf
    for px, py in ((ax, ay), (bx, by)):
        qx = max(x0 - px, 0.0, px - x1)
        qy = max(y0 - py, 0.0, py - y1)
        best = min(best, math.sqrt(qx * qx + qy * qy))
    for k in range(4):
        cx, cy = corners[k]
        best = min(best, _point_segment(cx, cy, ax, ay, bx, by))
    return best


@njit(cache=True)
def _cell_rect(
    ix: int, iy: int, gx0: float, gy0: float, cell: float
):  # pragma: no cover - compiled
    """Cell (ix, iy)'s rectangle, grown by GRID_PAD: (x0, y0, x1, y1)."""
    return (
        gx0 + ix * cell - GRID_PAD,
        gy0 + iy * cell - GRID_PAD,
        gx0 + (ix + 1) * cell + GRID_PAD,
        gy0 + (iy + 1) * cell + GRID_PAD,
    )


@njit(cache=True)
def _near_lists(
    raw: np.ndarray, gx0: float, gy0: float, cell: float, nx: int, ny: int, distance: float
):  # pragma: no cover - compiled
    """Per cell (row-major, then one extra 'everywhere' cell listing every wall, for points
    outside the grid), the walls within `distance` + LIST_MARGIN of the cell's rectangle, as CSR:
    the walls of cell c are items[starts[c]:starts[c + 1]]."""
    n_walls = raw.shape[0]
    n_cells = nx * ny
    starts = np.zeros(n_cells + 2, dtype=np.int64)
    for sweep in range(2):  # count, then fill
        if sweep == 1:
            for c in range(n_cells + 1):
                starts[c + 1] += starts[c]
            items = np.empty(starts[n_cells + 1], dtype=np.int64)
            fill = starts[:-1].copy()
        for iy in range(ny):
            for ix in range(nx):
                c = iy * nx + ix
                x0, y0, x1, y1 = _cell_rect(ix, iy, gx0, gy0, cell)
                for m in range(n_walls):
                    d = _segment_rect_distance(
                        raw[m, 0], raw[m, 1], raw[m, 2], raw[m, 3], x0, y0, x1, y1
                    )
                    if d <= distance + LIST_MARGIN:
                        if sweep == 0:
                            starts[c + 1] += 1
                        else:
                            items[fill[c]] = m
                            fill[c] += 1
        for m in range(n_walls):
            if sweep == 0:
                starts[n_cells + 1] += 1
            else:
                items[fill[n_cells]] = m
                fill[n_cells] += 1
    return starts, items


@njit(cache=True)
def _separated(
    nx_: float,
    ny_: float,
    px: np.ndarray,
    py: np.ndarray,
    ax: float,
    ay: float,
    bx: float,
    by: float,
):  # pragma: no cover - compiled
    """Whether the points (px, py) and the segment ab project onto the axis (nx_, ny_) with a gap
    of more than LIST_MARGIN between them."""
    length = math.sqrt(nx_ * nx_ + ny_ * ny_)
    if length == 0.0:
        return False
    lo = np.inf
    hi = -np.inf
    for k in range(px.shape[0]):
        v = px[k] * nx_ + py[k] * ny_
        lo = min(lo, v)
        hi = max(hi, v)
    wa = ax * nx_ + ay * ny_
    wb = bx * nx_ + by * ny_
    margin = LIST_MARGIN * length
    return min(wa, wb) > hi + margin or max(wa, wb) < lo - margin


@njit(cache=True)
def _wall_vs_cell(
    ax: float, ay: float, bx: float, by: float, px: np.ndarray, py: np.ndarray
):  # pragma: no cover - compiled
    """How wall ab relates to the segments from the points of a cell to a light; px, py (5,): the
    cell's four corners, then the light. VISIBLE: the wall meets none of the segments (with a
    margin); BLOCKED: it meets every one, well inside both; otherwise UNDECIDED."""
    # every segment cell -> light lies in the convex hull of the corners and the light: a
    # separating axis (the wall's normal, or the normal of a line through two of the five
    # points: the hull's edges are among them) proves that the wall meets none
    if _separated(-(by - ay), bx - ax, px, py, ax, ay, bx, by):
        return VISIBLE
    for i in range(5):
        for j in range(i + 1, 5):
            if _separated(-(py[j] - py[i]), px[j] - px[i], px, py, ax, ay, bx, by):
                return VISIBLE
    # blocked from every point: the crossing parameters (t along corner -> light, u along the
    # wall) well inside (0, 1) at the four corners, with one sign of the denominator; the set of
    # such points is convex (a wedge from the light cut by two lines parallel to the wall), so
    # the whole cell is then blocked
    lx = px[4]
    ly = py[4]
    ex = bx - ax
    ey = by - ay
    sign = 0.0
    for k in range(4):
        dx = lx - px[k]
        dy = ly - py[k]
        wx = ax - px[k]
        wy = ay - py[k]
        denom = dx * ey - dy * ex
        if abs(denom) < 1e-6:
            return UNDECIDED
        if sign == 0.0:
            sign = 1.0 if denom > 0.0 else -1.0
        elif (denom > 0.0) != (sign > 0.0):
            return UNDECIDED
        t = (wx * ey - wy * ex) / denom
        u = (wx * dy - wy * dx) / denom
        if not (LOS_EPS <= t <= 1.0 - LOS_EPS and LOS_EPS <= u <= 1.0 - LOS_EPS):
            return UNDECIDED
    return BLOCKED


@njit(cache=True)
def _los_tables(
    raw: np.ndarray,
    lights: np.ndarray,
    gx0: float,
    gy0: float,
    cell: float,
    nx: int,
    ny: int,
    light_range: float,
):  # pragma: no cover
    """Per (cell, light) (row c * L + light; the last cell is 'everywhere'): status VISIBLE,
    BLOCKED or UNDECIDED, and for UNDECIDED the walls to test with the exact crossing, as CSR
    over the rows."""
    n_walls = raw.shape[0]
    n_lights = lights.shape[0]
    n_cells = nx * ny
    rows = (n_cells + 1) * n_lights
    status = np.full(rows, UNDECIDED, dtype=np.int8)
    verdicts = np.empty(n_walls, dtype=np.int8)
    px = np.empty(5)
    py = np.empty(5)
    starts = np.zeros(rows + 1, dtype=np.int64)
    for sweep in range(2):  # count, then fill
        if sweep == 1:
            for r in range(rows):
                starts[r + 1] += starts[r]
            items = np.empty(starts[rows], dtype=np.int64)
        for iy in range(ny):
            for ix in range(nx):
                c = iy * nx + ix
                x0, y0, x1, y1 = _cell_rect(ix, iy, gx0, gy0, cell)
                px[0] = x0
                py[0] = y0
                px[1] = x1
                py[1] = y0
                px[2] = x1
                py[2] = y1
                px[3] = x0
                py[3] = y1
                for li in range(n_lights):
                    row = c * n_lights + li
                    lx = lights[li, 0]
                    ly = lights[li, 1]
                    qx = max(x0 - lx, 0.0, lx - x1)
                    qy = max(y0 - ly, 0.0, ly - y1)
                    if math.sqrt(qx * qx + qy * qy) > light_range + LIST_MARGIN:
                        status[row] = VISIBLE  # out of range from the whole cell: never asked
                        continue
                    px[4] = lx
                    py[4] = ly
                    blocked = False
                    n_undecided = 0
                    for m in range(n_walls):
                        verdicts[m] = _wall_vs_cell(
                            raw[m, 0], raw[m, 1], raw[m, 2], raw[m, 3], px, py
                        )
                        if verdicts[m] == BLOCKED:
                            blocked = True
                            break
                        if verdicts[m] == UNDECIDED:
                            n_undecided += 1
                    if blocked:
                        status[row] = BLOCKED
                    elif n_undecided == 0:
                        status[row] = VISIBLE
                    elif sweep == 0:
                        starts[row + 1] = n_undecided
                    else:
                        p = starts[row]
                        for m in range(n_walls):
                            if verdicts[m] == UNDECIDED:
                                items[p] = m
                                p += 1
        for li in range(n_lights):
            row = n_cells * n_lights + li
            if sweep == 0:
                starts[row + 1] = n_walls
            else:
                for m in range(n_walls):
                    items[starts[row] + m] = m
    return status, starts, items


# --------------------------------------------------------------------------- the kernel


@intrinsic
def _take_next(typingctx: object, counter: object):  # pragma: no cover - compiled
    """Atomically counter[0] += 1, returning the old value (threads share out the genomes)."""
    sig = types.int64(counter)

    def codegen(context: object, builder: object, signature: object, args: object):
        array = context.make_array(signature.args[0])(context, builder, args[0])
        one = ir.Constant(ir.IntType(64), 1)
        return builder.atomic_rmw("add", array.data, one, "monotonic")

    return sig, codegen


@njit(cache=True, nogil=True, error_model="numpy")
def _cell(
    x: float, y: float, gx0: float, gy0: float, inv: float, nx: int, ny: int
):  # pragma: no cover - compiled
    """The grid cell holding (x, y), row-major; nx * ny (the 'everywhere' cell) outside."""
    fx = (x - gx0) * inv
    fy = (y - gy0) * inv
    if fx >= 0.0 and fy >= 0.0 and fx < nx and fy < ny:
        return int(fy) * nx + int(fx)
    return nx * ny


@njit(cache=True, nogil=True, error_model="numpy")
def _ir_activation(t: float, radius: float, ir_range: float):  # pragma: no cover - compiled
    """The reference's IR activation for the nearest hit at t (m from the centre; inf: none)."""
    gap = t - radius
    if gap <= ir_range:
        return np.float64(np.float32(min(max(1.0 - gap / ir_range, 0.0), 1.0)))
    return 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def _exact_ray(
    x: float, y: float, angle: float, walls: np.ndarray, items: np.ndarray, lo: int, hi: int
):  # pragma: no cover - compiled
    """The reference's ray trace: distance along `angle` to the nearest of walls items[lo:hi]."""
    dx = math.cos(angle)
    dy = math.sin(angle)
    best = np.inf
    for j in range(lo, hi):
        m = items[j]
        wx = walls[m, 0] - x
        wy = walls[m, 1] - y
        ex = walls[m, 2]
        ey = walls[m, 3]
        denom = dx * ey - dy * ex
        if denom == 0.0:
            continue
        t = (wx * ey - wy * ex) / denom
        u = (wx * dy - wy * dx) / denom
        if t >= 0.0 and u >= 0.0 and u <= 1.0 and t < best:
            best = t
    return best


@njit(cache=True, nogil=True, error_model="numpy")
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
):  # pragma: no cover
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


@njit(cache=True, nogil=True, error_model="numpy")
def _bounded_reading(
    t_lo: float, t_hi: float, radius: float, ir_range: float, inv_range: float, reach_cut: float
):  # pragma: no cover
    """The reference's IR activation for a distance in [t_lo, t_hi] (see _bounded_hit), or -1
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


@njit(cache=True, nogil=True, error_model="numpy")
def _same(a: float, b: float):  # pragma: no cover - compiled
    """a and b are the same float, zeros' signs included."""
    return a == b and (a != 0.0 or math.copysign(1.0, a) == math.copysign(1.0, b))


@njit(cache=True, nogil=True, error_model="numpy")
def _lanes(  # pragma: no cover - compiled
    counter: np.ndarray,
    n_lanes: int,
    genomes: np.ndarray,
    walls: np.ndarray,
    lights: np.ndarray,
    ir_angles: np.ndarray,
    ir_ca: np.ndarray,
    ir_sa: np.ndarray,
    light_angles: np.ndarray,
    li_ca: np.ndarray,
    li_sa: np.ndarray,
    params: np.ndarray,
    iparams: np.ndarray,
    near_start: np.ndarray,
    near_items: np.ndarray,
    col_start: np.ndarray,
    col_items: np.ndarray,
    los_status: np.ndarray,
    los_start: np.ndarray,
    los_items: np.ndarray,
    traj: np.ndarray,
    out_f: np.ndarray,
    out_i: np.ndarray,
):
    """One thread's work: episodes n_lanes at a time, each lane taking the next genome not yet
    taken by any thread (counter[0]) as soon as its episode ends. Each step runs stage by stage
    over the lanes, so that their independent work overlaps in the CPU (one episode alone is
    one long chain of dependent operations)."""
    radius = params[P_RADIUS]
    ir_range = params[P_IR_RANGE]
    inv_range = 1.0 / ir_range
    light_range = params[P_LIGHT_RANGE]
    half_fov = params[P_HALF_FOV]
    vmax = params[P_VMAX]
    wheelbase = params[P_WHEELBASE]
    duration = params[P_DURATION]
    light_reward = params[P_REWARD]
    gx0 = params[P_GX0]
    gy0 = params[P_GY0]
    inv_near = params[P_INV_NEAR]
    inv_los = params[P_INV_LOS]
    cos_hf = params[P_COS_HF]
    sin_hf = params[P_SIN_HF]
    max_steps = iparams[I_MAX_STEPS]
    is_source = iparams[I_SOURCE] != 0
    record = iparams[I_RECORD] != 0
    nx = iparams[I_NX]
    ny = iparams[I_NY]
    lnx = iparams[I_LNX]
    lny = iparams[I_LNY]
    exact_only = iparams[I_EXACT] != 0
    cone_dot = iparams[I_CONE_DOT] != 0 and not exact_only
    reach_cut = (radius + ir_range) * (1.0 + 1e-12) + 1e-12
    inv_reach = 1.0 / reach_cut
    reach_q = radius * radius * (1.0 + 1e-9)  # beyond: sqrt(q) > radius, not reached
    n = genomes.shape[0]
    n_lights = lights.shape[0]
    n_ir = ir_angles.shape[0]
    n_light = light_angles.shape[0]
    n_in = n_ir + n_light
    G = n_lanes

    # lane state
    gid = np.full(G, -1, dtype=np.int64)
    active = np.zeros(G, dtype=np.bool_)
    xs = np.zeros(G)
    ys = np.zeros(G)
    ths = np.zeros(G)
    cs = np.ones(G)
    ss = np.zeros(G)
    old_x = np.zeros(G)
    old_y = np.zeros(G)
    old_th = np.zeros(G)
    steps = np.zeros(G, dtype=np.int64)
    reached = np.zeros(G, dtype=np.int64)
    next_light = np.zeros(G, dtype=np.int64)
    f1_sum = np.zeros(G)
    f2_sum = np.zeros(G)
    f1_now = np.zeros(G)
    ir_max = np.zeros(G)
    lefts = np.zeros(G)
    rights = np.zeros(G)
    z_l = np.zeros(G)
    z_r = np.zeros(G)
    lit = np.zeros((G, n_lights), dtype=np.bool_)
    inputs = np.zeros((G, n_in))
    weights = np.zeros((G, GENOME_LENGTH))
    # scratch
    t_lo = np.empty(n_ir)
    t_hi = np.empty(n_ir)
    state = np.zeros(n_ir, dtype=np.int64)
    order = np.empty(n_lights, dtype=np.int64)
    cand = np.empty(n_lights)

    n_active = 0
    drained = False  # no genome left to take
    while True:
        # ---- idle lanes take the next genomes
        for lane in range(G):
            if active[lane] or drained:
                continue
            g = _take_next(counter)
            if g >= n:
                drained = True
                break
            gid[lane] = g
            active[lane] = True
            n_active += 1
            for i in range(GENOME_LENGTH):
                weights[lane, i] = genomes[g, i]
            x = params[P_X0]
            y = params[P_Y0]
            th = params[P_TH0]
            xs[lane] = x
            ys[lane] = y
            ths[lane] = th
            cs[lane] = math.cos(th)
            ss[lane] = math.sin(th)
            steps[lane] = 0
            reached[lane] = 0
            next_light[lane] = -1 if is_source else 0
            f1_sum[lane] = 0.0
            f2_sum[lane] = 0.0
            for i in range(n_lights):
                lit[lane, i] = is_source or i == 0
            if record:
                traj[g, 0, 0] = x
                traj[g, 0, 1] = y
                traj[g, 0, 2] = th
        if n_active == 0:
            break

        # ---- IR: each beam's nearest wall among the cell's near walls
        for lane in range(G):
            if not active[lane]:
                continue
            x = xs[lane]
            y = ys[lane]
            th = ths[lane]
            c = cs[lane]
            s = ss[lane]
            cell = _cell(x, y, gx0, gy0, inv_near, nx, ny)
            lo = near_start[cell]
            hi = near_start[cell + 1]
            best = 0.0
            if hi == lo:
                for k in range(n_ir):
                    inputs[lane, k] = 0.0
                ir_max[lane] = 0.0
                continue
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
                    # the signed distance from the centre to the wall's line: a beam whose
                    # direction makes too small a dot product with the normal towards the line
                    # meets it (if at all) beyond the range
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
                    # a candidate beam points towards the line (denominator = -|e| dot(d, n),
                    # of sign -sign(h)) and meets it at t > 0 within about the range: unless the
                    # centre is almost on the line, only u's bounds remain to be decided
                    general = tau <= 1e-6
                    flip = -1.0 if h > 0.0 else 1.0
                    nt_s = flip * nt
                    for k in range(n_ir):
                        if ir_ca[k] * alpha + ir_sa[k] * beta < tau:
                            continue
                        dx = c * ir_ca[k] - s * ir_sa[k]
                        dy = s * ir_ca[k] + c * ir_sa[k]
                        if general:
                            verdict, t, err = _bounded_hit(
                                dx, dy, wx, wy, ex, ey, nt, e_d, e_u, reach_cut
                            )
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
                    t = _exact_ray(x, y, th + ir_angles[k], walls, near_items, lo, hi)
                    act = _ir_activation(t, radius, ir_range)
                inputs[lane, k] = act
                if act > best:
                    best = act
            ir_max[lane] = best

        # ---- light: the nearest lit light in range and in sight (ties: the lower index)
        for lane in range(G):
            if not active[lane]:
                continue
            x = xs[lane]
            y = ys[lane]
            lcell = _cell(x, y, gx0, gy0, inv_los, lnx, lny)
            n_cand = 0
            for i in range(n_lights):
                if lit[lane, i] and los_status[lcell * n_lights + i] != BLOCKED:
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
            seen = -1
            seen_d = 0.0
            for q in range(n_cand):
                i = order[q]
                row = lcell * n_lights + i
                visible = True
                if los_status[row] == UNDECIDED:
                    sdx = lights[i, 0] - x
                    sdy = lights[i, 1] - y
                    for j in range(los_start[row], los_start[row + 1]):
                        m = los_items[j]
                        wx = walls[m, 0] - x
                        wy = walls[m, 1] - y
                        ex = walls[m, 2]
                        ey = walls[m, 3]
                        denom = sdx * ey - sdy * ex
                        if denom == 0.0:
                            continue
                        t = (wx * ey - wy * ex) / denom
                        u = (wx * sdy - wy * sdx) / denom
                        if t >= 0.0 and t <= 1.0 and u >= 0.0 and u <= 1.0:
                            visible = False
                            break
                if visible:
                    seen = i
                    seen_d = cand[q]
                    break
            for k in range(n_light):
                inputs[lane, n_ir + k] = 0.0
            if seen >= 0:
                th = ths[lane]
                act = np.float64(np.float32(1.0 - seen_d / light_range))
                ldx = lights[seen, 0] - x
                ldy = lights[seen, 1] - y
                decided = False
                if cone_dot:
                    # bounds on the reference's error in the cone offset (atan2, the
                    # subtractions and the modulo: they grow with |theta|) and on the axes'
                    c = cs[lane]
                    s = ss[lane]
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
                            inputs[lane, n_ir + k] = act
                        elif dot > threshold - margin:
                            decided = False
                            break
                if not decided:
                    relative = math.atan2(ldy, ldx) - th
                    for k in range(n_light):
                        off = (relative - light_angles[k] + PI) % TWO_PI - PI
                        inputs[lane, n_ir + k] = act if abs(off) <= half_fov else 0.0

        # ---- network: the reference's sums in its order
        for lane in range(G):
            if not active[lane]:
                continue
            v = inputs[lane, 0]
            h0 = v * weights[lane, 0]
            h1 = v * weights[lane, 1]
            h2 = v * weights[lane, 2]
            for i in range(1, n_in):
                v = inputs[lane, i]
                h0 = h0 + v * weights[lane, 3 * i]
                h1 = h1 + v * weights[lane, 3 * i + 1]
                h2 = h2 + v * weights[lane, 3 * i + 2]
            pl = h0 * weights[lane, 48]
            pl = pl + h1 * weights[lane, 50]
            pl = pl + h2 * weights[lane, 52]
            pr = h0 * weights[lane, 49]
            pr = pr + h1 * weights[lane, 51]
            pr = pr + h2 * weights[lane, 53]
            slope = weights[lane, 54]
            z_l[lane] = 0.5 * (slope * pl)
            z_r[lane] = 0.5 * (slope * pr)
        for lane in range(G):
            if not active[lane]:
                continue
            zl = z_l[lane]
            zr = z_r[lane]
            out_l = 0.5 * (zl if zl == 0.0 else math.tanh(zl))  # tanh(+-0) = +-0
            out_r = 0.5 * (zr if zr == 0.0 else math.tanh(zr))
            left = min(max(out_l * 0.01, -vmax), vmax)
            right = min(max(out_r * 0.01, -vmax), vmax)
            lefts[lane] = left
            rights[lane] = right
            f1_now[lane] = (
                abs(left + right)
                / (2.0 * vmax)
                * (1.0 - math.sqrt(abs(left - right) / (2.0 * vmax)))
                * (1.0 - ir_max[lane])
            )

        # ---- move along the arc; carry the heading's (cos, sin) to the next sensing
        for lane in range(G):
            if not active[lane]:
                continue
            left = lefts[lane]
            right = rights[lane]
            x = xs[lane]
            y = ys[lane]
            th = ths[lane]
            linear = (left + right) / 2.0
            turn = (right - left) / wheelbase * duration
            half = turn / 2.0
            if half == 0.0:
                sh = 0.0
                sinc = 1.0
            else:
                sh = math.sin(half)
                sinc = sh / half
            chord = linear * duration * sinc
            direction = th + half
            cd = math.cos(direction)
            sd = math.sin(direction)
            old_x[lane] = x
            old_y[lane] = y
            old_th[lane] = th
            xs[lane] = x + chord * cd
            ys[lane] = y + chord * sd
            ths[lane] = th + turn
            if half == 0.0:
                cs[lane] = cd
                ss[lane] = sd
            else:
                ch = math.sqrt(1.0 - sh * sh) if abs(half) < 1.5 else math.cos(half)
                cs[lane] = cd * ch - sd * sh
                ss[lane] = sd * ch + cd * sh
            steps[lane] += 1

        # ---- collision, lights, f2, the episode's end; an ended lane takes the next genome
        for lane in range(G):
            if not active[lane]:
                continue
            g = gid[lane]
            x = xs[lane]
            y = ys[lane]
            th = ths[lane]
            step = steps[lane]
            crashed = False
            cell = _cell(x, y, gx0, gy0, inv_near, nx, ny)
            for j in range(col_start[cell], col_start[cell + 1]):
                m = col_items[j]
                px = walls[m, 0]
                py = walls[m, 1]
                ex = walls[m, 2]
                ey = walls[m, 3]
                sp = ((x - px) * ex + (y - py) * ey) / walls[m, 4]
                sp = min(max(sp, 0.0), 1.0)
                ax = x - (px + sp * ex)
                ay = y - (py + sp * ey)
                if math.sqrt(ax * ax + ay * ay) <= radius:
                    crashed = True
                    break
            if record:
                traj[g, step, 0] = x
                traj[g, step, 1] = y
                traj[g, step, 2] = th
            finished = False
            ended = crashed
            simulated = step
            if not crashed:
                # one pass over the lit lights: reached ones go off; the closest of the others
                # by squared distance (sqrt is monotonic: the sqrt of the least square is the
                # least distance, as the reference takes it); sqrt only where reaching is
                # possible
                any_reached = False
                closest_q = np.inf
                for i in range(n_lights):
                    if lit[lane, i]:
                        ldx = lights[i, 0] - x
                        ldy = lights[i, 1] - y
                        q = ldx * ldx + ldy * ldy
                        if q <= reach_q and math.sqrt(q) <= radius:
                            lit[lane, i] = False
                            any_reached = True
                            reached[lane] += 1
                        elif q < closest_q:
                            closest_q = q
                if any_reached:
                    if is_source:
                        finished = True
                        for i in range(n_lights):
                            if lit[lane, i]:
                                finished = False
                                break
                    else:
                        following = next_light[lane] + 1
                        if following < n_lights:
                            lit[lane, following] = True
                            next_light[lane] = following
                        else:
                            next_light[lane] = -1
                            finished = True
                    f2 = light_reward
                else:
                    closest = math.sqrt(closest_q) if closest_q < np.inf else 0.0
                    f2 = 1.0 / (1.0 + closest / 0.01)
                f1 = f1_now[lane]
                f1s = f1_sum[lane] + f1
                f2s = f2_sum[lane] + f2
                ended = finished or step >= max_steps
                if (
                    not ended
                    and not any_reached
                    and _same(x, old_x[lane])
                    and _same(y, old_y[lane])
                    and _same(th, old_th[lane])
                ):
                    # at rest: every later step is this step again (same state, same terms)
                    while step < max_steps:
                        step += 1
                        f1s += f1
                        f2s += f2
                    ended = True
                f1_sum[lane] = f1s
                f2_sum[lane] = f2s
            if not ended:
                continue
            # ---- the episode's results; the lane is free for the next genome
            if record:
                for k in range(simulated + 1, max_steps + 1):
                    traj[g, k, 0] = x
                    traj[g, k, 1] = y
                    traj[g, k, 2] = th
            out_f[g, 0] = f1_sum[lane] / max_steps
            out_f[g, 1] = f2_sum[lane] / max_steps
            out_f[g, 2] = step / max_steps if finished and not is_source else 1.0
            out_i[g, 0] = reached[lane]
            out_i[g, 1] = step - (1 if crashed else 0)
            out_i[g, 2] = 1 if crashed else 0
            out_i[g, 3] = simulated
            active[lane] = False
            n_active -= 1
            for i in range(n_in):
                inputs[lane, i] = 0.0


@njit(cache=True, parallel=True, error_model="numpy")
def _run_batch(  # pragma: no cover - compiled
    genomes: np.ndarray,
    walls: np.ndarray,
    lights: np.ndarray,
    ir_angles: np.ndarray,
    ir_ca: np.ndarray,
    ir_sa: np.ndarray,
    light_angles: np.ndarray,
    li_ca: np.ndarray,
    li_sa: np.ndarray,
    params: np.ndarray,
    iparams: np.ndarray,
    near_start: np.ndarray,
    near_items: np.ndarray,
    col_start: np.ndarray,
    col_items: np.ndarray,
    los_status: np.ndarray,
    los_start: np.ndarray,
    los_items: np.ndarray,
    traj: np.ndarray,
    out_f: np.ndarray,
    out_i: np.ndarray,
    n_threads: int,
    n_lanes: int,
):
    # the threads take genomes one at a time from a shared counter, so they finish together
    # however unequal the episodes (each genome's numbers do not depend on which thread ran it)
    counter = np.zeros(1, dtype=np.int64)
    for _ in prange(n_threads):
        _lanes(
            counter,
            n_lanes,
            genomes,
            walls,
            lights,
            ir_angles,
            ir_ca,
            ir_sa,
            light_angles,
            li_ca,
            li_sa,
            params,
            iparams,
            near_start,
            near_items,
            col_start,
            col_items,
            los_status,
            los_start,
            los_items,
            traj,
            out_f,
            out_i,
        )


# --------------------------------------------------------------------------- Python side


class _Prepared:
    """The kernel's per-(arena, task, rover) arrays, built once and cached."""

    def __init__(self, arena: Arena, task: Task, rover: RoverSpec) -> None:
        raw = np.ascontiguousarray(np.asarray(arena.walls, dtype=np.float64))
        ex = raw[:, 2] - raw[:, 0]
        ey = raw[:, 3] - raw[:, 1]
        length = np.sqrt(ex * ex + ey * ey)
        self.walls = np.ascontiguousarray(
            np.stack(
                [raw[:, 0], raw[:, 1], ex, ey, ex * ex + ey * ey, -ey / length, ex / length], 1
            )
        )
        self.lights = np.ascontiguousarray(np.asarray(task.lights, dtype=np.float64))
        self.ir_angles = np.ascontiguousarray(rover.ir.angles, dtype=np.float64)
        self.light_angles = np.ascontiguousarray(rover.light.angles, dtype=np.float64)
        self.ir_ca = np.cos(self.ir_angles)
        self.ir_sa = np.sin(self.ir_angles)
        self.li_ca = np.cos(self.light_angles)
        self.li_sa = np.sin(self.light_angles)
        half_fov = rover.light.fov / 2.0
        reach = rover.radius + rover.ir.range

        points = np.concatenate([raw[:, :2], raw[:, 2:], self.lights, [arena.start[:2]]])
        lo = points.min(axis=0) - reach - 0.01
        hi = points.max(axis=0) + reach + 0.01
        extent = hi - lo
        area = extent[0] * extent[1]
        near_cell = max(NEAR_CELL, math.sqrt(area / MAX_CELLS))
        # the line-of-sight table costs cells x lights x walls classifications to build
        los_cells = min(MAX_CELLS, LOS_WORK // (len(self.lights) * len(raw)))
        los_cell = max(LOS_CELL, math.sqrt(area / max(los_cells, 1)))
        nx, ny = (math.ceil(v / near_cell) for v in extent)
        lnx, lny = (math.ceil(v / los_cell) for v in extent)
        self.near_start, self.near_items = _near_lists(raw, lo[0], lo[1], near_cell, nx, ny, reach)
        self.col_start, self.col_items = _near_lists(
            raw, lo[0], lo[1], near_cell, nx, ny, rover.radius
        )
        self.los_status, self.los_start, self.los_items = _los_tables(
            raw, self.lights, lo[0], lo[1], los_cell, lnx, lny, rover.light.range
        )
        self.params = np.array(
            [
                rover.radius,
                rover.ir.range,
                rover.light.range,
                half_fov,
                rover.max_wheel_speed,
                rover.wheelbase,
                arena.step_duration,
                arena.light_reward,
                *(float(v) for v in arena.start),
                lo[0],
                lo[1],
                1.0 / near_cell,
                1.0 / los_cell,
                math.cos(half_fov),
                math.sin(half_fov),
            ]
        )
        self.iparams = np.array(
            [arena.max_steps, task.is_source, 0, nx, ny, lnx, lny, 0, 0 < half_fov < 1.5],
            dtype=np.int64,
        )


_DEFAULT_ROVER: dict[tuple, RoverSpec] = {}


def _default_rover() -> RoverSpec:
    """The shipped rover, as load_rover() gives it, read again only if its file changed (reading
    the YAML costs more than evaluating a small batch)."""
    path = default_rover_path()
    stat = path.stat()
    key = (str(path), stat.st_mtime_ns, stat.st_size)
    rover = _DEFAULT_ROVER.get(key)
    if rover is None:
        _DEFAULT_ROVER.clear()
        rover = _DEFAULT_ROVER[key] = load_rover(path)
    return rover


_PREPARED: dict[tuple, _Prepared] = {}
_PREPARED_MAX = 32


def _prepare(arena: Arena, task: Task, rover: RoverSpec) -> _Prepared:
    """The kernel's arrays for (arena, task, rover), from a cache keyed by their content (arenas
    are often loaded afresh)."""
    key = (
        np.asarray(arena.walls, dtype=np.float64).tobytes(),
        np.asarray(task.lights, dtype=np.float64).tobytes(),
        tuple(float(v) for v in arena.start),
        float(arena.step_duration),
        int(arena.max_steps),
        float(arena.light_reward),
        bool(task.is_source),
        rover,
    )
    prepared = _PREPARED.get(key)
    if prepared is None:
        prepared = _Prepared(arena, task, rover)
        if len(_PREPARED) >= _PREPARED_MAX:
            _PREPARED.pop(next(iter(_PREPARED)))
        _PREPARED[key] = prepared
    return prepared


def _run(
    arena: Arena,
    task: Task | str,
    genomes: np.ndarray,
    record_trajectories: bool,
    rover: RoverSpec | None,
    exact_only: bool,
) -> tuple[EpisodeResults, np.ndarray]:
    """evaluate_genomes_fast's work, plus the steps each episode computed (an episode at rest
    repeats its last step without computing it) as (N,) int. exact_only: no IR or cone
    shortcut, every beam and cone the reference's way (for tests)."""
    array = np.ascontiguousarray(validate_genomes(genomes, GENOME_LENGTH))
    if isinstance(task, str):
        task = arena.task(task)
    rover = _default_rover() if rover is None else rover
    if rover.input_count != 16:
        raise ValueError(f"the paper's network needs 16 inputs, the rover has {rover.input_count}")
    prep = _prepare(arena, task, rover)
    n = array.shape[0]
    max_steps = arena.max_steps
    iparams = prep.iparams.copy()
    iparams[I_RECORD] = record_trajectories
    iparams[I_EXACT] = exact_only
    traj = np.empty((n, max_steps + 1, 3) if record_trajectories else (1, 1, 3))
    out_f = np.empty((n, 3))
    out_i = np.empty((n, 4), dtype=np.int64)
    _run_batch(
        array,
        prep.walls,
        prep.lights,
        prep.ir_angles,
        prep.ir_ca,
        prep.ir_sa,
        prep.light_angles,
        prep.li_ca,
        prep.li_sa,
        prep.params,
        iparams,
        prep.near_start,
        prep.near_items,
        prep.col_start,
        prep.col_items,
        prep.los_status,
        prep.los_start,
        prep.los_items,
        traj,
        out_f,
        out_i,
        max(1, min(numba.get_num_threads(), n)),
        LANES,
    )
    results = EpisodeResults(
        f1=out_f[:, 0].copy(),
        f2=out_f[:, 1].copy(),
        target_time=out_f[:, 2].copy(),
        lights_reached=out_i[:, 0].astype(np.intp),
        steps_survived=out_i[:, 1].astype(np.intp),
        crashed=out_i[:, 2].astype(bool),
        trajectories=traj if record_trajectories else None,
    )
    return results, out_i[:, 3].copy()


def evaluate_genomes_fast(
    arena: Arena,
    task: Task | str,
    genomes: np.ndarray,
    record_trajectories: bool = False,
    rover: RoverSpec | None = None,
) -> EpisodeResults:
    """One episode per genome (N, 55) on a task: fb_sim.engine.evaluate_genomes, compiled.

    Same arguments, results and errors: GenomeError for malformed genomes, UnknownTaskError for
    an unknown task name, ValueError for a rover without 16 inputs."""
    return _run(arena, task, genomes, record_trajectories, rover, exact_only=False)[0]


def warm_up() -> float:
    """Compile the kernels (or load them from numba's cache) with a tiny arena; seconds taken."""
    start = time.perf_counter()
    rover = _default_rover()
    box = [[0.0, 0.0, 0.5, 0.0], [0.5, 0.0, 0.5, 0.5], [0.5, 0.5, 0.0, 0.5], [0.0, 0.5, 0.0, 0.0]]
    arena = parse_arena(
        {
            "name": "warm-up",
            "walls": box,
            "start": {"x": 0.25, "y": 0.25, "theta": 0.0},
            "episode": {"step_duration": 5.0, "max_steps": 3, "light_reward": 50.0},
            "tasks": {"source": {"kind": "source", "lights": [[0.1, 0.1]]}},
        },
        "warm-up",
        rover,
    )
    genomes = np.full((2, GENOME_LENGTH), 0.5)
    for record in (False, True):
        evaluate_genomes_fast(arena, "source", genomes, record_trajectories=record, rover=rover)
    return time.perf_counter() - start


__all__ = ["evaluate_genomes_fast", "warm_up"]
