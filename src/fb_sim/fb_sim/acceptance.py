"""Acceptance test of a task family (DESIGN.md): three verdicts per target trail and one per
source task, in seconds.

(1) bootstrap: of N random genomes (seeded) the fraction reaching at least 3 of the trail's 4
    lights is at most a threshold (default 0: none);
(2) feasibility: every trail light can be reached at all (a flood fill of the positions the body
    fits, from the start), the shortest such route fits in the distance an episode allows, and a
    hand-written controller (wall following with light seeking, best of 16 plans) finishes;
(3) coverage: every point of the trail's route (the shortest free path start -> light 1 -> ...
    -> light 4) lies within a radius (default 30 cm), measured along free space, of a source light.
source check, per source task: (a) the shortest route of the body from the start through all its
    lights, in any order, is at most a share (default 60 %) of the distance full speed covers in
    an episode; (b) the hand-written wall follower (best plan of hands) steps on at least
    11 of them.

`acceptance [--genomes 10000] [--seed 1] [--arena FILE] [--tasks T1 T2] [--json OUT]` prints one
line per source task and per trail per check and exits 0 when every check passes, 1 otherwise.
"""

from __future__ import annotations

import argparse
import heapq
import itertools
import json
import math
import sys
import time
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fb_controller.config import ConfigError
from fb_controller.drive import network_output_to_wheel_speed
from fb_controller.genome import random_genomes
from fb_controller.rover import RoverSpec, load_rover
from fb_sim.arena import TRAIL_LENGTH, Arena, load_arena
from fb_sim.engine import BatchEpisode, EpisodeResults, Policy, evaluate_genomes
from fb_sim.geometry import point_segment_distances, segments_cross

DEFAULT_GENOMES = 10_000
DEFAULT_SEED = 1
DEFAULT_THRESHOLD = 0.0
"""Largest fraction of random genomes allowed to reach BOOTSTRAP_LIGHTS lights (check 1): none.
(Until fb-family-2 it was 1 in 2,000; the families generator keeps its own, 1 in 5,000.)"""
BOOTSTRAP_LIGHTS = 3
"""Reaching this many lights at generation 0 is what lets a run from random starts succeed."""
DEFAULT_COVERAGE_RADIUS = 0.30
"""m along free space: the farthest a point of a trail's route may be from a source light."""
DEFAULT_GRID_STEP = 0.01
"""m: spacing of the grid of body-centre positions of the free-space flood fill."""
DEFAULT_SOURCE_ROUTE_SHARE = 0.6
"""The source check (a): largest share of an episode's reach (`episode_reach`) the shortest
route from the start through all the source lights may take (the paper: the episode "is more
than enough time for a robot following a path connecting all lights to step on them all")."""
DEFAULT_SOURCE_MIN_LIGHTS = 11
"""The source check (b): source lights the hand-written wall follower must step on (of 13; all
of them when a source task has fewer)."""

CHECKS = ("bootstrap", "feasibility", "coverage")

Evaluator = Callable[..., EpisodeResults]


# --------------------------------------------------------------------------- engines


def pick_engine(name: str = "auto") -> tuple[Evaluator, str]:
    """The genome evaluator: "fast" (fb_sim.fast, numba), "numpy" (fb_sim.engine), or "auto"
    (fast if it imports, else numpy). Both give the same results; returns (function, name)."""
    if name not in ("auto", "fast", "numpy"):
        raise ValueError(f"engine must be 'auto', 'fast' or 'numpy', got {name!r}")
    if name in ("auto", "fast"):
        try:
            from fb_sim.fast import evaluate_genomes_fast
        except Exception as error:  # any failure to import means: not available
            if name == "fast":
                raise RuntimeError(
                    f"the fast engine (fb_sim.fast) is not available: {error}"
                ) from error
        else:
            return evaluate_genomes_fast, "fast"
    return evaluate_genomes, "numpy"


def task_rng(seed: int, task: str) -> np.random.Generator:
    """The random genomes of `task` under `seed`: independent of the other tasks and of which
    tasks are checked (the same task and seed always give the same genomes)."""
    return np.random.default_rng([seed, zlib.crc32(task.encode())])


# --------------------------------------------------------------------------- (1) random genomes


@dataclass(frozen=True)
class ReachFractions:
    """Of `genomes` random genomes on a task: fraction (and count) reaching at least k lights,
    k = 1..4."""

    task: str
    genomes: int
    at_least: tuple[float, ...]
    seconds: float
    counts: tuple[int, ...] = ()

    def line(self) -> str:
        cells = "  ".join(f">={k}: {f:.4%}" for k, f in enumerate(self.at_least, start=1))
        return f"{self.task:>6}  {cells}  ({self.genomes} genomes, {self.seconds:.1f} s)"


