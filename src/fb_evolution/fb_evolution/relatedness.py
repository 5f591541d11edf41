"""How related a target trail is to the source task and to a set of family ancestors.

Two kinds of measure per trail (docs/DESIGN.md, sections 3.5 and 7: a seeded run appears to
succeed when some ancestors already get far along the trail at generation 0, so "related" should
mean "the ancestors' behaviour already covers the trail"):

structural (the maze and the lights only, no genomes):
  light_to_source_m   mean over the trail's 4 lights of the free-space distance to the nearest
                      source light, m;
  route_overlap       share of the trail's shortest route (start -> light 1 -> ... -> light 4)
                      within `radius` of the source task's routes (the union of the shortest free
                      paths from the start to every source light);
  route_length_m      the trail's shortest route, m;
  random_at_least_3   (generated families, added by the study report) the share of the
                      acceptance test's random genomes reaching >= 3 of the trail's lights.
behavioural (one ancestor set, generation 0):
  at_least_k          share of the set reaching >= k of the trail's lights, k = 1..4;
  path_overlap        mean over the set of the share of the trail's route within `radius` of the
                      ancestor's own path on the source task.

Distances are along free space (fb_sim.routes.FreeSpace: where the body fits), the same grid
the acceptance test uses. Pure library: evaluation is the fast engine, in-process.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fb_controller.rover import load_rover
from fb_sim.arena import TRAIL_LENGTH, Arena
from fb_sim.engine import evaluate_genomes
from fb_sim.routes import FreeSpace, Route, trail_route

DEFAULT_RADIUS = 0.075
"""m: a point of a route counts as covered within this distance (half a 15 cm corridor)."""

STRUCTURAL = ("light_to_source_m", "route_overlap", "route_length_m")
BEHAVIOURAL = ("at_least_1", "at_least_2", "at_least_3", "at_least_4", "path_overlap")


def route_points(
    space: FreeSpace, arena: Arena, task: str, route: Route | None = None
) -> npt.NDArray[np.float64]:
    """The trail's shortest free route (`route`, default computed) as points (R, 2), m;
    ValueError if a light is unreachable."""
    route = trail_route(space, arena, task) if route is None else route
    if route.unreachable:
        lights = ", ".join(str(i + 1) for i in route.unreachable)
        raise ValueError(f"{task}: light(s) {lights} cannot be reached, the trail has no route")
    return space.points[list(route.nodes)]


def source_route_points(
    space: FreeSpace, source_lights: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """The union of the shortest free paths from the start to every reachable source light,
    (S, 2) m (each light entered at its nearest node within the body radius)."""
    dist, pred = space.distances([space.start_node])
    nodes: set[int] = {space.start_node}
    for light in np.asarray(source_lights, dtype=np.float64).reshape(-1, 2):
        near = space.nodes_within(light, space.radius)
        near = near[np.isfinite(dist[near])]
        if near.size:
            nodes.update(space.path(pred, int(near[np.argmin(dist[near])])))
    return space.points[sorted(nodes)]


@dataclass(frozen=True)
class SourceGeometry:
    """What the structural measures need of a source task, computed once for every trail:
    field (n,) the free-space distance of each grid node to the nearest source light, m;
    routes (S, 2) the source routes' points (source_route_points)."""

    field: npt.NDArray[np.float64]
    routes: npt.NDArray[np.float64]


def source_geometry(space: FreeSpace, source_lights: npt.NDArray[np.float64]) -> SourceGeometry:
    lights = np.asarray(source_lights, dtype=np.float64)
    return SourceGeometry(space.distance_to_points(lights), source_route_points(space, lights))


