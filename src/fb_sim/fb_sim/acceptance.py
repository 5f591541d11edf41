"""Acceptance test of a task family (docs/DESIGN.md, section 4): three verdicts per target trail
and one per source task, in seconds.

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

The free-space route planner is fb_sim.routes, the hand-written wall follower fb_sim.baselines.
"""

from __future__ import annotations

import math
import time
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fb_controller.genome import random_genomes
from fb_controller.rover import RoverSpec, load_rover
from fb_sim.arena import TRAIL_LENGTH, Arena
from fb_sim.baselines import (
    HandWrittenResult,
    SourceWallFollower,
    hand_written,
    hand_written_source,
)
from fb_sim.engine import evaluate_genomes
from fb_sim.routes import (
    DEFAULT_GRID_STEP,
    FreeSpace,
    Route,
    SourceRoute,
    episode_reach,
    source_route,
    trail_route,
)

DEFAULT_GENOMES = 10_000
DEFAULT_SEED = 1
DEFAULT_THRESHOLD = 0.0
"""Largest fraction of random genomes allowed to reach BOOTSTRAP_LIGHTS lights (check 1): none.
(Until fb-family-2 it was 1 in 2,000; the families generator keeps its own, 1 in 5,000.)"""
BOOTSTRAP_LIGHTS = 3
"""Reaching this many lights at generation 0 is what lets a run from random starts succeed."""
DEFAULT_COVERAGE_RADIUS = 0.30
"""m along free space: the farthest a point of a trail's route may be from a source light."""
DEFAULT_SOURCE_ROUTE_SHARE = 0.6
"""The source check (a): largest share of an episode's reach (`episode_reach`) the shortest
route from the start through all the source lights may take (the paper: the episode "is more
than enough time for a robot following a path connecting all lights to step on them all")."""
DEFAULT_SOURCE_MIN_LIGHTS = 11
"""The source check (b): source lights the hand-written wall follower must step on (of 13; all
of them when a source task has fewer)."""

CHECKS = ("bootstrap", "feasibility", "coverage")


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
) -> ReachFractions:
    """Evaluate `genomes` uniform random genomes on `task` and count lights reached."""
    start = time.perf_counter()
    results = evaluate_genomes(arena, task, random_genomes(genomes, rng))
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
    data: dict[str, Any] = field(default_factory=dict)

    def line(self) -> str:
        status = "PASS" if self.passed else "FAIL"
        return f"{self.task:>6}  {self.check:<11}  {status}  {self.reason}"

    def to_json(self) -> dict[str, Any]:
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
    data: dict[str, Any] = {"radius_m": radius}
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
    data: dict[str, Any] = {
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
    settings: dict[str, Any]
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

    def to_json(self) -> dict[str, Any]:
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
        fractions = random_reach_fractions(arena, task, genomes, task_rng(seed, task))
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
        # Not a choice: the one engine, fb_sim.engine.evaluate_genomes, under the name the
        # published reports (docs/results/acceptance.json) record, so that they regenerate as
        # they are.
        "engine": "fast",
        "tasks": tasks,
        "source_tasks": source_tasks,
        "source_route_share": source_route_share,
        "source_min_lights": source_min_lights,
    }
    return FamilyReport(arena, verdicts, settings, time.perf_counter() - begin, source_verdicts)
