"""Copy finished runs' small results into docs/results/ and write docs/results/README.md.

The README is generated from the runs' files around the hand-written discussion in
DOCS_DIR/discussion.md, so every number in it comes from a file in DOCS_DIR:

* the main run (its Table 2 beside the paper's, spread, rank tests, ancestors at generation 0,
  figures): RUN_DIR's small files, copied into DOCS_DIR;
* with --also: further runs of the same family (other seeds, other tie rules and ancestor
  rules), each copied into DOCS_DIR/runs/<label>/, and a sensitivity table (runs with a solver
  per task and start, for every run), the default's tests pooled over its seeds and the
  ancestor-set sizes of every run;
* DOCS_DIR/acceptance.txt and DOCS_DIR/bootstrap_runs.txt (written by scripts/reproduce.sh)
  when present.

Usage: ./run python scripts/publish_results.py RUN_DIR [DOCS_DIR] [--also RUN_DIR ...]
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

from fb_evolution.stats import mann_whitney_u, wilcoxon_signed_rank

SMALL_FILES = (
    "config.yaml",
    "provenance.json",
    "table2.csv",
    "table2.md",
    "comparison.md",
    "rank_tests.md",
    "summary.json",
)
ROOT = str(Path(__file__).resolve().parents[1])
STARTS = ("EMO", "ESO", "random")


def copy_small_files(run_dir: Path, into: Path) -> None:
    """The run's small files, with this checkout's paths made relative."""
    into.mkdir(parents=True, exist_ok=True)
    for name in SMALL_FILES:
        if (run_dir / name).exists():
            text = (run_dir / name).read_text().replace(ROOT, ".")
            (into / name).write_text(text)
    results = into / "results"
    results.mkdir(exist_ok=True)
    for path in sorted((run_dir / "results").glob("target-*.json")):
        (results / path.name).write_text(path.read_text().replace(ROOT, "."))


def run_label(run_dir: Path) -> tuple[str, dict]:
    """<ties>-<ancestor rule>-seed<seed> and the run's config."""
    config = yaml.safe_load((run_dir / "config.yaml").read_text())
    ties = config["nsga2"].get("ties", "parents")
    rule = config["source"]["ancestors"]
    rule = "nondominated" if rule == "nondominated" else f"k{rule}"
    return f"{ties}-{rule}-seed{config['seed']}", config


def target_results(run_dir: Path) -> dict[tuple[str, str], dict]:
    """(task, start) -> the group's results JSON."""
    out = {}
    for path in sorted((run_dir / "results").glob("target-*.json")):
        r = json.loads(path.read_text())
        out[(r["task"], r["ancestry"])] = r
    return out


