"""The finish cut: a target episode may stop as soon as its rover provably cannot light the
trail's last light within max_steps, because its target time is then known to be 1.0.

    cut_table(world, cut) -> CutTable        # cut "finish" or "next-light"; cached by content
    remaining_steps(table, xy, next_light)   # the proven least further steps, (N,) int
    finish_bounds(world) -> FinishBounds      # the geometry behind the tables (tests, figures)

`fb_sim.fast` looks the table up once per step of a running target episode (rover at (x, y),
trail light j lit, `step` steps done): it stops the episode when step + need[j, cell] >
max_steps. With cut="finish", need is a lower bound on the steps to light every remaining
light; with cut="next-light", only on the steps to reach light j, so that lights_reached stays
exact as well. A cut episode keeps its target time (1.0); its F1, F2 and steps survived are
those of the steps it ran. Nothing is cut on a source task.

Why the bound holds. Notation: r the body radius (World.radius), v the wheel limit, T the step
duration, s = v T; p_0 the start, p_k the pose after step k.

1. A step moves the centre at most s: rules.kinematics.arc_move moves it by a chord of length
   |linear T sin(h) / h| with |linear| = |left + right| / 2 <= v (both wheels clamped) and
   |sin h| <= |h|, along one direction (cos, sin). Rounding (an ulp or two of the sine and the
   sums) adds less than 1e-14 m; the tables use S = s (1 + 1e-9) + 1e-9 m.
2. Every pose p_k (k >= 1) of a running episode is farther than r_c = r - 1e-9 m from every
   point of every wall: rules.collision.touches_wall ends the episode when the computed
   centre-to-segment distance is <= r (its rounding error is below 1e-12 m), and it tests every
   wall that can touch the body (World's lists are conservative).
3. The segment between consecutive poses a = p_k, b = p_{k+1} keeps a distance of at least
   rho = sqrt(r_c^2 - S^2 / 4) from every wall point w: for x = (1 - t) a + t b, 0 <= t <= 1,
       |x - w|^2 = (1 - t) |a - w|^2 + t |b - w|^2 - t (1 - t) |a - b|^2 > r_c^2 - S^2 / 4.
   (rho = 2.45 cm for the shipped rover, much more than r - s / 2 = 1.5 cm.) So the polyline
   p_k, p_{k+1}, ..., p_m is a path of length <= (m - k) S that avoids every set lying within
   distance < rho of a wall.
4. Lights: reach_lights turns a lit light off when the centre is within r of it (computed; the
   tables use R = r + 1e-9 m). On a target task one light is lit at a time, and the next comes
   on only after the step that reached it: if light j is lit after step k, lights j, ..., L - 1
   are reached at steps k < m_j < m_{j+1} < ... < m_{L-1}, the finish step.
5. Obstacles: for each wall a convex decagon, the rectangle around the wall with three more
   vertices on each end's half circle (at 45, 90 and 135 degrees), every vertex at distance
   rho_w from the wall, hence inside the convex capsule {x : dist(x, wall) <= rho_w}, with
   rho_w <= rho - 1e-7 m and rho_w < dist(wall, l) - R for every trail light l (a wall whose
   rho_w would be <= 0 gets no obstacle). Let G(a, b) be the length of the shortest path from a
   to b in the plane minus the obstacles' interiors. By 3, the rover's polyline is such a
   path; the discs of radius R around the lights meet no obstacle, so G(q, l) = |q - l| <= R
   for a point q within R of the light l.
6. G is computed exactly up to rounding: a shortest path among polygons bends only at their
   vertices (where polygons overlap, the corners their edges make are convex for the free
   space, and a shortest path does not bend there), so G is Dijkstra's distance over the
   visibility graph of the vertices and the two end points. A segment counts as blocked only if
   it passes more than 1e-9 m deep inside a polygon, so every truly visible pair is an edge of
   the computed graph, and its distances are <= G (vertices that far inside another obstacle
   are left out: no free path passes them).
7. Cells: the table's grid has cells of side CUT_CELL, centres c, half-diagonal h (padded for
   the rounding of the lookup). rho_w is also <= r_c - h - 1e-7 m, so for a pose p in c's cell
   the segment cp, within h of p and p farther than r_c from every wall, meets no obstacle:
   G(c, l) <= |c - p| + G(p, l) <= h + G(p, l).
Hence, for a pose p_k in c's cell with light j lit (q = p_{m_j}, q' = p_{m_{i+1}}):
       (m_j - k) S >= G(p_k, q) >= G(p_k, l_j) - R >= G(c, l_j) - h - R,
       (m_{i+1} - m_i) S >= G(l_i, l_{i+1}) - 2 R,
and every difference is >= 1 step. With need_j(c) = max(1, ceil((G(c, l_j) - h - R - eps) / S))
and leg_i = max(1, ceil((G(l_i, l_{i+1}) - 2 R - eps) / S)), eps = 1e-7 m (far above the
rounding of the computed G), the finish step is m_{L-1} >= k + need_j(c) + sum_{i >= j} leg_i;
when that exceeds max_steps the episode cannot finish. The "next-light" cut uses
m_j >= k + need_j(c) alone: light j cannot be reached either, so no later light is.
Where nothing is known the table says 0 (never cuts): outside the grid, and in a cell whose
centre lies inside an obstacle (by 7 no pose can be in it). Where G is infinite (no path) no
episode can finish: the table cuts at once.

Against the construction issue 23 proposed (obstacles inside capsules of radius r - s/2 - h,
obstacles near a light dropped) this one is sound for the same reasons and tighter: 3 keeps
sqrt(r^2 - s^2/4) = 2.45 cm instead of r - s/2 = 1.5 cm, which shortens every corner the
shortest path cuts; 7 needs the segment from the cell's centre to be free only near an actual
pose, so the cells do not shrink the obstacles (with CUT_CELL = 4 mm, h < r_c - rho); and an
obstacle beside a light is made thinner rather than dropped.

The tables are built with +, -, *, /, sqrt and comparisons only (no libm transcendental), in a
fixed order, so every machine builds the same table (about 0.1-0.5 s per (arena, task, rover),
once per process; cached by content like rules.world).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from fb_sim.rules.world import World, cell_of, point_segment_distance

CUTS = ("finish", "next-light")
"""The cuts evaluate_genomes and fast.run_batch accept (None: no cut)."""
CUT_CELL = 0.004
"""Side (m) of the table's cells: small enough that the cell term (7) does not shrink rho."""
VISIBILITY_TOL = 1e-9
"""m: a segment is blocked by a polygon only if it passes deeper than this inside."""
LENGTH_EPS = 1e-7
"""m: subtracted from every computed path length and obstacle radius (covers the rounding)."""
CELL_PAD = 1e-6
"""m: the cell a point is looked up in is its geometric cell grown by this much (rounding)."""
COLLISION_EPS = 1e-9
"""m: a pose that passed the collision test is farther than radius - this from every wall."""
STEP_SLACK = 1e-9
"""Relative and absolute (m) slack on the longest step, S = s (1 + this) + this."""
MIN_OBSTACLE = 1e-6
"""m: walls whose obstacle radius would be smaller get no obstacle (a subset is still sound)."""
UNREACHABLE = 1 << 40
"""Steps: no path at all (far beyond any max_steps, far below int64 overflow)."""
CAP_VERTICES = 5
"""Vertices of each end's half circle in a wall's polygon (at 0, 45, 90, 135, 180 degrees)."""


