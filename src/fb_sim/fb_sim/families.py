"""Task-family generator: new target trails for an arena, sampled under stated constraints and
kept only when they pass the acceptance test (fb_sim.acceptance), written as an arena file.

A candidate trail is 4 lights drawn (seeded) from a lattice of light positions. It must first
meet the structural constraints (`trail_violations`): 4 distinct lights, each clear of the walls,
consecutive lights out of each other's line of sight, light 1 hidden from the start, every light
reachable, a shortest free route neither too short nor too long. Then the three acceptance
verdicts (coverage, feasibility, bootstrap; the cheapest first): random genomes essentially
never reach 3 lights, the hand-written wall follower finishes, the source lights cover the route.

`families generate --trails 30 --seed 1 --output FILE` writes the family; the file is an arena
file (load_arena, `evolve --set arena_file=FILE`, `acceptance --arena FILE`) with a top-level
`generator` mapping recording the seed, the settings and every verdict. `families check FILE`
re-verifies it. Same seed, same settings, same base arena: the same file, byte for byte.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
import yaml

from fb_common.config import ConfigError, ConfigReader, field_path, load_yaml
from fb_common.files import atomic_write_text
from fb_controller.rover import RoverSpec, load_rover
from fb_sim.acceptance import (
    BOOTSTRAP_LIGHTS,
    CHECKS,
    Evaluator,
    Verdict,
    bootstrap_verdict,
    coverage_verdict,
    feasibility_verdict,
    pick_engine,
    positive_int,
    random_reach_fractions,
    seed_value,
    task_rng,
)
from fb_sim.arena import TRAIL_LENGTH, Arena, Task, load_arena
from fb_sim.baselines import hand_written
from fb_sim.geometry import point_segment_distances, segments_cross
from fb_sim.routes import FreeSpace, Route, episode_reach, trail_route

SOURCE_TASK = "source"
"""Name of the source task in a written family file."""
TRAIL_PREFIX = "G"
"""Generated trails are named G01, G02, ..."""
LATTICE_DECIMALS = 9
"""Lattice coordinates are rounded to this many decimals (0.075 + 5 * 0.15 is 0.825, exactly as
written in a file)."""
SOURCE_LAYOUT_STREAM = "source-layout"
"""generate_source_layout's random stream is task_rng(seed, this): apart from trail sampling."""

STRUCTURAL_REASONS = (
    "duplicate",
    "distinct",
    "wall_clearance",
    "line_of_sight",
    "start_sight",
    "reachable",
    "route_short",
    "route_long",
)
"""Keys of the structural rejections, in the order checked ("duplicate": drawn before)."""
ACCEPTANCE_ORDER = ("coverage", "feasibility", "bootstrap")
"""The acceptance checks in the order a candidate meets them (cheapest first)."""
REJECTION_ORDER = STRUCTURAL_REASONS + ACCEPTANCE_ORDER


# --------------------------------------------------------------------------- settings


@dataclass(frozen=True)
class GeneratorSettings:
    """The generator's constraints and the acceptance settings (config/family_generator.yaml).

    Lengths in m. Candidate lights lie on the lattice light_offset + k * light_spacing in x and y.
    """

    light_spacing: float = 0.15
    light_offset: float = 0.075
    min_wall_clearance: float = 0.07
    hidden_from_start: bool = True
    max_route_share: float = 0.5
    min_route_m: float = 0.6
    genomes: int = 10_000
    threshold: float = 1 / 5000
    coverage_radius: float = 0.30
    grid_step: float = 0.01
    max_attempts: int = 5000


SETTING_NAMES = tuple(f.name for f in dataclasses.fields(GeneratorSettings))


def default_settings_path() -> Path:
    """The settings file shipped in the package (fb_sim/config/family_generator.yaml)."""
    return Path(str(resources.files("fb_sim") / "config" / "family_generator.yaml"))


def _settings_values(data: object, source: str, prefix: str = "") -> dict[str, Any]:
    """Validate a (partial) settings mapping; ConfigError names `source` and the field."""
    check = ConfigReader(source)
    top = check.mapping({} if data is None else data, prefix, optional=SETTING_NAMES)
    positive = {"minimum": 0.0, "min_inclusive": False}
    rules: dict[str, Callable[[Any, str], Any]] = {
        "light_spacing": lambda v, p: check.number(v, p, **positive),
        "light_offset": lambda v, p: check.number(v, p, minimum=0.0),
        "min_wall_clearance": lambda v, p: check.number(v, p, **positive),
        "hidden_from_start": check.boolean,
        "max_route_share": lambda v, p: check.number(
            v, p, minimum=0.0, maximum=1.0, min_inclusive=False
        ),
        "min_route_m": lambda v, p: check.number(v, p, minimum=0.0),
        "genomes": lambda v, p: check.integer(v, p, minimum=1),
        "threshold": lambda v, p: check.number(v, p, minimum=0.0, maximum=1.0),
        "coverage_radius": lambda v, p: check.number(v, p, **positive),
        "grid_step": lambda v, p: check.number(v, p, maximum=0.1, **positive),
        "max_attempts": lambda v, p: check.integer(v, p, minimum=1),
    }
    return {key: rules[key](value, field_path(prefix, key)) for key, value in top.items()}


