"""Replicated results: one value per source seed, tested over seeds (pure library).

The claims of Family Bootstrapping ("EMO ancestors beat ESO ancestors", "ancestors beat a random
start") are about ancestor sets, and one source seed gives one EMO set and one ESO set. So the
unit here is the seed: each (seed, start, task) is summarised by its **success rate**, the share
of its target runs whose final population holds a solver, and every test over seeds is paired
by seed (docs/results/replicated/PROTOCOL.md fixes the tests before the runs).

    read_target_groups(run_dir)   the finished target groups of one run directory -> GroupRuns
    SeedTable.of(runs)            success rates (seeds, starts, tasks) of several runs
    compare(a, b, rng)            paired exact test over seeds, effect, bootstrap interval
    compare_all(...)              a table's comparisons with Holm's correction and verdicts
    verdict(...)                  supported / contradicted / not shown, for a claim "a beats b"

Arrays are (seeds,) or (seeds, starts, tasks); randomness only from an explicit Generator (the
bootstrap and, across many trails, the drawn sign flips).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fb_evolution.inference import (
    BootstrapInterval,
    CountTest,
    PairedTest,
    bootstrap_interval,
    fisher_exact,
    holm,
    paired_permutation,
)

ALPHA = 0.05
"""The family-wise level of every table's verdicts (after Holm's correction)."""

CLAIMED_PAIRS: tuple[tuple[str, str], ...] = (("EMO", "ESO"), ("EMO", "random"), ("ESO", "random"))
"""The paper's claims, each "the first start beats the second": multi-objective ancestors beat
single-objective ones, and both beat a random start."""

SUPPORTED, CONTRADICTED, NOT_SHOWN = "supported", "contradicted", "not shown"


@dataclass(frozen=True)
class GroupRuns:
    """One target group's runs (a seed's start on a task), from its results file.

    solved: (runs,) the share of each run's final population that solves (target time < 1);
    evaluated: (runs,) that share of the genomes evaluated in the last generation (NaN where the
    run predates the record); best: (runs,) each run's best normalised time (1: no solver)."""

    seed: int
    task: str
    start: str
    solved: NDArray[np.float64]
    evaluated: NDArray[np.float64]
    best: NDArray[np.float64]

    @property
    def runs(self) -> int:
        return int(self.solved.size)

    @property
    def solving_runs(self) -> int:
        """Runs whose final population holds a solver."""
        return int(np.count_nonzero(self.solved > 0.0))

    @property
    def success_rate(self) -> float:
        """The share of runs whose final population holds a solver."""
        return self.solving_runs / self.runs

    @classmethod
    def of(cls, seed: int, result: Mapping[str, Any]) -> GroupRuns:
        """From a target group's results JSON (pipeline.finish_group)."""
        if result.get("stage") != "target":
            raise ValueError(f"group {result.get('group')}: not a target group")
        solved = np.asarray(result["solved_fraction_per_run"], dtype=np.float64)
        evaluated = np.asarray(
            result.get("evaluated_solved_fraction_per_run", [np.nan] * solved.size),
            dtype=np.float64,
        )
        best = np.asarray(result["best_per_run"], dtype=np.float64)
        if not solved.size or solved.shape != evaluated.shape or solved.shape != best.shape:
            raise ValueError(f"group {result.get('group')}: per-run arrays of unequal lengths")
        return cls(seed, str(result["task"]), str(result["ancestry"]), solved, evaluated, best)


def read_target_groups(run_dir: Path, seed: int) -> list[GroupRuns]:
    """Every finished target group of a run directory (results/target-*.json), sorted by name."""
    paths = sorted((run_dir / "results").glob("target-*.json"))
    if not paths:
        raise FileNotFoundError(f"{run_dir}: no finished target group (results/target-*.json)")
    return [GroupRuns.of(seed, json.loads(p.read_text())) for p in paths]