class CutTable(NamedTuple):
    """What the compiled schedule looks up. need (L, cells + 1) int64: the least further steps
    from a cell with trail light j lit (0: unknown, never cuts; the last cell is 'outside the
    grid'); the grid's lower-left corner (gx0, gy0) m, inv = 1 / cell side, nx x ny cells
    (rules.world.cell_of's layout)."""

    need: np.ndarray
    gx0: float
    gy0: float
    inv: float
    nx: int
    ny: int


@dataclass(frozen=True)
class FinishBounds:
    """The geometry of one (arena, task, rover)'s tables.

    next_light (L, cells + 1) int64: need_j(c), steps to reach light j from cell c (0 unknown);
    legs (L - 1,) int64: leg_i, steps from light i to light i + 1; geodesic (L, cells + 1) m:
    G(c, l_j) (nan unknown); light_geodesic (L - 1,) m: G(l_i, l_{i+1}); polygon_start (P + 1,)
    int64 and polygons (V, 2) m: the obstacles (polygon p's vertices are
    polygons[polygon_start[p]:polygon_start[p + 1]], counter-clockwise), polygon_wall (P,): the
    wall of each, polygon_radius (P,): its rho_w. Grid: gx0, gy0, cell, nx, ny; the cell term h
    (half_diagonal), rho (obstacle radius before the lights' discs), step (S), reach (R)."""

    next_light: np.ndarray
    legs: np.ndarray
    geodesic: np.ndarray
    light_geodesic: np.ndarray
    polygon_start: np.ndarray
    polygons: np.ndarray
    polygon_wall: np.ndarray
    polygon_radius: np.ndarray
    gx0: float
    gy0: float
    cell: float
    nx: int
    ny: int
    half_diagonal: float
    rho: float
    step: float
    reach: float

    def table(self, cut: str) -> CutTable:
        """The schedule's table for `cut` ("finish" or "next-light")."""
        need = self.next_light.copy()
        if cut == "finish":
            tail = np.zeros(len(self.legs) + 1, dtype=np.int64)
            for i in range(len(self.legs) - 1, -1, -1):
                tail[i] = min(tail[i + 1] + self.legs[i], UNREACHABLE)
            known = need > 0
            need = np.where(known, np.minimum(need + tail[:, np.newaxis], UNREACHABLE), 0)
        return CutTable(
            np.ascontiguousarray(need, dtype=np.int64),
            self.gx0,
            self.gy0,
            1.0 / self.cell,
            self.nx,
            self.ny,
        )


