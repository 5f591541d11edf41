"""`library`: the ancestor library (fb_evolution.library) from the command line: list, add,
show, probe (fb_evolution.choice's generation-0 probe and choice) and remove sets."""

from __future__ import annotations

import argparse
import sqlite3
import sys
from pathlib import Path

import numpy as np
import yaml

from fb_common.cli import (
    RUNTIME_ERROR,
    USAGE_ERROR,
    OneLineParser,
    debugging,
    report_error,
)
from fb_common.config import ConfigError
from fb_evolution.choice import choose, probe_sets, probe_table
from fb_evolution.library import (
    AncestorLibrary,
    LibraryError,
    maze_sha256,
    no_sets_message,
    sets_from_run,
)
from fb_evolution.pipeline import LocalEvaluator
from fb_sim.arena import load_arena


def _parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="library",
        description="The ancestor library: family ancestors (EMO and ESO sets of finished "
        "source stages) stored in one SQLite file with their provenance, for "
        "`evolve --ancestors auto --library DB` to seed a new target task from the "
        "most related set.",
        epilog="Examples:\n"
        "  library add lib.sqlite runs/paper-seed2015-...   store a run's EMO and ESO sets\n"
        "  library list lib.sqlite\n"
        "  library show lib.sqlite fb-family-1/source/EMO/seed2015\n"
        "  library probe lib.sqlite --task T3               which set auto would choose\n"
        "  library remove lib.sqlite fb-family-1/source/ESO/seed2015\n"
        "Set names: <arena name>/<source task>/<ancestry>/seed<seed>; --prefix replaces\n"
        "the '<arena name>/<source task>' part.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = commands.add_parser("list", help="the stored sets and their provenance")
    p.add_argument("db", type=Path, metavar="DB", help="the library file")
    p = commands.add_parser(
        "add", help="store the EMO and ESO sets of a finished source stage (creates DB if missing)"
    )
    p.add_argument("db", type=Path, metavar="DB", help="the library file")
    p.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a run directory of evolve")
    p.add_argument(
        "--prefix",
        metavar="P",
        help="names P/<ancestry>/seed<seed> (default: <arena name>/<source task>)",
    )
    p.add_argument("--replace", action="store_true", help="replace sets of the same name")
    p = commands.add_parser("show", help="one set: provenance, fitness summary, config")
    p.add_argument("db", type=Path, metavar="DB", help="the library file")
    p.add_argument("name", metavar="NAME", help="the set's name (see `library list`)")
    p = commands.add_parser(
        "probe",
        help="probe every set of the arena's maze on a task "
        "(generation 0, fast engine) and print the choice",
    )
    p.add_argument("db", type=Path, metavar="DB", help="the library file")
    p.add_argument("--task", required=True, metavar="T", help="the target task, e.g. T3")
    p.add_argument(
        "--arena",
        type=Path,
        metavar="FILE",
        help="the arena (family) file defining the task (default: the shipped one)",
    )
    p = commands.add_parser("remove", help="delete one set")
    p.add_argument("db", type=Path, metavar="DB", help="the library file")
    p.add_argument("name", metavar="NAME", help="the set's name")
    return parser


def _list(library: AncestorLibrary) -> None:
    records = library.info()
    if not records:
        print(f"{library.path}: no ancestor sets")
        return
    width = max(len(r["name"]) for r in records)
    print(
        f"{'name':<{width}}  ancestry  {'n':>4}  source  maze          seed        created"
        "                    run_dir"
    )
    for r in records:
        print(
            f"{r['name']:<{width}}  {r['ancestry']:<8}  {r['count']:>4}  "
            f"{r['source_task']:<6}  {r['maze_sha256'][:12]}  {r['seed']:<10}  "
            f"{r['created'][:25]:<25}  {r['run_dir']}"
        )


def _show(library: AncestorLibrary, name: str) -> None:
    s = library.load(name)
    print(f"name:          {s.name}")
    for key in (
        "ancestry",
        "stage",
        "source_task",
        "arena_name",
        "arena_sha256",
        "maze_sha256",
        "seed",
        "commit",
        "run_dir",
        "created",
    ):
        print(f"{key + ':':<15}{getattr(s, key)}")
    print(f"{'genomes:':<15}{len(s)} x {s.X.shape[1]}")
    print(f"{'source lights:':<15}{len(s.source_lights)}")
    for j, objective in enumerate(s.objectives):
        column = s.F[:, j]
        print(
            f"  {objective}: min {column.min():.4f}  median {np.median(column):.4f}  "
            f"max {column.max():.4f}"
        )
    print("config:")
    print("  " + yaml.safe_dump(s.config, sort_keys=False).rstrip().replace("\n", "\n  "))


def _probe(library: AncestorLibrary, task: str, arena_file: Path | None) -> None:
    arena = load_arena(arena_file) if arena_file else load_arena()
    arena.task(task)  # an unknown task fails here, before any evaluation
    maze = maze_sha256(arena)
    sets = library.load_all(maze=maze)
    if not sets:
        raise LibraryError(no_sets_message(library, arena))
    probes = probe_sets(sets, task, LocalEvaluator(arena))
    print(
        f"probe of {len(sets)} sets on task {task} of {arena.name} (maze {maze[:12]}), "
        f"generation 0: share reaching >= k lights, best target time"
    )
    print(probe_table(probes, [len(s) for s in sets]))
    print(f"choice: {choose(probes).name}")


def main(argv: list[str] | None = None) -> int:
    """Entry point of `ros2 run fb_evolution library`."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "add":
            sets = sets_from_run(args.run_dir, args.prefix)
            with AncestorLibrary(args.db) as library:
                library.add_all(sets, replace=args.replace)  # all or none: one transaction
            for s in sets:
                print(f"added {s.name} ({len(s)} genomes, {s.ancestry})")
            return 0
        # every command but remove only reads: the file is opened read-only
        readonly = args.command != "remove"
        with AncestorLibrary(args.db, create=False, readonly=readonly) as library:
            if args.command == "list":
                _list(library)
            elif args.command == "show":
                _show(library, args.name)
            elif args.command == "probe":
                _probe(library, args.task, args.arena)
            elif args.command == "remove":
                library.remove(args.name)
                print(f"removed {args.name}")
        return 0
    except (LibraryError, ConfigError, KeyError, OSError) as error:
        return report_error("library", error, USAGE_ERROR)
    except sqlite3.Error as error:  # at run time, e.g. a library another process keeps locked
        if debugging():
            raise
        return report_error("library", f"{args.db}: {error}", RUNTIME_ERROR)


if __name__ == "__main__":
    sys.exit(main())
