"""Wall time of the paper's full protocol on this machine, and the engine's own share of it.

1. Runs `evolve --preset paper` for real (simulator node, evaluate_batch, checkpoints, the best
   paths recorded to MCAP, the report) and times it.
2. Runs the same protocol in-process (the pipeline with the fast engine called directly, one
   cohort at a time) with every engine call timed: the batches are the same genomes (the
   results are bit-identical), so that sum is the engine's own time in (1); the rest of (1) is
   the loop around the engine, the transport and the start-up.

`--tasks T1 T4` measures the source stage and those target tasks only and projects the six
(the target part scaled by 6 / number of tasks; tasks differ in how long their rovers live, so
that figure is an estimate). Figures are printed, never asserted.

`--scheduler local` times `evolve --scheduler local` (every group in a worker process of a
private Dask cluster, the engine in-process) instead of the simulator-node path.

The target stage's batches are evaluated with the engine's finish cut (fb_sim.finish_cut), as
evolve does. `--cut-shares` runs the in-process protocol only and evaluates every target batch a
second time without the cut: per task, the share of the computed rover-steps the cut skipped
and the ratio of the engine's wall times (the populations are the same either way).

Usage: ./run python benchmarks/protocol.py [--tasks T1 ...] [--seed 2015] [--no-record]
       [--scheduler local] [--cut-shares]
Last line: `protocol: X min` (the real run, or its projection), the engine's share beside it;
with --cut-shares: `cut: skipped S of the target stage's computed rover-steps, engine time R`.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fb_evolution.experiment import load_experiment
from fb_evolution.pipeline import LocalEvaluator, Pipeline, load_config_arena, write_config
from fb_sim import engine
from fb_sim.engine import EpisodeResults
from fb_sim.fast import warm_up

ALL_TASKS = ["T1", "T2", "T3", "T4", "T5", "T6"]


class TimedEngine:
    """LocalEvaluator with every call timed, per task (with the cut the pipeline asks for).
    compare_cut: every batch with a cut also evaluated without it, its time and the computed
    steps of both kept per task (full_seconds, computed, computed_cut)."""

    accepts_cut = True

    def __init__(self, inner: LocalEvaluator, compare_cut: bool = False) -> None:
        self.inner = inner
        self.compare_cut = compare_cut
        self.seconds: dict[str, float] = {}
        self.full_seconds: dict[str, float] = {}
        self.computed: dict[str, int] = {}
        self.computed_cut: dict[str, int] = {}
        self.genomes = 0

    def evaluate(self, task: str, genomes: np.ndarray, cut: str | None = None) -> EpisodeResults:
        if self.compare_cut and cut is not None:
            return self.evaluate_both(task, genomes, cut)
        started = time.perf_counter()
        results = self.inner.evaluate(task, genomes, cut=cut)
        self.seconds[task] = self.seconds.get(task, 0.0) + time.perf_counter() - started
        self.genomes += len(genomes)
        return results

    def evaluate_both(self, task: str, genomes: np.ndarray, cut: str) -> EpisodeResults:
        arena = self.inner.arena
        timed = {}
        for which in (cut, None):
            started = time.perf_counter()
            results, counts = engine._evaluate_counts(
                arena, task, genomes, False, None, False, which
            )
            timed[which] = (time.perf_counter() - started, results, int(counts[:, 0].sum()))
        (seconds, results, computed_cut), (full_seconds, full, computed) = timed[cut], timed[None]
        assert np.array_equal(results.target_time, full.target_time)
        self.seconds[task] = self.seconds.get(task, 0.0) + seconds
        self.full_seconds[task] = self.full_seconds.get(task, 0.0) + full_seconds
        self.computed[task] = self.computed.get(task, 0) + computed
        self.computed_cut[task] = self.computed_cut.get(task, 0) + computed_cut
        self.genomes += len(genomes)
        return results


def cut_shares(args: argparse.Namespace, root: Path) -> None:
    """The in-process protocol, every target batch also evaluated without the cut."""
    tasks = f"target.tasks=[{', '.join(args.tasks)}]"
    config = load_experiment(
        "paper", assignments=[tasks, "record.best_paths=false"], seed=args.seed
    )
    write_config(config, root / "in-process", {})
    warm_up()
    timed = TimedEngine(LocalEvaluator(load_config_arena(config)), compare_cut=True)
    started = time.perf_counter()
    Pipeline(config, root / "in-process", timed).run()
    print(f"in-process: {time.perf_counter() - started:.1f} s wall", flush=True)
    for task in args.tasks:
        print(
            f"cut {task}: skipped {1 - timed.computed_cut[task] / timed.computed[task]:.1%} of "
            f"{timed.computed[task]} computed rover-steps; engine {timed.seconds[task]:.1f} s "
            f"with the cut, {timed.full_seconds[task]:.1f} s without "
            f"({timed.seconds[task] / timed.full_seconds[task]:.2f})"
        )
    computed, cut = sum(timed.computed.values()), sum(timed.computed_cut.values())
    with_cut = sum(timed.seconds[task] for task in args.tasks)
    print(
        f"cut: skipped {1 - cut / computed:.1%} of the target stage's computed rover-steps, "
        f"engine time {with_cut / sum(timed.full_seconds.values()):.2f}"
    )


def stage_seconds(run_dir: Path) -> tuple[float, float]:
    """(source stage, target stage) wall seconds of a run: the source groups advance together
    (the longer one's time); the target stage from the last source group's results file to the
    last target group's."""
    results = run_dir / "results"
    source = max(json.loads(p.read_text())["seconds"] for p in results.glob("source-*.json"))
    end_source = max(p.stat().st_mtime for p in results.glob("source-*.json"))
    end_target = max(p.stat().st_mtime for p in results.glob("target-*.json"))
    return source, end_target - end_source


def same_populations(a: Path, b: Path) -> bool:
    for path in sorted((a / "populations").glob("*.npz")):
        with np.load(path) as x, np.load(b / "populations" / path.name) as y:
            if x.files != y.files or not all(np.array_equal(x[k], y[k]) for k in x.files):
                return False
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=ALL_TASKS)
    parser.add_argument("--seed", type=int, default=2015)
    parser.add_argument("--no-record", action="store_true")
    parser.add_argument(
        "--scheduler",
        metavar="SPEC",
        help="run evolve with --scheduler SPEC (e.g. local: a private Dask "
        "cluster, one worker per core) instead of the simulator nodes",
    )
    parser.add_argument(
        "--cut-shares",
        action="store_true",
        help="in-process only: the finish cut's skipped steps and time per target task",
    )
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp(prefix="fb-protocol-"))
    if args.cut_shares:
        cut_shares(args, root)
        return
    tasks = f"target.tasks=[{', '.join(args.tasks)}]"
    scale = len(ALL_TASKS) / len(args.tasks)

    run_dir = root / "evolve"
    command = [
        sys.executable,
        "-m",
        "fb_evolution.nodes.evolve",
        "--preset",
        "paper",
        "--seed",
        str(args.seed),
        "--output",
        str(run_dir),
        "--quiet",
        "--set",
        tasks,
    ]
    if args.no_record:
        command.append("--no-record")
    if args.scheduler:
        command += ["--scheduler", args.scheduler]
    started = time.perf_counter()
    subprocess.run(command, check=True)
    wall = time.perf_counter() - started
    source, target = stage_seconds(run_dir)
    rest = wall - source - target
    real = source + scale * target + rest
    print(
        f"evolve: {wall:.1f} s wall ({source:.1f} s source stage, {target:.1f} s target "
        f"stage of {len(args.tasks)} task(s), {rest:.1f} s start-up, recording and report)",
        flush=True,
    )

    config = load_experiment(
        "paper", assignments=[tasks, "record.best_paths=false"], seed=args.seed
    )
    local = root / "in-process"
    write_config(config, local, {})
    warm_up()
    engine = TimedEngine(LocalEvaluator(load_config_arena(config)))
    started = time.perf_counter()
    Pipeline(config, local, engine).run()
    in_process = time.perf_counter() - started
    # the same genomes: the two runs' final populations are bit-identical
    same = same_populations(run_dir, local)
    print(
        f"in-process: {in_process:.1f} s wall, engine {sum(engine.seconds.values()):.1f} s "
        f"for {engine.genomes} episodes (the same populations as evolve's: {same})",
        flush=True,
    )
    engine_total = engine.seconds.get("source", 0.0) + scale * sum(
        s for task, s in engine.seconds.items() if task != "source"
    )
    label = "projected from " + " ".join(args.tasks) if scale != 1 else "measured"
    print(
        f"protocol: {real / 60:.1f} min ({label}; the engine's own time "
        f"{engine_total / 60:.1f} min, {100 * engine_total / real:.0f} %)"
    )


if __name__ == "__main__":
    main()
