"""The world one rover lives in, as one value: `World`, the per-(arena, task, rover) tables that
every rule function takes (walls, lights, sensor directions, the body, the episode's numbers,
and the grids of near walls and line of sight that let the rules test only the walls that
matter).

    world_for(arena, task, rover) -> World       # built once (~0.05 s), cached by content
    default_rover() -> RoverSpec                  # the shipped rover, read once

The grids are conservative: a wall left out of a cell's list cannot touch the body or give an
IR reading anywhere in the cell, and a (cell, light) marked visible or blocked is so from every
point of the cell; everything undecided is left to the exact tests (fb_sim.rules.light).
- Near walls: per cell of a NEAR_CELL grid, the walls within the body radius (collision
  candidates) and within radius + IR range (IR candidates) of any point of the cell, plus a
  margin.
- Line of sight: per (cell of a coarser LOS_CELL grid, light), VISIBLE from every point of the
  cell, BLOCKED from every point (a wall crosses every segment cell -> light well inside both),
  or UNDECIDED, with the few walls that need the exact crossing test.
Points outside the grid fall in one extra 'everywhere' cell that lists every wall.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fb_common import detmath
from fb_controller.rover import RoverSpec, default_rover_path, load_rover
from fb_sim.arena import Arena, Task

NEAR_CELL = 0.01
"""Cell size (m) of the grid that lists each cell's near walls (at most MAX_CELLS cells)."""
LOS_CELL = 0.02
"""Cell size (m) of the line-of-sight grid (at most MAX_CELLS cells)."""
MAX_CELLS = 40_000
LOS_WORK = 20_000_000
"""At most this many (cell, light, wall) classifications for the line-of-sight table (~0.5 s)."""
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


class World(NamedTuple):
    """What the rule functions know of one (arena, task, rover); arrays are C-contiguous.

    walls (W, 7): x1, y1, ex = x2 - x1, ey = y2 - y1, ex^2 + ey^2, and the unit normal
    (-ey, ex) / |e|; lights (L, 2) m in the task's order; ir_angles, ir_ca, ir_sa (K,): the IR
    beams' directions from the heading (rad) and their cos, sin; light_angles, li_ca, li_sa (C,):
    the light cones' axes likewise. near_start, near_items / col_start, col_items (CSR, int64):
    each near-grid cell's IR and collision candidate walls; los_status (cells * L,) int8,
    los_start, los_items (CSR): the line-of-sight table.
    """

    walls: np.ndarray
    lights: np.ndarray
    ir_angles: np.ndarray
    ir_ca: np.ndarray
    ir_sa: np.ndarray
    light_angles: np.ndarray
    li_ca: np.ndarray
    li_sa: np.ndarray
    near_start: np.ndarray
    near_items: np.ndarray
    col_start: np.ndarray
    col_items: np.ndarray
    los_status: np.ndarray
    los_start: np.ndarray
    los_items: np.ndarray
    radius: float
    """Body radius, m (collision and reaching a light)."""
    ir_range: float
    """m from the body surface."""
    inv_ir_range: float
    """1 / ir_range."""
    reach_cut: float
    """Just beyond radius + ir_range (m from the centre): no IR reading from farther."""
    inv_reach: float
    """1 / reach_cut."""
    reach_q: float
    """Just beyond radius^2 (m^2): no light reached from a squared distance beyond."""
    light_range: float
    """m from the centre."""
    half_fov: float
    """Half a light cone's width, rad."""
    cos_hf: float
    sin_hf: float
    cone_dot: bool
    """The cones can be decided by a dot product (0 < half_fov < 1.5 rad)."""
    max_wheel_speed: float
    wheelbase: float
    step_duration: float
    light_reward: float
    max_steps: int
    is_source: bool
    x0: float
    y0: float
    theta0: float
    """The start pose."""
    gx0: float
    gy0: float
    """The grids' lower-left corner, m."""
    inv_near: float
    nx: int
    ny: int
    """1 / near cell size, and the near grid's cells per row and column."""
    inv_los: float
    lnx: int
    lny: int
    """The same for the line-of-sight grid."""


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def cell_of(
    x: float, y: float, gx0: float, gy0: float, inv: float, nx: int, ny: int
) -> int:  # pragma: no cover - compiled
    """The grid cell holding (x, y), row-major; nx * ny (the 'everywhere' cell) outside."""
    fx = (x - gx0) * inv
    fy = (y - gy0) * inv
    if fx >= 0.0 and fy >= 0.0 and fx < nx and fy < ny:
        return int(fy) * nx + int(fx)
    return nx * ny