def parse_generator_settings(
    data: object, source: str, prefix: str = "", base: GeneratorSettings | None = None
) -> GeneratorSettings:
    """Settings from plain data (any subset of the keys; the rest from `base`, default the
    dataclass defaults); ConfigError names `source` and the field (under `prefix`)."""
    values = _settings_values(data, source, prefix)
    return dataclasses.replace(GeneratorSettings() if base is None else base, **values)


def load_generator_settings(
    path: Path | None = None, overrides: Mapping[str, Any] = {}
) -> GeneratorSettings:
    """The shipped settings file, then `path` (any subset of the keys), then `overrides`
    (key -> value, as `--set key=value` gives them); each validated, ConfigError naming the
    file (or "--set") and the field."""
    shipped = default_settings_path()
    settings = parse_generator_settings(load_yaml(shipped), str(shipped))
    if path is not None:
        settings = parse_generator_settings(load_yaml(path), str(path), base=settings)
    if overrides:
        settings = parse_generator_settings(dict(overrides), "--set", base=settings)
    return settings


# --------------------------------------------------------------------------- candidates


def _point(p: Sequence[float]) -> str:
    return f"({float(p[0]):.3f}, {float(p[1]):.3f})"


def _reachable(space: FreeSpace, point: Sequence[float]) -> bool:
    """A free node within the body radius of `point` connected to the start (trail_route's rule)."""
    from_start = space.distances([space.start_node])[0]
    nodes = space.nodes_within(point, space.radius)
    return bool(nodes.size and np.isfinite(from_start[nodes]).any())


def light_candidates(arena: Arena, space: FreeSpace, settings: GeneratorSettings) -> np.ndarray:
    """The lattice points light_offset + k * light_spacing (x and y) strictly inside the arena's
    bounds, at least min_wall_clearance from every wall and reachable from the start in `space`;
    (K, 2) m, rows ordered by y then x, coordinates rounded to LATTICE_DECIMALS."""
    xmin, ymin, xmax, ymax = arena.bounds
    step, offset = settings.light_spacing, settings.light_offset

    def axis(lo: float, hi: float) -> np.ndarray:
        k = np.arange(math.floor((lo - offset) / step), math.ceil((hi - offset) / step) + 1)
        values = np.round(offset + k * step, LATTICE_DECIMALS)
        return values[(values > lo) & (values < hi)]

    gx, gy = np.meshgrid(axis(xmin, xmax), axis(ymin, ymax))  # rows: y, columns: x
    points = np.column_stack([gx.ravel(), gy.ravel()])
    if len(points) == 0:
        return np.zeros((0, 2))
    clearance = point_segment_distances(points, np.asarray(arena.walls)).min(axis=1)
    points = points[clearance >= settings.min_wall_clearance]
    keep = [_reachable(space, p) for p in points]
    return points[np.asarray(keep, dtype=bool)].reshape(-1, 2)


# --------------------------------------------------------------------------- structure


def _trail_arena(
    arena: Arena, name: str, lights: np.ndarray, source_lights: np.ndarray | None = None
) -> Arena:
    """`arena` with only the target task `name` (and the source task, when given)."""
    tasks = {}
    if source_lights is not None:
        source = np.array(source_lights, dtype=np.float64).reshape(-1, 2)
        source.flags.writeable = False
        tasks[SOURCE_TASK] = Task(SOURCE_TASK, "source", source)
    trail = np.array(lights, dtype=np.float64)
    trail.flags.writeable = False
    tasks[name] = Task(name, "target", trail)
    return dataclasses.replace(arena, tasks=tasks, generator=None)


