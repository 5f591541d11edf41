"""`evolve`: the whole Family Bootstrapping experiment from one command.

Starts the simulator worker(s) and the controller node (or uses simulator nodes already running),
evolves the source stage (ESO, EMO), selects the family ancestors, evolves every target task from
EMO, ESO and random starts, records each best path through the node graph to MCAP, and writes
Table 2 and the figures. Every generation is evaluated through the simulators' evaluate_batch
service and checkpointed; `--resume RUN_DIR` continues an interrupted run to the same result.

With `--library FILE` the run's EMO and ESO ancestors are stored in that ancestor library after
the source stage; `--ancestors auto --library FILE` skips the source stage and seeds every target
task from the library's most related set instead (fb_evolution.library).

`--live [--live-port P]` starts the Foxglove bridge (fb_evolution.nodes.bridge) beside the run's
simulator and controller, on evolve's ROS domain and under the lockstep namespace, prints its
ws:// URL, and stops it with the other nodes: Foxglove shows every best path as it is driven
through the nodes to be recorded (the batches of evolution go through evaluate_batch and publish
no topics).

The evaluation session (simulator workers, controller, the fault-tolerant batch scheduler over
them) is fb_evolution.nodes.session and nodes.workers, shared with `study`; what a run does with
its ancestor library is fb_evolution.library_runs.
"""

from __future__ import annotations

import argparse
import json
import shutil
import signal
import sys
from datetime import UTC, datetime
from pathlib import Path

import rclpy

from fb_common import cli
from fb_common.nodes import parameters
from fb_controller.genome_file import write_genome_file
from fb_evolution.distributed import (
    ClusterRunner,
    DaskEvaluator,
    connect,
    local_workers,
    open_scheduler,
)
from fb_evolution.experiment import PRESETS, ConfigError
from fb_evolution.library import LibraryError
from fb_evolution.library_runs import check_library, library_config, store_source_sets
from fb_evolution.live import DEFAULT_PORT
from fb_evolution.nodes.lockstep import LockstepDriver
from fb_evolution.nodes.replay import port_number
from fb_evolution.nodes.session import (
    RUN_ERRORS,
    Progress,
    Session,
    add_worker_arguments,
    check_new_output,
    close_evaluation,
    make_output,
    resume_command,
    run_failed,
    stopped,
)
from fb_evolution.ownership import DirectoryInUse, Ownership
from fb_evolution.pipeline import (
    Pipeline,
    StopRequested,
    load_config_arena,
    load_recorded_config,
    write_config,
)
from fb_evolution.provenance import record_resume
from fb_evolution.provenance import session as session_record
from fb_evolution.recording import write_bag
from fb_evolution.stop_signals import StopSignals
from fb_sim.arena import Arena


