"""The family file: a generated family (fb_sim.families) as an arena file, and its re-check.

`family_document` is the file's plain data (the base arena's walls, start and episode, the source
task, the trails G01 ... and a top-level `generator` mapping: seed, settings, attempts, rejections
and every trail's acceptance verdicts), `write_family` writes it as YAML, the same family giving
the same bytes; `check_family_file` re-verifies every trail of such a file with the settings and
seed it records.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fb_common.config import ConfigReader
from fb_common.files import atomic_write_text
from fb_controller.rover import RoverSpec, load_rover
from fb_sim.acceptance import BOOTSTRAP_LIGHTS, CHECKS, Verdict, task_rng
from fb_sim.arena import Arena, load_arena
from fb_sim.families import (
    LATTICE_DECIMALS,
    REJECTION_ORDER,
    GeneratedFamily,
    GeneratorSettings,
    acceptance_verdicts,
    parse_generator_settings,
    trail_structure,
)
from fb_sim.routes import FreeSpace, trail_route


def _round(value: float | np.floating[Any], digits: int = 6) -> float:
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


def _acceptance_summary(acceptance: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    return {
        check: _plain({k: v for k, v in acceptance[check].items() if k not in FILE_ONLY_DROPPED})
        for check in CHECKS
        if check in acceptance
    }


def _lights(lights: np.ndarray) -> list[list[float]]:
    return [[float(round(float(v), LATTICE_DECIMALS)) for v in row] for row in lights]


def family_document(family: GeneratedFamily) -> dict[str, Any]:
    """The plain data of the family file: an arena file (name, walls, start, episode, tasks)
    plus the `generator` mapping. No timing: the same family gives the same document."""
    base = family.base
    x, y, theta = (float(v) for v in base.start)
    tasks: dict[str, dict[str, Any]] = {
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


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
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
    results = []
    for name in arena.target_task_names:
        lights = arena.task(name).lights
        violations, route = trail_structure(arena, space, lights, settings, rover)
        if route is None:  # pragma: no cover - full structure checks always compute the route
            route = trail_route(space, arena, name)
        verdicts = acceptance_verdicts(
            arena,
            name,
            space,
            route,
            source_distance,
            settings,
            rover,
            task_rng(seed, name),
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
