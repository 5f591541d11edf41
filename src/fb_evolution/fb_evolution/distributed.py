"""The groups of one or more runs on a Dask distributed cluster (`evolve`/`study --scheduler`).

Each group is a chain of Dask tasks: a task (`evolve_segment`) takes the group's state at a
generation boundary (every run's NSGA-II state, the history so far), evolves it for about
`segment_seconds` of whole generations (or to its last) in the worker's process, evaluating with
the same fast engine as the simulator node (`fb_evolution.pipeline.LocalEvaluator`), and returns
the new state and the generations' reports. The client (`ClusterRunner`) writes each returned
state as the group's checkpoint, submits the next segment, and finishes the group's files as the
local pipeline does; the target groups of a run are submitted once its source stage is done and
its ancestors are chosen. An `auto` group's choice of ancestors (fb_evolution.choice: its
probes, or racing's short runs) is one task too (`choose_task`), evaluated in the worker's
process like a segment, so the client never waits on it. Many runs (the experiments of a study)
share the cluster at once, and a run can join while the others evolve (`ClusterRunner.add`: a
study's rules, once every experiment's source stage is done).

What is lost when:
- a worker: Dask runs its task again on another worker (the scheduler's allowed-failures); the
  task starts from the state it was given, so the result is the same;
- the client (evolve/study killed): at most the segments in flight; `--resume` continues from the
  checkpoints and the finished groups' files;
- the scheduler: `SchedulerLost`; the files are as for a lost client.

Results are bit-identical to a local run: each run's generator draws as in nsga2.ask/tell and an
episode does not depend on the batch it is in, nor on the host (the same fb, numpy and numba on
every worker: start them from the same checkout with `./run dask worker ...`).
"""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import CancelledError
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fb_evolution.evaluation import stage_cut
from fb_evolution.experiment import CMA_ANCESTRY
from fb_evolution.library import AncestorSet
from fb_evolution.nsga2 import NSGA2Config, NSGA2State
from fb_evolution.pipeline import (
    GenerationReport,
    Group,
    LocalEvaluator,
    Pipeline,
    StopRequested,
    cohort_batch,
    evolution_for,
    evolve_step,
    load_config_arena,
)
from fb_evolution.processes import die_with_parent
from fb_sim.arena import Arena
from fb_sim.engine import EpisodeResults

if TYPE_CHECKING:
    from fb_evolution.choice import Choice
    from fb_evolution.mocma import MOCMAConfig, MOCMAState

__all__ = [
    "SEGMENT_SECONDS",
    "ClusterRunner",
    "DaskEvaluator",
    "LocalDaskCluster",
    "SchedulerLost",
    "TaskFailed",
    "choose_task",
    "close_client",
    "connect",
    "evaluate_task",
    "evolve_segment",
    "free_port",
    "local_workers",
    "open_scheduler",
]

SEGMENT_SECONDS = 5.0
"""A task evolves its group for about this long (whole generations): the client checkpoints at
least this often per group, and a lost worker costs at most this much work."""


class SchedulerLost(RuntimeError):
    """The Dask scheduler cannot be reached (gone, or never there)."""


class TaskFailed(RuntimeError):
    """A group's task failed on every try (an error in it, or its workers lost too often)."""


def _engine_threads() -> None:
    """Run the engine on FB_ENGINE_THREADS threads in this task (default 1: a worker process
    per core, `dask worker --nworkers N --nthreads 1`, uses the host's cores)."""
    import numba

    wanted = int(os.environ.get("FB_ENGINE_THREADS", "1"))
    # numba.config sets its options at import (from the environment): no static attributes
    available = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
    numba.set_num_threads(max(1, min(wanted, available)))


def evolve_segment(
    group: Group,
    config: NSGA2Config | MOCMAConfig,
    states: list[NSGA2State] | list[MOCMAState],
    history: dict[str, np.ndarray],
    arena: Arena,
    seconds: float,
) -> tuple[list[Any], dict[str, np.ndarray], list[GenerationReport]]:
    """Worker side: evolve a group from a generation boundary for at least one generation and
    then until `seconds` have passed or it is finished. -> (every run's state, the history,
    the reports of the generations evolved). NSGA-II states, or MO-CMA-ES ones for the
    source-EMO-CMA group (`pipeline.evolution_for`)."""
    _engine_threads()
    evolution = evolution_for(group, config, states, history)
    evaluator = LocalEvaluator(arena)
    reports: list[GenerationReport] = []
    started = time.perf_counter()
    cut = stage_cut([group.stage])  # the target stage's batches: target time alone is read
    while not evolution.finished:
        results = evaluator.evaluate(group.task, cohort_batch([evolution]), cut=cut)
        reports += evolve_step([evolution], results)
        if time.perf_counter() - started >= seconds:
            break
    return evolution.states(), evolution.history(), reports