def covered_share(
    points: npt.NDArray[np.float64], cover: npt.NDArray[np.float64], radius: float
) -> float:
    """Share of `points` (R, 2) within `radius` (straight line) of any of `cover` (C, 2)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    cover = np.asarray(cover, dtype=np.float64).reshape(-1, 2)
    if points.shape[0] == 0 or cover.shape[0] == 0:
        return 0.0
    d2 = ((points[:, np.newaxis, :] - cover[np.newaxis, :, :]) ** 2).sum(axis=2)
    return float((d2.min(axis=1) <= radius * radius).mean())


def path_overlaps(
    route: npt.NDArray[np.float64], trajectories: npt.NDArray[np.float64], radius: float
) -> npt.NDArray[np.float64]:
    """Per path, the share of the route (R, 2) within `radius` of its poses: trajectories
    (N, T, 3) -> (N,)."""
    return np.array([covered_share(route, path[:, :2], radius) for path in trajectories])


def light_to_source_distances(
    space: FreeSpace, lights: npt.NDArray[np.float64], field: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """Free-space distance from each light (L, 2) to the nearest source light, (L,) m (inf where
    there is no free path); field: SourceGeometry.field."""
    out = []
    for light in np.asarray(lights, dtype=np.float64).reshape(-1, 2):
        near = space.nodes_within(light, space.radius)
        step = np.sqrt(((space.points[near] - light) ** 2).sum(axis=1))
        out.append(float((field[near] + step).min()) if near.size else np.inf)
    return np.array(out)


def structural_measures(
    space: FreeSpace,
    lights: npt.NDArray[np.float64],
    route: Route,
    source: SourceGeometry,
    radius: float = DEFAULT_RADIUS,
) -> dict[str, float]:
    """The structural measures (module docstring) of a trail, its lights (4, 2) and its route
    (routes.trail_route, every light reachable), against one source task."""
    points = space.points[list(route.nodes)]
    return {
        "light_to_source_m": float(light_to_source_distances(space, lights, source.field).mean()),
        "route_overlap": covered_share(points, source.routes, radius),
        "route_length_m": float(route.length),
    }


@dataclass(frozen=True)
class SourcePaths:
    """An ancestor set's paths on the source task, computed once and reused for every trail."""

    name: str
    genomes: npt.NDArray[np.float64]  # (N, 55)
    trajectories: npt.NDArray[np.float64]  # (N, max_steps + 1, 3)


def source_paths(
    arena: Arena, source_task: str, name: str, genomes: npt.NDArray[np.float64]
) -> SourcePaths:
    """Drive every genome (N, 55) of a set on the source task and keep its path."""
    results = evaluate_genomes(arena, source_task, genomes, record_trajectories=True)
    assert results.trajectories is not None  # asked for by record_trajectories
    return SourcePaths(name, np.asarray(genomes, dtype=np.float64), results.trajectories)


def behavioural_measures(
    arena: Arena,
    task: str,
    route: npt.NDArray[np.float64],
    paths: SourcePaths,
    radius: float = DEFAULT_RADIUS,
) -> dict[str, float]:
    """The behavioural measures (module docstring) of one ancestor set on one trail, whose
    route is the points (R, 2)."""
    reached = evaluate_genomes(arena, task, paths.genomes).lights_reached
    measures = {f"at_least_{k}": float(np.mean(reached >= k)) for k in range(1, TRAIL_LENGTH + 1)}
    measures["path_overlap"] = float(path_overlaps(route, paths.trajectories, radius).mean())
    return measures


def trail_measures(
    arena: Arena,
    tasks: Sequence[str],
    source_tasks: Sequence[str],
    sets: Sequence[tuple[str, str, npt.NDArray[np.float64]]],
    radius: float = DEFAULT_RADIUS,
    space: FreeSpace | None = None,
) -> dict[str, dict[str, dict[str, dict[str, float]]]]:
    """Every measure of every trail: task -> {"structural": {source task: {...}},
    "behavioural": {set name: {...}}}. sets: (name, its source task, genomes (N, 55)); each
    set's paths are driven on its own source task."""
    space = FreeSpace(arena, load_rover().radius) if space is None else space
    paths = [source_paths(arena, source, name, X) for name, source, X in sets]
    geometry = {
        source: source_geometry(space, arena.task(source).lights) for source in source_tasks
    }
    measures = {}
    for task in tasks:
        route = trail_route(space, arena, task)
        points = route_points(space, arena, task, route)
        lights = arena.task(task).lights
        measures[task] = {
            "structural": {
                source: structural_measures(space, lights, route, g, radius)
                for source, g in geometry.items()
            },
            "behavioural": {
                p.name: behavioural_measures(arena, task, points, p, radius) for p in paths
            },
        }
    return measures


__all__ = [
    "BEHAVIOURAL",
    "DEFAULT_RADIUS",
    "STRUCTURAL",
    "SourceGeometry",
    "SourcePaths",
    "behavioural_measures",
    "covered_share",
    "light_to_source_distances",
    "path_overlaps",
    "route_points",
    "source_geometry",
    "source_paths",
    "source_route_points",
    "structural_measures",
    "trail_measures",
]
