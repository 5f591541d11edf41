"""The arena as data: the maze's walls, the start pose, the episode rules and the tasks.

Loaded from a YAML file (default: the shipped fb_sim/config/arena.yaml) and validated on load;
every rejected file raises one ConfigError naming the file, the field and what is allowed.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal, cast

import numpy as np
import numpy.typing as npt

from fb_common.config import ConfigError, ConfigReader, field_path, load_yaml
from fb_controller.rover import RoverSpec, load_rover
from fb_sim.geometry import point_segment_distances

TRAIL_LENGTH = 4
"""Lights in every target task's hidden trail (the paper's rule, so not a config value)."""

MIN_WALL_LENGTH = 1e-6
"""Walls shorter than this (m) are refused as zero-length."""

TaskKind = Literal["source", "target"]


class UnknownTaskError(KeyError, ValueError):
    """A task name that the arena does not define; the message lists the known tasks."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


@dataclass(frozen=True, eq=False)
class Task:
    """One task of the arena.

    kind "source": all `lights` lit at the start, each goes off when reached, in any order.
    kind "target": `lights` is the hidden trail in order; only one is lit at a time, the first at
    the start, the next when the lit one is reached. lights (L, 2) in m.
    """

    name: str
    kind: TaskKind
    lights: npt.NDArray[np.float64]
    description: str = ""

    @property
    def is_source(self) -> bool:
        return self.kind == "source"

    @property
    def light_count(self) -> int:
        return int(self.lights.shape[0])

    def initial_lights_on(self) -> npt.NDArray[np.bool_]:
        """Lights lit at the start of an episode, bool (L,)."""
        lit = np.zeros(self.light_count, dtype=bool)
        if self.is_source:
            lit[:] = True
        else:
            lit[0] = True
        return lit


