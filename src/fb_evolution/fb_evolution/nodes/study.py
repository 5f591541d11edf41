"""`study`: Family Bootstrapping over N generated trails, from one command.

Generates the task family (or takes a family file), evolves the source stage once and every
trail from EMO, ESO and random starts through the simulator nodes (the same session as evolve:
a private ROS domain, K workers, evaluate_batch), then writes the per-trail tables, the study
summary (paired tests across trails, relatedness vs convergence, automatic ancestor choice) and
the figures. `--resume STUDY_DIR` continues an interrupted study to the same result.
"""

from __future__ import annotations

import argparse
import signal
import sys
from datetime import UTC, datetime
from pathlib import Path

import rclpy

from fb_common import cli
from fb_common.cli import positive_int
from fb_common.nodes import parameters
from fb_evolution.distributed import (
    ClusterRunner,
    DaskEvaluator,
    connect,
    local_workers,
    open_scheduler,
)
from fb_evolution.experiment import ConfigError, ExperimentConfig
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
from fb_evolution.provenance import session as session_record
from fb_evolution.stop_signals import StopSignals
from fb_evolution.study import (
    STUDY_PRESETS,
    SessionTiming,
    StudyDirectory,
    auto_experiment_configs,
    check_experiment,
    check_rule_budgets,
    experiment_configs,
    load_study,
    load_study_dir,
    prepare_family,
    write_study_config,
)
from fb_sim.arena import load_arena


