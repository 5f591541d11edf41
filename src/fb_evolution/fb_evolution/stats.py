"""Results statistics: the paper's Table 2 (P, M, B), its spread over runs, rank tests, hypervolume.

Inputs are the target fitness values of final target-stage populations: the normalised time to
light the trail's 4th light (time / total time), 1 for a rover that never does (minimised).

Per run (one final population):
  P = percentage of the population solving the task (fitness < 1),
  M = median fitness over the population, failures counting 1,
  B = best (smallest) fitness; 1 when nobody solved.
Per task and ancestry, over the runs (the figures of our Table 2):
  P, M, B pooled: the same three figures over the union of the runs' final populations;
  spread: minimum, median, maximum and interquartile range of the per-run P, and the number of
  runs in which at least one rover solved the task.
In the table B is left empty when nobody solved the task in any run (as the paper leaves ESO/T5
empty); M is then 1, which is what "failures count 1" gives.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats as scipy_stats

__all__ = [
    "SPREAD_ROWS",
    "TABLE2_ROWS",
    "Correlation",
    "RankTest",
    "RunFigures",
    "TaskSummary",
    "format_table2_cell",
    "format_table2_markdown",
    "hypervolume_2d",
    "mann_whitney_u",
    "rank_test_rows",
    "read_table2_csv",
    "run_figures",
    "spearman",
    "summarise_task",
    "table2_rows",
    "wilcoxon_signed_rank",
    "write_table2_csv",
]

SOLVED_BELOW = 1.0
"""A rover solves the task when its target fitness is below this (1 means it never finished)."""

TABLE2_ROWS = ("P", "M", "B")
"""The paper's rows."""
SPREAD_ROWS = ("P_min", "P_median", "P_max", "P_IQR", "runs_solving")
"""Our rows of the spread over runs, after the paper's."""


def _times(values: ArrayLike) -> NDArray[np.float64]:
    t = np.asarray(values, dtype=np.float64).ravel()
    if t.size == 0:
        raise ValueError("a final population must hold at least one fitness value")
    if not np.all(np.isfinite(t)) or np.any(t < 0.0):
        raise ValueError("target fitness values must be finite and >= 0")
    # Failures count 1 whatever the caller stored for them.
    return np.minimum(t, 1.0)


@dataclass(frozen=True)
class RunFigures:
    """P (%), M and B of one final population (see the module docstring)."""

    P: float
    M: float
    B: float


def run_figures(times: ArrayLike) -> RunFigures:
    """P, M, B of one final population. times: (n,) target fitness values."""
    t = _times(times)
    return RunFigures(
        P=100.0 * float(np.mean(t < SOLVED_BELOW)),
        M=float(np.median(t)),
        B=float(np.min(t)),
    )


@dataclass(frozen=True)
class TaskSummary:
    """One task and ancestry over its runs: pooled P, M, B, the per-run figures and P's spread."""

    n_runs: int
    P: float
    M: float
    B: float
    runs: tuple[RunFigures, ...]
    P_min: float
    P_median: float
    P_max: float
    P_q25: float
    P_q75: float
    runs_solving: int

    @property
    def P_IQR(self) -> float:
        """Interquartile range of the per-run P (numpy's linear interpolation)."""
        return self.P_q75 - self.P_q25

    @property
    def solved(self) -> bool:
        """Whether any rover of any run solved the task."""
        return self.B < SOLVED_BELOW


def summarise_task(runs: Sequence[ArrayLike]) -> TaskSummary:
    """Pooled and per-run figures of one task and ancestry. runs: per run (n_i,) fitness values."""
    if len(runs) == 0:
        raise ValueError("need at least one run")
    per_run = tuple(run_figures(r) for r in runs)
    pooled = run_figures(np.concatenate([_times(r) for r in runs]))
    p = np.array([r.P for r in per_run])
    q25, q50, q75 = np.percentile(p, [25.0, 50.0, 75.0])
    return TaskSummary(
        n_runs=len(per_run),
        P=pooled.P,
        M=pooled.M,
        B=pooled.B,
        runs=per_run,
        P_min=float(p.min()),
        P_median=float(q50),
        P_max=float(p.max()),
        P_q25=float(q25),
        P_q75=float(q75),
        runs_solving=int(np.sum(p > 0.0)),
    )