def evaluate_task(
    arena: Arena, task: str, genomes: np.ndarray, cut: str | None = None
) -> EpisodeResults:
    """Worker side: one batch with the fast engine (DaskEvaluator's); cut: the engine's."""
    _engine_threads()
    return LocalEvaluator(arena).evaluate(task, genomes, cut=cut)


def choose_task(
    rule: str,
    sets: Sequence[AncestorSet],
    task: str,
    arena: Arena,
    config: NSGA2Config,
    seed: int,
) -> Choice:
    """Worker side: an `auto` group's choice of ancestors (fb_evolution.choice.choose_by_rule),
    every evaluation with the fast engine in this process: the same choice as the client's
    evaluator would make (an episode does not depend on its batch or its host)."""
    from fb_evolution.choice import choose_by_rule

    _engine_threads()
    return choose_by_rule(rule, sets, task, LocalEvaluator(arena), config, seed)


def quiet_logging() -> None:
    """Keep distributed's own log lines (reconnect tracebacks, warnings) off the client's
    stderr: evolve and study say what went wrong in one line. Its warning about large task
    graphs is expected: the MO-CMA-ES group's state (a covariance matrix per parent) is about
    14 MB at the paper's sizes, sent once per segment."""
    warnings.filterwarnings("ignore", message="Sending large graph", category=UserWarning)
    for name in [n for n in logging.root.manager.loggerDict if n.startswith("distributed")] + [
        "distributed"
    ]:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def connect(address: str, timeout: float = 10.0) -> Any:
    """A distributed.Client of the scheduler at `address` (tcp://HOST:PORT); SchedulerLost if
    none answers within `timeout` seconds."""
    from distributed import Client

    quiet_logging()
    try:
        # distributed's Client.__init__ is not annotated
        return Client(address, timeout=timeout)  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError) as error:
        raise SchedulerLost(
            f"no Dask scheduler answers at {address} ({type(error).__name__})"
        ) from error


def close_client(client: Any) -> None:
    """Close a client without waiting long for a scheduler that may be gone."""
    try:
        client.close(timeout=5)
    except Exception:
        pass


class DaskEvaluator:
    """An fb_evolution.evaluation.Evaluator whose batches run as Dask tasks: the evaluator of
    the pipelines a ClusterRunner runs, for whatever a pipeline evaluates on the client (the
    runner itself sends every evaluation as a task: segments, and `auto` choices)."""

    accepts_cut = True

    def __init__(self, client: Any, arena: Arena) -> None:
        self.client = client
        self.arena = arena

    def evaluate(self, task: str, genomes: np.ndarray, cut: str | None = None) -> EpisodeResults:
        future = self.client.submit(
            evaluate_task, self.arena, task, np.asarray(genomes), cut, pure=False, retries=2
        )
        results: EpisodeResults = future.result()
        return results


@dataclass
class _Choosing:
    """An `auto` group waiting for its choice task: the candidate sets it was given."""

    pipeline: Pipeline
    group: Group
    sets: list[AncestorSet]
    too_large: list[AncestorSet]


@dataclass
class _Chain:
    """One group's task chain: where it stands on the client."""

    pipeline: Pipeline
    group: Group
    config: NSGA2Config | MOCMAConfig
    started: float
    first_generation: int


