"""The loop around the engine without the engine: milliseconds per generation of bookkeeping.

Three groups of one task (10 runs x 86 genomes each, the paper's target stage: 2,580 genomes a
generation) evolved for G generations with a stand-in for the engine (a cheap function of the
genomes, so only the loop is timed), two ways in the same process:
- per run: `nsga2.ask`/`tell` run by run, one batch per group, a checkpoint after every
  generation (the pipeline's loop before issue 14);
- the pipeline's loop: the runs stacked (`fb_evolution.batch`), the three groups co-advanced in
  one batch, checkpoints at most every 5 s.
Both give the same populations (checked). Figures printed, never asserted.

Usage: ./run python benchmarks/loop.py [--generations 60]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from fb_evolution.experiment import load_experiment
from fb_evolution.nsga2 import ask, initialize, tell
from fb_evolution.pipeline import (
    Group,
    Pipeline,
    _states_to_npz,
    atomic_write_npz,
    minimised_objectives,
    run_seed,
    write_config,
)
from fb_sim.engine import EpisodeResults


class StandIn:
    """Not the engine: target times from the genomes, with ties (as a flat fitness has)."""

    def evaluate(self, task: str, genomes: np.ndarray) -> EpisodeResults:
        n = len(genomes)
        t = np.clip(np.round(np.abs(genomes[:, 0] * genomes[:, 1]) * 4) / 8, 0.0, 1.0)
        zeros = np.zeros(n)
        return EpisodeResults(
            f1=zeros,
            f2=zeros,
            target_time=t,
            lights_reached=np.zeros(n, int),
            steps_survived=np.zeros(n, int),
            crashed=np.zeros(n, bool),
        )


def per_run(pipeline: Pipeline, groups: list[Group], root: Path) -> dict[str, np.ndarray]:
    evaluator, out = StandIn(), {}
    for group in groups:
        cfg = pipeline.nsga2_config(group)
        states = [
            initialize(cfg, run_seed(pipeline.config.seed, group.name, r))
            for r in range(group.runs)
        ]
        for _ in range(group.generations):
            asked = [ask(s, cfg) for s in states]
            results = evaluator.evaluate(group.task, np.vstack([X for X, _ in asked]))
            F = minimised_objectives(results, group.objectives)
            n = cfg.pop_size
            states = [tell(s, cfg, X, F[r * n : (r + 1) * n]) for r, (X, s) in enumerate(asked)]
            atomic_write_npz(root / f"{group.name}.npz", **_states_to_npz(states, {}))
        out[group.name] = np.stack([s.X for s in states])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=60)
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp(prefix="fb-loop-"))
    config = load_experiment(
        "paper", assignments=["target.population=86", "record.best_paths=false"]
    )
    write_config(config, root / "run", {})
    groups = [
        Group(f"target-T1-{a}", "target", "T1", "random", 10, 86, args.generations)
        for a in ("a", "b", "c")
    ]
    pipeline = Pipeline(config, root / "run", StandIn())
    started = time.perf_counter()
    expected = per_run(pipeline, groups, root)
    old = time.perf_counter() - started
    started = time.perf_counter()
    pipeline.run_groups(groups)
    new = time.perf_counter() - started
    same = True
    for group in groups:
        with np.load(pipeline.files.population(group.name)) as data:
            same &= bool(np.array_equal(data["X"], expected[group.name]))
    per_generation = 1e3 / args.generations
    print(
        f"per run, checkpoint every generation: {old * per_generation:.1f} ms a generation of "
        f"3 x 10 x 86"
    )
    print(
        f"stacked, co-advanced, throttled:      {new * per_generation:.1f} ms "
        f"(same populations: {same})"
    )
    print(f"loop: {old / new:.1f}x less time around the engine")


if __name__ == "__main__":
    main()