def random_reach_fractions(
    arena: Arena,
    task: str,
    genomes: int,
    rng: np.random.Generator,
    evaluate: Evaluator | None = None,
) -> ReachFractions:
    """Evaluate `genomes` uniform random genomes on `task` and count lights reached."""
    evaluate = pick_engine()[0] if evaluate is None else evaluate
    start = time.perf_counter()
    results = evaluate(arena, task, random_genomes(genomes, rng))
    counts = tuple(int((results.lights_reached >= k).sum()) for k in range(1, TRAIL_LENGTH + 1))
    return ReachFractions(
        task, genomes, tuple(c / genomes for c in counts), time.perf_counter() - start, counts
    )


@dataclass(frozen=True)
class Verdict:
    """One check of one trail: passed or not, the reason in words, and the numbers behind it."""

    task: str
    check: str
    passed: bool
    reason: str
    data: dict = field(default_factory=dict)

    def line(self) -> str:
        status = "PASS" if self.passed else "FAIL"
        return f"{self.task:>6}  {self.check:<11}  {status}  {self.reason}"

    def to_json(self) -> dict:
        return {"passed": self.passed, "reason": self.reason, **self.data}


def bootstrap_passes(count: int, genomes: int, threshold: float) -> bool:
    """Check (1)'s rule: count / genomes <= threshold (equality passes)."""
    return count <= threshold * genomes * (1 + 1e-12)


def allowed_text(threshold: float) -> str:
    """Check (1)'s threshold in words: "none" for 0, else "<= 0.050%"."""
    return "none" if threshold == 0 else f"<= {threshold:.3%}"


def bootstrap_verdict(fractions: ReachFractions, threshold: float = DEFAULT_THRESHOLD) -> Verdict:
    """Check (1): the fraction of random genomes reaching BOOTSTRAP_LIGHTS lights <= threshold."""
    k = BOOTSTRAP_LIGHTS
    count, n = fractions.counts[k - 1], fractions.genomes
    fraction = count / n
    passed = bootstrap_passes(count, n, threshold)
    context = ", ".join(
        f">={j} {c} ({c / n:.2%})" for j, c in enumerate(fractions.counts, start=1) if j != k
    )
    if passed:
        reason = (
            f"{count} of {n} random genomes ({fraction:.3%}) reach >= {k} lights "
            f"(allowed {allowed_text(threshold)}); {context}"
        )
    else:
        reason = (
            f"random genomes reach {k} lights too often ({count} of {n}, {fraction:.3%}; "
            f"allowed {allowed_text(threshold)}): the trail does not suffer from the bootstrap "
            f"problem; {context}"
        )
    data = {
        "genomes": n,
        "at_least_counts": list(fractions.counts),
        "at_least_fractions": list(fractions.at_least),
        "fraction": fraction,
        "threshold": threshold,
        "seconds": round(fractions.seconds, 3),
    }
    return Verdict(fractions.task, "bootstrap", passed, reason, data)


# --------------------------------------------------------------------------- hand-written control

SECTOR_ANGLES = np.array([0, 1, 2, 3, 4, -3, -2, -1]) * (math.pi / 4)
"""Each sensor's direction relative to the heading, in (-pi, pi]."""
MIRROR = np.array([0, 7, 6, 5, 4, 3, 2, 1])
"""Sensor k seen in a mirror (left <-> right)."""
HANDS = ("right", "left")


def wall_follower(hand: str = "right", corridor_reading: float = 0.37) -> Policy:
    """A reactive controller: seek the sensed light (walls push it off), else follow the wall on
    `hand` ("right" or "left") at `corridor_reading`, the IR reading of a rover centred in a
    15 cm corridor. Inputs (N, 16) -> outputs (N, 2) in (-0.5, 0.5), like a network.
    """
    if hand not in HANDS:
        raise ValueError(f"hand must be 'right' or 'left', got {hand!r}")

    def policy(inputs: np.ndarray) -> np.ndarray:
        ir, light = inputs[:, :8], inputs[:, 8:]
        if hand == "left":  # mirror the sensors; the turn is mirrored back at the end
            ir, light = ir[:, MIRROR], light[:, MIRROR]
        n = inputs.shape[0]
        side, diagonal, front = ir[:, 6], ir[:, 7], ir[:, 0]
        # follow the right wall; turn > 0 is counter-clockwise
        turn = 0.8 * (side - corridor_reading) + 0.8 * diagonal
        speed = np.full(n, 0.45)
        lost = (ir[:, 5] + side + diagonal) == 0  # no wall on the right: arc right to find it
        turn = np.where(lost, -0.12, turn)
        speed = np.where(lost, 0.4, speed)
        blocked = (front > 0.15) | (diagonal > 0.55)  # a wall ahead: turn left on the spot
        turn = np.where(blocked, 0.35, turn)
        speed = np.where(blocked, 0.0, speed)
        # a light in sight: turn towards its cone, drive only when it is ahead and clear
        seen = light.max(axis=1) > 0
        angle = SECTOR_ANGLES[light.argmax(axis=1)]
        push = 0.6 * (ir[:, 7] + 0.5 * ir[:, 6] - ir[:, 1] - 0.5 * ir[:, 2])
        seek = 0.45 * angle / (math.pi / 4) + push
        clear = 1.0 - np.maximum(front, 0.7 * np.maximum(ir[:, 1], ir[:, 7]))
        seek_speed = np.where(np.abs(angle) < 0.1, 0.45 * clear, 0.0)
        turn = np.where(seen, seek, turn)
        speed = np.where(seen, seek_speed, speed)
        if hand == "left":
            turn = -turn
        return np.column_stack([speed - turn, speed + turn]).clip(-0.499, 0.499)

    return policy