def _structure(
    arena: Arena,
    space: FreeSpace,
    lights: np.ndarray,
    settings: GeneratorSettings,
    rover: RoverSpec,
    first_only: bool = False,
) -> tuple[list[tuple[str, str]], Route | None]:
    """The violated structural constraints as (key, sentence), cheapest first (only the first
    one when `first_only`), and the trail's shortest route (None when not computed)."""
    lights = np.asarray(lights, dtype=np.float64)
    if lights.shape != (TRAIL_LENGTH, 2):
        raise ValueError(f"a trail is {TRAIL_LENGTH} lights (4, 2), got shape {lights.shape}")
    found: list[tuple[str, str]] = []

    def add(key: str, sentence: str) -> bool:
        found.append((key, sentence))
        return first_only

    for i in range(TRAIL_LENGTH):
        for j in range(i + 1, TRAIL_LENGTH):
            if np.sqrt(((lights[i] - lights[j]) ** 2).sum()) <= 1e-9 and add(
                "distinct",
                f"lights {i + 1} and {j + 1} are the same point {_point(lights[i])}: a trail "
                f"needs {TRAIL_LENGTH} distinct lights",
            ):
                return found, None
    walls = np.asarray(arena.walls, dtype=np.float64)
    gaps = point_segment_distances(lights, walls)  # (4, W)
    for i in range(TRAIL_LENGTH):
        k = int(np.argmin(gaps[i]))
        if gaps[i, k] < settings.min_wall_clearance and add(
            "wall_clearance",
            f"light {i + 1} at {_point(lights[i])} is {gaps[i, k]:.3f} m from wall {k}; every "
            f"light must be at least {settings.min_wall_clearance:g} m from every wall",
        ):
            return found, None
    hidden = segments_cross(lights[:-1], lights[1:], walls).any(axis=1)
    for i in np.flatnonzero(~hidden):
        if add(
            "line_of_sight",
            f"light {i + 2} at {_point(lights[i + 1])} is in line of sight of light {i + 1} at "
            f"{_point(lights[i])}: no wall hides the next light from the one just reached",
        ):
            return found, None
    start = np.asarray(arena.start[:2], dtype=np.float64)
    if (
        settings.hidden_from_start
        and not segments_cross(start, lights[0], walls).any()
        and add(
            "start_sight",
            f"light 1 at {_point(lights[0])} is in line of sight of the start {_point(start)}",
        )
    ):
        return found, None
    route = trail_route(space, _trail_arena(arena, "trail", lights), "trail")
    for i in route.unreachable:
        if add(
            "reachable",
            f"light {i + 1} at {_point(lights[i])} cannot be reached: no free path for the body "
            f"from the start",
        ):
            return found, route
    if not route.unreachable:
        limit = settings.max_route_share * episode_reach(arena, rover)
        if route.length < settings.min_route_m and add(
            "route_short",
            f"the shortest free route is {route.length:.2f} m, shorter than the minimum "
            f"{settings.min_route_m:g} m",
        ):
            return found, route
        if route.length > limit and add(
            "route_long",
            f"the shortest free route is {route.length:.2f} m, longer than "
            f"{settings.max_route_share:g} x {episode_reach(arena, rover):.2f} m = {limit:.2f} m "
            f"(share of the distance full speed covers in an episode)",
        ):
            return found, route
    return found, route


def trail_violations(
    arena: Arena,
    space: FreeSpace,
    lights: np.ndarray,
    settings: GeneratorSettings,
    rover: RoverSpec,
) -> list[str]:
    """The structural constraints (not the acceptance test) that the trail `lights` (4, 2) m
    breaks, each as a sentence; [] when it meets them all: 4 distinct lights; each at least
    min_wall_clearance from every wall; consecutive lights out of each other's line of sight (a
    wall crosses the segment between them, touching counts, as for the light sensor); light 1
    out of the start's line of sight (if hidden_from_start); every light reachable in `space`
    (built on `arena` with the rover's radius); the shortest free route start -> l1 -> ... -> l4
    in [min_route_m, max_route_share * episode_reach]."""
    return [sentence for _, sentence in _structure(arena, space, lights, settings, rover)[0]]


# --------------------------------------------------------------------------- source layout


def generate_source_layout(
    arena: Arena,
    seed: int,
    settings: GeneratorSettings,
    rover: RoverSpec | None = None,
    lights: int | None = None,
) -> np.ndarray:
    """Source-task lights, (L, 2) m, lattice points of light_candidates: a randomised greedy cover.

    Every free node reachable from the start counts as covered when it lies within
    coverage_radius along free space (FreeSpace.distance_to_points) of a chosen light. Each
    round adds the candidate covering most still-uncovered nodes (ties broken by the rng
    task_rng(seed, "source-layout")) until all are covered; with `lights` given, exactly that
    many, in greedy order. Deterministic per seed. ValueError when the candidates cannot cover
    free space, or `lights` is not in [1, K]."""
    rover = load_rover() if rover is None else rover
    space = FreeSpace(arena, rover.radius, settings.grid_step)
    candidates = light_candidates(arena, space, settings)
    if len(candidates) == 0:
        raise ValueError("no candidate light positions: the lattice misses the free space")
    if lights is not None and not 1 <= lights <= len(candidates):
        raise ValueError(f"lights must be in [1, {len(candidates)}] (the candidates), got {lights}")
    rng = task_rng(seed, SOURCE_LAYOUT_STREAM)
    reachable = np.isfinite(space.distances([space.start_node])[0])
    covers = np.stack(
        [reachable & (space.distance_to_points(c) <= settings.coverage_radius) for c in candidates]
    )  # (K, n)
    uncovered = reachable.copy()
    chosen: list[int] = []
    available = np.ones(len(candidates), dtype=bool)
    while (uncovered.any() if lights is None else len(chosen) < lights) and available.any():
        gains = np.where(available, (covers & uncovered).sum(axis=1), -1)
        if lights is None and gains.max() == 0:
            break
        best = np.flatnonzero(gains == gains.max())
        pick = int(best[rng.integers(len(best))]) if len(best) > 1 else int(best[0])
        chosen.append(pick)
        available[pick] = False
        uncovered &= ~covers[pick]
    if lights is None and uncovered.any():
        where = space.points[np.flatnonzero(uncovered)[0]]
        raise ValueError(
            f"{int(uncovered.sum())} reachable free positions (e.g. {_point(where)}) are farther "
            f"than {settings.coverage_radius:g} m along free space from every candidate light"
        )
    return candidates[chosen].copy()


# --------------------------------------------------------------------------- sampling


