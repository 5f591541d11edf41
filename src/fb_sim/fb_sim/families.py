"""Task-family generator: new target trails for an arena, sampled under stated constraints and
kept only when they pass the acceptance test (fb_sim.acceptance), written as an arena file.

A candidate trail is 4 lights drawn (seeded) from a lattice of light positions. It must first
meet the structural constraints (`trail_violations`): 4 distinct lights, each clear of the walls,
consecutive lights out of each other's line of sight, light 1 hidden from the start, every light
reachable, a shortest free route neither too short nor too long. Then the three acceptance
verdicts (coverage, feasibility, bootstrap; the cheapest first): random genomes essentially
never reach 3 lights, the hand-written wall follower finishes, the source lights cover the route.

The family file (an arena file with a top-level `generator` mapping recording the seed, the
settings and every verdict) is written and re-verified by fb_sim.family_file; the `families`
command (`families generate ...`, `families check FILE`) is fb_sim.families_cli. Same seed, same
settings, same base arena: the same file, byte for byte.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from fb_common.config import ConfigReader, field_path, load_yaml
from fb_controller.rover import RoverSpec, load_rover
from fb_sim.acceptance import (
    BOOTSTRAP_LIGHTS,
    CHECKS,
    Verdict,
    bootstrap_verdict,
    coverage_verdict,
    feasibility_verdict,
    random_reach_fractions,
    task_rng,
)
from fb_sim.arena import TRAIL_LENGTH, Arena, Task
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
    positive: dict[str, Any] = {"minimum": 0.0, "min_inclusive": False}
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


def _point(p: Sequence[float] | np.ndarray) -> str:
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
    candidates: np.ndarray = points[np.asarray(keep, dtype=bool)].reshape(-1, 2)
    return candidates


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


def trail_structure(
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
    for i in np.flatnonzero(~hidden).tolist():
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
    return [sentence for _, sentence in trail_structure(arena, space, lights, settings, rover)[0]]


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
    acceptance: dict[str, Any]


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


def acceptance_verdicts(
    arena: Arena,
    name: str,
    space: FreeSpace,
    route: Route,
    source_distance: np.ndarray,
    settings: GeneratorSettings,
    rover: RoverSpec,
    rng: np.random.Generator,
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
            fractions = random_reach_fractions(arena, name, genomes, rng)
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
        violations, route = trail_structure(arena, space, lights, settings, rover, first_only=True)
        if violations:
            rejections[violations[0][0]] += 1
            continue
        assert route is not None
        name = names[len(found)]
        trail_arena = _trail_arena(arena, name, lights, source_lights)
        verdicts = acceptance_verdicts(
            trail_arena,
            name,
            space,
            route,
            source_distance,
            settings,
            rover,
            task_rng(seed, name),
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


__all__ = [
    "GeneratedFamily",
    "GeneratedTrail",
    "GenerationError",
    "GeneratorSettings",
    "acceptance_verdicts",
    "generate_family",
    "generate_source_layout",
    "light_candidates",
    "load_generator_settings",
    "parse_generator_settings",
    "trail_structure",
    "trail_violations",
]
