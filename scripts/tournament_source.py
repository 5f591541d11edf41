"""The source stage under both tournament rules (nsga2.tournament: rank, dominance), side by side.

Runs the paper preset's source stage (ESO and EMO groups: 10 runs x 56 x 300 each) in process
once per rule, on the same seed and arena, then compares the EMO groups: each run's final
population's hypervolume in (F1, F2) (`source_fronts.run_rows`: both maximised, reference point
(0, 0)), its non-dominated count, best F1 and F2, the EMO ancestor set (the non-dominated set
of the union of the runs' fronts) and a Mann-Whitney U test of the runs' hypervolumes. The ESO
groups have one objective, where the two rules are the same rule: their populations are checked
equal, bit for bit.

Usage: ./run python scripts/tournament_source.py OUT_DIR [--arena FILE] [--seed S]
Writes OUT_DIR/<rule>/ (run directories) and OUT_DIR/tournament_source.md; prints the table.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from source_fronts import run_rows

from fb_evolution.experiment import load_experiment
from fb_evolution.pipeline import LocalEvaluator, Pipeline, write_config
from fb_evolution.provenance import git_commit
from fb_evolution.stats import mann_whitney_u
from fb_evolution.survival import TOURNAMENT_RULES
from fb_sim.arena import load_arena


def run_source(out: Path, rule: str, arena_file: str | None, seed: int | None) -> float:
    """The source stage under `rule` in out/<rule>/ (resumed if there); returns its seconds."""
    assignments = [f"nsga2.tournament={rule}"]
    if arena_file is not None:
        assignments.append(f"arena_file={arena_file}")
    config = load_experiment("paper", assignments=assignments, seed=seed)
    run_dir = out / rule
    run_dir.mkdir(parents=True, exist_ok=True)
    write_config(config, run_dir, {"command": " ".join(sys.argv), "commit": git_commit()})
    started = time.perf_counter()
    Pipeline(config, run_dir, LocalEvaluator(load_arena(config.arena_file))).run_source()
    return time.perf_counter() - started


def populations(run_dir: Path, group: str) -> dict[str, np.ndarray]:
    with np.load(run_dir / "populations" / f"{group}.npz") as data:
        return {k: np.array(data[k]) for k in ("X", "F")}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--arena", help="an arena or family file (default: the shipped arena)")
    parser.add_argument("--seed", type=int, help="the master seed (default: the preset's)")
    args = parser.parse_args()
    seconds = {rule: run_source(args.out, rule, args.arena, args.seed) for rule in TOURNAMENT_RULES}
    rows = {}
    lines = [
        f"# The source stage under both tournament rules ({args.arena or 'the shipped arena'}, "
        f"seed {args.seed if args.seed is not None else 'of the paper preset'})",
        "",
        "EMO source group (NSGA-II, 10 runs x 56 x 300): hypervolume of each run's final "
        "population in (F1, F2), both maximised, reference point (0, 0) "
        "(`scripts/tournament_source.py`).",
        "",
        "| tournament | hypervolume median (min–max) | non-dominated per run (median) | "
        "best F1 (median) | best F2 (median) | EMO ancestors (union non-dominated / union) | "
        "source stage s |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for rule in TOURNAMENT_RULES:
        run_dir = args.out / rule
        r = rows[rule] = run_rows(populations(run_dir, "source-EMO")["F"])
        with np.load(run_dir / "ancestors" / "EMO.npz") as data:
            union, nondominated = int(data["union_fronts"]), int(data["nondominated"])
        lines.append(
            f"| {rule} | {np.median(r['hv']):.4f} ({r['hv'].min():.4f}–{r['hv'].max():.4f}) | "
            f"{np.median(r['nd']):.0f} | {np.median(r['f1']):.3f} | {np.median(r['f2']):.3f} | "
            f"{nondominated} / {union} | {seconds[rule]:.0f} |"
        )
    test = mann_whitney_u(rows["dominance"]["hv"], rows["rank"]["hv"])
    eso = [populations(args.out / rule, "source-ESO") for rule in TOURNAMENT_RULES]
    same_eso = all(np.array_equal(eso[0][k], eso[1][k]) for k in ("X", "F"))
    lines += [
        "",
        f"dominance against rank, runs' hypervolumes: Mann-Whitney U = {test.statistic:.1f}, "
        f"p = {test.p_value:.3g}, effect (rank-biserial, > 0 when dominance's are larger) "
        f"{test.effect_size:+.2f}.",
        "",
        f"ESO source populations (one objective) equal under both rules, bit for bit: "
        f"{'yes' if same_eso else 'NO'}.",
        "",
    ]
    text = "\n".join(lines)
    (args.out / "tournament_source.md").write_text(text)
    print(text)
    return 0 if same_eso else 1


if __name__ == "__main__":
    sys.exit(main())