def build_parser() -> argparse.ArgumentParser:
    parser = parameters.ArgumentParser(
        prog="study",
        description="Family Bootstrapping across many generated trails: generate a task family "
        "that passes the acceptance test, evolve every trail from EMO, ESO and "
        "random starts, and report the paired tests across trails, relatedness vs "
        "convergence and the automatic choice of ancestors.",
        epilog="Examples:\n"
        "  study                                   N = 30 trails, the paper's numbers\n"
        "  study --preset study-quick              4 small trails, about a minute\n"
        "  study --trails 10 --family-seed 3 --output runs/study10\n"
        "  study --family my-family.yaml           trails from an existing family file\n"
        "  study --resume runs/study10             continue an interrupted study\n"
        "Results: STUDY_DIR/summary.md, summary.json, trails/*.md, relatedness.csv, "
        "figures/ (fb_evolution README: 'The study').",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--preset",
        choices=STUDY_PRESETS,
        help="the study's numbers (default: study, N = 30 on the paper preset)",
    )
    parser.add_argument(
        "--config",
        type=Path,
        metavar="FILE",
        help="a YAML file overriding any part of the study preset",
    )
    parser.add_argument(
        "--set",
        dest="assignments",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one value, e.g. --set family.trails=10 or "
        "--set experiment.overrides.target.runs=5 (repeatable)",
    )
    parser.add_argument("--seed", type=int, help="master seed of the evolution")
    parser.add_argument("--trails", type=positive_int, metavar="N", help="trails to generate")
    parser.add_argument("--family-seed", type=int, metavar="S", help="the generator's seed")
    parser.add_argument(
        "--family",
        type=Path,
        metavar="FILE",
        help="use the trails of this family file instead of generating them",
    )
    parser.add_argument(
        "--output",
        type=Path,
        metavar="STUDY_DIR",
        help="study directory (default: runs/study-seed<seed>-<time>)",
    )
    parser.add_argument(
        "--resume",
        type=Path,
        metavar="STUDY_DIR",
        help="continue the study in STUDY_DIR with its recorded config",
    )
    parser.add_argument(
        "--analyse",
        type=Path,
        metavar="STUDY_DIR",
        help="only (re)write the summary, tables and figures of a study",
    )
    add_worker_arguments(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    return parser


def _say(text: str) -> None:
    print(f"study: {text}", file=sys.stderr, flush=True)


def _setup(args: argparse.Namespace, raw: list[str], owner: Ownership) -> Path:
    """Validate the command line and create (or reopen) the study directory, owned by `owner`
    from then on."""
    if args.resume:
        if (
            args.preset
            or args.config
            or args.assignments
            or args.seed is not None
            or args.output
            or args.trails is not None
            or args.family_seed is not None
            or args.family
        ):
            raise ConfigError(
                "command line",
                "--resume",
                "takes the study's recorded config: do not combine it with --preset, "
                "--config, --set, --seed, --output, --trails, --family-seed or --family",
            )
        load_study_dir(args.resume)
        owner.take(args.resume, ["study", *raw])
        return args.resume
    args.preset = args.preset or "study"
    assignments = list(args.assignments)
    if args.trails is not None:
        assignments.append(f"family.trails={args.trails}")
    if args.family_seed is not None:
        assignments.append(f"family.seed={args.family_seed}")
    if args.family is not None:
        if not args.family.exists():
            raise ConfigError(str(args.family), "--family", "no such file")
        assignments.append(f"family.file={args.family.resolve()}")
    study = load_study(args.preset, args.config, assignments, args.seed)
    check_rule_budgets(study)
    if study.arena_file is not None:
        load_arena(study.arena_file)
    check_experiment(study)  # the experiments' settings and source task, before the family
    stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
    root = args.output or Path("runs") / f"{args.preset}-seed{study.seed}-{stamp}"
    check_new_output(root)
    make_output(root)
    owner.take(root, ["study", *raw])
    write_study_config(
        study,
        StudyDirectory(root),
        session_record(["study", *raw], preset=args.preset),
    )
    return root


def main(argv: list[str] | None = None) -> int:
    """Entry point of `ros2 run fb_evolution study`."""
    raw = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(rclpy.utilities.remove_ros_args(raw))
    owner = Ownership()  # the study directory's lock, held until the end (fb_evolution.ownership)
    try:
        return _main(args, raw, owner)
    finally:
        owner.release()


def _main(args: argparse.Namespace, raw: list[str], owner: Ownership) -> int:
    if args.analyse:
        from fb_evolution.study_report import analyse_study

        try:
            load_study_dir(args.analyse)
            owner.take(args.analyse, ["study", *raw])
            summary = analyse_study(args.analyse)
        except (ConfigError, ValueError, OSError, DirectoryInUse) as error:
            if cli.debugging():
                raise
            print(f"study: error: {cli.one_line(str(error))}", file=sys.stderr)
            return 2
        _say(f"{summary['trails']} trails analysed; summary in {args.analyse / 'summary.md'}")
        return 0
    # A signal is a flag from here on: one that lands while the study directory is being made
    # stops the study at its first safe point, with the resume command, not with a traceback.
    stop = StopSignals()
    stop.install()
    try:
        if args.scheduler:
            local_workers(args.scheduler)  # a bad local:N is bad usage
        root = _setup(args, raw, owner)
        study = load_study_dir(root)
    except (ConfigError, ValueError, OSError, DirectoryInUse) as error:
        if cli.debugging():
            raise
        print(f"study: error: {cli.one_line(str(error))}", file=sys.stderr)
        return cli.USAGE_ERROR
    files = StudyDirectory(root)
    session = progress = client = cluster = None
    timing = SessionTiming(args.scheduler or f"simulator nodes ({args.workers} worker(s))")
    resume = resume_command("study", root, args.scheduler)
    try:
        if not files.family.exists():
            _say(
                f"the family of {study.family.file}"
                if study.family.file
                else f"generating {study.family.trails} trails (generator seed {study.family.seed})"
            )
        family = prepare_family(study, files, progress=None if args.quiet else _say)
        stop.check()
        arena = load_arena(family)
        configs = {}
        for name, config in experiment_configs(study, family, arena).items():
            run_dir = root / name
            if (run_dir / "config.yaml").exists():
                config = load_recorded_config(run_dir)
            else:
                run_dir.mkdir(parents=True, exist_ok=True)
                write_config(
                    config,
                    run_dir,
                    session_record(["study", *raw], study=str(root)),
                )
            load_config_arena(config)
            configs[run_dir] = config
        main_config = next(iter(configs.values()))
        _say(
            f"{len(main_config.target.tasks)} trails; {len(configs)} source task(s): "
            + ", ".join(c.source.task for c in configs.values())
            + f"; study directory {root}"
        )
        if args.scheduler:
            # every experiment's groups at once on the Dask cluster
            address, cluster = open_scheduler(args.scheduler, root / "logs" / "dask")
            client = connect(address)
            _say(
                f"groups on a private Dask cluster of {cluster.n_workers} workers at {address}"
                if cluster is not None
                else f"groups on the Dask cluster at {address}"
            )
            progress = Progress(None, args.quiet)

            def pipelines(configs: dict[Path, ExperimentConfig]) -> list[Pipeline]:
                assert progress is not None  # set just above
                return [
                    Pipeline(
                        config,
                        run_dir,
                        DaskEvaluator(client, load_config_arena(config)),
                        progress.generation,
                        progress.start,
                        stop.requested,
                    )
                    for run_dir, config in configs.items()
                ]

            def evolve_with_rules(configs: dict[Path, ExperimentConfig]) -> bool:
                """The experiments, and the rules' experiments as soon as every experiment's
                source stage is done (the library is complete then): the rules' groups fill
                the cluster while the experiments' last target groups finish. -> whether
                there were rules."""
                experiments = pipelines(configs)
                waiting = {id(p) for p in experiments}
                rules: dict[Path, ExperimentConfig] = {}

                def after_source(pipeline: Pipeline) -> None:
                    waiting.discard(id(pipeline))
                    if waiting or rules:
                        return
                    rules.update(rule_configs())
                    if rules:
                        say_rules()
                        for rule_pipeline in pipelines(rules):
                            runner.add(rule_pipeline)

                runner = ClusterRunner(
                    client,
                    address,
                    args.segment_seconds,
                    should_stop=stop.requested,
                    after_source=after_source,
                )
                runner.run(experiments)
                return bool(rules)
        else:
            session = Session(args, files.experiment, main_config.arena_file, stop)
            stop.check()
            progress = Progress(session.node, args.quiet)

            def evolve(configs: dict[Path, ExperimentConfig]) -> None:
                for run_dir, config in configs.items():
                    pipeline = Pipeline(
                        config,
                        run_dir,
                        session.evaluator,
                        progress.generation,
                        progress.start,
                        stop.requested,
                    )
                    pipeline.run()

        def rule_configs() -> dict[Path, ExperimentConfig]:
            """The automatic choice's rules, from the library of the experiments' sets."""
            return auto_experiment_configs(
                study, files, session_record(["study", *raw], study=str(root))
            )

        def say_rules() -> None:
            _say(f"automatic choice: rules {', '.join(study.auto_rules)} on every trail")

        timing.lap("set-up")
        if args.scheduler:
            # the rules start once the experiments' source stages are done: one part
            with_rules = evolve_with_rules(configs)
            timing.lap("experiments and rules" if with_rules else "experiments")
        else:
            evolve(configs)
            timing.lap("experiments")
            rules = rule_configs()
            if rules:
                say_rules()
                evolve(rules)
                timing.lap("rules")
        progress.close()
        from fb_evolution.study_report import analyse_study

        analyse_study(root)
        timing.lap("analysis")
        timing.outcome = "done"
        _say(f"done; summary in {files.summary_md}")
        return 0
    except (StopRequested, KeyboardInterrupt):
        if progress is not None:
            progress.close()
        return stopped("study", stop.signum or signal.SIGINT, resume)
    except RUN_ERRORS as error:
        timing.outcome = "failed"
        if progress is not None:
            progress.close()
        return run_failed("study", error, resume)
    finally:
        timing.lap("" if timing.outcome == "done" else "the part cut short")
        StopSignals.shielded(lambda: timing.append_to(files.timing))
        close_evaluation(session, client, cluster)


if __name__ == "__main__":
    sys.exit(main())