@dataclass(frozen=True)
class HandWrittenResult:
    """The best plan of the hand-written controller on a task (`plan[k]`: the hand followed
    while looking for trail light k + 1) and its episode (with its path)."""

    task: str
    plan: tuple[str, ...]
    results: EpisodeResults
    plans_finishing: int
    plans_tried: int

    @property
    def finished(self) -> bool:
        return bool(self.results.target_time[0] < 1)

    def line(self) -> str:
        r = self.results
        outcome = f"time {r.target_time[0]:.3f}" if r.target_time[0] < 1 else "not finished"
        return (
            f"{self.task:>6}  best plan {'-'.join(self.plan)}: {r.lights_reached[0]} lights, "
            f"{outcome}  ({self.plans_finishing} of {self.plans_tried} plans finish)"
        )


def hand_written(arena: Arena, task: str) -> HandWrittenResult:
    """Run the wall follower with light seeking on a target task under every plan of hands
    (right or left for each of the 4 trail lights: 16 plans, one batch). The controller counts
    the lights it has stepped on (a button press a real rover feels) to switch hands; otherwise
    it is reactive. Returns the fastest plan (or the one reaching most lights)."""
    plans = list(itertools.product(HANDS, repeat=TRAIL_LENGTH))
    results = run_plans(arena, task, plans)
    best = int(np.lexsort((results.target_time, -results.lights_reached))[0])
    return HandWrittenResult(
        task, plans[best], _row(results, best), int((results.target_time < 1).sum()), len(plans)
    )


def run_plans(
    arena: Arena, task: str, plans: Sequence[Sequence[str]], rover: RoverSpec | None = None
) -> EpisodeResults:
    """The wall follower under each plan of hands, one batch: plan p (K hands) follows the wall
    on hand p[min(c, K - 1)] after stepping on c lights. Results with trajectories, (P,) rows."""
    policies = {hand: wall_follower(hand) for hand in HANDS}
    episode = BatchEpisode(arena, task, len(plans), rover)
    hands = np.array([list(plan) for plan in plans])
    depth = hands.shape[1]
    paths = [episode.pose.copy()]
    while not episode.all_done:
        inputs = episode.observe().inputs
        current = hands[np.arange(len(plans)), np.minimum(episode.lights_reached, depth - 1)]
        outputs = np.zeros((len(plans), 2))
        for hand, policy in policies.items():
            mask = current == hand
            outputs[mask] = policy(inputs)[mask]
        episode.advance(network_output_to_wheel_speed(outputs))
        paths.append(episode.pose.copy())
    while len(paths) < arena.max_steps + 1:
        paths.append(paths[-1])
    return episode.results(np.stack(paths, axis=1))


def _row(results: EpisodeResults, k: int) -> EpisodeResults:
    """Row k of a batch's results, as a batch of one."""
    trajectories = None if results.trajectories is None else results.trajectories[k : k + 1]
    return EpisodeResults(
        **{
            name: getattr(results, name)[k : k + 1]
            for name in ("f1", "f2", "target_time", "lights_reached", "steps_survived", "crashed")
        },
        trajectories=trajectories,
    )


# --------------------------------------------------------------------------- free space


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
    return gaps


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
            self.moves.append((di, dj, step * math.hypot(di, dj), k[ok]))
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

    def nodes_within(self, point: Sequence[float], distance: float) -> np.ndarray:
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


def _xy(point: Sequence[float]) -> str:
    return f"({point[0]:.3f}, {point[1]:.3f})"


# --------------------------------------------------------------------------- (2), (3) verdicts