def _task_order(final_times: Mapping[str, Mapping[str, Sequence[ArrayLike]]]) -> list[str]:
    tasks: list[str] = []
    for per_task in final_times.values():
        for task in per_task:
            if task not in tasks:
                tasks.append(task)
    return tasks


def table2_rows(
    final_times: Mapping[str, Mapping[str, Sequence[ArrayLike]]],
    tasks: Sequence[str] | None = None,
    spread: bool = True,
) -> list[dict[str, str | float | int | None]]:
    """Our Table 2 as rows ready for CSV or Markdown.

    final_times: ancestry (e.g. "EMO", "ESO", "random") -> task ("T1".."T6") -> per run the
    (n,) target fitness of the final population. tasks: column order (default: order of first
    appearance). -> one dict per (ancestry, row), ancestries in the mapping's order, rows
    ``TABLE2_ROWS`` then (with ``spread``) ``SPREAD_ROWS``; keys "ancestry", "row", then one per
    task holding a float (P rows in %, M and B as fractions of the total time; runs_solving an
    int), or None where the value does not exist (B with no solver; a task not run).
    """
    columns = list(tasks) if tasks is not None else _task_order(final_times)
    row_names = TABLE2_ROWS + (SPREAD_ROWS if spread else ())
    rows: list[dict[str, str | float | int | None]] = []
    for ancestry, per_task in final_times.items():
        summaries = {t: summarise_task(per_task[t]) for t in columns if t in per_task}
        for name in row_names:
            row: dict[str, str | float | int | None] = {"ancestry": ancestry, "row": name}
            for task in columns:
                s = summaries.get(task)
                if s is None:
                    row[task] = None
                elif name == "B" and not s.solved:
                    row[task] = None
                else:
                    row[task] = getattr(s, name)
            rows.append(row)
    return rows


def _columns(rows: Sequence[Mapping[str, object]]) -> list[str]:
    columns: list[str] = []
    for row in rows:
        for key in row:
            if key not in ("ancestry", "row") and key not in columns:
                columns.append(key)
    return columns