class TrailSampler:
    """Draws candidate trails (indices into `candidates` (K, 2)) uniformly among the sequences
    of 4 candidates in which each light is hidden from the one before (a wall crosses the
    segment) and, if hidden_from_start, light 1 from the start: every such sequence equally
    likely. Drawn light by light, each weighted by the number of ways to complete the trail
    from it (integer walk counts, so the draw is exact), with `rng`'s integers only.

    Drawing 4 candidates independently and rejecting those in sight gives the same
    distribution, but on the shipped maze 2 of 3 draws fail that way (and max_attempts would
    count them)."""

    def __init__(self, arena: Arena, candidates: np.ndarray, settings: GeneratorSettings) -> None:
        walls = np.asarray(arena.walls, dtype=np.float64)
        k = len(candidates)
        starts = np.repeat(candidates, k, axis=0)
        ends = np.tile(candidates, (k, 1))
        self.hidden = segments_cross(starts, ends, walls).any(axis=1).reshape(k, k)
        np.fill_diagonal(self.hidden, False)
        start = np.broadcast_to(np.asarray(arena.start[:2], dtype=np.float64), candidates.shape)
        first = segments_cross(start, candidates, walls).any(axis=1)
        self.first = first if settings.hidden_from_start else np.ones(k, dtype=bool)
        # ways[m][i]: sequences of m more lights after light i, each hidden from the one before
        h = self.hidden.astype(np.int64)
        ways = [np.ones(k, dtype=np.int64)]
        for _ in range(TRAIL_LENGTH - 1):
            ways.append(h @ ways[-1])
        self.ways = ways
        self.total = int((self.first * ways[-1]).sum())

    def draw(self, rng: np.random.Generator) -> tuple[int, ...]:
        """One candidate trail, 4 indices; ValueError when no sequence exists."""
        if self.total == 0:
            raise ValueError(
                "no sequence of 4 candidate lights has each light hidden from the one before"
                " (and light 1 from the start)"
            )
        weights = self.first * self.ways[-1]
        picks: list[int] = []
        for m in range(TRAIL_LENGTH - 1, -1, -1):
            cumulative = np.cumsum(weights)
            r = int(rng.integers(int(cumulative[-1])))
            picks.append(int(np.searchsorted(cumulative, r, side="right")))
            if m:
                weights = self.hidden[picks[-1]] * self.ways[m - 1]
        return tuple(picks)


# --------------------------------------------------------------------------- generation


@dataclass(frozen=True)
class GeneratedTrail:
    """One accepted trail: lights (4, 2) m in order, its shortest free route (m), the 1-based
    index of the sampled candidate that gave it, and its verdicts (Verdict.to_json() by check)."""

    name: str
    lights: np.ndarray
    route_length: float
    attempt: int
    acceptance: dict


@dataclass(frozen=True)
class GeneratedFamily:
    """A generated family: the base arena (walls, start, episode), the source task's name and
    lights (L, 2), the trails, and how they were found (rejections: reason -> count, one reason
    per rejected candidate, the first failed in REJECTION_ORDER; seconds: wall time)."""

    base: Arena
    source_task: str
    source_lights: np.ndarray
    trails: tuple[GeneratedTrail, ...]
    seed: int
    settings: GeneratorSettings
    attempts: int
    rejections: dict[str, int]
    seconds: float
    extra_sources: tuple[tuple[str, np.ndarray], ...] = ()
    """Further source tasks written after the first: (name, lights (L, 2)); the trails were
    accepted against the first source task only (coverage check)."""


class GenerationError(RuntimeError):
    """max_attempts candidates were sampled before enough trails were accepted."""

    def __init__(self, message: str, found: int, attempts: int, rejections: dict[str, int]) -> None:
        super().__init__(message)
        self.found = found
        self.attempts = attempts
        self.rejections = rejections


def trail_names(count: int) -> list[str]:
    """G01, G02, ...: zero-padded to the width of `count` (at least 2 digits)."""
    width = max(2, len(str(count)))
    return [f"{TRAIL_PREFIX}{k:0{width}d}" for k in range(1, count + 1)]


def _verdicts(
    arena: Arena,
    name: str,
    space: FreeSpace,
    route: Route,
    source_distance: np.ndarray,
    settings: GeneratorSettings,
    rover: RoverSpec,
    rng: np.random.Generator,
    evaluate: Evaluator,
    genomes: int,
    stop_early: bool,
) -> dict[str, Verdict]:
    """The acceptance verdicts of target task `name` of `arena`, in ACCEPTANCE_ORDER (stopping
    after the first failure when `stop_early`)."""
    verdicts: dict[str, Verdict] = {}
    for check in ACCEPTANCE_ORDER:
        if check == "coverage":
            verdict = coverage_verdict(
                arena, name, route, space, source_distance, settings.coverage_radius
            )
        elif check == "feasibility":
            verdict = feasibility_verdict(arena, name, hand_written(arena, name), route, rover)
        else:
            fractions = random_reach_fractions(arena, name, genomes, rng, evaluate)
            verdict = bootstrap_verdict(fractions, settings.threshold)
        verdicts[check] = verdict
        if stop_early and not verdict.passed:
            break
    return verdicts


def _count_text(rejections: Mapping[str, int]) -> str:
    return ", ".join(f"{k} {v}" for k, v in rejections.items()) or "none"