def feasibility_verdict(
    arena: Arena, task: str, hand: HandWrittenResult, route: Route, rover: RoverSpec
) -> Verdict:
    """Check (2): every light reachable, the route within an episode's reach, and the
    hand-written controller finishing (best plan)."""
    r = hand.results
    lights = arena.task(task).lights
    reached = int(r.lights_reached[0])
    plan = "-".join(hand.plan)
    if hand.finished:
        controller = (
            f"the hand-written wall follower finishes at {r.target_time[0]:.3f} of the episode "
            f"(plan {plan}, {hand.plans_finishing} of {hand.plans_tried} plans finish)"
        )
    else:
        how = (
            f"crashed at step {int(r.steps_survived[0]) + 1}"
            if r.crashed[0]
            else f"ran out of the {arena.max_steps} steps"
        )
        controller = (
            f"the hand-written wall follower reached only {reached} of {TRAIL_LENGTH} lights "
            f"(best of {hand.plans_tried} plans: {plan}; {how})"
        )
    reach = episode_reach(arena, rover)
    data = {
        "controller_finished": hand.finished,
        "controller_lights": reached,
        "controller_time": float(r.target_time[0]),
        "controller_plan": list(hand.plan),
        "plans_finishing": hand.plans_finishing,
        "plans_tried": hand.plans_tried,
        "unreachable_lights": [i + 1 for i in route.unreachable],
        "route_length_m": None if route.unreachable else round(route.length, 4),
        "episode_reach_m": round(reach, 4),
    }
    if route.unreachable:
        walled = ", ".join(f"light {i + 1} at {_xy(lights[i])}" for i in route.unreachable)
        reason = (
            f"{walled} cannot be reached at all: no free path for the body (radius "
            f"{rover.radius * 100:.3g} cm) from the start, it is walled in; {controller}"
        )
        return Verdict(task, "feasibility", False, reason, data)
    if route.length > reach:
        reason = (
            f"the shortest free route is {route.length:.2f} m, longer than the {reach:.2f} m the "
            f"rover covers at full speed in an episode; {controller}"
        )
        return Verdict(task, "feasibility", False, reason, data)
    route_text = f"every light has a free path (shortest route {route.length:.2f} m of {reach:.1f})"
    if hand.finished:
        return Verdict(task, "feasibility", True, f"{controller}; {route_text}", data)
    return Verdict(
        task,
        "feasibility",
        False,
        f"{controller}, although {route_text}: the trail needs more than wall following",
        data,
    )


def coverage_verdict(
    arena: Arena,
    task: str,
    route: Route,
    space: FreeSpace,
    source_distance: np.ndarray | None,
    radius: float = DEFAULT_COVERAGE_RADIUS,
) -> Verdict:
    """Check (3): every node of the trail's shortest route within `radius` (along free space)
    of a source light. `source_distance`: FreeSpace.distance_to_points of the source lights
    (None: the arena has no source task)."""
    data: dict = {"radius_m": radius}
    if source_distance is None:
        return Verdict(task, "coverage", False, "the arena has no source task", data)
    if route.unreachable:
        which = " and ".join(str(i + 1) for i in route.unreachable)
        noun = "light" if len(route.unreachable) == 1 else "lights"
        reason = f"{noun} {which} cannot be reached, so no source light can cover the route"
        return Verdict(task, "coverage", False, reason, data)
    along = source_distance[list(route.nodes)]
    worst = int(np.argmax(along))
    farthest = float(along[worst])
    point = space.points[route.nodes[worst]]
    uncovered = float((along > radius).mean())
    data |= {
        "max_distance_m": round(farthest, 4) if math.isfinite(farthest) else None,
        "farthest_point": [round(float(v), 4) for v in point],
        "route_share_beyond_radius": round(uncovered, 4),
    }
    if farthest <= radius:
        reason = (
            f"every point of the route (start, lights 1-{TRAIL_LENGTH}; {route.length:.2f} m) is "
            f"within {farthest * 100:.1f} cm along free space of a source light "
            f"(allowed {radius * 100:.0f} cm)"
        )
        return Verdict(task, "coverage", True, reason, data)
    distance = f"{farthest * 100:.1f} cm" if math.isfinite(farthest) else "no free path"
    reason = (
        f"the route passes {_xy(point)}, {distance} along free space from the nearest source "
        f"light (allowed {radius * 100:.0f} cm; {uncovered:.0%} of the route is farther): the "
        f"source task does not cover that corridor or room"
    )
    return Verdict(task, "coverage", False, reason, data)


# --------------------------------------------------------------------------- the source check

_EPISODE_STATE = (
    "pose",
    "lights_on",
    "next_light",
    "steps",
    "done",
    "crashed",
    "finished",
    "lights_reached",
    "f1_sum",
    "f2_sum",
    "finish_step",
    "wheel_speeds",
)
"""BatchEpisode's per-rover state arrays (its docstring's list): what a fork copies."""


def _episode_rows(episode: BatchEpisode, rows: np.ndarray) -> BatchEpisode:
    """A new batch holding copies of `rows` (M,) of `episode`, at the same step."""
    fork = BatchEpisode(episode.arena, episode.task, len(rows), episode.rover)
    for name in _EPISODE_STATE:
        setattr(fork, name, getattr(episode, name)[rows].copy())
    fork.step = episode.step
    return fork


