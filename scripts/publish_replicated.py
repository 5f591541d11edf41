"""Publish the replicated results (docs/results/replicated/PROTOCOL.md) from their run folders.

    ./run python scripts/publish_replicated.py reproduction OUT RUN_DIR...
    ./run python scripts/publish_replicated.py study OUT --s1 STUDY... [--sh STUDY...]
                                                         [--s2 STUDY...] [--s3 STUDY...]

reproduction: RUN_DIRs are evolve runs of the paper preset, one per source seed. Writes
  OUT/reproduction/: table2.md (P both ways, M, B beside the paper's), tests.md (R1 per task,
  R2 over the six tasks, R3 per seed: the protocol's tables), tests.json, success.csv (every
  seed's success rate per start and task), and one folder per run (config, provenance, summary
  with fingerprints, results, ancestor sets: what `verify` needs to re-run a group).
study: STUDY dirs are `study` runs, one per seed, of part S1 (the frozen trails), SH (the
  held-out trails), S2 (S1's trails and ancestor sets, the target stage's tie rule changed) and
  S3 (S1's trails, 33 ancestors of S1's sets in a population of S1's size). Writes OUT/study/:
  tests.md, tests.json, success.csv and the per-study folders. Checks that every seed's S1, SH
  and S2 have the same ancestor sets (their fingerprints) and that S3's are subsets of S1's,
  and refuses if not.

Every run must be made by one commit with no uncommitted files (provenance.json), or the
script refuses; the commit is printed in each file. Test randomness (bootstrap intervals and,
across more than 20 trails, drawn sign flips) comes from one generator seeded 2026, in the
order the tables are written, so the published numbers reproduce exactly.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import shutil
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fb_common.files import atomic_write_text
from fb_evolution.experiment import load_run_config
from fb_evolution.fingerprints import file_fingerprint
from fb_evolution.replication import (
    CLAIMED_PAIRS,
    Comparison,
    GroupRuns,
    SeedTable,
    compare_all,
    comparison_record,
    comparisons_markdown,
    count_comparisons,
    count_comparisons_markdown,
    read_target_groups,
)
from fb_evolution.report import PAPER_TASKS, paper_table2
from fb_evolution.stats import summarise_task

TEST_SEED = 2026
STARTS = ("EMO", "ESO", "random")
PUBLISHED_FILES = ("config.yaml", "provenance.json", "summary.json")


class Refused(ValueError):
    """The runs cannot be published together (one line, exit 1)."""


def commit_of(run_dir: Path) -> str:
    """The one commit that made a run (every session of it), with nothing uncommitted."""
    record = json.loads((run_dir / "provenance.json").read_text())
    sessions = [record, *record.get("resumed", [])]
    commits = {s.get("commit") for s in sessions if "commit" in s}
    dirty = sorted({f for s in sessions for f in s.get("uncommitted", [])})
    if len(commits) != 1 or None in commits:
        raise Refused(f"{run_dir}: made by commits {sorted(map(str, commits))}, not one")
    if dirty:
        raise Refused(f"{run_dir}: made with uncommitted files {dirty}")
    return str(commits.pop())


def one_commit(run_dirs: Sequence[Path]) -> str:
    commits = {d: commit_of(d) for d in run_dirs}
    if len(set(commits.values())) != 1:
        raise Refused(f"the runs were made by several commits: {sorted(set(commits.values()))}")
    return next(iter(commits.values()))


def checkout_root(path: Path) -> Path | None:
    """The git checkout holding `path` (the nearest parent with .git), or None."""
    for parent in [path.resolve(), *path.resolve().parents]:
        if (parent / ".git").exists():
            return parent
    return None


def copy_text(source: Path, to: Path, root: Path | None) -> None:
    """Copy a text file, with paths inside the checkout that made it written relative to the
    checkout (a published file names no path of the machine that ran it)."""
    text = source.read_text()
    if root is not None:
        text = text.replace(f"{root}/", "")
    to.write_text(text)


def copy_published(run_dir: Path, to: Path) -> None:
    """The files `verify` needs to re-run a group of a run: config, provenance, summary (with
    fingerprints), results, the EMO and ESO ancestor sets."""
    if to.exists():
        shutil.rmtree(to)
    (to / "results").mkdir(parents=True)
    root = checkout_root(run_dir)
    for name in PUBLISHED_FILES:
        if (run_dir / name).exists():
            copy_text(run_dir / name, to / name, root)
    for path in sorted((run_dir / "results").glob("*.json")):
        shutil.copy2(path, to / "results" / path.name)
    (to / "ancestors").mkdir()
    for name in ("EMO", "ESO"):
        shutil.copy2(run_dir / "ancestors" / f"{name}.npz", to / "ancestors" / f"{name}.npz")


def success_csv(table: SeedTable) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["seed", "start", "task", "runs", "runs_with_a_solver", "success_rate"])
    for i, seed in enumerate(table.seeds):
        for j, start in enumerate(table.starts):
            for k, task in enumerate(table.tasks):
                writer.writerow(
                    [
                        seed,
                        start,
                        task,
                        int(table.runs[i, j, k]),
                        int(table.solving[i, j, k]),
                        f"{table.success[i, j, k]:.6g}",
                    ]
                )
    return out.getvalue()


def ancestor_prints(run_dir: Path) -> dict[str, str]:
    return {
        name: file_fingerprint(run_dir / "ancestors" / f"{name}.npz", "ancestors")
        for name in ("EMO", "ESO")
    }


def final_times(run_dir: Path, group: str) -> list[np.ndarray]:
    """Per run, the final population's target times (runs x (population,))."""
    with np.load(run_dir / "populations" / f"{group}.npz") as data:
        return [row[:, 0] for row in np.array(data["F"])]


