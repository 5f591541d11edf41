"""`acceptance`: the acceptance test of a task family (fb_sim.acceptance) from the command line.

`acceptance [--genomes 10000] [--seed 1] [--arena FILE] [--tasks T1 T2] [--json OUT]` prints one
line per source task and per trail per check and exits 0 when every check passes, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path

from fb_common.cli import (
    USAGE_ERROR,
    OneLineParser,
    fraction,
    length,
    positive_int,
    report_error,
    seed_value,
)
from fb_common.config import ConfigError
from fb_sim.acceptance import (
    BOOTSTRAP_LIGHTS,
    DEFAULT_COVERAGE_RADIUS,
    DEFAULT_GENOMES,
    DEFAULT_SEED,
    DEFAULT_SOURCE_MIN_LIGHTS,
    DEFAULT_SOURCE_ROUTE_SHARE,
    DEFAULT_THRESHOLD,
    allowed_text,
    check_family,
)
from fb_sim.arena import load_arena
from fb_sim.routes import DEFAULT_GRID_STEP


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="acceptance",
        description="Acceptance test of a task family (docs/DESIGN.md): three verdicts per target "
        "trail and one per source task, in seconds.",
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
        type=fraction,
        default=DEFAULT_THRESHOLD,
        help=f"check 1: largest fraction of random genomes allowed to reach "
        f"{BOOTSTRAP_LIGHTS} lights (default {DEFAULT_THRESHOLD:g}: none)",
    )
    parser.add_argument(
        "--coverage-radius",
        type=length,
        default=DEFAULT_COVERAGE_RADIUS,
        metavar="M",
        help=f"check 3: farthest (m, along free space) a point of a trail's route may be from a "
        f"source light (default {DEFAULT_COVERAGE_RADIUS})",
    )
    parser.add_argument(
        "--grid",
        type=length,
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
        type=fraction,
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
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: the three checks on every target trail and the source check; exit 0 if all
    pass, else 1."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        arena = load_arena(args.arena)
    except ConfigError as error:
        return report_error("acceptance", error, USAGE_ERROR)
    try:
        report = check_family(
            arena,
            tasks=args.tasks,
            genomes=args.genomes,
            seed=args.seed,
            threshold=args.threshold,
            coverage_radius=args.coverage_radius,
            grid_step=args.grid,
            source_tasks=args.source_tasks,
            source_route_share=args.source_route_share,
            source_min_lights=args.source_min_lights,
        )
    except (KeyError, ValueError, RuntimeError) as error:
        return report_error("acceptance", error, USAGE_ERROR)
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
