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
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import os
import shutil
import signal
import sys
import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from fb_common.isolation import DomainClaim, claim_domain_id
from fb_controller.genome import GENOME_LENGTH
from fb_controller.genome_file import write_genome_file
from fb_evolution.distributed import (
    SEGMENT_SECONDS,
    ClusterRunner,
    DaskEvaluator,
    SchedulerLost,
    TaskFailed,
    close_client,
    connect,
    local_workers,
    open_scheduler,
)
from fb_evolution.experiment import (
    CMA_ANCESTRY,
    PRESETS,
    ConfigError,
    ExperimentConfig,
    load_experiment,
    load_run_config,
)
from fb_evolution.library import (
    AncestorLibrary,
    LibraryError,
    maze_sha256,
    no_sets_message,
    set_name,
    sets_from_run,
)
from fb_evolution.live import DEFAULT_PORT, LiveViewError, layout_path
from fb_evolution.nodes.bridge import BridgeProcess
from fb_evolution.nodes.lockstep import LockstepDriver, LockstepError
from fb_evolution.nodes.replay import port_number
from fb_evolution.pipeline import (
    MAXIMISED,
    GenerationReport,
    Group,
    Pipeline,
    RunDirectory,
    StopRequested,
    library_candidates,
    load_config_arena,
    write_config,
)
from fb_evolution.processes import ChildProcess, python_module
from fb_evolution.provenance import git_commit
from fb_evolution.recording import write_bag
from fb_msgs.msg import GenerationStats
from fb_msgs.srv import EvaluateBatch
from fb_sim.arena import Arena
from fb_sim.engine import EpisodeResults


