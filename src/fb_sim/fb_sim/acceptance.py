"""Acceptance test of a task family (DESIGN.md): three verdicts per target trail, in seconds.

(1) bootstrap: of N random genomes (seeded) the fraction reaching at least 3 of the trail's 4
    lights is at most a threshold (default 1 in 2,000: essentially never);
(2) feasibility: every trail light can be reached at all (a flood fill of the positions the body
    fits, from the start), the shortest such route fits in the distance an episode allows, and a
    hand-written controller (wall following with light seeking, best of 16 plans) finishes;
(3) coverage: every point of the trail's route (the shortest free path start -> light 1 -> ...
    -> light 4) lies within a radius (default 30 cm), measured along free space, of a source light.

`acceptance [--genomes 10000] [--seed 1] [--arena FILE] [--tasks T1 T2] [--json OUT]` prints one
line per trail per check and exits 0 when every trail passes every check, 1 otherwise.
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
DEFAULT_THRESHOLD = 1 / 2000
"""Largest fraction of random genomes allowed to reach BOOTSTRAP_LIGHTS lights (check 1)."""
BOOTSTRAP_LIGHTS = 3
"""Reaching this many lights at generation 0 is what lets a run from random starts succeed."""
DEFAULT_COVERAGE_RADIUS = 0.30
"""m along free space: the farthest a point of a trail's route may be from a source light."""
DEFAULT_GRID_STEP = 0.01
"""m: spacing of the grid of body-centre positions of the free-space flood fill."""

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
            f"(allowed <= {threshold:.3%}); {context}"
        )
    else:
        reason = (
            f"random genomes reach {k} lights too often ({count} of {n}, {fraction:.3%} > "
            f"{threshold:.3%}): the trail does not suffer from the bootstrap problem; {context}"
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
    policies = {hand: wall_follower(hand) for hand in HANDS}
    episode = BatchEpisode(arena, task, len(plans))
    hands = np.array(plans)
    paths = [episode.pose.copy()]
    while not episode.all_done:
        inputs = episode.observe().inputs
        current = hands[np.arange(len(plans)), np.minimum(episode.lights_reached, TRAIL_LENGTH - 1)]
        outputs = np.zeros((len(plans), 2))
        for hand, policy in policies.items():
            mask = current == hand
            outputs[mask] = policy(inputs)[mask]
        episode.advance(network_output_to_wheel_speed(outputs))
        paths.append(episode.pose.copy())
    while len(paths) < arena.max_steps + 1:
        paths.append(paths[-1])
    results = episode.results(np.stack(paths, axis=1))
    best = int(np.lexsort((results.target_time, -results.lights_reached))[0])
    chosen = EpisodeResults(
        **{
            name: getattr(results, name)[best : best + 1]
            for name in ("f1", "f2", "target_time", "lights_reached", "steps_survived", "crashed")
        },
        trajectories=results.trajectories[best : best + 1],
    )
    return HandWrittenResult(
        task, plans[best], chosen, int((results.target_time < 1).sum()), len(plans)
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


# --------------------------------------------------------------------------- the whole family


@dataclass(frozen=True)
class FamilyReport:
    """The verdicts of every checked trail and the settings they were made with."""

    arena: Arena
    verdicts: dict[str, dict[str, Verdict]]
    settings: dict
    seconds: float

    @property
    def passed(self) -> bool:
        return all(v.passed for checks in self.verdicts.values() for v in checks.values())

    def failures(self) -> dict[str, list[str]]:
        return {
            task: [name for name, v in checks.items() if not v.passed]
            for task, checks in self.verdicts.items()
            if not all(v.passed for v in checks.values())
        }

    def lines(self) -> list[str]:
        out = []
        for checks in self.verdicts.values():
            out += [v.line() for v in checks.values()]
        return out

    def summary(self) -> str:
        n = len(self.verdicts)
        if self.passed:
            return f"PASS: all {n} trails pass all {len(CHECKS)} checks ({self.seconds:.1f} s)"
        failed = "; ".join(f"{t} ({', '.join(c)})" for t, c in self.failures().items())
        return f"FAIL: {len(self.failures())} of {n} trails fail: {failed} ({self.seconds:.1f} s)"

    def to_json(self) -> dict:
        return {
            "arena": self.arena.name,
            "arena_file": self.arena.source_file,
            "arena_sha256": self.arena.sha256,
            "passed": self.passed,
            "settings": self.settings,
            "seconds": round(self.seconds, 3),
            "tasks": {
                task: {
                    "passed": all(v.passed for v in checks.values()),
                    **{name: v.to_json() for name, v in checks.items()},
                }
                for task, checks in self.verdicts.items()
            },
        }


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
) -> FamilyReport:
    """Run the three checks on the target tasks `tasks` (default: all of the arena's)."""
    begin = time.perf_counter()
    rover = load_rover() if rover is None else rover
    tasks = list(arena.target_task_names if tasks is None else tasks)
    for task in tasks:
        if arena.task(task).is_source:  # UnknownTaskError for unknown names
            raise ValueError(f"{task!r} is a source task; only target trails are checked")
    evaluate, engine_name = pick_engine(engine)
    space = FreeSpace(arena, rover.radius, grid_step)
    sources = [arena.task(name).lights for name in arena.source_task_names]
    source_distance = space.distance_to_points(np.concatenate(sources)) if sources else None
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
    }
    return FamilyReport(arena, verdicts, settings, time.perf_counter() - begin)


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
        f"{BOOTSTRAP_LIGHTS} lights (default 1/2000 = {DEFAULT_THRESHOLD})",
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
        "--engine",
        choices=("auto", "fast", "numpy"),
        default="auto",
        help="genome evaluator for check 1 (default auto: fb_sim.fast if it imports, else numpy)",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: the three checks on every target trail; exit 0 if all pass, else 1."""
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
        )
    except (KeyError, ValueError, RuntimeError) as error:
        print(f"acceptance: {error}", file=sys.stderr)
        return 2
    s = report.settings
    print(
        f"arena {arena.name} ({arena.source_file}, sha256 {arena.sha256})\n"
        f"(1) bootstrap: {s['genomes']} random genomes per trail (seed {s['seed']}, "
        f"{s['engine']} engine), >= {BOOTSTRAP_LIGHTS} lights at most {s['threshold']:.3%}; "
        f"(2) feasibility: lights reachable ({s['grid_step_m'] * 100:g} cm flood fill), "
        f"the wall follower finishes; (3) coverage: route within "
        f"{s['coverage_radius_m'] * 100:g} cm of a source light"
    )
    for line in report.lines():
        print(line)
    print(report.summary())
    if args.json:
        Path(args.json).write_text(json.dumps(report.to_json(), indent=2) + "\n")
    return 0 if report.passed else 1


if __name__ == "__main__":
    raise SystemExit(main())