@dataclass(frozen=True)
class SourceWallFollower:
    """The wall follower on a source task under every plan of hands.

    A plan gives the hand to follow after stepping on c lights, c = 0 .. L - 1 (2^L plans, the
    source-task version of `hand_written`'s plans for a trail). `plan`: the best plan's hands up to
    the count it reached (the rest never act); `results`: its episode (one row, with the path);
    `behaviours`: how many distinct episodes the plans make (plans that differ only in hands they
    never use drive alike); `one_hand`: lights stepped on with one hand throughout, by hand;
    `outcomes`: every distinct episode as (the hands it used, lights stepped on, the step of its
    last light), in the order they ended."""

    task: str
    plan: tuple[str, ...]
    results: EpisodeResults
    last_light_step: int
    behaviours: int
    plans: int
    one_hand: dict[str, int]
    outcomes: tuple[tuple[tuple[str, ...], int, int], ...] = field(default=(), repr=False)

    @property
    def lights(self) -> int:
        return int(self.results.lights_reached[0])

    def line(self) -> str:
        hands = ", ".join(f"{hand} {count}" for hand, count in self.one_hand.items())
        return (
            f"{self.task:>6}  best plan {'-'.join(self.plan)}: {self.lights} lights by step "
            f"{self.last_light_step}  (one hand throughout: {hands})"
        )


def hand_written_source(
    arena: Arena, task: str = "source", rover: RoverSpec | None = None
) -> SourceWallFollower:
    """Run the wall follower with light seeking on a source task under all 2^L plans of hands
    (switched by the count of lights stepped on, as `hand_written` does on a trail) and return
    the plan stepping on the most lights (ties: the earliest last light, then the first plan in
    the order right before left).

    The plans are explored as a tree: two rovers start (right hand, left hand), and a rover that
    steps on a light and goes on is replaced by two copies of itself, one per hand for what
    follows. Since the rovers of a batch do not interact, this drives exactly the episodes of all
    2^L plans run in one batch, each once however many plans share it (2^L episodes at most)."""
    rover = load_rover() if rover is None else rover
    source = arena.task(task)
    if not source.is_source:
        raise ValueError(f"{task!r} is a target task; the source check needs a source task")
    light_count = source.light_count
    policies = {hand: wall_follower(hand) for hand in HANDS}
    episode = BatchEpisode(arena, source, len(HANDS), rover)
    prefixes: list[tuple[str, ...]] = [(hand,) for hand in HANDS]
    last_step = np.zeros(len(HANDS), dtype=np.intp)
    ended: list[tuple[tuple[str, ...], int, int]] = []  # (hands, lights, last light's step)
    while True:
        rows = episode.active()
        observation = episode.sense(rows)
        current = np.array([prefixes[k][int(episode.lights_reached[k])] for k in rows])
        inputs = observation.inputs
        outputs = np.zeros((rows.size, 2))
        for hand, policy in policies.items():
            mask = current == hand
            if mask.any():
                outputs[mask] = policy(inputs[mask])
        before = episode.lights_reached.copy()
        episode.advance_rows(
            rows, network_output_to_wheel_speed(outputs), observation.ir.max(axis=1)
        )
        last_step[episode.lights_reached > before] = episode.step
        for k in np.flatnonzero(episode.done & (episode.steps == episode.step)).tolist():
            ended.append((prefixes[k], int(episode.lights_reached[k]), int(last_step[k])))
        if episode.all_done:
            break
        rows = episode.active()
        grown = episode.lights_reached[rows] > before[rows]
        if grown.any() or rows.size < episode.n:
            keep: list[int] = []
            new_prefixes: list[tuple[str, ...]] = []
            for k, fork in zip(rows.tolist(), grown.tolist(), strict=True):
                prefix = prefixes[k]
                if not fork:
                    keep.append(k)
                    new_prefixes.append(prefix)
                    continue
                # the hands for every count from here to the new one (more than one only when
                # a step lands on two lights at once: then the copies drive alike)
                added = int(episode.lights_reached[k]) + 1 - len(prefix)
                for hands in itertools.product(HANDS, repeat=added):
                    keep.append(k)
                    new_prefixes.append(prefix + hands)
            index = np.asarray(keep, dtype=np.intp)
            episode = _episode_rows(episode, index)
            last_step = last_step[index]
            prefixes = new_prefixes
    rank = {hand: i for i, hand in enumerate(HANDS)}
    hands, lights, step = min(ended, key=lambda e: (-e[1], e[2], [rank[h] for h in e[0]]))
    full_plan = hands + (hands[-1],) * (light_count - len(hands))  # the rest never act
    plans = [full_plan, *((hand,) * light_count for hand in HANDS)]
    results = run_plans(arena, task, plans, rover)
    if int(results.lights_reached[0]) != lights:  # the tree and the batch must agree
        raise RuntimeError("the wall follower's best source plan drove differently in a batch")
    one_hand = {hand: int(results.lights_reached[1 + i]) for i, hand in enumerate(HANDS)}
    return SourceWallFollower(
        task,
        hands,
        _row(results, 0),
        step,
        len(ended),
        len(HANDS) ** light_count,
        one_hand,
        tuple(ended),
    )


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


