"""The second half of the bootstrap check of a task family: random-start target runs.

The acceptance test (fb_sim.acceptance) screens each trail with random genomes at generation 0
(none of 10,000 may reach 3 lights). That screen alone is not enough: a trail with 0 of 10,000
was still solved by 1 random-start run of 10 (docs/results/fb-family-1-parents). So each trail
is also evolved from random genomes with the paper's target-stage numbers (population 86, 500
generations) under every tie rule of survival, a few runs each; the trail passes when no run
finds a solver. The runs are the pipeline's own groups (`target-<task>-random`), evaluated
in-process with the fast engine, in a run directory of their own (resumable like any run).
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fb_evolution.experiment import load_experiment
from fb_evolution.pipeline import Group, LocalEvaluator, Pipeline, load_config_arena, write_config
from fb_evolution.survival import TIE_RULES

__all__ = ["RandomStartOutcome", "random_start_runs"]


@dataclass(frozen=True)
class RandomStartOutcome:
    """The random-start runs of one trail under one tie rule."""

    task: str
    ties: str
    runs: int
    runs_with_a_solver: int
    solved_fraction_per_run: tuple[float, ...]
    seconds: float

    @property
    def passed(self) -> bool:
        return self.runs_with_a_solver == 0

    def line(self) -> str:
        verdict = "PASS" if self.passed else "FAIL"
        return (
            f"{self.task:>6}  random starts ({self.ties:>7} ties)  {verdict}  "
            f"{self.runs_with_a_solver} of {self.runs} runs find a solver "
            f"({self.seconds:.0f} s)"
        )


def random_start_runs(
    run_dir: Path,
    arena_file: str | None,
    tasks: Sequence[str] | None = None,
    runs: int = 3,
    population: int = 86,
    generations: int = 500,
    ties: Sequence[str] = TIE_RULES,
    seed: int = 1,
) -> list[RandomStartOutcome]:
    """Evolve `runs` random-start runs of `population` x `generations` on every task (default:
    every target task of the arena) under each tie rule, in `run_dir/<ties>/` (resumed where
    they stopped). -> one outcome per task and tie rule, in that order."""
    outcomes = []
    for rule in ties:
        assignments = [
            f"target.runs={runs}",
            f"target.population={population}",
            f"target.generations={generations}",
            "target.ancestries=[random]",
            f"nsga2.ties={rule}",
            "record.best_paths=false",
        ]
        if arena_file is not None:
            assignments.append(f"arena_file={arena_file}")
        config = load_experiment("paper", assignments=assignments, seed=seed)
        arena = load_config_arena(config)
        names = list(tasks) if tasks is not None else list(arena.target_task_names)
        # every task of the check: written into the run's config, so a resume sees them
        config = load_experiment(
            "paper", assignments=[*assignments, f"target.tasks=[{', '.join(names)}]"], seed=seed
        )
        directory = Path(run_dir) / rule
        if not (directory / "config.yaml").exists():
            write_config(config, directory, {"purpose": "bootstrap check: random starts"})
        recorded = json.loads((directory / "provenance.json").read_text())["arena_sha256"]
        if recorded != arena.sha256:
            raise ValueError(
                f"{directory} holds runs of another arena (sha256 {recorded[:12]}, "
                f"this one {arena.sha256[:12]}): choose another directory"
            )
        pipeline = Pipeline(config, directory, LocalEvaluator(arena))
        for task in names:
            group = Group(
                f"target-{task}-random", "target", task, "random", runs, population, generations
            )
            started = time.perf_counter()
            pipeline.run_group(group)
            result: dict[str, Any] = json.loads(pipeline.files.results(group.name).read_text())
            solved = tuple(float(x) for x in result["solved_fraction_per_run"])
            outcomes.append(
                RandomStartOutcome(
                    task,
                    rule,
                    runs,
                    sum(x > 0 for x in solved),
                    solved,
                    time.perf_counter() - started,
                )
            )
    return outcomes