def generate_family(
    arena: Arena,
    trails: int,
    seed: int,
    settings: GeneratorSettings | None = None,
    source_lights: np.ndarray | None = None,
    rover: RoverSpec | None = None,
    progress: Callable[[str], None] | None = None,
) -> GeneratedFamily:
    """Sample `trails` target trails for `arena` that meet the structural constraints and pass
    the acceptance test with `source_lights` (L, 2) as the source task (default: the arena's
    first source task's lights).

    Candidates: 4 lights drawn uniformly from light_candidates by np.random.default_rng(seed);
    one drawn before (accepted or not) is skipped as a duplicate; then trail_violations (first
    failure only), then coverage, feasibility, bootstrap. Trail k is checked under the name it
    would get (G01, ...), its random genomes from task_rng(seed, name), so `families check`
    reproduces its verdicts exactly. `progress` gets one line per accepted trail.
    GenerationError after max_attempts candidates; ValueError for bad arguments."""
    begin = time.perf_counter()
    settings = GeneratorSettings() if settings is None else settings
    rover = load_rover() if rover is None else rover
    if trails < 1:
        raise ValueError(f"trails must be at least 1, got {trails}")
    if seed < 0:
        raise ValueError(f"the seed must be >= 0, got {seed}")
    if settings.min_wall_clearance <= rover.radius:
        raise ValueError(
            f"min_wall_clearance {settings.min_wall_clearance:g} m must exceed the body radius "
            f"{rover.radius:g} m (an arena file refuses lights closer to a wall)"
        )
    if source_lights is None:
        if not arena.source_task_names:
            raise ValueError(f"the arena {arena.name!r} has no source task: give source_lights")
        source_lights = arena.task(arena.source_task_names[0]).lights
    source_lights = np.array(source_lights, dtype=np.float64)
    if source_lights.ndim != 2 or source_lights.shape[1] != 2 or len(source_lights) == 0:
        raise ValueError(f"source_lights must be (L, 2) with L >= 1, got {source_lights.shape}")
    source_lights.flags.writeable = False

    space = FreeSpace(arena, rover.radius, settings.grid_step)
    candidates = light_candidates(arena, space, settings)
    if len(candidates) < TRAIL_LENGTH:
        raise ValueError(
            f"only {len(candidates)} candidate light positions (lattice {settings.light_offset:g}"
            f" + k * {settings.light_spacing:g} m, clearance {settings.min_wall_clearance:g} m, "
            f"reachable): a trail needs {TRAIL_LENGTH}"
        )
    sampler = TrailSampler(arena, candidates, settings)
    source_distance = space.distance_to_points(source_lights)
    evaluate = pick_engine()[0]
    names = trail_names(trails)
    rng = np.random.default_rng(seed)
    seen: set[tuple[int, ...]] = set()
    rejections = dict.fromkeys(REJECTION_ORDER, 0)
    found: list[GeneratedTrail] = []
    attempt = 0
    while len(found) < trails:
        if attempt >= settings.max_attempts:
            counts = {k: v for k, v in rejections.items() if v}
            raise GenerationError(
                f"gave up after {attempt} attempts (max_attempts): found {len(found)} of "
                f"{trails} trails; rejections: {_count_text(counts)}",
                len(found),
                attempt,
                counts,
            )
        attempt += 1
        picks = sampler.draw(rng)
        if picks in seen:
            rejections["duplicate"] += 1
            continue
        seen.add(picks)
        lights = candidates[list(picks)]
        violations, route = _structure(arena, space, lights, settings, rover, first_only=True)
        if violations:
            rejections[violations[0][0]] += 1
            continue
        assert route is not None
        name = names[len(found)]
        trail_arena = _trail_arena(arena, name, lights, source_lights)
        verdicts = _verdicts(
            trail_arena,
            name,
            space,
            route,
            source_distance,
            settings,
            rover,
            task_rng(seed, name),
            evaluate,
            settings.genomes,
            stop_early=True,
        )
        failed = [check for check, v in verdicts.items() if not v.passed]
        if failed:
            rejections[failed[0]] += 1
            continue
        lights = lights.copy()
        lights.flags.writeable = False
        trail = GeneratedTrail(
            name=name,
            lights=lights,
            route_length=route.length,
            attempt=attempt,
            acceptance={check: verdicts[check].to_json() for check in CHECKS},
        )
        found.append(trail)
        if progress is not None:
            b = trail.acceptance["bootstrap"]
            f = trail.acceptance["feasibility"]
            progress(
                f"{name}: accepted at attempt {attempt} ({len(found)} of {trails}, "
                f"{attempt / len(found):.1f} attempts per trail so far): route "
                f"{route.length:.2f} m, {b['at_least_counts'][BOOTSTRAP_LIGHTS - 1]} of "
                f"{b['genomes']} random genomes reach {BOOTSTRAP_LIGHTS} lights, wall follower "
                f"{f['controller_time']:.3f} [{time.perf_counter() - begin:.1f} s]"
            )
    return GeneratedFamily(
        base=arena,
        source_task=SOURCE_TASK,
        source_lights=source_lights,
        trails=tuple(found),
        seed=seed,
        settings=settings,
        attempts=attempt,
        rejections={k: v for k, v in rejections.items() if v},
        seconds=time.perf_counter() - begin,
    )


