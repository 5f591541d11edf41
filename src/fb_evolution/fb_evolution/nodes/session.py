"""The evaluation session of evolve and study (ROS 2): their shared command-line options, the
progress bars and the generation_stats topic, the `Session` of simulator workers, controller
and the run's node, and what both say when a run cannot start, stops or fails (the output
directory's checks, the resume command, the one-line error rule)."""

from __future__ import annotations

import argparse
import signal
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from fb_common import cli
from fb_common.cli import positive_int, positive_seconds
from fb_common.config import ConfigError
from fb_evolution.distributed import SEGMENT_SECONDS, close_client
from fb_evolution.library import LibraryError
from fb_evolution.live import layout_path
from fb_evolution.node_processes import NodeProcesses
from fb_evolution.nodes.bridge import BridgeProcess
from fb_evolution.nodes.workers import ServiceEvaluator
from fb_evolution.pipeline import MAXIMISED, AncestorSetTooLarge, GenerationReport, Group
from fb_evolution.stop_signals import StopSignals
from fb_msgs.msg import GenerationStats


def add_worker_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of the evaluation session (Session): --workers, --external-workers,
    --worker-timeout; and --scheduler (a Dask cluster instead)."""
    parser.add_argument(
        "--workers",
        type=positive_int,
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
        type=positive_seconds,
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
        type=positive_seconds,
        default=SEGMENT_SECONDS,
        metavar="S",
        help="with --scheduler: seconds of evolution per Dask task, so also how "
        "often each group is checkpointed (default %(default)g)",
    )


def check_new_output(path: Path, option: str = "--output") -> None:
    """A new run's directory must not hold anything yet (an empty directory will do); ConfigError
    naming `option` otherwise (before anything is made)."""
    try:
        if path.exists() and not path.is_dir():
            raise ConfigError(str(path), option, "is a file, not a directory: choose another")
        if path.is_dir() and any(path.iterdir()):
            raise ConfigError(
                str(path), option, "exists and is not empty: choose another or --resume it"
            )
    except OSError as error:  # e.g. a directory that cannot be read
        raise unwritable(path, option, error) from error


def make_output(path: Path, option: str = "--output") -> None:
    """Create the run directory `path` (and its parents) and make sure files can be written in
    it; ConfigError naming `option` and the reason otherwise (a path under a file, a read-only
    directory or mount, /proc)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as error:
        raise unwritable(path, option, error) from error


def unwritable(path: Path, option: str, error: OSError) -> ConfigError:
    reason = error.strerror or str(error)
    return ConfigError(str(path), option, f"cannot be created or written here ({reason})")


def resume_command(program: str, run_dir: Path, scheduler: str | None) -> str:
    """The command that resumes `run_dir`, as the user types it here (fb_common.cli.user_command:
    `./run evolve --resume ...` on the pip set-up, `ros2 run fb_evolution evolve ...` else)."""
    extra = ["--scheduler", scheduler] if scheduler else []
    return cli.user_command(program, "--resume", str(run_dir), *extra)


RUN_ERRORS: tuple[type[BaseException], ...] = (ValueError, RuntimeError, OSError, LibraryError)
"""What ends a run of evolve or study with one line (`run_failed`) instead of a traceback:
configuration found wrong at run time (ConfigError, AncestorSetTooLarge: ValueErrors), a simulator
worker, the lockstep driver or the Dask cluster failing (RuntimeErrors), the live view or a file
that cannot be written (OSErrors), the ancestor library (LibraryError). FB_DEBUG=1 prints the
traceback too."""
NOT_RESUMABLE: tuple[type[BaseException], ...] = (ConfigError, AncestorSetTooLarge)
"""Errors that a resume would meet again (the run's recorded config is the problem): no resume
hint, their message says what to do instead."""


def run_failed(program: str, error: BaseException, resume: str) -> int:
    """The one-line error rule of evolve and study for RUN_ERRORS: `program: error: message`,
    then the command that resumes the run unless the error is NOT_RESUMABLE; -> exit status 1."""
    if cli.debugging():
        traceback.print_exception(error)
    lines = [f"{program}: error: {cli.one_line(str(error))}"]
    if not isinstance(error, NOT_RESUMABLE):
        lines.append(f"{program}: resume with: {resume}")
    print("\n".join(lines), file=sys.stderr, flush=True)
    return cli.RUNTIME_ERROR


def stopped(program: str, signum: int, resume: str) -> int:
    """What evolve and study say when a signal stops them; -> exit status 128 + signum."""
    print(
        f"\n{program}: {signal.Signals(signum).name} received; every group's last checkpoint is "
        f"saved.\n{program}: resume with: {resume}",
        file=sys.stderr,
        flush=True,
    )
    return 128 + signum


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
        if self.publisher is None or self.node is None:  # both None, or neither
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


class Session:
    """The processes and the ROS node of one evolve (or study) invocation: the simulator workers
    and the controller (fb_evolution.node_processes), the Foxglove bridge with --live, the node
    `evolve` and its ServiceEvaluator over the workers."""

    def __init__(
        self, args: argparse.Namespace, run_dir: Path, arena_file: str | None, stop: StopSignals
    ) -> None:
        self.processes = NodeProcesses()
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
        external = None
        if args.external_workers:
            external = [ns.strip() for ns in args.external_workers.split(",") if ns.strip()]
        self.processes.start(logs, args.workers, external, arena_file)
        if self.processes.claim is not None:
            print(
                f"evolve: nodes on private ROS domain {self.processes.claim.domain_id} (localhost)",
                file=sys.stderr,
            )
        self.lockstep_namespace = self.processes.lockstep_namespace
        bridge = None
        if getattr(args, "live", False):  # evolve's option; study's sessions have no live view
            # on evolve's domain (os.environ), watching the namespace the best paths are driven in
            bridge = BridgeProcess(
                logs / "bridge.log",
                port=args.live_port,
                ros_args=["-r", f"__ns:={self.lockstep_namespace}"],
                pass_fds=self.processes.inherit,
            )
            self.processes.add(bridge.process)
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("evolve")
        self.evaluator = ServiceEvaluator(
            self.node, self.processes.namespaces, args.worker_timeout, stop.requested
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
        self.processes.stop_children()
        if rclpy.ok():
            if self.node is not None:
                self.node.destroy_node()
            rclpy.shutdown()
        self.processes.release()


def close_evaluation(session: Session | None, client: Any = None, cluster: Any = None) -> None:
    """The end of a run, however it ends: the session's nodes stopped (with SIGINT and SIGTERM
    ignored meanwhile), then the Dask client and the private cluster closed."""
    if session is not None:
        StopSignals.shielded(session.close)
    else:
        StopSignals.shielded(lambda: None)
    if client is not None:
        close_client(client)
    if cluster is not None:
        cluster.close()