class ClusterRunner:
    """Runs every unfinished group of some pipelines on a Dask cluster (see the module)."""

    def __init__(
        self,
        client: Any,
        address: str,
        segment_seconds: float = SEGMENT_SECONDS,
        should_stop: Callable[[], bool] | None = None,
        after_source: Callable[[Pipeline], None] | None = None,
        poll_seconds: float = 0.5,
    ) -> None:
        """`should_stop` is asked at least every `poll_seconds`: True cancels the tasks in flight
        and raises StopRequested (every returned segment is checkpointed). `after_source(p)`
        runs once a pipeline's source stage and ancestors are done (evolve stores them in its
        library there)."""
        self.client = client
        self.address = address
        self.segment_seconds = segment_seconds
        self.should_stop = should_stop or (lambda: False)
        self.after_source = after_source or (lambda pipeline: None)
        self.poll_seconds = poll_seconds
        self.chains: dict[Any, _Chain] = {}
        self.choices: dict[Any, _Choosing] = {}
        self.source_left: dict[int, set[str]] = {}
        self.launched: dict[int, set[str]] = {}
        self.arenas: dict[int, Arena] = {}

    def run(self, pipelines: Sequence[Pipeline]) -> None:
        """Every pipeline to its end (all at once, and those `add`ed meanwhile); SchedulerLost,
        StopRequested, or the error of a task that failed on every try."""
        from distributed import wait

        try:
            for pipeline in pipelines:
                self.add(pipeline)
            while self.chains or self.choices:
                try:
                    # distributed's wait is not annotated
                    done = wait(  # type: ignore[no-untyped-call]
                        [*self.chains, *self.choices],
                        timeout=self.poll_seconds,
                        return_when="FIRST_COMPLETED",
                    ).done
                except TimeoutError:
                    done = set()
                for future in done:
                    if future in self.choices:
                        self.chosen(future)
                    else:
                        self.completed(future)
                if self.should_stop():
                    raise StopRequested("stopped; every returned segment is checkpointed")
                self.check_scheduler()
        except (CancelledError, OSError) as error:
            self.check_scheduler()
            raise SchedulerLost(
                f"lost the Dask scheduler at {self.address} ({type(error).__name__})"
            ) from error
        finally:
            for future in [*self.chains, *self.choices]:
                future.cancel()
            self.chains.clear()
            self.choices.clear()

    def add(self, pipeline: Pipeline) -> None:
        """A pipeline's groups onto the cluster: its source groups now, its target groups as
        their ancestors can be made (`release`). Also while `run` runs (from `after_source`)."""
        self.arenas[id(pipeline)] = load_config_arena(pipeline.config)
        pipeline.rebuild_results()  # a finished group's lost results file
        source = [g for g in pipeline.groups if g.stage == "source"]
        self.source_left[id(pipeline)] = {g.name for g in source if not pipeline.done(g)}
        self.launched[id(pipeline)] = set()
        for group in source:
            self.launch(pipeline, group)
        self.release(pipeline)

    def check_scheduler(self) -> None:
        if self.client.status not in ("running", "newly-created"):
            raise SchedulerLost(
                f"lost the Dask scheduler at {self.address} (client {self.client.status})"
            )

    def release(self, pipeline: Pipeline) -> None:
        """Launch the target groups whose ancestors can be made now (Pipeline.ancestries_ready:
        EMO, ESO and random once the NSGA-II source groups are done, EMO-CMA once its own is too,
        so a slow MO-CMA-ES source group holds back only its own targets); once the whole source
        stage is done, the hook `after_source`."""
        source = {g.name for g in pipeline.groups if g.stage == "source"}
        left = self.source_left[id(pipeline)]
        ready = (
            pipeline.ancestries_ready(source - left)
            if source
            else set(pipeline.config.target.ancestries)
        )  # no source stage: nothing to wait for
        launched = self.launched[id(pipeline)]
        if not ready - launched:
            return
        if source and {"EMO", "ESO", "random"} & ready:
            pipeline.ensure_nsga2_ancestors()
        if source and CMA_ANCESTRY in ready and pipeline.config.source.mocma:
            pipeline.ensure_cma_ancestors()
        if source and not left:
            self.after_source(pipeline)
        for group in pipeline.groups:
            if group.stage == "target" and group.ancestry in ready - launched:
                self.launch(pipeline, group)
        launched |= ready

    def launch(self, pipeline: Pipeline, group: Group) -> None:
        """A group's first task (from its checkpoint, or generation 0); for an `auto` group
        whose ancestors are still to be chosen, its choice task first (`chosen` launches it)."""
        if pipeline.done(group):
            return
        if (
            group.ancestry == "auto"
            and not pipeline.files.checkpoint(group.name).exists()
            and pipeline.auto_choice_made(group) is None
        ):
            sets, too_large = pipeline.auto_candidates(group)
            future = self.client.submit(
                choose_task,
                pipeline.config.ancestor_rule,
                sets,
                group.task,
                self.arenas[id(pipeline)],
                pipeline.nsga2_config(group),
                pipeline.config.seed,
                pure=False,
                retries=2,
                # the group cannot start without it, as a run's targets wait for its source
                priority=1,
                key=f"{group.name}|{pipeline.files.root.name}|choice|{time.monotonic_ns()}",
            )
            self.choices[future] = _Choosing(pipeline, group, sets, too_large)
            return
        evolution = pipeline.open_group(group)
        if evolution.finished:
            pipeline.finish(evolution)
            return
        chain = _Chain(pipeline, group, evolution.config, time.perf_counter(), evolution.generation)
        self.submit(chain, evolution.states(), evolution.history())

    def submit(
        self,
        chain: _Chain,
        states: list[NSGA2State] | list[MOCMAState],
        history: dict[str, np.ndarray],
    ) -> None:
        """The group's next segment, source groups at a higher Dask priority than target
        groups; its key: group|run directory|g<generation>|<unique>."""
        # Source groups first: every target group of a run waits for them, and with many
        # chains on few workers a chain's next segment otherwise waits behind all the others'.
        future = self.client.submit(
            evolve_segment,
            chain.group,
            chain.config,
            states,
            history,
            self.arenas[id(chain.pipeline)],
            self.segment_seconds,
            pure=False,
            retries=2,
            priority=1 if chain.group.stage == "source" else 0,
            key=f"{chain.group.name}|{chain.pipeline.files.root.name}|g{states[0].generation}"
            f"|{time.monotonic_ns()}",
        )
        self.chains[future] = chain

    def chosen(self, future: Any) -> None:
        """An `auto` group's choice returned: written as the local pipeline writes it, and the
        group launched from it."""
        choosing = self.choices.pop(future)
        pipeline, group = choosing.pipeline, choosing.group
        choice = _result(future, f"the choice of ancestors of group {group.name}", pipeline)
        pipeline.write_auto_choice(group, choice, choosing.sets, choosing.too_large)
        self.launch(pipeline, group)

    def completed(self, future: Any) -> None:
        chain = self.chains.pop(future)
        pipeline, group = chain.pipeline, chain.group
        states, history, reports = _result(future, f"the task of group {group.name}", pipeline)
        for report in reports:
            pipeline.on_generation(report)
        if states[0].generation < group.generations:
            pipeline.checkpoint([evolution_for(group, chain.config, states, history)])
            self.submit(chain, states, history)
            return
        timing = {
            "seconds": time.perf_counter() - chain.started,
            "generations_timed": group.generations - chain.first_generation,
        }
        pipeline.finish_group(group, states, history, timing)
        pipeline.files.checkpoint(group.name).unlink(missing_ok=True)
        if group.stage == "source":
            self.source_left[id(pipeline)].discard(group.name)
            self.release(pipeline)