def source_verdict(
    arena: Arena,
    route: SourceRoute,
    hand: SourceWallFollower,
    rover: RoverSpec,
    route_share: float = DEFAULT_SOURCE_ROUTE_SHARE,
    min_lights: int = DEFAULT_SOURCE_MIN_LIGHTS,
) -> Verdict:
    """The source check: (a) the shortest route through all the source task's lights is at most
    `route_share` of the episode's reach (`episode_reach`), (b) the hand-written wall follower
    (best plan) steps on at least `min_lights` of them (all of them when the task has fewer)."""
    task = route.task
    lights = arena.task(task).lights
    reach = episode_reach(arena, rover)
    needed = min(min_lights, len(lights))
    data: dict = {
        "lights": len(lights),
        "unreachable_lights": [i + 1 for i in route.unreachable],
        "route_length_m": None if route.unreachable else round(route.length, 4),
        "route_lower_bound_m": None if route.unreachable else round(route.lower_bound, 4),
        "route_order": [i + 1 for i in route.order],
        "episode_reach_m": round(reach, 4),
        "route_share": None if route.unreachable else round(route.length / reach, 4),
        "max_route_share": route_share,
        "controller_lights": hand.lights,
        "controller_plan": list(hand.plan),
        "controller_last_light_step": hand.last_light_step,
        "controller_one_hand": dict(hand.one_hand),
        "min_controller_lights": needed,
        "plans": hand.plans,
        "plan_behaviours": hand.behaviours,
    }
    controller = (
        f"the hand-written wall follower steps on {hand.lights} of {len(lights)} "
        f"(best plan {'-'.join(hand.plan)}, last light at step {hand.last_light_step} of "
        f"{arena.max_steps}; one hand throughout: "
        f"{', '.join(f'{h} {n}' for h, n in hand.one_hand.items())}; needed {needed})"
    )
    if route.unreachable:
        walled = ", ".join(f"light {i + 1} at {_xy(lights[i])}" for i in route.unreachable)
        reason = (
            f"{walled} cannot be reached at all: no free path for the body from the start; "
            f"{controller}"
        )
        return Verdict(task, "source", False, reason, data)
    share = route.length / reach
    order = " ".join(str(i + 1) for i in route.order)
    route_text = (
        f"the shortest route through all {len(lights)} lights is {route.length:.2f} m "
        f"({share:.0%} of the {reach:.1f} m an episode covers at full speed; allowed "
        f"{route_share:.0%}; no route is shorter than {route.lower_bound:.2f} m), lights in "
        f"the order {order}"
    )
    problems = []
    if share > route_share * (1 + 1e-12):
        problems.append("the route is too long for the episode")
    if hand.lights < needed:
        problems.append("the wall follower steps on too few lights")
    if problems:
        reason = f"{'; '.join(problems)}: {route_text}; {controller}"
        return Verdict(task, "source", False, reason, data)
    return Verdict(task, "source", True, f"{route_text}; {controller}", data)


# --------------------------------------------------------------------------- the whole family


@dataclass(frozen=True)
class FamilyReport:
    """The verdicts of every checked trail (`verdicts`: task -> check -> Verdict), the source
    check of every checked source task (`sources`: task -> Verdict), and the settings they were
    made with. The family passes when every one of them passes."""

    arena: Arena
    verdicts: dict[str, dict[str, Verdict]]
    settings: dict
    seconds: float
    sources: dict[str, Verdict] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        trails = all(v.passed for checks in self.verdicts.values() for v in checks.values())
        return trails and all(v.passed for v in self.sources.values())

    def failures(self) -> dict[str, list[str]]:
        """Task -> the names of its failed checks (trails and source tasks alike)."""
        failed = {
            task: [name for name, v in checks.items() if not v.passed]
            for task, checks in self.verdicts.items()
            if not all(v.passed for v in checks.values())
        }
        failed |= {task: [v.check] for task, v in self.sources.items() if not v.passed}
        return failed

    def lines(self) -> list[str]:
        out = [v.line() for v in self.sources.values()]
        for checks in self.verdicts.values():
            out += [v.line() for v in checks.values()]
        return out

    def summary(self) -> str:
        n = len(self.verdicts)
        sources = len(self.sources)
        checked = f"all {n} trails pass all {len(CHECKS)} checks"
        if sources:
            checked += (
                ", the source task passes the source check"
                if sources == 1
                else f", all {sources} source tasks pass the source check"
            )
        if self.passed:
            return f"PASS: {checked} ({self.seconds:.1f} s)"
        trails = {t: c for t, c in self.failures().items() if t in self.verdicts}
        parts = []
        if trails:
            failed = "; ".join(f"{t} ({', '.join(c)})" for t, c in trails.items())
            parts.append(f"{len(trails)} of {n} trails fail: {failed}")
        bad = [t for t, v in self.sources.items() if not v.passed]
        if bad:
            parts.append(f"source check fails: {', '.join(bad)}")
        return f"FAIL: {'; '.join(parts)} ({self.seconds:.1f} s)"

    def to_json(self) -> dict:
        return {
            "arena": self.arena.name,
            "arena_file": self.arena.source_file,
            "arena_sha256": self.arena.sha256,
            "passed": self.passed,
            "settings": self.settings,
            "seconds": round(self.seconds, 3),
            "sources": {task: v.to_json() for task, v in self.sources.items()},
            "tasks": {
                task: {
                    "passed": all(v.passed for v in checks.values()),
                    **{name: v.to_json() for name, v in checks.items()},
                }
                for task, checks in self.verdicts.items()
            },
        }