@dataclass(frozen=True)
class SeedTable:
    """Success rates and run counts of several seeds' runs: values[seed, start, task]."""

    seeds: tuple[int, ...]
    starts: tuple[str, ...]
    tasks: tuple[str, ...]
    success: NDArray[np.float64]  # (seeds, starts, tasks) success rate
    solving: NDArray[np.int64]  # (seeds, starts, tasks) runs with a solver
    runs: NDArray[np.int64]  # (seeds, starts, tasks) runs

    @classmethod
    def of(
        cls,
        groups: Sequence[GroupRuns],
        starts: Sequence[str] | None = None,
        tasks: Sequence[str] | None = None,
    ) -> SeedTable:
        """From every seed's groups; each (seed, start, task) must appear exactly once."""
        seeds = tuple(sorted({g.seed for g in groups}))
        starts = tuple(starts or sorted({g.start for g in groups}))
        tasks = tuple(tasks or sorted({g.task for g in groups}))
        shape = (len(seeds), len(starts), len(tasks))
        success = np.full(shape, np.nan)
        solving = np.full(shape, -1, dtype=np.int64)
        runs = np.zeros(shape, dtype=np.int64)
        for g in groups:
            if g.start not in starts or g.task not in tasks:
                continue
            i, j, k = seeds.index(g.seed), starts.index(g.start), tasks.index(g.task)
            if runs[i, j, k]:
                raise ValueError(f"seed {g.seed}: {g.start} on {g.task} appears twice")
            success[i, j, k], solving[i, j, k], runs[i, j, k] = (
                g.success_rate,
                g.solving_runs,
                g.runs,
            )
        missing = np.argwhere(runs == 0)
        if missing.size:
            i, j, k = missing[0]
            raise ValueError(f"seed {seeds[i]}: no finished group of {starts[j]} on {tasks[k]}")
        return cls(seeds, starts, tasks, success, solving, runs)

    def of_start(self, start: str) -> NDArray[np.float64]:
        """Success rates (seeds, tasks) of one start."""
        return self.success[:, self.starts.index(start)]

    def mean_over_tasks(self, start: str) -> NDArray[np.float64]:
        """Per seed, the start's success rate averaged over the tasks (seeds,)."""
        mean: NDArray[np.float64] = self.of_start(start).mean(axis=1)
        return mean


@dataclass(frozen=True)
class Comparison:
    """ "a beats b" tested over paired units: the test, the mean difference's interval, the
    units where a > b and where b > a, Holm's p over the comparison's table and the verdict."""

    label: str
    a: str
    b: str
    mean_a: float
    mean_b: float
    wins: int
    losses: int
    test: PairedTest
    difference: BootstrapInterval
    p_holm: float
    verdict: str


def verdict(p_holm: float, difference: float, alpha: float = ALPHA) -> str:
    """The reading of a claim "a beats b": supported when the corrected p < alpha and a's mean
    is higher, contradicted when it is < alpha and b's is, else not shown (no difference the
    test can see: never read as "a beats b" or "at least as good")."""
    if p_holm < alpha and difference > 0.0:
        return SUPPORTED
    if p_holm < alpha and difference < 0.0:
        return CONTRADICTED
    return NOT_SHOWN


def compare(
    a: ArrayLike, b: ArrayLike, rng: np.random.Generator
) -> tuple[PairedTest, BootstrapInterval]:
    """The paired test of a against b (n,) each (exact Wilcoxon signed-rank over sign flips;
    drawn from rng beyond 20 non-zero differences) and the mean difference a - b with its 95 %
    percentile bootstrap interval over the n units (10,000 resamples from rng)."""
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    test = paired_permutation(x, y, rng)
    return test, bootstrap_interval(x - y, rng)


def compare_all(
    rows: Sequence[tuple[str, str, str, ArrayLike, ArrayLike]], rng: np.random.Generator
) -> list[Comparison]:
    """One table's comparisons: rows (label, a, b, values of a (n,), values of b (n,)), tested
    in order from rng, then Holm's correction over the table and each row's verdict."""
    tested = []
    for label, a, b, x, y in rows:
        xa, ya = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        test, interval = compare(xa, ya, rng)
        tested.append((label, a, b, xa, ya, test, interval))
    corrected = holm([t[5].p_value for t in tested]) if tested else np.zeros(0)
    return [
        Comparison(
            label,
            a,
            b,
            float(x.mean()),
            float(y.mean()),
            int(np.count_nonzero(x > y)),
            int(np.count_nonzero(x < y)),
            test,
            interval,
            float(p),
            verdict(float(p), interval.estimate),
        )
        for (label, a, b, x, y, test, interval), p in zip(tested, corrected, strict=True)
    ]


@dataclass(frozen=True)
class CountComparison:
    """Fisher's exact test of two starts' runs with a solver within one seed, Holm-corrected
    over its table."""

    label: str
    a: str
    b: str
    test: CountTest
    p_holm: float