def ancestor_table(shares: dict) -> str:
    lines = [
        "| ancestors | task | >= 1 light | >= 2 | >= 3 | 4 (solved) |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for ancestry, per_task in shares.items():
        for task, values in per_task.items():
            lines.append(
                f"| {ancestry} | {task} | " + " | ".join(f"{100 * v:.1f}%" for v in values) + " |"
            )
    return "\n".join(lines)


def runs_table(run_dir: Path) -> str:
    lines = [
        "| group | runs with a solver | per-run P (%) | first solver (generation, per run) "
        "| wall time |",
        "|---|---:|---|---|---:|",
    ]
    for path in sorted((run_dir / "results").glob("target-*.json")):
        r = json.loads(path.read_text())
        p = [round(100 * x) for x in r["solved_fraction_per_run"]]
        first = ["–" if g is None else str(g) for g in r["first_solver_generation_per_run"]]
        lines.append(
            f"| {r['group']} | {sum(x > 0 for x in p)}/{r['runs']} | "
            f"{' '.join(map(str, p))} | {' '.join(first)} | {r['seconds']:.0f} s |"
        )
    return "\n".join(lines)


def sensitivity_table(runs: list[tuple[str, Path]], tasks: list[str]) -> str:
    """Runs with a solver per task and start, one row per (run, start)."""
    lines = [
        "| ties | ancestors | seed | start | " + " | ".join(tasks) + " | all |",
        "|---|---|---|---|" + "---:|" * (len(tasks) + 1),
    ]
    for label, run_dir in runs:
        ties, rule, seed = label.split("-")
        results = target_results(run_dir)
        for start in STARTS:
            cells, total, n = [], 0, 0
            for task in tasks:
                r = results.get((task, start))
                if r is None:
                    cells.append("–")
                    continue
                solving = sum(x > 0 for x in r["solved_fraction_per_run"])
                total, n = total + solving, n + r["runs"]
                cells.append(f"{solving}/{r['runs']}")
            lines.append(
                f"| {ties} | {rule} | {seed.removeprefix('seed')} | {start} | "
                + " | ".join(cells)
                + f" | {total}/{n} |"
            )
    return "\n".join(lines)


def set_sizes_table(runs: list[tuple[str, Path]]) -> str:
    lines = [
        "| run | union of the EMO run fronts | its non-dominated set | EMO ancestors | "
        "of which dominated | ESO ancestors | target population |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for label, run_dir in runs:
        s = json.loads((run_dir / "summary.json").read_text()).get("ancestor_sets", {})
        lines.append(
            f"| {label} | {s.get('union_fronts', '–')} | {s.get('nondominated', '–')} | "
            f"{s.get('EMO', '–')} | {s.get('EMO_dominated', '–')} | {s.get('ESO', '–')} "
            f"| {s.get('target_population', '–')} |"
        )
    return "\n".join(lines)


def pooled_tests(runs: list[tuple[str, Path]], tasks: list[str]) -> tuple[str, dict]:
    """Over the seeds of one setting: per task, runs with a solver of all seeds' runs and the
    Mann-Whitney U of per-run P; across (task, seed) cells, the paired Wilcoxon of the share
    of runs with a solver."""
    per_run: dict[tuple[str, str], list[float]] = defaultdict(list)
    cells: dict[str, list[float]] = defaultdict(list)
    for _, run_dir in runs:
        results = target_results(run_dir)
        for task in tasks:
            for start in STARTS:
                r = results[(task, start)]
                per_run[(task, start)] += [100 * x for x in r["solved_fraction_per_run"]]
                cells[start].append(float(np.mean([x > 0 for x in r["solved_fraction_per_run"]])))
    data: dict = {"per_task": [], "paired": []}
    lines = [
        "| task | EMO runs with a solver | ESO | random | EMO vs ESO: U, p, effect | "
        "EMO vs random | ESO vs random |",
        "|---|---:|---:|---:|---|---|---|",
    ]
    for task in tasks:
        counts = {
            s: (sum(p > 0 for p in per_run[(task, s)]), len(per_run[(task, s)])) for s in STARTS
        }
        tests = {}
        for a, b in (("EMO", "ESO"), ("EMO", "random"), ("ESO", "random")):
            tests[f"{a}-{b}"] = mann_whitney_u(per_run[(task, a)], per_run[(task, b)])
        data["per_task"].append(
            {
                "task": task,
                "runs_with_a_solver": counts,
                "mann_whitney_P": {k: t.__dict__ for k, t in tests.items()},
            }
        )
        lines.append(
            f"| {task} | "
            + " | ".join(f"{c}/{n}" for c, n in counts.values())
            + " | "
            + " | ".join(
                f"{t.statistic:.1f}, {t.p_value:.3g}, {t.effect_size:+.2f}" for t in tests.values()
            )
            + " |"
        )
    lines += [
        "",
        "| paired over (task, seed) cells: share of runs with a solver | cells | "
        "mean a | mean b | wins a / b / ties | Wilcoxon W, p, effect |",
        "|---|---:|---:|---:|---|---|",
    ]
    for a, b in (("EMO", "ESO"), ("EMO", "random"), ("ESO", "random")):
        x, y = np.array(cells[a]), np.array(cells[b])
        t = wilcoxon_signed_rank(x, y)
        wins = (int((x > y).sum()), int((x < y).sum()), int((x == y).sum()))
        data["paired"].append({"a": a, "b": b, "cells": len(x), "wins": wins, **t.__dict__})
        lines.append(
            f"| {a} vs {b} | {len(x)} | {x.mean():.2f} | {y.mean():.2f} | "
            f"{wins[0]} / {wins[1]} / {wins[2]} | {t.statistic:.1f}, {t.p_value:.3g}, "
            f"{t.effect_size:+.2f} |"
        )
    return "\n".join(lines), data


def ancestor_objectives(runs: list[tuple[str, Path]]) -> dict:
    """Per run, the source objectives (F1, F2, the paper's sign) of its ancestor sets: size,
    F2 quartiles, and how many EMO ancestors reach almost no light (F2 < 0.5)."""
    out = {}
    for label, run_dir in runs:
        entry = {}
        for ancestry in ("EMO", "ESO"):
            path = run_dir / "ancestors" / f"{ancestry}.npz"
            if not path.exists():
                continue
            with np.load(path) as data:
                F = np.array(data["F"])
            f2 = F[:, -1]
            entry[ancestry] = {
                "size": len(F),
                "F2_quartiles": np.quantile(f2, [0, 0.25, 0.5, 0.75, 1]).tolist(),
                "F2_below_0.5": int((f2 < 0.5).sum()),
            }
        out[label] = entry
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("docs", type=Path, nargs="?", default=Path("docs/results"))
    parser.add_argument(
        "--command",
        default="scripts/reproduce.sh",
        help="the script that produced the runs (named in the README)",
    )
    parser.add_argument("--title", default="Reproduction of the paper's experiment (Table 2)")
    parser.add_argument(
        "--also",
        type=Path,
        nargs="*",
        default=[],
        help="further runs of the same family (seeds, tie and ancestor rules)",
    )
    args = parser.parse_args()
    run_dir, docs = args.run_dir, args.docs
    docs.mkdir(parents=True, exist_ok=True)
    copy_small_files(run_dir, docs)
    for path in (docs / "acceptance.txt", docs / "acceptance.json"):
        if path.exists():
            path.write_text(path.read_text().replace(ROOT, "."))
    (docs / "figures").mkdir(exist_ok=True)
    for png in (run_dir / "figures").glob("*.png"):
        shutil.copy2(png, docs / "figures" / png.name)
    summary = json.loads((run_dir / "summary.json").read_text())
    provenance = json.loads((run_dir / "provenance.json").read_text())
    main_label, main_config = run_label(run_dir)
    tasks = list(main_config["target"]["tasks"])
    runs = [(main_label, run_dir)] + [(run_label(r)[0], r) for r in args.also]
    for label, other in runs[1:]:
        copy_small_files(other, docs / "runs" / label)
    (docs / "ancestor_objectives.json").write_text(
        json.dumps(ancestor_objectives(runs), indent=1) + "\n"
    )

    def read(name: str, default: str) -> str:
        path = docs / name
        return path.read_text().replace(ROOT, ".") if path.exists() else default

    discussion = read("discussion.md", "(discussion to be written)\n")
    acceptance = read("acceptance.txt", "(run the acceptance command)\n")
    bootstrap = read("bootstrap_runs.txt", "")
    arena_name = Path(provenance["arena_file"]).name
    sets = summary.get("ancestor_sets", {})
    sections = []
    if len(runs) > 1:
        ties, rule = main_label.split("-")[:2]
        default_runs = [(lab, r) for lab, r in runs if lab.startswith(f"{ties}-{rule}-")]
        pooled, pooled_data = pooled_tests(default_runs, tasks)
        (docs / "pooled_tests.json").write_text(json.dumps(pooled_data, indent=1))
        sections.append(f"""## Sensitivity: runs with a solver (of 10) per task and start, every run
Rows from each run's `results/target-*.json` ([runs/](runs/) holds every run's small files;
the first run is this page's main run, its files at the top of docs/results).

{sensitivity_table(runs, tasks)}

## The default ({ties} ties, {rule} ancestors) pooled over its {len(default_runs)} seeds
Per task: runs with a solver of all {10 * len(default_runs)} runs, and Mann-Whitney U of per-run
P (% of the final population solving; effect = rank-biserial, > 0: the first start larger).
Then, paired over the {len(tasks) * len(default_runs)} (task, seed) cells, the share of runs with
a solver (Wilcoxon signed-rank; ties dropped). Data: [pooled_tests.json](pooled_tests.json).

{pooled}

## The ancestor sets of every run
From each run's `summary.json` (`ancestor_sets`): under `nondominated` the EMO set is the whole
non-dominated set of the union of the runs' final fronts (none dominated) and the ESO set and the
target population take its size; under `k86` it is padded to 86 by rank, then crowding.

{set_sizes_table(runs)}
""")
    label = read("label.md", "").rstrip()
    text = f"""# {args.title}
{chr(10) + label + chr(10) if label else ""}
Produced by `{args.command}` (one command, from scratch). Main run: `{main_label}`
(`./run evolve --preset paper --seed {provenance["seed"]}`), commit
`{provenance.get("commit", "unknown")}`; arena/family file `{arena_name}` with SHA-256
`{provenance["arena_sha256"]}` (frozen before any comparison ran on it; the acceptance output
below is for the same file). Tie rule `{main_config["nsga2"].get("ties", "parents")}`, ancestor
rule `{main_config["source"]["ancestors"]}`: {sets.get("EMO", "?")} EMO and
{sets.get("ESO", "?")} ESO ancestors, target population {sets.get("target_population", "?")}
([summary.json](summary.json)). Source stage 2 × 10 runs of 56 × 300 generations; target stage
6 tasks × 3 starts × 10 runs × 500 generations. Bags, populations and checkpoints stay in the run
directories (not committed).

## Acceptance of the task family (before the comparison)
```
{acceptance.rstrip()}
```
{
        f'''
Random-start target runs, the second half of the bootstrap check
([bootstrap_runs.json](bootstrap_runs.json)):
```
{bootstrap.rstrip()}
```
'''
        if bootstrap
        else ""
    }
## Table 2: ours beside the paper's (main run)
P: % of the final population solving the task (pooled over the 10 runs); M: median normalised
time to the last light (failures count 1); B: best normalised time. The paper has no random row
(it only says random starts fail).

{(run_dir / "comparison.md").read_text().split(chr(10), 2)[2].strip()}

## Spread over the 10 runs (main run)
{runs_table(run_dir)}

Full table with the spread rows: [table2.md](table2.md) ([csv](table2.csv)).

## Rank tests of the main run (Mann-Whitney U, two-sided, per-run P and B; B = 1 without solver)
{(run_dir / "rank_tests.md").read_text().split(chr(10), 2)[2].strip()}

{chr(10).join(sections)}
## The ancestors at generation 0 (main run): share reaching 1-4 lights of each trail
{ancestor_table(summary.get("ancestor_light_shares", {}))}

## Figures (main run)
- Best path per task and ancestry: ![best paths](figures/best_paths.png)
- Convergence (best target time, share of solvers per generation):
  ![convergence](figures/convergence.png)
- Source stage, final populations and EMO ancestors (F1 × F2):
  ![source fronts](figures/source_fronts.png)

## Discussion
{discussion.rstrip()}
"""
    (docs / "README.md").write_text(text)
    print(f"wrote {docs / 'README.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
