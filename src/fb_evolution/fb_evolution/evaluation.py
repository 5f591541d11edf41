"""The one evaluator protocol of fb_evolution: whatever evaluates batches of genomes for the
pipeline and for the rules of the automatic choice (fb_evolution.choice) has
`evaluate(task, genomes (N, 55)) -> EpisodeResults (N,)`, one full episode each.

Its implementations: `pipeline.LocalEvaluator` (in-process, the fast engine), the evolve and
study nodes' `nodes.workers.ServiceEvaluator` (the simulator nodes' evaluate_batch service,
with `submit`), `distributed.DaskEvaluator` (a Dask task). All run the same engine, so the
results are the same bit for bit.

The target stage's batches are evaluated with the engine's finish cut (fb_sim.finish_cut): an
episode that provably cannot finish stops early. Its target time is the same, its other
results are not, and NSGA-II reads the target time alone from those batches (`stage_cut` says
which batches may be cut). An evaluator that can cut says so with `accepts_cut = True` and
takes `cut=` in `evaluate` (and `submit`); `submit` below passes the cut to no other, which
then evaluates every episode in full: the same target times, only slower.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Protocol, cast

import numpy as np

from fb_sim.engine import EpisodeResults


class Evaluator(Protocol):
    """Evaluates a batch of genomes (N, 55) on a task: one full episode each.

    An evaluator may also offer `submit(task, genomes) -> Pending` (an object whose `result()`
    gives the EpisodeResults), to evaluate one batch while the pipeline evolves another
    (`submit`, below, falls back to `evaluate`)."""

    def evaluate(self, task: str, genomes: np.ndarray) -> EpisodeResults: ...


class CuttingEvaluator(Protocol):
    """An Evaluator that can run the engine's cut (`accepts_cut = True`)."""

    accepts_cut: bool

    def evaluate(
        self, task: str, genomes: np.ndarray, cut: str | None = None
    ) -> EpisodeResults: ...


TARGET_CUT = "finish"
"""The cut of the target stage's batches: their target time, nothing else, is read."""


def stage_cut(stages: Iterable[str]) -> str | None:
    """The cut for one batch of groups of these stages ("source", "target"): TARGET_CUT when
    every group is of the target stage (NSGA-II reads their target time alone), else None."""
    stages = list(stages)
    return TARGET_CUT if stages and all(stage == "target" for stage in stages) else None


class Pending(Protocol):
    """An evaluation under way."""

    def result(self) -> EpisodeResults: ...


class Evaluated:
    """An evaluation already made (the Pending of an evaluator without `submit`)."""

    def __init__(self, results: EpisodeResults) -> None:
        self.results = results

    def result(self) -> EpisodeResults:
        return self.results


def submit(evaluator: Evaluator, task: str, genomes: np.ndarray, cut: str | None = None) -> Pending:
    """Start evaluating a batch: the evaluator's own `submit` if it has one, else at once.
    `cut` goes to an evaluator that accepts it (`accepts_cut`); any other runs every episode."""
    cuts = cut is not None and getattr(evaluator, "accepts_cut", False)
    start = getattr(evaluator, "submit", None)
    if start is not None:
        pending: Pending = start(task, genomes, cut=cut) if cuts else start(task, genomes)
        return pending
    if cuts:
        return Evaluated(cast(CuttingEvaluator, evaluator).evaluate(task, genomes, cut=cut))
    return Evaluated(evaluator.evaluate(task, genomes))