# ------------------------------------------------------------------------------- reproduction


def pooled_share(pooled: np.ndarray, per_seed: Sequence[np.ndarray]) -> str:
    """A share in % pooled over all runs, and in brackets the lowest and highest seed's."""
    seeds = [100 * float(s.mean()) for s in per_seed]
    return f"{100 * float(pooled.mean()):.3g} ({min(seeds):.3g}–{max(seeds):.3g})"


def table2_markdown(run_dirs: Sequence[Path], groups: Sequence[GroupRuns]) -> str:
    """Table 2 over every seed's runs beside the paper's: P as the evaluated share (headline)
    and as the survivors' share, pooled over all runs of all seeds, with the range of the
    per-seed values; M and B over the pooled final populations."""
    paper = paper_table2()
    seeds = sorted({g.seed for g in groups})
    by = {(g.seed, g.start, g.task): g for g in groups}
    dirs = dict(zip(seeds, run_dirs, strict=True))
    lines = [
        "| start | row | source | " + " | ".join(PAPER_TASKS) + " |",
        "|---|---|---|" + "---:|" * len(PAPER_TASKS),
    ]

    def cell(value: float | None, digits: str) -> str:
        return "–" if value is None else format(value, digits)

    for start in STARTS:
        rows: dict[str, list[str]] = {
            "P evaluated": [],
            "P survivors": [],
            "M": [],
            "B": [],
            "runs with a solver": [],
        }
        for task in PAPER_TASKS:
            per_seed = [by[(s, start, task)] for s in seeds]
            evaluated = np.concatenate([g.evaluated for g in per_seed])
            survivors = np.concatenate([g.solved for g in per_seed])
            rows["P evaluated"].append(pooled_share(evaluated, [g.evaluated for g in per_seed]))
            rows["P survivors"].append(pooled_share(survivors, [g.solved for g in per_seed]))
            times = [t for s in seeds for t in final_times(dirs[s], f"target-{task}-{start}")]
            summary = summarise_task(times)
            rows["M"].append(f"{summary.M:.2f}")
            rows["B"].append(f"{summary.B:.2f}" if summary.solved else "–")
            rows["runs with a solver"].append(
                f"{sum(g.solving_runs for g in per_seed)}/{sum(g.runs for g in per_seed)}"
            )
        if start in paper:
            lines.append(
                f"| {start} | P | paper | "
                + " | ".join(cell(v, ".3g") for v in paper[start]["P"])
                + " |"
            )
        for name, values in rows.items():
            if name in ("M", "B") and start in paper:
                lines.append(
                    f"| {start} | {name} | paper | "
                    + " | ".join(cell(v, ".2f") for v in paper[start][name])
                    + " |"
                )
            lines.append(f"| {start} | {name} | ours | " + " | ".join(values) + " |")
    return "\n".join(lines)