def validate_cut(cut: str | None) -> str | None:
    """`cut` if it is None or one of CUTS; ValueError otherwise."""
    if cut is not None and cut not in CUTS:
        raise ValueError(f"cut must be None or one of {', '.join(CUTS)}, got {cut!r}")
    return cut


# --------------------------------------------------------------------------- geometry


@njit(cache=True)
def _obstacles(
    walls: np.ndarray, lights: np.ndarray, rho: float, reach: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover - compiled
    """The obstacles (5): per wall of walls (W, 7) (World's rows: x1, y1, ex, ey, ...), the
    decagon at radius rho_w = min(rho, dist(wall, light) - reach - LENGTH_EPS over lights (L,
    2)), counter-clockwise. -> (start (P + 1,) int64, vertices (V, 2), wall (P,) int64,
    radius (P,))."""
    n_walls = walls.shape[0]
    k = math.sqrt(0.5)
    verts = np.empty((n_walls * 2 * CAP_VERTICES, 2))
    start = np.zeros(n_walls + 1, dtype=np.int64)
    wall_of = np.empty(n_walls, dtype=np.int64)
    radius = np.empty(n_walls)
    dirs = np.empty((CAP_VERTICES, 2))
    n_poly = 0
    v = 0
    for m in range(n_walls):
        ax = walls[m, 0]
        ay = walls[m, 1]
        ex = walls[m, 2]
        ey = walls[m, 3]
        length = math.sqrt(ex * ex + ey * ey)
        if length < 1e-9:
            continue
        rw = rho
        for j in range(lights.shape[0]):
            d = point_segment_distance(lights[j, 0], lights[j, 1], ax, ay, ax + ex, ay + ey)
            rw = min(rw, d - reach - LENGTH_EPS)
        if rw < MIN_OBSTACLE:
            continue
        ux = ex / length
        uy = ey / length
        # counter-clockwise: end b's half circle from -n to +n through u (n = u turned left),
        # then end a's from +n to -n through -u
        dirs[0, 0], dirs[0, 1] = uy, -ux
        dirs[1, 0], dirs[1, 1] = k * (ux + uy), k * (uy - ux)
        dirs[2, 0], dirs[2, 1] = ux, uy
        dirs[3, 0], dirs[3, 1] = k * (ux - uy), k * (uy + ux)
        dirs[4, 0], dirs[4, 1] = -uy, ux
        for i in range(CAP_VERTICES):
            verts[v, 0] = ax + ex + rw * dirs[i, 0]
            verts[v, 1] = ay + ey + rw * dirs[i, 1]
            v += 1
        for i in range(CAP_VERTICES):
            verts[v, 0] = ax - rw * dirs[i, 0]
            verts[v, 1] = ay - rw * dirs[i, 1]
            v += 1
        wall_of[n_poly] = m
        radius[n_poly] = rw
        n_poly += 1
        start[n_poly] = v
    return (
        start[: n_poly + 1].copy(),
        verts[:v].copy(),
        wall_of[:n_poly].copy(),
        radius[:n_poly].copy(),
    )


@njit(cache=True)
def _half_planes(
    start: np.ndarray, verts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - compiled
    """Each polygon edge's half-plane: planes (V, 3) [nx, ny, offset], the outward unit normal
    of the edge from vertex i to the next and n . v_i (inside: offset - n . x > 0); boxes (P, 4)
    [xmin, ymin, xmax, ymax]."""
    n_poly = start.shape[0] - 1
    planes = np.zeros((verts.shape[0], 3))
    boxes = np.empty((n_poly, 4))
    for p in range(n_poly):
        a = start[p]
        b = start[p + 1]
        area = 0.0
        for i in range(a, b):
            j = a + (i - a + 1) % (b - a)
            area += verts[i, 0] * verts[j, 1] - verts[j, 0] * verts[i, 1]
        sign = 1.0 if area > 0.0 else -1.0
        boxes[p, 0] = np.inf
        boxes[p, 1] = np.inf
        boxes[p, 2] = -np.inf
        boxes[p, 3] = -np.inf
        for i in range(a, b):
            j = a + (i - a + 1) % (b - a)
            dx = verts[j, 0] - verts[i, 0]
            dy = verts[j, 1] - verts[i, 1]
            length = math.sqrt(dx * dx + dy * dy)
            nx_ = sign * dy / length
            ny_ = -sign * dx / length
            planes[i, 0] = nx_
            planes[i, 1] = ny_
            planes[i, 2] = nx_ * verts[i, 0] + ny_ * verts[i, 1]
            boxes[p, 0] = min(boxes[p, 0], verts[i, 0])
            boxes[p, 1] = min(boxes[p, 1], verts[i, 1])
            boxes[p, 2] = max(boxes[p, 2], verts[i, 0])
            boxes[p, 3] = max(boxes[p, 3], verts[i, 1])
    return planes, boxes


@njit(cache=True, inline="always")
def _inside(
    x: float, y: float, p: int, start: np.ndarray, planes: np.ndarray
) -> bool:  # pragma: no cover - compiled
    """(x, y) deeper than VISIBILITY_TOL inside polygon p."""
    for i in range(start[p], start[p + 1]):
        if planes[i, 2] - (planes[i, 0] * x + planes[i, 1] * y) <= VISIBILITY_TOL:
            return False
    return True


@njit(cache=True, inline="always")
def _blocked(
    ax: float,
    ay: float,
    bx: float,
    by: float,
    p: int,
    start: np.ndarray,
    planes: np.ndarray,
    boxes: np.ndarray,
) -> bool:  # pragma: no cover - compiled
    """Whether the segment ab passes deeper than VISIBILITY_TOL inside polygon p (clipping it
    to every edge's half-plane moved in by the tolerance leaves a piece)."""
    if (
        max(ax, bx) < boxes[p, 0]
        or max(ay, by) < boxes[p, 1]
        or min(ax, bx) > boxes[p, 2]
        or min(ay, by) > boxes[p, 3]
    ):
        return False
    dx = bx - ax
    dy = by - ay
    t0 = 0.0
    t1 = 1.0
    for i in range(start[p], start[p + 1]):
        # depth along the segment: d0 + t slope, must stay > 0
        d0 = planes[i, 2] - (planes[i, 0] * ax + planes[i, 1] * ay) - VISIBILITY_TOL
        slope = -(planes[i, 0] * dx + planes[i, 1] * dy)
        if slope == 0.0:
            if d0 <= 0.0:
                return False
        elif slope > 0.0:
            t0 = max(t0, -d0 / slope)
        else:
            t1 = min(t1, -d0 / slope)
        if t0 >= t1:
            return False
    return True


@njit(cache=True)
def _visible(
    ax: float,
    ay: float,
    bx: float,
    by: float,
    start: np.ndarray,
    planes: np.ndarray,
    boxes: np.ndarray,
) -> bool:  # pragma: no cover - compiled
    """Whether the segment ab is blocked by no polygon."""
    for p in range(start.shape[0] - 1):
        if _blocked(ax, ay, bx, by, p, start, planes, boxes):
            return False
    return True


@njit(cache=True)
def _graph_nodes(
    start: np.ndarray, verts: np.ndarray, planes: np.ndarray
) -> np.ndarray:  # pragma: no cover - compiled
    """The vertices that can be on a free path: not deep inside another polygon, (K, 2)."""
    n_poly = start.shape[0] - 1
    keep = np.ones(verts.shape[0], dtype=np.bool_)
    for p in range(n_poly):
        for i in range(start[p], start[p + 1]):
            for q in range(n_poly):
                if q != p and _inside(verts[i, 0], verts[i, 1], q, start, planes):
                    keep[i] = False
                    break
    return verts[keep].copy()


@njit(cache=True)
def _dijkstra(
    sx: float,
    sy: float,
    nodes: np.ndarray,
    adjacent: np.ndarray,
    lengths: np.ndarray,
    start: np.ndarray,
    planes: np.ndarray,
    boxes: np.ndarray,
) -> np.ndarray:  # pragma: no cover - compiled
    """G from (sx, sy) to every node (K,) (inf where no path), over the visibility graph
    adjacent (K, K) bool with edge lengths (K, K)."""
    k = nodes.shape[0]
    dist = np.full(k, np.inf)
    for v in range(k):
        if _visible(sx, sy, nodes[v, 0], nodes[v, 1], start, planes, boxes):
            dx = nodes[v, 0] - sx
            dy = nodes[v, 1] - sy
            dist[v] = math.sqrt(dx * dx + dy * dy)
    done = np.zeros(k, dtype=np.bool_)
    for _ in range(k):
        u = -1
        best = np.inf
        for v in range(k):
            if not done[v] and dist[v] < best:
                best = dist[v]
                u = v
        if u < 0:
            break
        done[u] = True
        for v in range(k):
            if adjacent[u, v] and not done[v]:
                d = best + lengths[u, v]
                if d < dist[v]:
                    dist[v] = d
    return dist


@njit(cache=True)
def _to_point(
    x: float,
    y: float,
    tx: float,
    ty: float,
    dist: np.ndarray,
    nodes: np.ndarray,
    start: np.ndarray,
    planes: np.ndarray,
    boxes: np.ndarray,
) -> float:  # pragma: no cover - compiled
    """G from (x, y) to the point (tx, ty) whose distances to the nodes are dist (K,)."""
    dx = tx - x
    dy = ty - y
    best = np.inf
    if _visible(x, y, tx, ty, start, planes, boxes):
        best = math.sqrt(dx * dx + dy * dy)
    for v in range(nodes.shape[0]):
        if dist[v] < best:
            ex = nodes[v, 0] - x
            ey = nodes[v, 1] - y
            d = math.sqrt(ex * ex + ey * ey) + dist[v]
            if d < best and _visible(x, y, nodes[v, 0], nodes[v, 1], start, planes, boxes):
                best = d
    return best


@njit(cache=True, parallel=True)
def _cell_geodesics(
    lights: np.ndarray,
    dists: np.ndarray,
    nodes: np.ndarray,
    start: np.ndarray,
    planes: np.ndarray,
    boxes: np.ndarray,
    gx0: float,
    gy0: float,
    cell: float,
    nx: int,
    ny: int,
) -> np.ndarray:  # pragma: no cover - compiled
    """G(c, l_j) for every cell centre c and light j: (L, nx * ny + 1), nan where c lies inside
    an obstacle and in the last ('outside') cell. dists (L, K): G from each light to the nodes.
    Candidates are tried in increasing order of |c - v| + G(v, l_j) and the first visible one
    is the least over the visible ones."""
    n_lights = lights.shape[0]
    k = nodes.shape[0]
    n_poly = start.shape[0] - 1
    out = np.full((n_lights, nx * ny + 1), np.nan)
    for iy in prange(ny):
        seen = np.zeros(k + 1, dtype=np.int8)  # per node: 0 unknown, 1 visible, 2 blocked
        direct = np.empty(k)
        tried = np.zeros(k + 1, dtype=np.bool_)
        cy = gy0 + (iy + 0.5) * cell
        for ix in range(nx):
            cx = gx0 + (ix + 0.5) * cell
            c = iy * nx + ix
            inside = False
            for p in range(n_poly):
                if _inside(cx, cy, p, start, planes):
                    inside = True
                    break
            if inside:
                continue
            for v in range(k):
                seen[v] = 0
                ex = nodes[v, 0] - cx
                ey = nodes[v, 1] - cy
                direct[v] = math.sqrt(ex * ex + ey * ey)
            for j in range(n_lights):
                lx = lights[j, 0] - cx
                ly = lights[j, 1] - cy
                to_light = math.sqrt(lx * lx + ly * ly)
                for v in range(k + 1):
                    tried[v] = False
                best = np.inf
                while True:
                    pick = -1
                    value = np.inf
                    if not tried[k]:
                        pick = k
                        value = to_light
                    for v in range(k):
                        if not tried[v]:
                            d = direct[v] + dists[j, v]
                            if d < value:
                                value = d
                                pick = v
                    if pick < 0 or not value < np.inf:
                        break
                    tried[pick] = True
                    if pick == k:
                        if _visible(cx, cy, lights[j, 0], lights[j, 1], start, planes, boxes):
                            best = value
                            break
                        continue
                    if seen[pick] == 0:
                        vis = _visible(cx, cy, nodes[pick, 0], nodes[pick, 1], start, planes, boxes)
                        seen[pick] = 1 if vis else 2
                    if seen[pick] == 1:
                        best = value
                        break
                out[j, c] = best
    return out


@njit(cache=True)
def _steps_needed(length: float, step: float) -> int:  # pragma: no cover - compiled
    """max(1, ceil(length / step)) for a lower bound `length` (m) on a path's length;
    UNREACHABLE for an infinite one. Integer arithmetic and comparisons only."""
    if not length < np.inf:
        return UNREACHABLE
    x = length / step
    if x <= 1.0:
        return 1
    if x >= UNREACHABLE:
        return UNREACHABLE
    n = int(x)
    if n < x:
        n += 1
    return n


@njit(cache=True)
def _need_steps(
    geodesic: np.ndarray, half_diagonal: float, reach: float, step: float
) -> np.ndarray:  # pragma: no cover - compiled
    """need_j(c) (L, cells + 1) from G(c, l_j): 0 where unknown (nan)."""
    out = np.zeros(geodesic.shape, dtype=np.int64)
    for j in range(geodesic.shape[0]):
        for c in range(geodesic.shape[1]):
            g = geodesic[j, c]
            if g == g:
                out[j, c] = _steps_needed(g - half_diagonal - reach - LENGTH_EPS, step)
    return out


@njit(cache=True)
def _light_legs(
    lights: np.ndarray,
    nodes: np.ndarray,
    start: np.ndarray,
    planes: np.ndarray,
    boxes: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - compiled
    """-> (dists (L, K): G from each light to every node, light_geodesic (L - 1,): G between
    consecutive lights)."""
    k = nodes.shape[0]
    n_lights = lights.shape[0]
    adjacent = np.zeros((k, k), dtype=np.bool_)
    lengths = np.zeros((k, k))
    for u in range(k):
        for v in range(u + 1, k):
            if _visible(nodes[u, 0], nodes[u, 1], nodes[v, 0], nodes[v, 1], start, planes, boxes):
                dx = nodes[v, 0] - nodes[u, 0]
                dy = nodes[v, 1] - nodes[u, 1]
                d = math.sqrt(dx * dx + dy * dy)
                adjacent[u, v] = adjacent[v, u] = True
                lengths[u, v] = lengths[v, u] = d
    dists = np.empty((n_lights, k))
    for j in range(n_lights):
        dists[j] = _dijkstra(
            lights[j, 0], lights[j, 1], nodes, adjacent, lengths, start, planes, boxes
        )
    legs = np.empty(max(n_lights - 1, 0))
    for i in range(n_lights - 1):
        legs[i] = _to_point(
            lights[i + 1, 0],
            lights[i + 1, 1],
            lights[i, 0],
            lights[i, 1],
            dists[i],
            nodes,
            start,
            planes,
            boxes,
        )
    return dists, legs


# --------------------------------------------------------------------------- building, caching


def build_finish_bounds(world: World, cell: float = CUT_CELL) -> FinishBounds:
    """The tables of a target task's World, built afresh (finish_bounds caches them)."""
    if world.is_source:
        raise ValueError("the finish cut needs a target task (a trail), not a source task")
    walls = np.ascontiguousarray(world.walls)
    lights = np.ascontiguousarray(world.lights)
    step = world.max_wheel_speed * world.step_duration * (1.0 + STEP_SLACK) + STEP_SLACK
    r_c = world.radius - COLLISION_EPS
    reach = world.radius + COLLISION_EPS
    half_diagonal = math.sqrt(2.0) * (0.5 * cell + CELL_PAD) * (1.0 + 1e-12)
    clearance_sq = r_c * r_c - 0.25 * step * step
    clearance = math.sqrt(clearance_sq) if clearance_sq > 0.0 else 0.0
    rho = min(clearance, r_c - half_diagonal) - LENGTH_EPS
    start, verts, wall_of, radius = _obstacles(walls, lights, rho, reach)
    planes, boxes = _half_planes(start, verts)
    nodes = _graph_nodes(start, verts, planes)
    dists, light_geodesic = _light_legs(lights, nodes, start, planes, boxes)
    points = np.concatenate([walls[:, :2], walls[:, :2] + walls[:, 2:4], lights])
    lo = points.min(axis=0) - cell
    hi = points.max(axis=0) + cell
    nx, ny = (math.ceil(float(v) / cell) for v in hi - lo)
    geodesic = _cell_geodesics(
        lights, dists, nodes, start, planes, boxes, float(lo[0]), float(lo[1]), cell, nx, ny
    )
    legs = np.array(
        [_steps_needed(g - 2.0 * reach - LENGTH_EPS, step) for g in light_geodesic],
        dtype=np.int64,
    )
    return FinishBounds(
        next_light=_need_steps(geodesic, half_diagonal, reach, step),
        legs=legs,
        geodesic=geodesic,
        light_geodesic=light_geodesic,
        polygon_start=start,
        polygons=verts,
        polygon_wall=wall_of,
        polygon_radius=radius,
        gx0=float(lo[0]),
        gy0=float(lo[1]),
        cell=float(cell),
        nx=int(nx),
        ny=int(ny),
        half_diagonal=half_diagonal,
        rho=rho,
        step=step,
        reach=reach,
    )


_BOUNDS: dict[tuple[object, ...], FinishBounds] = {}
_TABLES: dict[tuple[object, ...], CutTable] = {}
_CACHE_MAX = 32


def _key(world: World) -> tuple[object, ...]:
    """What the tables depend on: the walls, the trail, the body, the step."""
    return (
        world.walls.tobytes(),
        world.walls.shape,
        world.lights.tobytes(),
        world.lights.shape,
        world.radius,
        world.max_wheel_speed,
        world.step_duration,
    )


def finish_bounds(world: World) -> FinishBounds:
    """The FinishBounds of a target task's World, from a cache keyed by content."""
    key = _key(world)
    bounds = _BOUNDS.get(key)
    if bounds is None:
        bounds = build_finish_bounds(world)
        if len(_BOUNDS) >= _CACHE_MAX:
            _BOUNDS.pop(next(iter(_BOUNDS)))
        _BOUNDS[key] = bounds
    return bounds


def cut_table(world: World, cut: str) -> CutTable:
    """The schedule's table of a target task's World for `cut` ("finish" or "next-light"),
    cached by content."""
    validate_cut(cut)
    key = (*_key(world), cut)
    table = _TABLES.get(key)
    if table is None:
        table = finish_bounds(world).table(cut)
        if len(_TABLES) >= _CACHE_MAX:
            _TABLES.pop(next(iter(_TABLES)))
        _TABLES[key] = table
    return table


def no_cut_table(world: World) -> CutTable:
    """A table that never cuts (every entry unknown), shaped for `world`'s lights."""
    return CutTable(
        np.zeros((max(world.lights.shape[0], 1), 1), dtype=np.int64), 0.0, 0.0, 1.0, 0, 0
    )


@njit(cache=True, nogil=True, inline="always")
def needed_steps(
    table: CutTable, x: float, y: float, light: int
) -> int:  # pragma: no cover - compiled
    """The table's least further steps for a rover at (x, y) with trail light `light` lit
    (0: unknown)."""
    cell = cell_of(x, y, table.gx0, table.gy0, table.inv, table.nx, table.ny)
    n: int = table.need[light, cell]
    return n


@njit(cache=True)
def _remaining(
    table: CutTable, xy: np.ndarray, lights: np.ndarray
) -> np.ndarray:  # pragma: no cover - compiled
    out = np.zeros(xy.shape[0], dtype=np.int64)
    for i in range(xy.shape[0]):
        out[i] = needed_steps(table, xy[i, 0], xy[i, 1], lights[i])
    return out


def remaining_steps(table: CutTable, xy: np.ndarray, next_light: np.ndarray) -> np.ndarray:
    """The proven least further steps (N,) int64 for rovers at xy (N, 2) m with trail light
    next_light (N,) lit, as the schedule looks them up (0: unknown)."""
    xy = np.ascontiguousarray(xy, dtype=np.float64).reshape(-1, 2)
    lights = np.ascontiguousarray(next_light, dtype=np.int64).reshape(-1)
    return _remaining(table, xy, lights)


__all__ = [
    "CUTS",
    "CUT_CELL",
    "CutTable",
    "FinishBounds",
    "build_finish_bounds",
    "cut_table",
    "finish_bounds",
    "needed_steps",
    "no_cut_table",
    "remaining_steps",
    "validate_cut",
]