# --------------------------------------------------------------------------- the file


def _round(value: float, digits: int = 6) -> float:
    return float(round(float(value), digits))


def _plain(value: Any) -> Any:
    """Plain YAML-able data: numpy scalars and arrays to Python, floats rounded to 6 digits."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [_plain(v) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return _round(value) if math.isfinite(value) else None
    return value


FILE_ONLY_DROPPED = ("seconds", "reason", "at_least_fractions")
"""Verdict fields left out of the file's summary (timing, prose, and what the counts give)."""


def _acceptance_summary(acceptance: Mapping[str, Mapping[str, Any]]) -> dict:
    return {
        check: _plain({k: v for k, v in acceptance[check].items() if k not in FILE_ONLY_DROPPED})
        for check in CHECKS
        if check in acceptance
    }


def _lights(lights: np.ndarray) -> list[list[float]]:
    return [[float(round(float(v), LATTICE_DECIMALS)) for v in row] for row in lights]


def family_document(family: GeneratedFamily) -> dict:
    """The plain data of the family file: an arena file (name, walls, start, episode, tasks)
    plus the `generator` mapping. No timing: the same family gives the same document."""
    base = family.base
    x, y, theta = (float(v) for v in base.start)
    tasks: dict[str, dict] = {
        family.source_task: {
            "kind": "source",
            "description": f"{len(family.source_lights)} lights on"
            + (
                f" (the source task of {base.name})"
                if _same_as_base(family)
                else f" (generated layout, seed {family.seed})"
            ),
            "lights": _lights(family.source_lights),
        }
    }
    for name, lights in family.extra_sources:
        tasks[name] = {
            "kind": "source",
            "description": f"{len(lights)} lights on (a further generated source layout)",
            "lights": _lights(lights),
        }
    for trail in family.trails:
        tasks[trail.name] = {
            "kind": "target",
            "description": f"generated trail (seed {family.seed}, attempt {trail.attempt}): "
            f"shortest free route {trail.route_length:.2f} m",
            "trail": _lights(trail.lights),
        }
    found = len(family.trails)
    generator = {
        "seed": family.seed,
        "base_arena": {
            "name": base.name,
            "file": Path(base.source_file).name if base.source_file else None,
            "sha256": base.sha256 or None,
        },
        "source_layout": "base arena" if _same_as_base(family) else "generated",
        "settings": _plain(dataclasses.asdict(family.settings)),
        "attempts": family.attempts,
        "attempts_per_trail": _round(family.attempts / found, 3) if found else None,
        "rejections": {k: family.rejections[k] for k in REJECTION_ORDER if k in family.rejections},
        "bootstrap_genomes": "task_rng(seed, trail name) of fb_sim.acceptance",
        "trails": {
            trail.name: {
                "attempt": trail.attempt,
                "route_length_m": _round(trail.route_length, 4),
                "acceptance": _acceptance_summary(trail.acceptance),
            }
            for trail in family.trails
        },
    }
    return {
        "name": f"{base.name}-generated-seed{family.seed}",
        "walls": [[float(v) for v in row] for row in base.walls],
        "start": {"x": x, "y": y, "theta": theta},
        "episode": {
            "step_duration": float(base.step_duration),
            "max_steps": int(base.max_steps),
            "light_reward": float(base.light_reward),
        },
        "tasks": tasks,
        "generator": generator,
    }


def _same_as_base(family: GeneratedFamily) -> bool:
    base = family.base
    if not base.source_task_names:
        return False
    lights = base.task(base.source_task_names[0]).lights
    return lights.shape == family.source_lights.shape and bool(
        np.array_equal(lights, family.source_lights)
    )


FILE_HEADER = """\
# A task family made by the generator (fb_sim.families):
#   families generate --trails {trails} --seed {seed} ...
# An arena file (fb_sim.arena.load_arena): walls, start and episode of the base arena {base},
# the source task, and the generated target trails. `generator` records the seed, the settings
# and every trail's acceptance verdicts; re-verify with `families check FILE`.
# Do not edit by hand: the file is the family's identity (its sha256 is recorded with every run).
"""


class _FamilyDumper(yaml.SafeDumper):
    """Block mappings; lists of plain values (points, walls, counts) on one line each."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flat = all(v is None or isinstance(v, bool | int | float | str) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flat)


_FamilyDumper.add_representer(list, _represent_list)


def family_text(family: GeneratedFamily) -> str:
    """The family file's text: a comment header, then family_document as YAML."""
    header = FILE_HEADER.format(trails=len(family.trails), seed=family.seed, base=family.base.name)
    body = yaml.dump(
        family_document(family),
        Dumper=_FamilyDumper,
        sort_keys=False,
        default_flow_style=False,
        allow_unicode=True,
        width=100,
    )
    return header + body


def write_family(path: Path, family: GeneratedFamily) -> Path:
    """Write the family file atomically (fb_common.files); the same family gives the same
    bytes. Returns the path."""
    path = Path(path)
    atomic_write_text(path, family_text(family))
    return path


# --------------------------------------------------------------------------- check