def reproduction(out: Path, run_dirs: Sequence[Path]) -> None:
    commit = one_commit(run_dirs)
    groups: list[GroupRuns] = []
    sets: dict[int, dict[str, Any]] = {}
    ordered = sorted(run_dirs, key=lambda d: load_run_config(d / "config.yaml").seed)
    for run_dir in ordered:
        seed = load_run_config(run_dir / "config.yaml").seed
        groups += read_target_groups(run_dir, seed)
        with np.load(run_dir / "ancestors" / "EMO.npz") as data:
            size = int(data["X"].shape[0])
        sets[seed] = {"EMO_set_size": size, "fingerprints": ancestor_prints(run_dir)}
    table = SeedTable.of(groups, starts=STARTS, tasks=PAPER_TASKS)
    rng = np.random.default_rng(TEST_SEED)
    per_task = compare_all(
        [
            (task, a, b, table.of_start(a)[:, k], table.of_start(b)[:, k])
            for k, task in enumerate(table.tasks)
            for a, b in CLAIMED_PAIRS
        ],
        rng,
    )
    overall = compare_all(
        [
            ("T1–T6", a, b, table.mean_over_tasks(a), table.mean_over_tasks(b))
            for a, b in CLAIMED_PAIRS
        ],
        rng,
    )
    counts = count_comparisons(table, CLAIMED_PAIRS)
    folder = out / "reproduction"
    folder.mkdir(parents=True, exist_ok=True)
    n = len(table.seeds)
    seeds = f"{table.seeds[0]}–{table.seeds[-1]}"
    header = (
        f"Made by `scripts/publish_replicated.py` from {n} runs of the paper preset "
        f"(source seeds {seeds}), all at commit `{commit}`; protocol: "
        f"[../PROTOCOL.md](../PROTOCOL.md). Per-seed success rates: [success.csv](success.csv); "
        f"the numbers of every table: [tests.json](tests.json).\n"
    )
    sizes = ", ".join(f"{s}: {v['EMO_set_size']}" for s, v in sets.items())
    atomic_write_text(
        folder / "table2.md",
        f"# Table 2 over {n} ancestor-set pairs\n\n"
        + header
        + "\nP evaluated (the headline reading): % of the last generation's evaluated genomes "
        "solving, pooled over every run of every seed (in brackets: the lowest and highest "
        "seed's value). P survivors: the same for the final population after survival. M: "
        "median normalised time to the last light over the pooled final populations (failures "
        "count 1); B: the best; runs with a solver: over all seeds. The paper has no random "
        f"row. EMO ancestor sets (and target populations) per seed: {sizes}.\n\n"
        + table2_markdown(ordered, groups)
        + "\n",
    )
    tests = (
        f"# Tests over {n} ancestor-set pairs\n\n"
        + header
        + "\n## R2: over the six tasks (the paper's claims)\n\nPer seed, a start's success "
        "rate (share of its target runs with a solver at the end) averaged over T1–T6; exact "
        "paired Wilcoxon signed-rank test over the seeds; Holm over these 3 tests. With "
        f"{n} seeds the smallest possible two-sided p is {2 / 2**n:.3g}.\n\n"
        + comparisons_markdown(overall, "seed")
        + "\n\n## R1: per task\n\nThe same test per task; Holm over the table's "
        f"{len(per_task)} tests.\n\n"
        + comparisons_markdown(per_task, "seed")
        + "\n\n## R3: per seed\n\nWithin one seed (one EMO and one ESO set), runs with a "
        "solver over the six tasks, Fisher's exact test; Holm over the table's "
        f"{len(counts)} tests. The unit here is the target run within one set pair: it says "
        "whether a seed's sets differ, not whether the claim holds.\n\n"
        + count_comparisons_markdown(counts)
        + "\n"
    )
    atomic_write_text(folder / "tests.md", tests)
    atomic_write_text(folder / "success.csv", success_csv(table))
    record = {
        "commit": commit,
        "seeds": list(table.seeds),
        "ancestor_sets": {str(s): v for s, v in sets.items()},
        "R2_over_tasks": [comparison_record(c) for c in overall],
        "R1_per_task": [comparison_record(c) for c in per_task],
        "R3_per_seed": [
            {
                "label": c.label,
                "a": c.a,
                "b": c.b,
                "k_a": c.test.k_a,
                "n_a": c.test.n_a,
                "k_b": c.test.k_b,
                "n_b": c.test.n_b,
                "p": c.test.p_value,
                "p_holm": c.p_holm,
            }
            for c in counts
        ],
        "test_seed": TEST_SEED,
    }
    atomic_write_text(folder / "tests.json", json.dumps(record, indent=1) + "\n")
    for run_dir in ordered:
        copy_published(run_dir, folder / "runs" / run_dir.name)
    print(f"publish_replicated: wrote {folder} ({n} seeds, commit {commit[:10]})")


# ------------------------------------------------------------------------------------ study


def study_table(
    study_dirs: Sequence[Path], starts: Sequence[str] = STARTS
) -> tuple[SeedTable, dict[int, dict[str, str]], dict[int, Path]]:
    """A part's success rates, each seed's ancestor fingerprints and experiment directory."""
    groups: list[GroupRuns] = []
    prints, experiments = {}, {}
    for root in study_dirs:
        experiment = root / "experiment"
        seed = load_run_config(experiment / "config.yaml").seed
        groups += read_target_groups(experiment, seed)
        prints[seed] = ancestor_prints(experiment)
        experiments[seed] = experiment
    return SeedTable.of(groups, starts=starts), prints, experiments