def _result(future: Any, what: str, pipeline: Pipeline) -> Any:
    """A finished task's result; TaskFailed naming `what` if it raised (the scheduler's or the
    connection's errors pass: ClusterRunner.run turns them into SchedulerLost)."""
    try:
        return future.result()
    except (CancelledError, OSError):
        raise
    except Exception as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else ""
        raise TaskFailed(
            f"{what} ({pipeline.files.root}) failed: {type(error).__name__}: {first}"
        ) from error


def local_workers(spec: str) -> int | None:
    """The worker count of a `--scheduler` value naming a private cluster on this machine:
    "local" -> one per core (os.cpu_count()), "local:N" -> N; None for a scheduler's address
    (tcp://HOST:PORT). ValueError for "local:" with anything but a positive integer."""
    if spec != "local" and not spec.startswith("local:"):
        return None
    if spec == "local":
        return max(1, os.cpu_count() or 1)
    count = spec.removeprefix("local:")
    if not count.isdigit() or int(count) < 1:
        raise ValueError(
            f"--scheduler {spec}: expected local, local:N (N >= 1 workers) or tcp://HOST:PORT"
        )
    return int(count)


def open_scheduler(spec: str, log_dir: Path) -> tuple[str, LocalDaskCluster | None]:
    """The scheduler address for a `--scheduler` value, and the cluster started for it: for
    "local"/"local:N" a private LocalDaskCluster of N one-thread workers on 127.0.0.1 (logs in
    `log_dir`; the caller closes it), else (spec, None)."""
    workers = local_workers(spec)
    if workers is None:
        return spec, None
    log_dir.mkdir(parents=True, exist_ok=True)
    cluster = LocalDaskCluster(workers=workers, log_dir=log_dir)
    try:
        cluster.__enter__()
    except BaseException:
        cluster.close()
        raise
    return cluster.address, cluster


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port free on `host` right now."""
    import socket

    with socket.socket() as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


class LocalDaskCluster:
    """A real Dask cluster on this machine (`--scheduler local`, tests and benchmarks): `dask
    scheduler` and K `dask worker` processes as a user starts them, every server bound to
    127.0.0.1 (the dashboards' HTTP servers too), each in a process group of its own so that
    `kill_worker`, `kill_scheduler` and `close` end exactly the processes started here.

    The cluster ends with the process that started it, however that ends (SIGKILL included):
    the scheduler and each `dask worker` (a nanny) get SIGKILL from the kernel when it dies
    (processes.die_with_parent: Linux's parent-death signal), and what a nanny started ends
    with the nanny (its worker process exits when the nanny's end of their pipe closes,
    distributed.process.AsyncProcess; multiprocessing's resource tracker when its last writer
    is gone). Start it from the main thread (the signal follows the starting thread).

        with LocalDaskCluster(workers=2) as cluster:
            run(["study", "--scheduler", cluster.address, ...])
    """

    HOST = "127.0.0.1"

    def __init__(
        self,
        workers: int,
        log_dir: Path | None = None,
        env: dict[str, str] | None = None,
        timeout: float = 60.0,
    ) -> None:
        self.n_workers = workers
        self.log_dir = log_dir
        self.env = {**os.environ, **(env or {})}
        self.timeout = timeout
        self.port = free_port(self.HOST)
        self.address = f"tcp://{self.HOST}:{self.port}"
        self.scheduler: subprocess.Popen[bytes] | None = None
        self.workers: list[subprocess.Popen[bytes]] = []

    def _start(self, name: str, *args: str) -> subprocess.Popen[bytes]:
        log = (
            subprocess.DEVNULL
            if self.log_dir is None
            else open(Path(self.log_dir) / f"{name}.log", "ab")
        )
        try:
            return subprocess.Popen(
                [sys.executable, "-m", "dask", *args],
                stdout=log,
                stderr=log,
                env=self.env,
                start_new_session=True,
                preexec_fn=die_with_parent(signal.SIGKILL),
            )
        finally:
            if not isinstance(log, int):  # a file opened here, not subprocess.DEVNULL
                log.close()

    def start_scheduler(self) -> None:
        self.scheduler = self._start(
            "scheduler",
            "scheduler",
            "--host",
            self.HOST,
            "--port",
            str(self.port),
            "--no-dashboard",
            "--dashboard-address",
            f"{self.HOST}:0",
        )

    def add_worker(self) -> subprocess.Popen[bytes]:
        """One more worker process (one thread, no dashboard server)."""
        worker = self._start(
            f"worker{len(self.workers)}",
            "worker",
            self.address,
            "--host",
            self.HOST,
            "--no-dashboard",
            "--dashboard-address",
            f"{self.HOST}:0",
            "--nthreads",
            "1",
            "--death-timeout",
            "30",
            "--name",
            f"fb-test-{len(self.workers)}",
        )
        self.workers.append(worker)
        return worker

    def wait_for_workers(self, n: int) -> None:
        """Until the scheduler has n workers (RuntimeError after the timeout)."""
        client = connect(self.address, timeout=self.timeout)
        try:
            client.wait_for_workers(n, timeout=self.timeout)
        finally:
            close_client(client)

    def __enter__(self) -> LocalDaskCluster:
        self.start_scheduler()
        for _ in range(self.n_workers):
            self.add_worker()
        try:
            self.wait_for_workers(self.n_workers)
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @staticmethod
    def _kill(process: subprocess.Popen[bytes] | None) -> None:
        if process is None or process.poll() is not None:
            return
        try:
            os.killpg(process.pid, signal.SIGKILL)  # the process and its children (the nanny's)
        except ProcessLookupError:
            pass
        process.wait(timeout=30)

    def kill_worker(self, index: int) -> None:
        """SIGKILL worker `index` and the processes it started."""
        self._kill(self.workers[index])

    def kill_scheduler(self) -> None:
        self._kill(self.scheduler)

    def close(self) -> None:
        for worker in self.workers:
            self._kill(worker)
        self._kill(self.scheduler)
