"""Drawings of the arena with matplotlib (Agg): the maze, a task's lights, rover paths.

`python -m fb_sim.draw OUTPUT.png [ARENA.yaml]` draws one panel per task (the source task, then
T1..T6), like the paper's figures 2 and 3: walls, the start pose, the lights (numbered in trail
order for target tasks), and on each source panel the shortest route of the body through all its
lights (fb_sim.routes.source_route, dotted, lights numbered in its order; `--no-route` leaves
it out).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt
from matplotlib.patches import Circle, FancyArrow

from fb_controller.rover import RoverSpec, load_rover
from fb_sim.arena import Arena, Task, load_arena
from fb_sim.routes import FreeSpace, episode_reach, source_route

WALL_COLOUR = "#222222"
LIGHT_COLOUR = "#f2b705"
START_COLOUR = "#1f77b4"
PATH_COLOURS = ("#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf")
ROUTE_COLOUR = "#1f77b4"


def draw_arena(
    ax: Any,
    arena: Arena,
    task: Task | str | None = None,
    rover: RoverSpec | None = None,
    title: str | None = None,
) -> None:
    """Draw the walls, the start pose and (if given) a task's lights on a matplotlib Axes."""
    rover = load_rover() if rover is None else rover
    if isinstance(task, str):
        task = arena.task(task)
    for x1, y1, x2, y2 in arena.walls:
        ax.plot([x1, x2], [y1, y2], color=WALL_COLOUR, linewidth=2.0, solid_capstyle="round")
    x, y, theta = arena.start
    ax.add_patch(Circle((x, y), rover.radius, fill=False, edgecolor=START_COLOUR, linewidth=1.2))
    ax.add_patch(
        FancyArrow(
            x,
            y,
            1.6 * rover.radius * math.cos(theta),
            1.6 * rover.radius * math.sin(theta),
            width=0.003,
            head_width=0.012,
            length_includes_head=True,
            color=START_COLOUR,
        )
    )
    if task is not None:
        for i, (lx, ly) in enumerate(task.lights):
            ax.add_patch(
                Circle((lx, ly), rover.radius, facecolor=LIGHT_COLOUR, edgecolor="#7a5c00", lw=0.8)
            )
            label = str(i + 1) if not task.is_source else ""
            if label:
                ax.text(lx, ly, label, ha="center", va="center", fontsize=8, weight="bold")
    xmin, ymin, xmax, ymax = arena.bounds
    margin = 0.02
    ax.set_xlim(xmin - margin, xmax + margin)
    ax.set_ylim(ymin - margin, ymax + margin)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title is None and task is not None:
        title = task.name if not task.description else f"{task.name}"
    if title:
        ax.set_title(title, fontsize=10)


def draw_paths(
    ax: Any,
    paths: npt.ArrayLike,
    colours: Sequence[str] = PATH_COLOURS,
    labels: Sequence[str] | None = None,
    linewidth: float = 1.2,
) -> None:
    """Overlay rover paths (N, T, 3) (or one (T, 3)) [x, y, theta] on an Axes drawn by draw_arena;
    each path ends with a dot at its last pose."""
    array = np.asarray(paths, dtype=np.float64)
    if array.ndim == 2:
        array = array[np.newaxis]
    for i, path in enumerate(array):
        colour = colours[i % len(colours)]
        label = labels[i] if labels is not None and i < len(labels) else None
        ax.plot(path[:, 0], path[:, 1], color=colour, linewidth=linewidth, label=label)
        ax.plot(path[-1, 0], path[-1, 1], "o", color=colour, markersize=3)
    if labels:
        ax.legend(fontsize=7, loc="upper right")


def draw_source_route(
    ax: Any, arena: Arena, task: Task | str = "source", rover: RoverSpec | None = None
) -> float:
    """Overlay the shortest route of the body through all lights of a source task (dotted) on an
    Axes drawn by draw_arena, each light numbered in the route's order; returns its length, m
    (inf, nothing drawn, when a light cannot be reached)."""
    rover = load_rover() if rover is None else rover
    name = task if isinstance(task, str) else task.name
    space = FreeSpace(arena, rover.radius)
    route = source_route(space, arena, name)
    if route.unreachable:
        return math.inf
    points = space.points[list(route.nodes)]  # (K, 2)
    ax.plot(points[:, 0], points[:, 1], ":", color=ROUTE_COLOUR, linewidth=1.4)
    lights = arena.task(name).lights
    for rank, k in enumerate(route.order, start=1):
        ax.text(*lights[k], str(rank), ha="center", va="center", fontsize=7, color="#333333")
    return route.length


def draw_family(
    arena: Arena,
    output: str | Path,
    rover: RoverSpec | None = None,
    columns: int = 4,
    source_routes: bool = True,
) -> Path:
    """One panel per task of the arena (source first), saved as a PNG at `output`; with
    `source_routes`, each source panel shows its shortest route through all lights."""
    rover = load_rover() if rover is None else rover
    names = list(arena.source_task_names) + list(arena.target_task_names)
    rows = math.ceil(len(names) / columns)
    xmin, ymin, xmax, ymax = arena.bounds
    aspect = (ymax - ymin) / (xmax - xmin)
    fig, axes = plt.subplots(
        rows, columns, figsize=(3.2 * columns, 3.2 * columns * aspect * rows / columns + 0.6 * rows)
    )
    axes = np.atleast_1d(axes).ravel()
    for ax, name in zip(axes, names, strict=False):
        task = arena.task(name)
        title = (
            f"{name} ({task.light_count} lights, all on)"
            if task.is_source
            else f"{name}: trail 1-4"
        )
        draw_arena(ax, arena, task, rover, title=title)
        if task.is_source and source_routes:
            length = draw_source_route(ax, arena, task, rover)
            if math.isfinite(length):
                share = length / episode_reach(arena, rover)
                ax.set_title(f"{title}\nroute {length:.2f} m ({share:.0%} of reach)", fontsize=10)
    for ax in axes[len(names) :]:
        ax.axis("off")
    fig.suptitle(f"arena {arena.name}: start bottom right, facing left", fontsize=11)
    fig.tight_layout()
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(output, dpi=120)
    plt.close(fig)
    return output


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: draw the arena's tasks to a PNG."""
    parser = argparse.ArgumentParser(description="Draw the arena and its tasks to a PNG.")
    parser.add_argument("output", help="PNG file to write")
    parser.add_argument("arena", nargs="?", default=None, help="arena YAML (default: shipped)")
    parser.add_argument(
        "--no-route",
        action="store_true",
        help="leave out the shortest route through the source lights",
    )
    args = parser.parse_args(argv)
    path = draw_family(load_arena(args.arena), args.output, source_routes=not args.no_route)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