class StopSignals:
    """SIGINT and SIGTERM ask the run to stop at the next safe point (after a checkpoint,
    between bags, while waiting for a worker); a second signal stops at once. A flag, not an
    exception raised from the handler: such an exception can land in a __del__ and be lost."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def __call__(self, signum: int, frame: object) -> None:
        if self.signum is not None:
            raise KeyboardInterrupt
        self.signum = signum

    def requested(self) -> bool:
        return self.signum is not None

    def check(self) -> None:
        """Raise StopRequested if a signal arrived."""
        if self.signum is not None:
            raise StopRequested(signal.Signals(self.signum).name)

    def install(self) -> None:
        signal.signal(signal.SIGTERM, self)
        signal.signal(signal.SIGINT, self)

    @staticmethod
    def shielded(close: Callable[[], None]) -> None:
        """Run the clean-up `close` with SIGINT and SIGTERM ignored (a second Ctrl-C cannot cut
        it short), then give both their default handlers back."""
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        try:
            close()
        finally:
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)


class WorkerError(RuntimeError):
    """No simulator worker could evaluate a batch."""


class ServiceEvaluator:
    """Evaluates batches through the evaluate_batch service of K simulator nodes.

    A batch is cut into K contiguous shares, one per live worker, sent at once; a share whose
    worker fails (gone, timed out) goes to another worker. Each genome's episode does not depend
    on the batch it is in, so results do not depend on K or on failures.
    """

    def __init__(
        self,
        node: Node,
        namespaces: list[str],
        timeout: float,
        should_stop: Callable[[], bool] = lambda: False,
    ) -> None:
        self.node = node
        self.timeout = timeout
        self.should_stop = should_stop
        self.clients = {
            ns: node.create_client(EvaluateBatch, f"{ns.rstrip('/')}/evaluate_batch")
            for ns in namespaces
        }
        self.dead: set[str] = set()

    def wait_for_workers(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        for ns, client in self.clients.items():
            while not client.wait_for_service(timeout_sec=0.1):
                if self.should_stop():
                    raise StopRequested("stopped while waiting for the workers")
                if time.monotonic() > deadline:
                    raise WorkerError(
                        f"simulator worker {ns!r} has no evaluate_batch service after {timeout} s"
                    )

    def live(self) -> list[str]:
        return [ns for ns in self.clients if ns not in self.dead]

    def evaluate(self, task: str, genomes: np.ndarray) -> EpisodeResults:
        return self.submit(task, genomes).result()

    def submit(self, task: str, genomes: np.ndarray) -> ServiceBatch:
        """Send a batch's shares now; `result()` waits for them (the pipeline evolves another
        batch meanwhile)."""
        return ServiceBatch(self, task, genomes)

    def send(
        self, task: str, genomes: np.ndarray, shares: list[tuple[int, int]]
    ) -> dict[tuple[int, int], tuple[str, Any]]:
        """Each share to a live worker, round robin: share -> (namespace, future)."""
        workers = self.live()
        if not workers:
            raise WorkerError("every simulator worker has failed; see the worker logs")
        calls = {}
        for i, (start, stop) in enumerate(shares):
            ns = workers[i % len(workers)]
            request = EvaluateBatch.Request(
                task=task, genome_length=GENOME_LENGTH, genomes=genomes[start:stop].reshape(-1)
            )
            calls[(start, stop)] = (ns, self.clients[ns].call_async(request))
        return calls

    @staticmethod
    def shares(n: int, k: int) -> list[tuple[int, int]]:
        """n genomes in k contiguous shares as equal as possible: [(start, stop), ...]."""
        k = max(1, min(k, n))
        bounds = np.linspace(0, n, k + 1).round().astype(int)
        return [(int(a), int(b)) for a, b in itertools.pairwise(bounds) if b > a]


class ServiceBatch:
    """One batch under way on the simulator workers (ServiceEvaluator.submit)."""

    def __init__(self, evaluator: ServiceEvaluator, task: str, genomes: np.ndarray) -> None:
        self.evaluator = evaluator
        self.task = task
        self.genomes = np.ascontiguousarray(genomes, dtype=np.float64)
        shares = evaluator.shares(len(self.genomes), len(evaluator.live()))
        self.calls = evaluator.send(task, self.genomes, shares)
        self.deadline = time.monotonic() + evaluator.timeout

    def result(self) -> EpisodeResults:
        """Wait for every share; a share whose worker fails or times out goes to another."""
        ev = self.evaluator
        parts: dict[int, EvaluateBatch.Response] = {}
        calls = self.calls
        while calls:
            while any(not f.done() for _, f in calls.values()) and time.monotonic() < self.deadline:
                rclpy.spin_once(ev.node, timeout_sec=0.05)
                if ev.should_stop():
                    raise StopRequested("stopped while a batch was being evaluated")
                for ns, future in calls.values():  # a worker that vanished will never answer
                    if not future.done() and not ev.clients[ns].service_is_ready():
                        ev.dead.add(ns)
                if all(f.done() or ns in ev.dead for ns, f in calls.values()):
                    break
            pending = []
            for share, (ns, future) in calls.items():
                if future.done() and future.result() is not None:
                    response = future.result()
                    if not response.success:
                        raise WorkerError(f"worker {ns!r} refused a batch: {response.message}")
                    parts[share[0]] = response
                else:
                    future.cancel()
                    ev.dead.add(ns)
                    ev.node.get_logger().warn(
                        f"worker {ns!r} did not answer; its share of "
                        f"{share[1] - share[0]} genomes goes elsewhere"
                    )
                    pending.append(share)
            calls = ev.send(self.task, self.genomes, pending) if pending else {}
            self.deadline = time.monotonic() + ev.timeout
        ordered = [parts[start] for start in sorted(parts)]
        return EpisodeResults(
            f1=np.concatenate([r.f1_obstacle_avoidance for r in ordered]),
            f2=np.concatenate([r.f2_light_reaching for r in ordered]),
            target_time=np.concatenate([r.target_time for r in ordered]),
            lights_reached=np.concatenate([np.asarray(r.lights_reached, int) for r in ordered]),
            steps_survived=np.concatenate([np.asarray(r.steps_survived, int) for r in ordered]),
            crashed=np.concatenate([np.asarray(r.crashed, bool) for r in ordered]),
        )


class Progress:
    """A progress bar per open group on stderr (a task's groups advance together), and the
    generation_stats topic."""

    def __init__(self, node: Node | None, quiet: bool) -> None:
        from tqdm import tqdm

        self.tqdm = tqdm
        self.quiet = quiet
        self.bars: dict[str, Any] = {}
        self.node = node
        self.publisher = (
            None
            if node is None
            else node.create_publisher(GenerationStats, "generation_stats", 100)
        )

    def start(self, group: Group, done: int) -> None:
        if group.name in self.bars:
            self.bars.pop(group.name).close()
        self.bars[group.name] = self.tqdm(
            total=group.generations,
            initial=done,
            desc=group.name,
            unit="gen",
            file=sys.stderr,
            disable=self.quiet,
            leave=True,
            dynamic_ncols=True,
        )

    def generation(self, report: GenerationReport) -> None:
        group = report.group
        maximise = [MAXIMISED[o] for o in group.objectives]
        overall = np.where(maximise, report.best.max(axis=0), report.best.min(axis=0))
        bar = self.bars.get(group.name)
        if bar is not None:
            postfix = {
                o.split("_")[0]: f"{v:.3f}" for o, v in zip(group.objectives, overall, strict=True)
            }
            if group.stage == "target":
                postfix["solved"] = f"{100 * report.solved_fraction.mean():.0f}%"
            bar.set_postfix(postfix, refresh=False)
            bar.update(report.generation - bar.n)
            if report.generation >= group.generations:
                self.bars.pop(group.name).close()
        if self.publisher is None:
            return
        seconds = time.time()
        for run in range(group.runs):
            self.publisher.publish(
                GenerationStats(
                    stamp=Time(sec=int(seconds), nanosec=int((seconds % 1) * 1e9)),
                    stage=group.stage,
                    ancestry=group.ancestry,
                    task=group.task,
                    run=run,
                    generation=report.generation - 1,
                    generations=group.generations,
                    population_size=group.population,
                    objective_names=list(group.objectives),
                    maximise=maximise,
                    best=report.best[run].tolist(),
                    mean=report.mean[run].tolist(),
                    solved_fraction=float(report.solved_fraction[run]),
                )
            )
        rclpy.spin_once(self.node, timeout_sec=0.0)

    def close(self) -> None:
        for bar in self.bars.values():
            bar.close()
        self.bars = {}


def add_worker_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of the evaluation session (Session): --workers, --external-workers,
    --worker-timeout; and --scheduler (a Dask cluster instead)."""
    parser.add_argument(
        "--workers",
        type=int,
        default=1,
        metavar="K",
        help="simulator worker processes to start (default 1)",
    )
    parser.add_argument(
        "--external-workers",
        metavar="NS[,NS...]",
        help="use simulator nodes already running under these namespaces "
        "(e.g. /w0,/w1, on any host of the ROS domain) instead of "
        "starting workers; a controller is started beside the first",
    )
    parser.add_argument(
        "--worker-timeout",
        type=float,
        default=120.0,
        metavar="S",
        help="seconds a worker may take for one batch before its share is "
        "sent elsewhere (default 120)",
    )
    parser.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT|local[:N]",
        help="hand the groups to the Dask cluster of this scheduler (`dask "
        "scheduler` on one host, `dask worker tcp://HOST:PORT` on the "
        "others; README: several hosts) instead of the local simulator "
        "workers; `local` starts a private cluster on this machine, one "
        "worker per core (`local:N`: N), bound to 127.0.0.1, for the "
        "run's length; the results are the same",
    )
    parser.add_argument(
        "--segment-seconds",
        type=float,
        default=SEGMENT_SECONDS,
        metavar="S",
        help="with --scheduler: seconds of evolution per Dask task, so also how "
        "often each group is checkpointed (default %(default)g)",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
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
        default="paper",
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


class Session:
    """The processes and the ROS node of one evolve invocation."""

    def __init__(
        self, args: argparse.Namespace, run_dir: Path, arena_file: str | None, stop: StopSignals
    ) -> None:
        self.children: list[ChildProcess] = []
        self.claim: DomainClaim | None = None
        self.node: Node | None = None
        try:
            self._start(args, run_dir, arena_file, stop)
        except BaseException:
            self.close()
            raise

    def _start(
        self, args: argparse.Namespace, run_dir: Path, arena_file: str | None, stop: StopSignals
    ) -> None:
        logs = run_dir / "logs"
        inherit: tuple[int, ...] = ()
        if args.external_workers:
            namespaces = [ns.strip() for ns in args.external_workers.split(",") if ns.strip()]
        else:
            # A private ROS domain: two evolve runs on one machine never see each other.
            self.claim = claim_domain_id()
            os.environ.update(self.claim.environment())
            print(
                f"evolve: nodes on private ROS domain {self.claim.domain_id} (localhost)",
                file=sys.stderr,
            )
            namespaces = ["/"] + [f"/worker{k}" for k in range(1, max(1, args.workers))]
            # The children inherit the domain's lock: the id stays claimed while any lives.
            inherit = (self.claim.lock_file.fileno(),)
            arena = ["-p", f"arena_file:={arena_file}"] if arena_file else []
            for k, ns in enumerate(namespaces):
                self.children.append(
                    ChildProcess(
                        python_module(
                            "fb_sim.nodes.sim", "--ros-args", "-r", f"__ns:={ns}", *arena
                        ),
                        logs / f"sim{k}.log",
                        pass_fds=inherit,
                    )
                )
        self.lockstep_namespace = namespaces[0]
        self.children.append(
            ChildProcess(
                python_module(
                    "fb_controller.nodes.controller",
                    "--ros-args",
                    "-r",
                    f"__ns:={self.lockstep_namespace}",
                ),
                logs / "controller.log",
                pass_fds=inherit,
            )
        )
        bridge = None
        if getattr(args, "live", False):  # evolve's option; study's sessions have no live view
            # on evolve's domain (os.environ), watching the namespace the best paths are driven in
            bridge = BridgeProcess(
                logs / "bridge.log",
                port=args.live_port,
                ros_args=["-r", f"__ns:={self.lockstep_namespace}"],
                pass_fds=inherit,
            )
            self.children.append(bridge.process)
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("evolve")
        self.evaluator = ServiceEvaluator(
            self.node, namespaces, args.worker_timeout, stop.requested
        )
        self.evaluator.wait_for_workers(60.0)
        if bridge is not None:
            url = bridge.wait_until_serving()
            print(
                f"evolve: live view on {url}: in Foxglove, Open connection -> Foxglove "
                f"WebSocket -> {url}, with the layout {layout_path()}; the best paths show "
                f"as they are recorded",
                file=sys.stderr,
                flush=True,
            )

    def close(self) -> None:
        for child in reversed(self.children):
            child.stop()
        if rclpy.ok():
            if self.node is not None:
                self.node.destroy_node()
            rclpy.shutdown()
        if self.claim is not None:
            self.claim.release()


def record_best_paths(session: Session, pipeline: Pipeline, quiet: bool, stop: StopSignals) -> None:
    """Drive each best genome through the graph in lockstep and write its MCAP bag."""
    arena = load_config_arena(pipeline.config)
    bags = pipeline.files.root / "bags"
    if bags.exists():  # bags being written when an earlier evolve was killed
        for stale in bags.glob(".*.partial"):
            shutil.rmtree(stale, ignore_errors=True)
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
    with AncestorLibrary(config.ancestor_library, create=not needs_sets) as library:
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
        for ancestor_set in sets:
            if held.get(ancestor_set.name) == ancestor_set.run_dir:
                continue
            library.add(ancestor_set)
            if not quiet:
                print(
                    f"evolve: stored ancestor set {ancestor_set.name} ({len(ancestor_set)} "
                    f"genomes) in {library_path}",
                    file=sys.stderr,
                )


def main(argv: list[str] | None = None) -> int:
    """Entry point of `ros2 run fb_evolution evolve`."""
    raw = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(rclpy.utilities.remove_ros_args(raw))
    try:
        if args.resume:
            if (
                args.config
                or args.assignments
                or args.seed is not None
                or args.output
                or args.library
                or args.ancestors
            ):
                raise ConfigError(
                    "command line",
                    "--resume",
                    "takes the run's recorded config: do not combine it with "
                    "--config, --set, --seed, --output, --library or --ancestors",
                )
            run_dir = args.resume
            if not (run_dir / "config.yaml").exists():
                raise ConfigError(str(run_dir), "config.yaml", "no run to resume here")
            config = load_run_config(run_dir / "config.yaml")
            check_library(config, run_dir)
        else:
            config = library_config(args)
            stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
            run_dir = args.output or Path("runs") / f"{args.preset}-seed{config.seed}-{stamp}"
            if run_dir.exists() and any(run_dir.iterdir()):
                raise ConfigError(
                    str(run_dir),
                    "--output",
                    "exists and is not empty: choose another or --resume it",
                )
            check_library(config, run_dir)
            run_dir.mkdir(parents=True, exist_ok=True)
            write_config(
                config,
                run_dir,
                {
                    "command": ["evolve", *raw],
                    "preset": args.preset,
                    "commit": git_commit(),
                    "started": datetime.now(UTC).isoformat(),
                },
            )
        load_config_arena(config)  # fail early on a bad arena file
        if args.scheduler:
            local_workers(args.scheduler)  # a bad local:N is bad usage
    except (ConfigError, ValueError, LibraryError) as error:
        print(f"evolve: error: {error}", file=sys.stderr)
        return 2

    stop = StopSignals()
    stop.install()
    session = None
    progress = None
    client = cluster = None
    resume = f"evolve --resume {run_dir}" + (
        f" --scheduler {args.scheduler}" if args.scheduler else ""
    )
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
        signum = stop.signum or signal.SIGINT
        print(
            f"\nevolve: {signal.Signals(signum).name} received; every group's last checkpoint "
            f"is saved.\nevolve: resume with: {resume}",
            file=sys.stderr,
        )
        return 128 + signum
    except (
        WorkerError,
        LockstepError,
        LibraryError,
        SchedulerLost,
        TaskFailed,
        LiveViewError,
    ) as error:
        if progress is not None:
            progress.close()
        print(f"evolve: error: {error}\nevolve: resume with: {resume}", file=sys.stderr)
        return 1
    finally:
        if session is not None:
            StopSignals.shielded(session.close)
        else:
            StopSignals.shielded(lambda: None)
        if client is not None:
            close_client(client)
        if cluster is not None:
            cluster.close()


if __name__ == "__main__":
    sys.exit(main())