def count_comparisons(table: SeedTable, pairs: Sequence[tuple[str, str]]) -> list[CountComparison]:
    """Per seed and pair: runs with a solver over all tasks, Fisher's exact test, Holm over
    the seeds x pairs (within a seed the unit is the target run: "do these two sets differ")."""
    tests = []
    for i, seed in enumerate(table.seeds):
        for a, b in pairs:
            ja, jb = table.starts.index(a), table.starts.index(b)
            tests.append(
                (
                    f"seed {seed}",
                    a,
                    b,
                    fisher_exact(
                        int(table.solving[i, ja].sum()),
                        int(table.runs[i, ja].sum()),
                        int(table.solving[i, jb].sum()),
                        int(table.runs[i, jb].sum()),
                    ),
                )
            )
    corrected = holm([t[3].p_value for t in tests]) if tests else np.zeros(0)
    return [
        CountComparison(label, a, b, test, float(p))
        for (label, a, b, test), p in zip(tests, corrected, strict=True)
    ]


def format_p(p: float) -> str:
    """A p-value in a table: 3 significant digits, scientific below 0.001."""
    return f"{p:.2e}" if p < 1e-3 else f"{p:.3g}"


def comparisons_markdown(comparisons: Sequence[Comparison], unit: str) -> str:
    """A Markdown table of comparisons: label, pair, means, wins–losses over `unit`s, the
    test's statistic and effect, p, Holm's p, the mean difference [95 % interval], verdict."""
    lines = [
        f"| | a vs b | mean a | mean b | {unit}s a > b – b > a | rank-biserial r "
        "| p | p (Holm) | mean a − b [95 % CI] | a beats b? |",
        "|---|---|---:|---:|---:|---:|---:|---:|---|---|",
    ]
    for c in comparisons:
        drawn = " (drawn)" if c.test.test.endswith("~") else ""
        d = c.difference
        lines.append(
            f"| {c.label} | {c.a} vs {c.b} | {c.mean_a:.3f} | {c.mean_b:.3f} | "
            f"{c.wins}–{c.losses} | {c.test.effect:+.2f} | {format_p(c.test.p_value)}{drawn} | "
            f"{format_p(c.p_holm)} | {d.estimate:+.3f} [{d.low:+.3f}, {d.high:+.3f}] | "
            f"{c.verdict} |"
        )
    return "\n".join(lines)


def count_comparisons_markdown(comparisons: Sequence[CountComparison]) -> str:
    """A Markdown table of per-seed Fisher tests."""
    lines = [
        "| | a vs b | runs with a solver, a | b | difference | p | p (Holm) |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for c in comparisons:
        t = c.test
        lines.append(
            f"| {c.label} | {c.a} vs {c.b} | {t.k_a}/{t.n_a} | {t.k_b}/{t.n_b} | "
            f"{t.difference:+.3f} | {format_p(t.p_value)} | {format_p(c.p_holm)} |"
        )
    return "\n".join(lines)


def comparison_record(c: Comparison) -> dict[str, Any]:
    """A comparison as plain data (the JSON beside each table)."""
    return {
        "label": c.label,
        "a": c.a,
        "b": c.b,
        "mean_a": c.mean_a,
        "mean_b": c.mean_b,
        "wins": c.wins,
        "losses": c.losses,
        "test": c.test.test,
        "statistic": c.test.statistic,
        "effect_rank_biserial": c.test.effect,
        "n": c.test.n,
        "n_nonzero": c.test.n_nonzero,
        "p": c.test.p_value,
        "p_holm": c.p_holm,
        "mean_difference": c.difference.estimate,
        "ci95": [c.difference.low, c.difference.high],
        "bootstrap_resamples": c.difference.resamples,
        "verdict": c.verdict,
    }


__all__ = [
    "ALPHA",
    "CLAIMED_PAIRS",
    "CONTRADICTED",
    "NOT_SHOWN",
    "SUPPORTED",
    "Comparison",
    "CountComparison",
    "GroupRuns",
    "SeedTable",
    "compare",
    "compare_all",
    "comparison_record",
    "comparisons_markdown",
    "count_comparisons",
    "count_comparisons_markdown",
    "format_p",
    "read_target_groups",
    "verdict",
]