def build_parser() -> argparse.ArgumentParser:
    parser = parameters.ArgumentParser(
        prog="evolve",
        description="Family Bootstrapping (Moshaiov & Tal): evolve family ancestors on the source "
        "task (ESO and EMO), then seed every target task with them; compare with "
        "random starts; record best paths to MCAP; write Table 2 and figures.",
        epilog="Examples:\n"
        "  evolve                          the paper's protocol (preset paper)\n"
        "  evolve --preset smoke           a quick look, under a minute\n"
        "  evolve --set target.generations=100 --seed 3 --output runs/short\n"
        "  evolve --resume runs/short      continue an interrupted run\n"
        "  evolve --library lib.sqlite     ...and store the run's EMO and ESO ancestors\n"
        "  evolve --ancestors auto --library lib.sqlite --set target.tasks=[T3]\n"
        "                                  no source stage: seed T3 from the library\n"
        "Results: RUN_DIR/table2.md, table2.csv, figures/, bags/, best/ (README: "
        "'Where results go').\n\n"
        "Ancestor library (`library --help`): an SQLite file of family ancestors with\n"
        "provenance. --library FILE on a run with a source stage stores its sets after\n"
        "that stage as <arena name>/<source task>/<EMO|ESO>/seed<seed> (FILE is created\n"
        "if missing; a name already there from another run is refused). --ancestors auto\n"
        "replaces the target ancestries with [auto], plus random if the preset's (after\n"
        "--config and --set) include random: for each task every library set of this\n"
        "maze is probed at generation 0 and the one whose genomes reach the most trail\n"
        "lights seeds the runs (RUN_DIR/ancestors/auto-<task>.json shows the probe).",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--preset",
        choices=PRESETS,
        help="the experiment's numbers (default: paper, Table 1 of the paper)",
    )
    parser.add_argument(
        "--config",
        type=Path,
        metavar="FILE",
        help="a YAML file overriding any part of the preset (same layout)",
    )
    parser.add_argument(
        "--set",
        dest="assignments",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one number, e.g. --set source.runs=3 (repeatable)",
    )
    parser.add_argument("--seed", type=int, help="master seed (default: the preset's)")
    parser.add_argument(
        "--output",
        type=Path,
        metavar="RUN_DIR",
        help="run directory (default: runs/<preset>-seed<seed>-<time>)",
    )
    parser.add_argument(
        "--resume",
        type=Path,
        metavar="RUN_DIR",
        help="continue the run in RUN_DIR with its own recorded config",
    )
    add_worker_arguments(parser)
    parser.add_argument(
        "--library",
        type=Path,
        metavar="FILE",
        help="an ancestor library (SQLite): store this run's EMO and ESO "
        "ancestors in it after the source stage, or, with --ancestors auto, "
        "seed from it (recorded in the config as ancestors.library)",
    )
    parser.add_argument(
        "--ancestors",
        choices=("auto",),
        help="auto: no source stage; seed each target task from the most "
        "related set of --library (target ancestries become [auto] or "
        "[auto, random])",
    )
    parser.add_argument(
        "--no-record", action="store_true", help="skip recording the best paths to MCAP"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.add_argument(
        "--live",
        action="store_true",
        help="start the Foxglove bridge beside the run's nodes (its URL is "
        "printed; README: Live view in Foxglove): Foxglove shows each best "
        "path as it is driven through the nodes to be recorded",
    )
    parser.add_argument(
        "--live-port",
        type=port_number,
        default=DEFAULT_PORT,
        metavar="PORT",
        help=f"the bridge's port with --live (default: {DEFAULT_PORT}; 0: any free port)",
    )
    return parser


def record_best_paths(session: Session, pipeline: Pipeline, quiet: bool, stop: StopSignals) -> None:
    """Drive each best genome through the graph in lockstep and write its MCAP bag."""
    arena = load_config_arena(pipeline.config)
    bags = pipeline.files.root / "bags"
    if bags.exists():  # bags being written when an earlier evolve was killed
        for stale in bags.glob(".*.partial"):
            shutil.rmtree(stale, ignore_errors=True)
    assert session.node is not None  # a Session's node exists once it is made
    driver = LockstepDriver(session.node, session.lockstep_namespace)
    try:
        _record(driver, pipeline, arena, quiet, stop)
    finally:
        driver.destroy()


def _record(
    driver: LockstepDriver, pipeline: Pipeline, arena: Arena, quiet: bool, stop: StopSignals
) -> None:
    for group, genome, target_time in pipeline.best_genomes():
        stop.check()
        files = pipeline.files
        bag = files.bag(group.task, group.ancestry)
        write_genome_file(
            files.best_genome(group.task, group.ancestry),
            genome,
            task=group.task,
            ancestry=group.ancestry,
            target_time=target_time,
            seed=pipeline.config.seed,
        )
        if bag.exists():
            continue
        episode = driver.drive(genome, group.task, seed=pipeline.config.seed)
        result = episode.final_state.result
        metadata = {
            "genome": json.dumps([float(g) for g in genome]),
            "task": group.task,
            "ancestry": group.ancestry,
            "seed": str(pipeline.config.seed),
            "target_time": repr(float(result.target_time)),
            "f1_obstacle_avoidance": repr(float(result.f1_obstacle_avoidance)),
            "f2_light_reaching": repr(float(result.f2_light_reaching)),
            "lights_reached": str(result.lights_reached),
            "crashed": str(result.crashed),
            "arena_sha256": arena.sha256,
        }
        bag.parent.mkdir(parents=True, exist_ok=True)
        write_bag(bag, episode.messages, episode.qos, metadata)
        if not quiet:
            print(
                f"recorded {bag} ({episode.steps} steps, target time {result.target_time:.3f})",
                file=sys.stderr,
            )


def main(argv: list[str] | None = None) -> int:
    """Entry point of `ros2 run fb_evolution evolve`."""
    raw = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(rclpy.utilities.remove_ros_args(raw))
    owner = Ownership()  # the run directory's lock, held until the end (fb_evolution.ownership)
    try:
        return _main(args, raw, owner)
    finally:
        owner.release()


def _main(args: argparse.Namespace, raw: list[str], owner: Ownership) -> int:
    try:
        if args.scheduler:
            local_workers(args.scheduler)  # a bad local:N is bad usage
        if args.resume:
            if (
                args.preset
                or args.config
                or args.assignments
                or args.seed is not None
                or args.output
                or args.library
                or args.ancestors
            ):
                raise ConfigError(
                    "command line",
                    "--resume",
                    "takes the run's recorded config: do not combine it with --preset, "
                    "--config, --set, --seed, --output, --library or --ancestors",
                )
            run_dir = args.resume
            if not (run_dir / "config.yaml").exists():
                raise ConfigError(str(run_dir), "config.yaml", "no run to resume here")
            owner.take(run_dir, ["evolve", *raw])
            config = load_recorded_config(run_dir)  # refused if edited since the run was made
            load_config_arena(config)  # a bad arena file or task name, before any work
            check_library(config, run_dir)
            record_resume(run_dir / "provenance.json", session_record(["evolve", *raw]))
        else:
            args.preset = args.preset or "paper"
            config = library_config(args)
            load_config_arena(config)  # a bad arena file or task name, before any work
            stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
            run_dir = args.output or Path("runs") / f"{args.preset}-seed{config.seed}-{stamp}"
            check_new_output(run_dir)
            check_library(config, run_dir)
            make_output(run_dir)
            owner.take(run_dir, ["evolve", *raw])
            write_config(
                config,
                run_dir,
                session_record(["evolve", *raw], preset=args.preset),
            )
    except (ConfigError, ValueError, LibraryError, OSError, DirectoryInUse) as error:
        if cli.debugging():
            raise
        print(f"evolve: error: {cli.one_line(str(error))}", file=sys.stderr)
        return cli.USAGE_ERROR

    stop = StopSignals()
    stop.install()
    session = None
    progress = None
    client = cluster = None
    resume = resume_command("evolve", run_dir, args.scheduler)
    try:
        if args.scheduler:
            # the groups on a Dask cluster; simulator nodes only to record the best paths
            address, cluster = open_scheduler(args.scheduler, run_dir / "logs" / "dask")
            client = connect(address)
            progress = Progress(None, args.quiet)
            pipeline = Pipeline(
                config,
                run_dir,
                DaskEvaluator(client, load_config_arena(config)),
                progress.generation,
                progress.start,
                stop.requested,
            )
            where = (
                f"a private Dask cluster of {cluster.n_workers} workers at {address}"
                if cluster is not None
                else f"the Dask cluster at {address}"
            )
            print(f"evolve: run directory {run_dir}; groups on {where}", file=sys.stderr)
            ClusterRunner(
                client,
                address,
                args.segment_seconds,
                should_stop=stop.requested,
                after_source=lambda p: store_source_sets(p, args.quiet),
            ).run([pipeline])
            progress.close()
            if config.record_best_paths and not args.no_record:
                session = Session(args, run_dir, config.arena_file, stop)
                record_best_paths(session, pipeline, args.quiet, stop)
        else:
            session = Session(args, run_dir, config.arena_file, stop)
            stop.check()
            progress = Progress(session.node, args.quiet)
            pipeline = Pipeline(
                config,
                run_dir,
                session.evaluator,
                progress.generation,
                progress.start,
                stop.requested,
            )
            print(f"evolve: run directory {run_dir}", file=sys.stderr)
            pipeline.run_source()
            store_source_sets(pipeline, args.quiet)
            pipeline.run()
            progress.close()
            if config.record_best_paths and not args.no_record:
                record_best_paths(session, pipeline, args.quiet, stop)
        stop.check()
        from fb_evolution.report import write_report

        write_report(run_dir)
        print(f"evolve: done; Table 2 in {run_dir / 'table2.md'}", file=sys.stderr)
        return 0
    except (StopRequested, KeyboardInterrupt):
        if progress is not None:
            progress.close()
        return stopped("evolve", stop.signum or signal.SIGINT, resume)
    except RUN_ERRORS as error:
        if progress is not None:
            progress.close()
        return run_failed("evolve", error, resume)
    finally:
        close_evaluation(session, client, cluster)


if __name__ == "__main__":
    sys.exit(main())
