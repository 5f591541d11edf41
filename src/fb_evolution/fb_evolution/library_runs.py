"""What a run does with its ancestor library (`--library FILE`, `--ancestors auto`): the run's
config, the check before any node starts, and storing the source stage's sets after it."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

from fb_evolution.experiment import (
    CMA_ANCESTRY,
    ConfigError,
    ExperimentConfig,
    load_experiment,
)
from fb_evolution.library import (
    AncestorLibrary,
    LibraryError,
    maze_sha256,
    no_sets_message,
    set_name,
    sets_from_run,
)
from fb_evolution.pipeline import Pipeline, RunDirectory, library_candidates, load_config_arena


def library_config(args: argparse.Namespace) -> ExperimentConfig:
    """The experiment of a new run: the preset, --config, --set, --seed, then --library and
    --ancestors auto (as overrides of ancestors.library and target.ancestries)."""
    assignments = list(args.assignments)
    if args.ancestors == "auto":
        if args.library is None:
            raise ConfigError(
                "command line",
                "--ancestors",
                "auto seeds from an ancestor library: add --library FILE",
            )
        if not args.library.is_file():
            raise ConfigError(
                "command line",
                "--library",
                f"{args.library}: no such file; fill a library first (evolve "
                f"--library FILE on a normal run, or library add FILE RUN_DIR)",
            )
        base = load_experiment(args.preset, args.config, assignments, args.seed)
        ancestries = ["auto"] + (["random"] if "random" in base.target.ancestries else [])
        assignments.append(f"target.ancestries=[{', '.join(ancestries)}]")
    if args.library is not None:
        # JSON is YAML: the absolute path survives as a string; --resume works from anywhere.
        assignments.append(f"ancestors.library={json.dumps(str(args.library.resolve()))}")
    config = load_experiment(args.preset, args.config, assignments, args.seed)
    if config.ancestor_library is not None and not Path(config.ancestor_library).is_absolute():
        # given by --config or --set: relative to where evolve was started, made absolute
        config = dataclasses.replace(
            config, ancestor_library=str(Path(config.ancestor_library).resolve())
        )
    return config


def check_library(config: ExperimentConfig, run_dir: Path | None) -> None:
    """Fail early (before any node starts) when the library cannot serve the run: `auto` needs
    sets of the run's maze; a run that stores its sets needs their names free (or held by this
    same run: a resume)."""
    if config.ancestor_library is None:
        return
    arena = load_config_arena(config)
    # A resumed run reuses the choices it wrote: the library may even be gone by then.
    chosen = RunDirectory(run_dir) if run_dir is not None else None
    needs_sets = "auto" in config.target.ancestries and any(
        chosen is None or not chosen.auto_choice(task).exists() for task in config.target.tasks
    )
    if not needs_sets and not config.needs_source_stage:
        return
    # only read when the run seeds from it; else made here if missing, for the run to fill
    with AncestorLibrary(
        config.ancestor_library, create=not needs_sets, readonly=needs_sets
    ) as library:
        if needs_sets and not library.names(maze=maze_sha256(arena)):
            raise LibraryError(no_sets_message(library, arena))
        if (
            needs_sets
            and config.target.population is not None
            and not library_candidates(config, config.target.population)[0]
        ):
            raise LibraryError(
                f"{library.path}: every ancestor set of this maze has more "
                f"genomes than target.population {config.target.population}: "
                f"raise it with --set target.population=N"
            )
        if not config.needs_source_stage:
            return
        mine = str(run_dir.resolve()) if run_dir is not None else None
        held = {r["name"]: r["run_dir"] for r in library.info()}
        stored = ("EMO", "ESO", CMA_ANCESTRY) if config.source.mocma else ("EMO", "ESO")
        for ancestry in stored:
            name = set_name(arena.name, config.source.task, ancestry, config.seed)
            if name in held and held[name] != mine:
                raise LibraryError(
                    f"{library.path}: a set named {name!r} is already stored (from "
                    f"{held[name]}); remove it (library remove {library.path} {name}) or "
                    f"choose another --seed"
                )


def store_source_sets(pipeline: Pipeline, quiet: bool) -> None:
    """The run's EMO and ESO ancestors into its library (sets this run stored before, on an
    interrupted run, are kept)."""
    library_path = pipeline.config.ancestor_library
    if library_path is None or not any(g.stage == "source" for g in pipeline.groups):
        return
    sets = sets_from_run(pipeline.files.root)
    with AncestorLibrary(library_path) as library:
        held = {r["name"]: r["run_dir"] for r in library.info()}
        new = [s for s in sets if held.get(s.name) != s.run_dir]
        library.add_all(new)  # all or none: one transaction
        for ancestor_set in new:
            if not quiet:
                print(
                    f"evolve: stored ancestor set {ancestor_set.name} ({len(ancestor_set)} "
                    f"genomes) in {library_path}",
                    file=sys.stderr,
                )