# --------------------------------------------------------------------------- the grids


@njit(cache=True)
def _segments_meet(
    ax: float, ay: float, bx: float, by: float, cx: float, cy: float, dx: float, dy: float
) -> bool:  # pragma: no cover - compiled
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
def point_segment_distance(
    px: float, py: float, ax: float, ay: float, bx: float, by: float
) -> float:  # pragma: no cover - compiled
    """Distance from (px, py) to the segment from (ax, ay) to (bx, by), m."""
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
) -> float:  # pragma: no cover - compiled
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
        best = min(best, point_segment_distance(cx, cy, ax, ay, bx, by))
    return best


@njit(cache=True)
def _cell_rect(
    ix: int, iy: int, gx0: float, gy0: float, cell: float
) -> tuple[float, float, float, float]:  # pragma: no cover - compiled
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
) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - compiled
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
) -> bool:  # pragma: no cover - compiled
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
) -> int:  # pragma: no cover - compiled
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
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover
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


# --------------------------------------------------------------------------- building, caching


_BuildArgs = tuple[np.ndarray, np.ndarray, tuple[float, ...], RoverSpec, float, int, float, bool]


def _build_args(arena: Arena, task: Task, rover: RoverSpec) -> _BuildArgs:
    """_build's arguments for (arena, task, rover)."""
    return (
        np.asarray(arena.walls, dtype=np.float64),
        np.asarray(task.lights, dtype=np.float64),
        tuple(float(v) for v in arena.start),
        rover,
        float(arena.step_duration),
        int(arena.max_steps),
        float(arena.light_reward),
        bool(task.is_source),
    )


def build_world(arena: Arena, task: Task, rover: RoverSpec) -> World:
    """The tables of (arena, task, rover), built afresh (world_for caches them)."""
    return _build(*_build_args(arena, task, rover))


