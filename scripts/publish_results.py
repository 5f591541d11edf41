"""Copy a finished run's small results into docs/results/ and write docs/results/README.md.

The README is generated from the run's files (tables, rank tests, the ancestors' reach at
generation 0, figures, provenance) around the hand-written discussion in
docs/results/discussion.md, so every number in it comes from the run.

Usage: ./run python scripts/publish_results.py RUN_DIR [DOCS_DIR]
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

SMALL_FILES = ("config.yaml", "provenance.json", "table2.csv", "table2.md", "comparison.md",
               "rank_tests.md", "summary.json")


def ancestor_table(shares: dict) -> str:
    lines = ["| ancestors | task | >= 1 light | >= 2 | >= 3 | 4 (solved) |",
             "|---|---|---:|---:|---:|---:|"]
    for ancestry, per_task in shares.items():
        for task, values in per_task.items():
            lines.append(f"| {ancestry} | {task} | "
                         + " | ".join(f"{100 * v:.1f}%" for v in values) + " |")
    return "\n".join(lines)


def runs_table(run_dir: Path) -> str:
    lines = ["| group | runs with a solver | per-run P (%) | first solver (generation, per run) "
             "| wall time |", "|---|---:|---|---|---:|"]
    for path in sorted((run_dir / "results").glob("target-*.json")):
        r = json.loads(path.read_text())
        p = [round(100 * x) for x in r["solved_fraction_per_run"]]
        first = ["–" if g is None else str(g) for g in r["first_solver_generation_per_run"]]
        lines.append(f"| {r['group']} | {sum(x > 0 for x in p)}/{r['runs']} | "
                     f"{' '.join(map(str, p))} | {' '.join(first)} | {r['seconds']:.0f} s |")
    return "\n".join(lines)


def main() -> int:
    run_dir = Path(sys.argv[1])
    docs = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("docs/results")
    docs.mkdir(parents=True, exist_ok=True)
    for name in SMALL_FILES:
        shutil.copy2(run_dir / name, docs / name)
    # The published files speak of the repository, not of the machine they were made on.
    root = str(Path(__file__).resolve().parents[1])
    for path in [docs / n for n in SMALL_FILES] + [docs / "acceptance.txt",
                                                   docs / "acceptance.json"]:
        if path.exists():
            path.write_text(path.read_text().replace(root, "."))
    (docs / "figures").mkdir(exist_ok=True)
    for png in (run_dir / "figures").glob("*.png"):
        shutil.copy2(png, docs / "figures" / png.name)
    summary = json.loads((run_dir / "summary.json").read_text())
    provenance = json.loads((run_dir / "provenance.json").read_text())
    discussion = (docs / "discussion.md").read_text() if (docs / "discussion.md").exists() \
        else "(discussion to be written)\n"
    acceptance = (docs / "acceptance.txt").read_text() if (docs / "acceptance.txt").exists() \
        else "(run the acceptance command)\n"
    arena_name = Path(provenance["arena_file"]).name
    text = f"""# Reproduction of the paper's experiment (Table 2)

Produced by `scripts/reproduce.sh` (one command, from scratch), i.e.
`./run evolve --preset paper --seed {provenance['seed']}` then `scripts/publish_results.py`.
Commit `{provenance.get('commit', 'unknown')}`; arena/family file `{arena_name}`
with SHA-256 `{provenance['arena_sha256']}` (frozen before this run; the acceptance output
below is for the same file). The full preset: source stage 2 × 10 runs of 56 × 300 generations,
86 ancestors per ancestry, target stage 6 tasks × 3 starts × 10 runs of 86 × 500 generations.
Bags, populations and checkpoints stay in the run directory (not committed).

## Acceptance of the task family (before the comparison)
```
{acceptance.rstrip()}
```

## Table 2: ours beside the paper's
P: % of the final population solving the task (pooled over the 10 runs); M: median normalised
time to the last light (failures count 1); B: best normalised time. The paper has no random row
(it only says random starts fail).

{(run_dir / 'comparison.md').read_text().split(chr(10), 2)[2].strip()}

## Spread over the 10 runs
{runs_table(run_dir)}

Full table with the spread rows: [table2.md](table2.md) ([csv](table2.csv)).

## Rank tests (Mann-Whitney U, two-sided, per-run P and per-run B; B = 1 for a run without solver)
{(run_dir / 'rank_tests.md').read_text().split(chr(10), 2)[2].strip()}

## The ancestors at generation 0: share reaching 1-4 lights of each trail
{ancestor_table(summary.get('ancestor_light_shares', {}))}

## Figures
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