@dataclass(frozen=True, eq=False)
class Arena:
    """The maze shared by all tasks. walls (W, 4) rows [x1, y1, x2, y2] m; start (x, y, theta)
    in m and rad; step_duration s; light_reward is F2's H."""

    name: str
    walls: npt.NDArray[np.float64]
    start: tuple[float, float, float]
    step_duration: float
    max_steps: int
    light_reward: float
    tasks: dict[str, Task] = field(repr=False)
    source_file: str = ""
    sha256: str = ""
    """Digest of the file's bytes, to record which family a run used."""
    generator: dict[str, Any] | None = field(default=None, repr=False)
    """The optional top-level `generator` mapping of a generated family file (fb_sim.families):
    plain data, not validated here (`families check` reads it); None when the file has none."""

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the walls, m."""
        xs = self.walls[:, [0, 2]]
        ys = self.walls[:, [1, 3]]
        return float(xs.min()), float(ys.min()), float(xs.max()), float(ys.max())

    @property
    def task_names(self) -> tuple[str, ...]:
        return tuple(self.tasks)

    @property
    def target_task_names(self) -> tuple[str, ...]:
        return tuple(name for name, task in self.tasks.items() if not task.is_source)

    @property
    def source_task_names(self) -> tuple[str, ...]:
        return tuple(name for name, task in self.tasks.items() if task.is_source)

    def task(self, name: str) -> Task:
        """The task called `name`; UnknownTaskError (listing the known ones) if there is none."""
        try:
            return self.tasks[name]
        except (KeyError, TypeError):
            raise UnknownTaskError(
                f"unknown task {name!r}; the arena {self.name!r} has: {', '.join(self.tasks)}"
            ) from None


def default_arena_path() -> Path:
    """The arena file shipped in the package (fb_sim/config/arena.yaml)."""
    return Path(str(resources.files("fb_sim") / "config" / "arena.yaml"))


def load_arena(path: str | Path | None = None, rover: RoverSpec | None = None) -> Arena:
    """Load and validate an arena file (default: the shipped one); raises ConfigError.

    `rover` (default: the shipped rover) gives the body radius that lights and the start pose
    must keep from every wall.
    """
    path = default_arena_path() if path is None else Path(path)
    rover = load_rover() if rover is None else rover
    data = load_yaml(path)
    arena = parse_arena(data, str(path), rover)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return dataclasses.replace(
        arena,
        source_file=str(path),
        sha256=digest,
    )


def parse_arena(data: object, source: str, rover: RoverSpec) -> Arena:
    """Validate already-loaded arena data (as from YAML); `source` names it in errors."""
    check = ConfigReader(source)
    top = check.mapping(
        data, "", required=("name", "walls", "start", "episode", "tasks"), optional=("generator",)
    )
    name = check.string(top["name"], "name")
    radius = rover.radius

    wall_items = check.sequence(top["walls"], "walls", min_length=1)
    walls = np.empty((len(wall_items), 4))
    for i, item in enumerate(wall_items):
        path = field_path("walls", i)
        walls[i] = check.numbers(item, path, length=4)
        dx, dy = walls[i, 2] - walls[i, 0], walls[i, 3] - walls[i, 1]
        if math.sqrt(dx * dx + dy * dy) < MIN_WALL_LENGTH:  # IEEE only (no libm hypot)
            raise check.error(path, f"a wall must have non-zero length (>= {MIN_WALL_LENGTH:g} m)")
    walls.flags.writeable = False
    xmin, xmax = walls[:, [0, 2]].min(), walls[:, [0, 2]].max()
    ymin, ymax = walls[:, [1, 3]].min(), walls[:, [1, 3]].max()
    bounds_text = f"x in ({xmin:g}, {xmax:g}), y in ({ymin:g}, {ymax:g})"

    def check_clear(x: float, y: float, path: str, what: str) -> None:
        if not (xmin < x < xmax and ymin < y < ymax):
            raise check.error(
                path, f"{what} ({x:g}, {y:g}) must lie inside the arena: {bounds_text}"
            )
        gaps = point_segment_distances(np.array([x, y]), walls)
        k = int(np.argmin(gaps))
        if gaps[k] <= radius:
            raise check.error(
                path,
                f"{what} ({x:g}, {y:g}) is {gaps[k]:.4g} m from wall {k}; it must be more than "
                f"the body radius {radius:g} m from every wall",
            )

    start_map = check.mapping(top["start"], "start", required=("x", "y", "theta"))
    start = (
        check.number(start_map["x"], "start.x"),
        check.number(start_map["y"], "start.y"),
        check.number(start_map["theta"], "start.theta", minimum=-4 * math.pi, maximum=4 * math.pi),
    )
    check_clear(start[0], start[1], "start", "the start position")

    episode = check.mapping(
        top["episode"], "episode", required=("step_duration", "max_steps", "light_reward")
    )
    step_duration = check.number(
        episode["step_duration"], "episode.step_duration", minimum=0.0, min_inclusive=False
    )
    max_steps = check.integer(episode["max_steps"], "episode.max_steps", minimum=1)
    light_reward = check.number(episode["light_reward"], "episode.light_reward", minimum=0.0)

    task_map = check.mapping(top["tasks"], "tasks", any_keys=True)
    if not task_map:
        raise check.error("tasks", "at least one task is needed")
    tasks: dict[str, Task] = {}
    for task_name, spec in task_map.items():
        tpath = field_path("tasks", task_name)
        spec = check.mapping(
            spec, tpath, required=("kind",), optional=("lights", "trail", "description")
        )
        # One of TaskKind's values: check.string has checked it against them.
        kind = cast(
            TaskKind,
            check.string(spec["kind"], field_path(tpath, "kind"), choices=("source", "target")),
        )
        key = "lights" if kind == "source" else "trail"
        other = "trail" if kind == "source" else "lights"
        if other in spec:
            raise check.error(
                field_path(tpath, other),
                f"a {kind} task lists its lights under '{key}', not '{other}'",
            )
        if key not in spec:
            raise check.error(tpath, f"missing required key {key} (a {kind} task's lights)")
        lpath = field_path(tpath, key)
        if kind == "source":
            items = check.sequence(spec[key], lpath, min_length=1)
        else:
            items = check.sequence(spec[key], lpath)
            if len(items) != TRAIL_LENGTH:
                raise check.error(
                    lpath,
                    f"a target trail must have exactly {TRAIL_LENGTH} lights, got {len(items)}",
                )
        lights = np.empty((len(items), 2))
        for i, item in enumerate(items):
            ipath = field_path(lpath, i)
            lights[i] = check.numbers(item, ipath, length=2)
            check_clear(lights[i, 0], lights[i, 1], ipath, "the light")
        lights.flags.writeable = False
        description = ""
        if "description" in spec:
            description = check.string(spec["description"], field_path(tpath, "description"))
        tasks[task_name] = Task(name=task_name, kind=kind, lights=lights, description=description)

    generator = None
    if "generator" in top:
        generator = check.mapping(top["generator"], "generator", any_keys=True)

    return Arena(
        name=name,
        walls=walls,
        start=start,
        step_duration=step_duration,
        max_steps=max_steps,
        light_reward=light_reward,
        tasks=tasks,
        source_file=source,
        generator=generator,
    )


__all__ = [
    "TRAIL_LENGTH",
    "Arena",
    "ConfigError",
    "Task",
    "UnknownTaskError",
    "default_arena_path",
    "load_arena",
    "parse_arena",
]