def check_subsets(part: Path, whole: Path) -> None:
    """Every ancestor of `part`'s EMO and ESO sets is a genome of `whole`'s (bit for bit)."""
    for name in ("EMO", "ESO"):
        with (
            np.load(part / "ancestors" / f"{name}.npz") as a,
            np.load(whole / "ancestors" / f"{name}.npz") as b,
        ):
            rows = {row.tobytes() for row in np.array(b["X"])}
            if not all(row.tobytes() in rows for row in np.array(a["X"])):
                raise Refused(f"{part}: its {name} set is not a subset of {whole}'s")


def paired_parts(
    a: SeedTable,
    b: SeedTable,
    starts: Sequence[str],
    names: tuple[str, str],
    rng: np.random.Generator,
) -> list[Comparison]:
    """Per start, part a against part b over their common seeds (trail means), Holm over the
    starts (and, given both EMO and ESO, the change of EMO's lead over ESO)."""
    common = [s for s in a.seeds if s in b.seeds]
    ia, ib = [a.seeds.index(s) for s in common], [b.seeds.index(s) for s in common]
    rows: list[tuple[str, str, str, Any, Any]] = [
        (start, names[0], names[1], a.mean_over_tasks(start)[ia], b.mean_over_tasks(start)[ib])
        for start in starts
    ]
    if "EMO" in starts and "ESO" in starts:
        gap_a = a.mean_over_tasks("EMO")[ia] - a.mean_over_tasks("ESO")[ia]
        gap_b = b.mean_over_tasks("EMO")[ib] - b.mean_over_tasks("ESO")[ib]
        rows.append(("EMO − ESO", names[0], names[1], gap_a, gap_b))
    return compare_all(rows, rng)


def across_seeds(label: str, table: SeedTable, rng: np.random.Generator) -> list[Comparison]:
    return compare_all(
        [
            (label, a, b, table.mean_over_tasks(a), table.mean_over_tasks(b))
            for a, b in CLAIMED_PAIRS
        ],
        rng,
    )


def within_seeds(table: SeedTable, rng: np.random.Generator) -> list[Comparison]:
    return compare_all(
        [
            (f"seed {seed}", a, b, table.of_start(a)[i], table.of_start(b)[i])
            for i, seed in enumerate(table.seeds)
            for a, b in CLAIMED_PAIRS
        ],
        rng,
    )


PART_STARTS = {"s1": STARTS, "sh": STARTS, "s2": STARTS, "s3": ("EMO", "ESO")}
TITLES = {
    "s1": "S1: the 30 frozen trails",
    "sh": "SH: the 24 held-out trails",
    "s2": "S2: the 30 frozen trails, the target stage's tie rule `parents`",
    "s3": "S3: the 30 frozen trails, 33 ancestors in a population of S1's size",
}