def check_source(
    arena: Arena,
    task: str = "source",
    space: FreeSpace | None = None,
    rover: RoverSpec | None = None,
    route_share: float = DEFAULT_SOURCE_ROUTE_SHARE,
    min_lights: int = DEFAULT_SOURCE_MIN_LIGHTS,
    grid_step: float = DEFAULT_GRID_STEP,
) -> Verdict:
    """The source check of one source task (`source_route`, `hand_written_source`,
    `source_verdict`); `space` (default: a new FreeSpace of the arena) is reused if given."""
    rover = load_rover() if rover is None else rover
    space = FreeSpace(arena, rover.radius, grid_step) if space is None else space
    route = source_route(space, arena, task)
    hand = hand_written_source(arena, task, rover)
    return source_verdict(arena, route, hand, rover, route_share, min_lights)


def check_family(
    arena: Arena,
    tasks: Sequence[str] | None = None,
    genomes: int = DEFAULT_GENOMES,
    seed: int = DEFAULT_SEED,
    threshold: float = DEFAULT_THRESHOLD,
    coverage_radius: float = DEFAULT_COVERAGE_RADIUS,
    grid_step: float = DEFAULT_GRID_STEP,
    engine: str = "auto",
    rover: RoverSpec | None = None,
    source_tasks: Sequence[str] | None = None,
    source_route_share: float = DEFAULT_SOURCE_ROUTE_SHARE,
    source_min_lights: int = DEFAULT_SOURCE_MIN_LIGHTS,
) -> FamilyReport:
    """Run the three checks on the target tasks `tasks` (default: all of the arena's) and the
    source check on the source tasks `source_tasks` (default: all of the arena's; () for none)."""
    begin = time.perf_counter()
    rover = load_rover() if rover is None else rover
    tasks = list(arena.target_task_names if tasks is None else tasks)
    for task in tasks:
        if arena.task(task).is_source:  # UnknownTaskError for unknown names
            raise ValueError(f"{task!r} is a source task; only target trails are checked")
    source_tasks = list(arena.source_task_names if source_tasks is None else source_tasks)
    for task in source_tasks:
        if not arena.task(task).is_source:
            raise ValueError(f"{task!r} is a target task; the source check is for source tasks")
    evaluate, engine_name = pick_engine(engine)
    space = FreeSpace(arena, rover.radius, grid_step)
    sources = [arena.task(name).lights for name in arena.source_task_names]
    source_distance = space.distance_to_points(np.concatenate(sources)) if sources else None
    source_verdicts = {
        task: check_source(
            arena, task, space, rover, source_route_share, source_min_lights, grid_step
        )
        for task in source_tasks
    }
    verdicts: dict[str, dict[str, Verdict]] = {}
    for task in tasks:
        fractions = random_reach_fractions(arena, task, genomes, task_rng(seed, task), evaluate)
        route = trail_route(space, arena, task)
        hand = hand_written(arena, task)
        verdicts[task] = {
            "bootstrap": bootstrap_verdict(fractions, threshold),
            "feasibility": feasibility_verdict(arena, task, hand, route, rover),
            "coverage": coverage_verdict(
                arena, task, route, space, source_distance, coverage_radius
            ),
        }
    settings = {
        "genomes": genomes,
        "seed": seed,
        "threshold": threshold,
        "bootstrap_lights": BOOTSTRAP_LIGHTS,
        "coverage_radius_m": coverage_radius,
        "grid_step_m": grid_step,
        "engine": engine_name,
        "tasks": tasks,
        "source_tasks": source_tasks,
        "source_route_share": source_route_share,
        "source_min_lights": source_min_lights,
    }
    return FamilyReport(arena, verdicts, settings, time.perf_counter() - begin, source_verdicts)


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def seed_value(text: str) -> int:
    """argparse type: a seed, an integer >= 0."""
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def _fraction(text: str) -> float:
    value = float(text)
    if not 0 <= value <= 1:
        raise argparse.ArgumentTypeError(f"must be a fraction in [0, 1], got {value}")
    return value