@dataclass(frozen=True)
class TrailCheck:
    """One trail of a family file re-verified: structural violations and acceptance verdicts."""

    name: str
    violations: list[str]
    verdicts: dict[str, Verdict]
    route_length: float

    @property
    def passed(self) -> bool:
        return not self.violations and all(v.passed for v in self.verdicts.values())

    def line(self) -> str:
        if self.passed:
            b = self.verdicts["bootstrap"].data
            f = self.verdicts["feasibility"].data
            c = self.verdicts["coverage"].data
            return (
                f"{self.name:>6}  PASS  route {self.route_length:.2f} m; "
                f"{b['at_least_counts'][BOOTSTRAP_LIGHTS - 1]} of {b['genomes']} random genomes "
                f"reach {BOOTSTRAP_LIGHTS} lights; wall follower finishes at "
                f"{f['controller_time']:.3f}; farthest route point "
                f"{c['max_distance_m'] * 100:.1f} cm from a source light"
            )
        problems = [f"structure: {v}" for v in self.violations]
        problems += [f"{k}: {v.reason}" for k, v in self.verdicts.items() if not v.passed]
        return f"{self.name:>6}  FAIL  " + "; ".join(problems)


def check_family_file(
    path: Path, genomes: int | None = None, rover: RoverSpec | None = None
) -> tuple[Arena, GeneratorSettings, list[TrailCheck]]:
    """Re-verify every target trail of a family file with its recorded settings (genomes:
    override of the recorded count) and seed; ConfigError for a file that is not a family."""
    rover = load_rover() if rover is None else rover
    arena = load_arena(path, rover)
    check = ConfigReader(str(path))
    if arena.generator is None:
        raise check.error(
            "",
            "no top-level 'generator' mapping: not a generated family file (check an arena "
            "file with the acceptance command)",
        )
    generator = check.mapping(
        arena.generator, "generator", required=("seed", "settings"), any_keys=True
    )
    seed = check.integer(generator["seed"], "generator.seed", minimum=0)
    settings = parse_generator_settings(generator["settings"], str(path), "generator.settings")
    if genomes is not None:
        settings = dataclasses.replace(settings, genomes=genomes)
    if not arena.source_task_names:
        raise check.error("tasks", "a family file needs a source task")
    source_lights = np.concatenate([arena.task(n).lights for n in arena.source_task_names])
    space = FreeSpace(arena, rover.radius, settings.grid_step)
    source_distance = space.distance_to_points(source_lights)
    evaluate = pick_engine()[0]
    results = []
    for name in arena.target_task_names:
        lights = arena.task(name).lights
        violations, route = _structure(arena, space, lights, settings, rover)
        if route is None:  # pragma: no cover - full structure checks always compute the route
            route = trail_route(space, arena, name)
        verdicts = _verdicts(
            arena,
            name,
            space,
            route,
            source_distance,
            settings,
            rover,
            task_rng(seed, name),
            evaluate,
            settings.genomes,
            stop_early=False,
        )
        results.append(
            TrailCheck(
                name,
                [s for _, s in violations],
                {c: verdicts[c] for c in CHECKS},
                route.length,
            )
        )
    return arena, settings, results


# --------------------------------------------------------------------------- command line


EPILOG = """\
examples:
  families generate --trails 30 --seed 1 --output family-seed1.yaml
  families generate --trails 6 --seed 7 --output f.yaml --set genomes=2000 --set min_route_m=1.0
  families generate --trails 10 --seed 2 --output f.yaml --source-lights 13  # generated source
  families check family-seed1.yaml
  acceptance --arena family-seed1.yaml     # the family file is an arena file: so do
  evolve --set arena_file=$PWD/family-seed1.yaml --set 'target.tasks=[G01, G02, G03]'
  sim --ros-args -p arena_file:=$PWD/family-seed1.yaml -p task:=G01

exit status: 0 done / every trail passes; 1 gave up after max_attempts / a trail fails;
2 bad usage or input; 130 interrupted (nothing written)
"""


