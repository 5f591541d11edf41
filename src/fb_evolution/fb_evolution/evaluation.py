"""The one evaluator protocol of fb_evolution: whatever evaluates batches of genomes for the
pipeline and for the rules of the automatic choice (fb_evolution.choice) has
`evaluate(task, genomes (N, 55)) -> EpisodeResults (N,)`, one full episode each.

Its implementations: `pipeline.LocalEvaluator` (in-process, the fast engine), the evolve and
study nodes' `nodes.workers.ServiceEvaluator` (the simulator nodes' evaluate_batch service,
with `submit`), `distributed.DaskEvaluator` (a Dask task). All run the same engine, so the
results are the same bit for bit.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from fb_sim.engine import EpisodeResults


class Evaluator(Protocol):
    """Evaluates a batch of genomes (N, 55) on a task: one full episode each.

    An evaluator may also offer `submit(task, genomes) -> Pending` (an object whose `result()`
    gives the EpisodeResults), to evaluate one batch while the pipeline evolves another
    (`submit`, below, falls back to `evaluate`)."""

    def evaluate(self, task: str, genomes: np.ndarray) -> EpisodeResults: ...


class Pending(Protocol):
    """An evaluation under way."""

    def result(self) -> EpisodeResults: ...


class Evaluated:
    """An evaluation already made (the Pending of an evaluator without `submit`)."""

    def __init__(self, results: EpisodeResults) -> None:
        self.results = results

    def result(self) -> EpisodeResults:
        return self.results


def submit(evaluator: Evaluator, task: str, genomes: np.ndarray) -> Pending:
    """Start evaluating a batch: the evaluator's own `submit` if it has one, else at once."""
    start = getattr(evaluator, "submit", None)
    if start is not None:
        pending: Pending = start(task, genomes)
        return pending
    return Evaluated(evaluator.evaluate(task, genomes))