def _length(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be a positive length in m, got {value}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="acceptance",
        description=__doc__.split("\n\n")[0],
        epilog="Exit status: 0 every trail passes every check, 1 some check fails, 2 bad usage "
        "or a bad arena file.",
    )
    parser.add_argument(
        "--genomes",
        type=positive_int,
        default=DEFAULT_GENOMES,
        help=f"random genomes per trail for check 1 (default {DEFAULT_GENOMES})",
    )
    parser.add_argument(
        "--seed",
        type=seed_value,
        default=DEFAULT_SEED,
        help=f"seed of the random genomes; each task draws its own from (seed, task name) "
        f"(default {DEFAULT_SEED})",
    )
    parser.add_argument(
        "--arena",
        default=None,
        metavar="FILE",
        help="arena YAML file (default: the shipped fb_sim/config/arena.yaml)",
    )
    parser.add_argument(
        "--tasks",
        nargs="+",
        default=None,
        metavar="TASK",
        help="target trails to check (default: every target task of the arena)",
    )
    parser.add_argument(
        "--json",
        default=None,
        metavar="OUT",
        help="also write the results (with the arena file's sha256) as JSON to OUT",
    )
    parser.add_argument(
        "--threshold",
        type=_fraction,
        default=DEFAULT_THRESHOLD,
        help=f"check 1: largest fraction of random genomes allowed to reach "
        f"{BOOTSTRAP_LIGHTS} lights (default {DEFAULT_THRESHOLD:g}: none)",
    )
    parser.add_argument(
        "--coverage-radius",
        type=_length,
        default=DEFAULT_COVERAGE_RADIUS,
        metavar="M",
        help=f"check 3: farthest (m, along free space) a point of a trail's route may be from a "
        f"source light (default {DEFAULT_COVERAGE_RADIUS})",
    )
    parser.add_argument(
        "--grid",
        type=_length,
        default=DEFAULT_GRID_STEP,
        metavar="M",
        help=f"grid step (m) of the free-space flood fill (default {DEFAULT_GRID_STEP})",
    )
    parser.add_argument(
        "--source-tasks",
        nargs="*",
        default=None,
        metavar="TASK",
        help="source tasks to give the source check (default: every source task of the arena; "
        "the option with no names: none)",
    )
    parser.add_argument(
        "--source-route-share",
        type=_fraction,
        default=DEFAULT_SOURCE_ROUTE_SHARE,
        metavar="F",
        help=f"source check (a): largest share of an episode's reach the shortest route through "
        f"all source lights may take (default {DEFAULT_SOURCE_ROUTE_SHARE})",
    )
    parser.add_argument(
        "--source-min-lights",
        type=positive_int,
        default=DEFAULT_SOURCE_MIN_LIGHTS,
        metavar="N",
        help=f"source check (b): source lights the hand-written wall follower must step on "
        f"(default {DEFAULT_SOURCE_MIN_LIGHTS}; all of them when a task has fewer)",
    )
    parser.add_argument(
        "--engine",
        choices=("auto", "fast", "numpy"),
        default="auto",
        help="genome evaluator for check 1 (default auto: fb_sim.fast if it imports, else numpy)",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: the three checks on every target trail and the source check; exit 0 if all
    pass, else 1."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        arena = load_arena(args.arena)
    except ConfigError as error:
        print(f"acceptance: {error}", file=sys.stderr)
        return 2
    try:
        report = check_family(
            arena,
            tasks=args.tasks,
            genomes=args.genomes,
            seed=args.seed,
            threshold=args.threshold,
            coverage_radius=args.coverage_radius,
            grid_step=args.grid,
            engine=args.engine,
            source_tasks=args.source_tasks,
            source_route_share=args.source_route_share,
            source_min_lights=args.source_min_lights,
        )
    except (KeyError, ValueError, RuntimeError) as error:
        print(f"acceptance: {error}", file=sys.stderr)
        return 2
    s = report.settings
    print(
        f"arena {arena.name} ({arena.source_file}, sha256 {arena.sha256})\n"
        f"(1) bootstrap: {s['genomes']} random genomes per trail (seed {s['seed']}, "
        f"{s['engine']} engine), >= {BOOTSTRAP_LIGHTS} lights allowed "
        f"{allowed_text(s['threshold'])}; "
        f"(2) feasibility: lights reachable ({s['grid_step_m'] * 100:g} cm flood fill), "
        f"the wall follower finishes; (3) coverage: route within "
        f"{s['coverage_radius_m'] * 100:g} cm of a source light; source check: the shortest "
        f"route through all source lights at most {s['source_route_share']:.0%} of an "
        f"episode's reach, the wall follower steps on at least {s['source_min_lights']}"
    )
    for line in report.lines():
        print(line)
    print(report.summary())
    if args.json:
        Path(args.json).write_text(json.dumps(report.to_json(), indent=2) + "\n")
    return 0 if report.passed else 1


if __name__ == "__main__":
    raise SystemExit(main())