def _build(
    wall_rows: np.ndarray,
    light_rows: np.ndarray,
    start: tuple[float, ...],
    rover: RoverSpec,
    step_duration: float,
    max_steps: int,
    light_reward: float,
    is_source: bool,
) -> World:
    raw = np.ascontiguousarray(wall_rows, dtype=np.float64).reshape(-1, 4)
    ex = raw[:, 2] - raw[:, 0]
    ey = raw[:, 3] - raw[:, 1]
    length = np.sqrt(ex * ex + ey * ey)
    walls = np.ascontiguousarray(
        np.stack([raw[:, 0], raw[:, 1], ex, ey, ex * ex + ey * ey, -ey / length, ex / length], 1)
    )
    lights = np.ascontiguousarray(light_rows, dtype=np.float64).reshape(-1, 2)
    ir_angles = np.ascontiguousarray(rover.ir.angles, dtype=np.float64)
    light_angles = np.ascontiguousarray(rover.light.angles, dtype=np.float64)
    half_fov = rover.light.fov / 2.0
    reach = rover.radius + rover.ir.range

    points = np.concatenate([raw[:, :2], raw[:, 2:], lights, [start[:2]]])
    lo = points.min(axis=0) - reach - 0.01
    hi = points.max(axis=0) + reach + 0.01
    extent = hi - lo
    area = extent[0] * extent[1]
    near_cell = max(NEAR_CELL, math.sqrt(area / MAX_CELLS))
    # the line-of-sight table costs cells x lights x walls classifications to build
    los_cells = min(MAX_CELLS, LOS_WORK // max(len(lights) * len(raw), 1))
    los_cell = max(LOS_CELL, math.sqrt(area / max(los_cells, 1)))
    nx, ny = (math.ceil(v / near_cell) for v in extent)
    lnx, lny = (math.ceil(v / los_cell) for v in extent)
    near_start, near_items = _near_lists(raw, lo[0], lo[1], near_cell, nx, ny, reach)
    col_start, col_items = _near_lists(raw, lo[0], lo[1], near_cell, nx, ny, rover.radius)
    los_status, los_start, los_items = _los_tables(
        raw, lights, lo[0], lo[1], los_cell, lnx, lny, rover.light.range
    )
    x0, y0, theta0 = start
    reach_cut = (float(rover.radius) + float(rover.ir.range)) * (1.0 + 1e-12) + 1e-12
    return World(
        walls=walls,
        lights=lights,
        ir_angles=ir_angles,
        ir_ca=detmath.cos_array(ir_angles),
        ir_sa=detmath.sin_array(ir_angles),
        light_angles=light_angles,
        li_ca=detmath.cos_array(light_angles),
        li_sa=detmath.sin_array(light_angles),
        near_start=near_start,
        near_items=near_items,
        col_start=col_start,
        col_items=col_items,
        los_status=los_status,
        los_start=los_start,
        los_items=los_items,
        radius=float(rover.radius),
        ir_range=float(rover.ir.range),
        inv_ir_range=1.0 / float(rover.ir.range),
        reach_cut=reach_cut,
        inv_reach=1.0 / reach_cut,
        reach_q=float(rover.radius) * float(rover.radius) * (1.0 + 1e-9),
        light_range=float(rover.light.range),
        half_fov=float(half_fov),
        cos_hf=detmath.cos(half_fov),
        sin_hf=detmath.sin(half_fov),
        cone_dot=bool(0 < half_fov < 1.5),
        max_wheel_speed=float(rover.max_wheel_speed),
        wheelbase=float(rover.wheelbase),
        step_duration=float(step_duration),
        light_reward=float(light_reward),
        max_steps=int(max_steps),
        is_source=bool(is_source),
        x0=x0,
        y0=y0,
        theta0=theta0,
        gx0=float(lo[0]),
        gy0=float(lo[1]),
        inv_near=1.0 / near_cell,
        nx=int(nx),
        ny=int(ny),
        inv_los=1.0 / los_cell,
        lnx=int(lnx),
        lny=int(lny),
    )


_DEFAULT_ROVER: dict[tuple[str, int, int], RoverSpec] = {}


def default_rover() -> RoverSpec:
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


_WORLDS: dict[tuple[object, ...], World] = {}
_WORLDS_MAX = 32


def world_for(arena: Arena, task: Task, rover: RoverSpec) -> World:
    """The World of (arena, task, rover), from a cache keyed by their content (arenas are often
    loaded afresh)."""
    return _cached(_build_args(arena, task, rover))


def sensor_world(walls: np.ndarray, lights: np.ndarray, rover: RoverSpec) -> World:
    """A World for sensing only: walls (W, 4), lights (L, 2) m, L >= 1 (its episode numbers are
    placeholders)."""
    lights = np.asarray(lights, dtype=np.float64).reshape(-1, 2)
    start = (float(lights[0, 0]), float(lights[0, 1]), 0.0)
    return _cached((np.asarray(walls, dtype=np.float64), lights, start, rover, 1.0, 1, 1.0, True))


def _cached(args: _BuildArgs) -> World:
    """_build's World for `args`, from _WORLDS when their content was seen before."""
    walls, lights = args[0], args[1]
    key = (walls.tobytes(), walls.shape, lights.tobytes(), lights.shape, *args[2:])
    world = _WORLDS.get(key)
    if world is None:
        world = _build(*args)
        if len(_WORLDS) >= _WORLDS_MAX:
            _WORLDS.pop(next(iter(_WORLDS)))
        _WORLDS[key] = world
    return world


__all__ = ["World", "build_world", "cell_of", "default_rover", "sensor_world", "world_for"]