def study(out: Path, parts: dict[str, Sequence[Path]]) -> None:
    dirs = [d for ds in parts.values() for d in ds]
    commit = one_commit(
        [p for d in dirs for p in (d, d / "experiment") if (p / "provenance.json").exists()]
    )
    rng = np.random.default_rng(TEST_SEED)
    tables: dict[str, SeedTable] = {}
    prints: dict[str, dict[int, dict[str, str]]] = {}
    experiments: dict[str, dict[int, Path]] = {}
    for name, ds in parts.items():
        tables[name], prints[name], experiments[name] = study_table(ds, PART_STARTS[name])
    for name, by_seed in prints.items():  # one seed, one pair of ancestor sets
        for seed, p in by_seed.items():
            if seed not in prints["s1"]:
                raise Refused(f"seed {seed}: {name} has no S1 study to be read against")
            if name == "s3":
                check_subsets(experiments[name][seed], experiments["s1"][seed])
            elif p != prints["s1"][seed]:
                raise Refused(f"seed {seed}: {name}'s ancestor sets are not s1's")
    folder = out / "study"
    folder.mkdir(parents=True, exist_ok=True)
    text = [
        "# The study over ancestor-set pairs\n",
        f"Made by `scripts/publish_replicated.py` at commit `{commit}`; protocol: "
        "[../PROTOCOL.md](../PROTOCOL.md). Success rate: share of a (seed, trail, start)'s "
        "target runs with a solver at the end. Per-seed values: [success.csv](success.csv); "
        "numbers: [tests.json](tests.json).\n",
    ]
    record: dict[str, Any] = {"commit": commit, "test_seed": TEST_SEED, "parts": {}}
    for name, table in tables.items():
        if name == "s3":
            continue  # read against S1 below
        n = len(table.seeds)
        over = across_seeds("trail mean", table, rng)
        within = within_seeds(table, rng)
        text += [
            f"## {TITLES[name]}\n",
            f"Seeds {', '.join(map(str, table.seeds))}; {len(table.tasks)} trails.\n",
            "**Over seeds** (the claim): per seed, a start's success rate averaged over the "
            f"trails; exact paired Wilcoxon over the {n} seeds (smallest possible two-sided p "
            f"{2 / 2**n:.3g}); Holm over 3.\n",
            comparisons_markdown(over, "seed") + "\n",
            "**Per seed, across trails** (each set pair's consistency over trails): paired "
            "Wilcoxon over the trails, exact up to 20 non-zero differences, else from 100,000 "
            f"drawn sign flips (marked); Holm over the table's {len(within)} tests.\n",
            comparisons_markdown(within, "trail") + "\n",
        ]
        record["parts"][name] = {
            "seeds": list(table.seeds),
            "trails": list(table.tasks),
            "over_seeds": [comparison_record(c) for c in over],
            "within_seeds": [comparison_record(c) for c in within],
            "ancestor_sets": {str(s): p for s, p in prints[name].items()},
        }
    if "s2" in tables:
        ties = paired_parts(tables["s2"], tables["s1"], STARTS, ("parents", "random"), rng)
        text += [
            "## The tie rule alone: S2 (`parents`) against S1 (`random`)\n",
            "Same seeds, same ancestor sets (fingerprints checked), same target population; "
            "only the target stage's tie rule differs. Per seed, the start's success rate "
            "averaged over the 30 trails under each rule; the last row tests whether the rule "
            "changes EMO's lead over ESO (its difference under `parents` against under "
            f"`random`). Exact paired Wilcoxon over the seeds; Holm over the {len(ties)} "
            "tests.\n",
            comparisons_markdown(ties, "seed") + "\n",
        ]
        record["ties"] = [comparison_record(c) for c in ties]
    if "s3" in tables:
        size = paired_parts(
            tables["s3"], tables["s1"], ("EMO", "ESO"), ("33 ancestors", "whole set"), rng
        )
        text += [
            "## The set size alone: S3 (33 ancestors) against S1 (the whole set)\n",
            "Same seeds, same source stage, same population; S3 seeds 33 of S1's ancestors "
            "(checked to be subsets of S1's sets) and fills the rest with random genomes. Per "
            "seed, the start's success rate averaged over the 30 trails; the last row tests "
            "whether the size changes EMO's lead over ESO. Exact paired Wilcoxon over the "
            f"seeds; Holm over the {len(size)} tests.\n",
            comparisons_markdown(size, "seed") + "\n",
        ]
        record["size"] = [comparison_record(c) for c in size]
    atomic_write_text(folder / "tests.md", "\n".join(text))
    atomic_write_text(folder / "tests.json", json.dumps(record, indent=1) + "\n")
    atomic_write_text(
        folder / "success.csv",
        "".join(f"# {name}\n" + success_csv(table) for name, table in tables.items()),
    )
    for root in dirs:
        to = folder / "runs" / root.name
        copy_published(root / "experiment", to / "experiment")
        for name in ("study.yaml", "provenance.json", "summary.json", "timing.json"):
            if (root / name).exists():
                copy_text(root / name, to / name, checkout_root(root))
    print(f"publish_replicated: wrote {folder} (commit {commit[:10]})")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="publish_replicated", description=__doc__.split("\n\n")[0]
    )
    sub = parser.add_subparsers(dest="what", required=True)
    rep = sub.add_parser("reproduction", help="the replicated reproduction (part R)")
    rep.add_argument("out", type=Path)
    rep.add_argument("runs", type=Path, nargs="+")
    stu = sub.add_parser("study", help="the replicated study (part S)")
    stu.add_argument("out", type=Path)
    for part in ("s1", "sh", "s2", "s3"):
        stu.add_argument(f"--{part}", type=Path, nargs="+", default=[])
    args = parser.parse_args(argv)
    try:
        if args.what == "reproduction":
            reproduction(args.out, args.runs)
        else:
            parts = {p: getattr(args, p) for p in ("s1", "sh", "s2", "s3") if getattr(args, p)}
            if "s1" not in parts:
                raise Refused("--s1 is needed (S2 and SH are read against it)")
            study(args.out, parts)
    except (Refused, FileNotFoundError, ValueError) as error:
        print(f"publish_replicated: error: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