def format_table2_cell(row_name: str, value: object) -> str:
    """One Table 2 value as printed: P rows to 0.1 %, runs_solving whole, times to 0.01; None
    or NaN as a dash."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if row_name == "runs_solving":
        return str(int(value))  # type: ignore[call-overload]
    if row_name.startswith("P"):
        return f"{float(value):.1f}"  # type: ignore[arg-type]
    return f"{float(value):.2f}"  # type: ignore[arg-type]


def format_table2_markdown(rows: Sequence[Mapping[str, object]]) -> str:
    """A GitHub-Markdown table of :func:`table2_rows` output: columns ancestry, row, T1.. T6.

    P rows with one decimal (%), M and B with two, runs_solving as an integer, "–" for None.
    """
    columns = _columns(rows)
    lines = [
        "| ancestry | row | " + " | ".join(columns) + " |",
        "|---|---|" + "---:|" * len(columns),
    ]
    for row in rows:
        name = str(row["row"])
        cells = [format_table2_cell(name, row.get(c)) for c in columns]
        lines.append(f"| {row['ancestry']} | {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_table2_csv(rows: Sequence[Mapping[str, object]], path: str | Path) -> None:
    """Write :func:`table2_rows` output as CSV (wide format, like the paper's table).

    Format: a header ``ancestry,row,T1,...,T6`` (the task columns of the rows, in order), then
    one line per (ancestry, row) in the order given; ``row`` is one of P, M, B, P_min, P_median,
    P_max, P_IQR, runs_solving. Values are plain decimals (floats in Python's shortest exact
    repr; runs_solving an integer); an empty cell means no value. P is in percent, M and B are
    fractions of the total time. Read back with :func:`read_table2_csv`.
    """
    columns = _columns(rows)
    with Path(path).open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(["ancestry", "row", *columns])
        for row in rows:
            cells: list[str] = []
            for c in columns:
                value = row.get(c)
                if value is None or (isinstance(value, float) and math.isnan(value)):
                    cells.append("")
                elif isinstance(value, bool | int | np.integer):
                    cells.append(str(int(value)))
                else:
                    cells.append(repr(float(value)))  # type: ignore[arg-type]
            writer.writerow([row["ancestry"], row["row"], *cells])


def read_table2_csv(path: str | Path) -> list[dict[str, str | float | int | None]]:
    """Rows of a file written by :func:`write_table2_csv` (numbers parsed, empty cells None)."""
    rows: list[dict[str, str | float | int | None]] = []
    with Path(path).open(newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        for record in reader:
            row: dict[str, str | float | int | None] = {
                "ancestry": record["ancestry"],
                "row": record["row"],
            }
            for key, text in record.items():
                if key in ("ancestry", "row"):
                    continue
                if text == "" or text is None:
                    row[key] = None
                elif record["row"] == "runs_solving":
                    row[key] = int(text)
                else:
                    row[key] = float(text)
            rows.append(row)
    return rows


@dataclass(frozen=True)
class RankTest:
    """A two-sided rank test: its statistic, p-value and rank-biserial effect size in [-1, 1].

    A positive effect size means the first group's values tend to be LARGER than the second's
    (for P: more solvers; for times: slower).
    """

    test: str
    statistic: float
    p_value: float
    effect_size: float
    n_a: int
    n_b: int


def _sample(values: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = np.asarray(values, dtype=np.float64).ravel()
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a non-empty array of finite values")
    return arr


def mann_whitney_u(a: ArrayLike, b: ArrayLike) -> RankTest:
    """Mann-Whitney U test of two independent groups (e.g. per-run P of EMO vs ESO runs).

    a: (n_a,), b: (n_b,). statistic = U of ``a`` (pairs with a_i > b_j, ties counting 1/2), as
    ``scipy.stats.mannwhitneyu(a, b, alternative="two-sided")`` returns it (exact p for small
    samples without ties, else the normal approximation with tie correction); effect size =
    rank-biserial correlation 2U / (n_a n_b) - 1 = P(a > b) - P(a < b). If all values are equal
    the p-value is 1.
    """
    x = _sample(a, "a")
    y = _sample(b, "b")
    result = scipy_stats.mannwhitneyu(x, y, alternative="two-sided")
    u = float(result.statistic)
    p = float(result.pvalue)
    if math.isnan(p):
        p = 1.0
    return RankTest("mann-whitney-u", u, p, 2.0 * u / (x.size * y.size) - 1.0, x.size, y.size)


def wilcoxon_signed_rank(a: ArrayLike, b: ArrayLike) -> RankTest:
    """Wilcoxon signed-rank test of paired values (e.g. per-trail P of EMO vs ESO, paired by task).

    a, b: (n,). Zero differences are dropped (Wilcoxon's convention, scipy's default); the
    absolute differences are ranked with average ranks for ties. statistic = min(W+, W-) as
    ``scipy.stats.wilcoxon(a, b)`` returns it, p-value two-sided; effect size = matched-pairs
    rank-biserial correlation (W+ - W-) / (W+ + W-), positive when a tends to exceed b. With no
    non-zero difference: statistic 0, p-value 1, effect size 0.
    """
    x = _sample(a, "a")
    y = _sample(b, "b")
    if x.shape != y.shape:
        raise ValueError(f"paired samples need equal lengths, got {x.size} and {y.size}")
    d = x - y
    d = d[d != 0.0]
    if d.size == 0:
        return RankTest("wilcoxon-signed-rank", 0.0, 1.0, 0.0, x.size, y.size)
    ranks = scipy_stats.rankdata(np.abs(d))
    w_plus = float(ranks[d > 0].sum())
    w_minus = float(ranks[d < 0].sum())
    result = scipy_stats.wilcoxon(x, y, zero_method="wilcox", alternative="two-sided")
    p = float(result.pvalue)
    if math.isnan(p):
        p = 1.0
    effect = (w_plus - w_minus) / (w_plus + w_minus)
    return RankTest("wilcoxon-signed-rank", float(result.statistic), p, effect, x.size, y.size)


def rank_test_rows(
    final_times: Mapping[str, Mapping[str, Sequence[ArrayLike]]],
    pairs: Iterable[tuple[str, str]] = (("EMO", "ESO"), ("EMO", "random"), ("ESO", "random")),
    metrics: Sequence[str] = ("P", "B"),
) -> list[dict[str, str | float | int]]:
    """Mann-Whitney U of the per-run figures of two ancestries, per task and metric.

    final_times as for :func:`table2_rows`; metrics among "P", "M", "B" (per-run values; a run
    with no solver has B = 1). -> one dict per (task, pair, metric) with keys task, a, b,
    metric, median_a, median_b, U, p_value, effect_size (rank-biserial; > 0: a larger), n_a, n_b.
    Pairs or tasks missing from final_times are skipped.
    """
    rows: list[dict[str, str | float | int]] = []
    for task in _task_order(final_times):
        for first, second in pairs:
            if first not in final_times or second not in final_times:
                continue
            if task not in final_times[first] or task not in final_times[second]:
                continue
            runs_a = summarise_task(final_times[first][task]).runs
            runs_b = summarise_task(final_times[second][task]).runs
            for metric in metrics:
                va = [getattr(r, metric) for r in runs_a]
                vb = [getattr(r, metric) for r in runs_b]
                test = mann_whitney_u(va, vb)
                rows.append(
                    {
                        "task": task,
                        "a": first,
                        "b": second,
                        "metric": metric,
                        "median_a": float(np.median(va)),
                        "median_b": float(np.median(vb)),
                        "U": test.statistic,
                        "p_value": test.p_value,
                        "effect_size": test.effect_size,
                        "n_a": test.n_a,
                        "n_b": test.n_b,
                    }
                )
    return rows


@dataclass(frozen=True)
class Correlation:
    """A rank correlation: rho in [-1, 1] (None when a sample is constant: undefined), its
    two-sided p-value (None likewise) and the number of pairs."""

    method: str
    rho: float | None
    p_value: float | None
    n: int


def spearman(x: ArrayLike, y: ArrayLike) -> Correlation:
    """Spearman's rank correlation of paired values x, y (n,), n >= 3: the Pearson correlation of
    their average ranks, as ``scipy.stats.spearmanr`` gives it (p from the t distribution with
    n - 2 degrees of freedom). A constant sample has no ranks to correlate: rho and p are None."""
    a = _sample(x, "x")
    b = _sample(y, "y")
    if a.shape != b.shape:
        raise ValueError(f"paired samples need equal lengths, got {a.size} and {b.size}")
    if a.size < 3:
        raise ValueError(f"a rank correlation needs at least 3 pairs, got {a.size}")
    if np.all(a == a[0]) or np.all(b == b[0]):
        return Correlation("spearman", None, None, a.size)
    result = scipy_stats.spearmanr(a, b)
    return Correlation("spearman", float(result.statistic), float(result.pvalue), a.size)


def hypervolume_2d(F: ArrayLike, ref: ArrayLike) -> float:
    """Exact hypervolume of 2-objective points (both minimised) w.r.t. a reference point.

    F: (n, 2), ref: (2,). Only points strictly better than ``ref`` in both objectives count
    (for ZDT3 with ref (1.1, 1.1) that drops the points beyond it). Sweep: points sorted by f1
    (then f2); each point that improves the best f2 so far adds the rectangle
    (ref1 - f1) x (best_f2 - f2). Dominated and duplicate points add nothing.
    """
    pts = np.asarray(F, dtype=np.float64)
    r = np.asarray(ref, dtype=np.float64).ravel()
    if pts.ndim != 2 or pts.shape[1] != 2 or r.shape != (2,):
        raise ValueError(f"need F (n, 2) and ref (2,), got {pts.shape} and {r.shape}")
    if pts.size and not np.all(np.isfinite(pts)):
        raise ValueError("F must be finite")
    pts = pts[np.all(pts < r, axis=1)]
    if pts.shape[0] == 0:
        return 0.0
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
    volume = 0.0
    best_f2 = r[1]
    for f1, f2 in pts:
        if f2 < best_f2:
            volume += (r[0] - f1) * (best_f2 - f2)
            best_f2 = f2
    return float(volume)