class _Parser(argparse.ArgumentParser):
    """argparse whose errors (of every subcommand) are one line, `families: error: ... (see
    `families generate --help`)`, exit 2, instead of the usage text followed by the error."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"families: error: {_one_line(message)} (see `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="families",
        description="Generate task families (target trails that meet the structural "
        "constraints and pass\nthe acceptance test) as arena files, and re-check them. "
        "`families COMMAND --help` for each.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    gen = commands.add_parser(
        "generate",
        help="sample trails and write a family file",
        description="Sample target trails under the constraints, keep those passing the "
        "acceptance test, and write\nthe family (an arena file) with its seed and settings; "
        "the same seed gives the same file.\nProgress: one line per accepted trail on stderr.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    gen.add_argument("--trails", type=positive_int, required=True, help="trails to generate")
    gen.add_argument("--seed", type=seed_value, default=1, help="generator seed (default 1)")
    gen.add_argument("--output", required=True, metavar="FILE", help="family file to write")
    gen.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    gen.add_argument(
        "--arena",
        default=None,
        metavar="BASE",
        help="base arena file: walls, start, episode, source task (default: the shipped one)",
    )
    gen.add_argument(
        "--settings",
        default=None,
        metavar="YAML",
        help="generator settings file, any subset of the keys of the shipped "
        "fb_sim/config/family_generator.yaml",
    )
    gen.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        dest="assignments",
        help=f"override one setting (repeatable); keys: {', '.join(SETTING_NAMES)}",
    )
    gen.add_argument(
        "--source-layout",
        choices=("arena", "generated"),
        default=None,
        help="source task: the base arena's (default) or a generated greedy cover of free space",
    )
    gen.add_argument(
        "--source-lights",
        type=positive_int,
        default=None,
        metavar="N",
        help="with a generated source layout: exactly N lights (default: as many as covering "
        "free space takes)",
    )
    gen.add_argument("--quiet", action="store_true", help="no progress lines")
    chk = commands.add_parser(
        "check",
        help="re-verify every trail of a family file",
        description="Re-verify every target trail of a family file against the structural "
        "constraints and the\nacceptance test, with the settings and seed the file records "
        "(the same random genomes).\nOne line per trail; exit 0 when all pass, 1 otherwise, "
        "2 for a file that is not a family.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    chk.add_argument("file", metavar="FILE", help="family file written by `families generate`")
    chk.add_argument(
        "--genomes",
        type=positive_int,
        default=None,
        help="random genomes per trail (default: the recorded setting)",
    )
    return parser


def _assignments(texts: Sequence[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for text in texts:
        key, sep, value = text.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set takes key=value (e.g. genomes=2000), got {text!r}")
        try:
            out[key.strip()] = yaml.safe_load(value) if value.strip() else None
        except yaml.YAMLError as error:
            problem = getattr(error, "problem", None) or error
            raise ValueError(
                f"--set {key.strip()}: {value!r} is not a valid YAML value "
                f"({_one_line(str(problem))})"
            ) from error
    return out


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _error(message: str) -> int:
    print(f"families: error: {_one_line(message)}", file=sys.stderr)
    return 2


def _generate(args: argparse.Namespace) -> int:
    output = Path(args.output)
    if output.is_dir():
        return _error(f"{output} is a directory; --output names the family file to write")
    if output.exists() and not args.force:
        return _error(f"{output} exists; refusing to overwrite it (use --force)")
    if not output.parent.is_dir():
        return _error(f"the directory of {output} does not exist")
    layout = args.source_layout or ("generated" if args.source_lights is not None else "arena")
    if layout == "arena" and args.source_lights is not None:
        return _error("--source-lights needs --source-layout generated")
    try:
        rover = load_rover()
        arena = load_arena(args.arena, rover)
        settings = load_generator_settings(
            None if args.settings is None else Path(args.settings), _assignments(args.assignments)
        )
        source = None
        if layout == "generated":
            source = generate_source_layout(arena, args.seed, settings, rover, args.source_lights)
    except (ConfigError, ValueError) as error:
        return _error(str(error))
    except KeyboardInterrupt:
        print("families: interrupted; nothing written", file=sys.stderr)
        return 130
    accepted = [0]

    def progress(line: str) -> None:
        accepted[0] += 1
        if not args.quiet:
            print(f"families: {line}", file=sys.stderr, flush=True)

    try:
        family = generate_family(arena, args.trails, args.seed, settings, source, rover, progress)
        if output.exists() and not args.force:
            return _error(f"{output} appeared while generating; refusing to overwrite it")
        write_family(output, family)
    except KeyboardInterrupt:
        print(
            f"families: interrupted after {accepted[0]} accepted trails; nothing written",
            file=sys.stderr,
        )
        return 130
    except GenerationError as error:
        print(f"families: {error}", file=sys.stderr)
        return 1
    except ValueError as error:
        return _error(str(error))
    print(
        f"wrote {output}: {len(family.trails)} trails, {family.attempts} attempts "
        f"({family.attempts / len(family.trails):.1f} per trail), seed {family.seed}, "
        f"{family.seconds:.1f} s"
    )
    return 0


def _check(args: argparse.Namespace) -> int:
    try:
        arena, settings, results = check_family_file(Path(args.file), args.genomes)
    except (ConfigError, ValueError) as error:
        return _error(str(error))
    print(
        f"family {arena.name} ({arena.source_file}, sha256 {arena.sha256}): {len(results)} "
        f"trails, {settings.genomes} genomes each, threshold {settings.threshold:g}"
    )
    for result in results:
        print(result.line())
    failed = [r.name for r in results if not r.passed]
    if failed:
        print(f"FAIL: {len(failed)} of {len(results)} trails fail: {', '.join(failed)}")
        return 1
    print(f"PASS: all {len(results)} trails")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Command line `families generate ...` / `families check FILE`; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # --help (0) or bad usage (2, message printed by argparse)
        return int(stop.code or 0)
    if args.command == "generate":
        return _generate(args)
    return _check(args)


__all__ = [
    "GeneratedFamily",
    "GeneratedTrail",
    "GenerationError",
    "GeneratorSettings",
    "family_document",
    "generate_family",
    "generate_source_layout",
    "light_candidates",
    "load_generator_settings",
    "main",
    "parse_generator_settings",
    "trail_violations",
    "write_family",
]


if __name__ == "__main__":
    raise SystemExit(main())
