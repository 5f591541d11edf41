"""Route planning in free space: where the rover's body fits and how far it is along free
space between two places (`FreeSpace`, a flood fill of body-centre positions), a trail's
shortest free route through its lights in order (`trail_route`), and a source task's shortest
route through all its lights in any order (`source_route`, exact by `open_path_tsp`).

Used by the acceptance test (fb_sim.acceptance), the family generator (fb_sim.families), the
drawings (fb_sim.draw) and the relatedness measures (fb_evolution.relatedness).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fb_controller.rover import RoverSpec
from fb_sim.arena import Arena
from fb_sim.geometry import point_segment_distances, segments_cross

DEFAULT_GRID_STEP = 0.01
"""m: spacing of the grid of body-centre positions of the free-space flood fill."""


def segment_clearances(starts: np.ndarray, ends: np.ndarray, walls: np.ndarray) -> np.ndarray:
    """Exact distance from each segment start->end (M, 2), (M, 2) to the nearest wall, (M,):
    0 where it crosses a wall, else the least of its ends' distances to the walls and the
    walls' ends' distances to it."""
    starts = np.asarray(starts, dtype=np.float64).reshape(-1, 2)
    ends = np.asarray(ends, dtype=np.float64).reshape(-1, 2)
    if len(starts) == 0:
        return np.zeros(0)
    gaps = np.minimum(
        point_segment_distances(starts, walls).min(axis=1),
        point_segment_distances(ends, walls).min(axis=1),
    )
    proper = (starts != ends).any(axis=1)  # a zero-length segment is just its point
    if proper.any():
        ends_of_walls = np.concatenate([walls[:, :2], walls[:, 2:]])  # (2W, 2)
        segments = np.column_stack([starts[proper], ends[proper]])  # (M', 4)
        inner = point_segment_distances(ends_of_walls, segments).min(axis=0)
        crossing = segments_cross(starts[proper], ends[proper], walls).any(axis=1)
        gaps[proper] = np.where(crossing, 0.0, np.minimum(gaps[proper], inner))
    clearances: np.ndarray = gaps
    return clearances


_STEPS = ((1, 0), (0, 1), (1, 1), (-1, 1))
"""Grid moves (di, dj) checked once; each is also taken backwards (8-connectivity)."""


class FreeSpace:
    """Where the rover's centre can be and go: a grid of positions `step` apart, anchored at the
    start pose, each free if the body there touches no wall (centre more than the body radius
    from every wall, the engine's collision rule), and the 8-connected moves between free
    neighbours whose whole straight segment keeps more than the radius from every wall (checked
    exactly). A passage narrower than the body diameter plus about one grid step may be missed
    (reported blocked); nothing is ever reported free that is not.

    Shortest paths (Dijkstra, move lengths step or step * sqrt 2) are distances along free space.
    """

    def __init__(self, arena: Arena, radius: float, step: float = DEFAULT_GRID_STEP) -> None:
        if step <= 0:
            raise ValueError(f"the grid step must be positive, got {step}")
        self.arena = arena
        self.radius = radius
        self.step = step
        walls = np.asarray(arena.walls, dtype=np.float64)
        self.walls = walls
        xmin, ymin, xmax, ymax = arena.bounds
        sx, sy = arena.start[0], arena.start[1]
        i0 = math.floor((sx - xmin) / step)
        j0 = math.floor((sy - ymin) / step)
        self.nx = i0 + math.floor((xmax - sx) / step) + 1
        self.ny = j0 + math.floor((ymax - sy) / step) + 1
        self.x0 = sx - i0 * step
        self.y0 = sy - j0 * step
        xs = self.x0 + step * np.arange(self.nx)
        ys = self.y0 + step * np.arange(self.ny)
        gx, gy = np.meshgrid(xs, ys)  # (ny, nx)
        self.points = np.column_stack([gx.ravel(), gy.ravel()])  # node k = j * nx + i
        clearance = point_segment_distances(self.points, walls).min(axis=1)
        self.free = clearance > radius
        self.start_node = j0 * self.nx + i0
        # moves: for each of the 4 directions, the nodes k whose move k -> k + offset is free
        self.moves: list[tuple[int, int, float, np.ndarray]] = []
        jj, ii = np.nonzero(self.free.reshape(self.ny, self.nx))
        for di, dj in _STEPS:
            inside = (ii + di >= 0) & (ii + di < self.nx) & (jj + dj < self.ny)
            k = jj[inside] * self.nx + ii[inside]
            k2 = k + dj * self.nx + di
            k, k2 = k[self.free[k2]], k2[self.free[k2]]
            ok = segment_clearances(self.points[k], self.points[k2], walls) > radius
            self.moves.append((di, dj, step * math.sqrt(di * di + dj * dj), k[ok]))
        self._neighbours = self._adjacency()
        self._cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def _adjacency(self) -> list[list[tuple[int, float]]]:
        neighbours: list[list[tuple[int, float]]] = [[] for _ in range(self.nx * self.ny)]
        for di, dj, length, nodes in self.moves:
            offset = dj * self.nx + di
            for k in nodes.tolist():
                neighbours[k].append((k + offset, length))
                neighbours[k + offset].append((k, length))
        return neighbours

    def nodes_within(self, point: Sequence[float] | np.ndarray, distance: float) -> np.ndarray:
        """Free nodes within `distance` (inclusive) of a point, (K,) int."""
        d = np.sqrt(((self.points - np.asarray(point, dtype=np.float64)) ** 2).sum(axis=1))
        return np.flatnonzero(self.free & (d <= distance))

    def distances(
        self, origins: Sequence[int], initial: Sequence[float] | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Dijkstra from the origin nodes (at `initial` distances, default 0): (distance (n,) m,
        inf where unreachable; predecessor (n,) int, -1 at origins and unreached nodes)."""
        initial = [0.0] * len(origins) if initial is None else list(initial)
        key = None
        if len(origins) == 1 and initial[0] == 0.0:
            key = int(origins[0])
            if key in self._cache:
                return self._cache[key]
        n = self.nx * self.ny
        dist = np.full(n, np.inf)
        pred = np.full(n, -1, dtype=np.intp)
        best = [math.inf] * n
        heap = []
        for node, d0 in zip(origins, initial, strict=True):
            node = int(node)
            if d0 < best[node]:
                best[node] = d0
                heap.append((d0, node))
        heapq.heapify(heap)
        done = [False] * n
        pred_list = [-1] * n
        neighbours = self._neighbours
        while heap:
            d, k = heapq.heappop(heap)
            if done[k]:
                continue
            done[k] = True
            for nb, length in neighbours[k]:
                nd = d + length
                if nd < best[nb]:
                    best[nb] = nd
                    pred_list[nb] = k
                    heapq.heappush(heap, (nd, nb))
        dist[:] = best
        pred[:] = pred_list
        if key is not None:
            self._cache[key] = (dist, pred)
        return dist, pred

    def path(self, pred: np.ndarray, node: int) -> list[int]:
        """Nodes from the origin to `node` along the predecessors."""
        nodes = [int(node)]
        while pred[nodes[-1]] >= 0:
            nodes.append(int(pred[nodes[-1]]))
        return nodes[::-1]

    def distance_to_points(self, points: np.ndarray) -> np.ndarray:
        """Distance along free space from the nearest of `points` (L, 2) to every node, (n,):
        each point enters at the free nodes within the body radius of it that it sees along a
        segment keeping clear of the walls, at their straight distance."""
        origins: list[int] = []
        initial: list[float] = []
        for point in np.asarray(points, dtype=np.float64).reshape(-1, 2):
            nodes = self.nodes_within(point, self.radius)
            if nodes.size == 0:
                continue
            starts = np.tile(point, (nodes.size, 1))
            clear = segment_clearances(starts, self.points[nodes], self.walls) > self.radius
            nodes = nodes[clear]
            origins += nodes.tolist()
            initial += np.sqrt(((self.points[nodes] - point) ** 2).sum(axis=1)).tolist()
        if not origins:
            return np.full(self.nx * self.ny, np.inf)
        return self.distances(origins, initial)[0]


@dataclass(frozen=True)
class Route:
    """A trail's shortest free route: start -> light 1 -> ... -> light 4, on a FreeSpace grid.

    unreachable: indices (0-based) of trail lights no free position within the body radius of
    which is connected to the start; nodes and length are only set when every light is reachable
    (nodes: the grid nodes along the route, length in m; leg_lengths per light)."""

    task: str
    unreachable: tuple[int, ...]
    nodes: tuple[int, ...] = ()
    length: float = math.inf
    leg_lengths: tuple[float, ...] = ()


def trail_route(space: FreeSpace, arena: Arena, task: str) -> Route:
    """Which lights of the trail can be reached at all, and the shortest route through them in
    order (a light counts as reached at a position within the body radius of it, as in the
    engine)."""
    lights = arena.task(task).lights
    from_start, _ = space.distances([space.start_node])
    targets = [space.nodes_within(light, space.radius) for light in lights]
    unreachable = tuple(
        i for i, t in enumerate(targets) if t.size == 0 or not np.isfinite(from_start[t]).any()
    )
    if unreachable:
        return Route(task, unreachable)
    origin = space.start_node
    nodes: list[int] = [origin]
    legs: list[float] = []
    for target in targets:
        dist, pred = space.distances([origin])
        end = int(target[np.argmin(dist[target])])
        legs.append(float(dist[end]))
        nodes += space.path(pred, end)[1:]
        origin = end
    return Route(task, (), tuple(nodes), float(sum(legs)), tuple(legs))


def episode_reach(arena: Arena, rover: RoverSpec) -> float:
    """The farthest the rover's centre can travel in an episode at full speed, m."""
    return rover.max_wheel_speed * arena.step_duration * arena.max_steps


def open_path_tsp(distances: np.ndarray) -> tuple[float, tuple[int, ...]]:
    """The shortest open path that starts at point 0 and visits every other point once (ending
    anywhere): Held-Karp over subsets, vectorised with numpy. distances (n + 1, n + 1), row 0 the
    start; returns (length, the visiting order of points 1..n as indices 1..n). Exact; 2^n x n
    states (n = 13: about 100,000)."""
    d = np.asarray(distances, dtype=np.float64)
    if d.ndim != 2 or d.shape[0] != d.shape[1] or d.shape[0] < 2:
        raise ValueError(f"distances must be a square (n + 1, n + 1) matrix, n >= 1: {d.shape}")
    n = d.shape[0] - 1
    full = 1 << n
    cost = np.full((full, n), np.inf)  # cost[S, j]: start -> every point of S, ending at j
    parent = np.full((full, n), -1, dtype=np.intp)
    for j in range(n):
        cost[1 << j, j] = d[0, j + 1]
    masks = np.arange(full)
    sizes = np.zeros(full, dtype=np.intp)
    for j in range(n):
        sizes += (masks >> j) & 1
    legs = d[1:, 1:]
    for size in range(2, n + 1):
        layer = masks[sizes == size]
        for j in range(n):
            subsets = layer[(layer >> j) & 1 == 1]
            before = cost[subsets ^ (1 << j)] + legs[:, j]  # (M, n): ... ending at i, then j
            best = np.argmin(before, axis=1)
            cost[subsets, j] = before[np.arange(subsets.size), best]
            parent[subsets, j] = best
    last = int(np.argmin(cost[full - 1]))
    length = float(cost[full - 1, last])
    order = []
    subset = full - 1
    while last >= 0:
        order.append(last + 1)
        previous = int(parent[subset, last])
        subset ^= 1 << last
        last = previous if subset else -1
    return length, tuple(order[::-1])


@dataclass(frozen=True)
class SourceRoute:
    """The shortest route of the body from the start through every light of a source task, in
    any order, on a FreeSpace grid (a light is stepped on at a position within the body radius
    of it, as in the engine).

    unreachable: indices (0-based) of lights the body cannot reach at all; the rest only when
    every light is reachable. order: light indices (0-based) in visiting order; length: the
    route driven in that order, m (nodes: its grid nodes, leg_lengths: per light); lower_bound:
    no route through all the lights is shorter, m (the exact open-path optimum over the lights'
    free distances to each other, each light's nearest points taken)."""

    task: str
    unreachable: tuple[int, ...]
    order: tuple[int, ...] = ()
    length: float = math.inf
    lower_bound: float = math.inf
    nodes: tuple[int, ...] = ()
    leg_lengths: tuple[float, ...] = ()


def source_route(space: FreeSpace, arena: Arena, task: str = "source") -> SourceRoute:
    """The shortest route from the start through all lights of a source task.

    First the exact open-path optimum (`open_path_tsp`) over the free distances between the
    lights (from the nearest grid position within the body radius of one light to the nearest of
    another's: a lower bound, since a real route enters and leaves a light at one position); then
    the route in that order driven exactly (Dijkstra leg by leg from every position the previous
    leg can end at), an upper bound. Both are distances along the grid."""
    source = arena.task(task)
    if not source.is_source:
        raise ValueError(f"{task!r} is a target task; the source route needs a source task")
    lights = source.lights
    from_start, _ = space.distances([space.start_node])
    discs = [space.nodes_within(light, space.radius) for light in lights]
    unreachable = tuple(
        i for i, d in enumerate(discs) if d.size == 0 or not np.isfinite(from_start[d]).any()
    )
    if unreachable:
        return SourceRoute(task, unreachable)
    n = len(lights)
    distances = np.zeros((n + 1, n + 1))
    for i, disc in enumerate(discs):
        distances[0, i + 1] = distances[i + 1, 0] = from_start[disc].min()
        field, _ = space.distances(disc.tolist())
        for j, other in enumerate(discs):
            distances[i + 1, j + 1] = 0.0 if i == j else field[other].min()
    lower, order = open_path_tsp(distances)
    order = tuple(k - 1 for k in order)
    # drive the route in that order: each leg a Dijkstra from every position the last one can
    # end at (at its distance so far), ending at the nearest position within reach of the light
    ends, reached = np.array([space.start_node]), np.zeros(1)
    legs_search: list[tuple[np.ndarray, np.ndarray]] = []
    for k in order:
        dist, pred = space.distances(ends.tolist(), reached.tolist())
        legs_search.append((dist, pred))
        ends, reached = discs[k], dist[discs[k]]
    node = int(ends[np.argmin(reached)])
    length = float(reached.min())
    pieces: list[list[int]] = []
    legs: list[float] = []
    for dist, pred in reversed(legs_search):  # walk back through each leg's predecessors
        piece = space.path(pred, node)
        pieces.append(piece)
        legs.append(float(dist[node] - dist[piece[0]]))
        node = piece[0]
    nodes = [space.start_node]
    for piece in reversed(pieces):
        nodes += piece[1:]
    return SourceRoute(task, (), order, length, lower, tuple(nodes), tuple(legs[::-1]))
