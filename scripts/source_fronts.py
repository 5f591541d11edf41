"""The source fronts of NSGA-II and MO-CMA-ES side by side, from one run directory.

Per EMO source group (source-EMO: NSGA-II; source-EMO-CMA: MO-CMA-ES, the same objectives, runs,
population and generations): each run's final population's hypervolume in (F1, F2) (both
maximised; the reference point (0, 0), the worst value of each), its non-dominated count and
its best F1 and F2; the ancestor set each gives (the non-dominated set of the union of its runs'
fronts); and a Mann-Whitney U test of the runs' hypervolumes.

Usage: ./run python scripts/source_fronts.py RUN_DIR OUT.md
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from fb_evolution.stats import hypervolume_2d, mann_whitney_u
from fb_evolution.survival import non_dominated_rank

GROUPS = (("source-EMO", "NSGA-II", "EMO"), ("source-EMO-CMA", "MO-CMA-ES", "EMO-CMA"))


def run_rows(F: np.ndarray) -> dict[str, np.ndarray]:
    """Per run of a (runs, population, 2) maximised F: hypervolume, non-dominated, best F1/F2."""
    hv, nd = [], []
    for f in F:
        hv.append(hypervolume_2d(-f, (0.0, 0.0)))
        nd.append(int((non_dominated_rank(-f) == 0).sum()))
    return {
        "hv": np.array(hv),
        "nd": np.array(nd),
        "f1": F[..., 0].max(axis=1),
        "f2": F[..., 1].max(axis=1),
    }


def main() -> int:
    run_dir, out = Path(sys.argv[1]), Path(sys.argv[2])
    rows, lines = (
        {},
        [
            f"# Source fronts: NSGA-II and MO-CMA-ES ({run_dir.name})",
            "",
            "Hypervolume of each run's final population in (F1, F2), both maximised, "
            "reference point (0, 0) (`scripts/source_fronts.py`).",
            "",
            "| group | algorithm | runs | hypervolume median (min–max) | "
            "non-dominated per run (median) | best F1 (median) | best F2 (median) | "
            "ancestors (union non-dominated / union) |",
            "|---|---|---:|---:|---:|---:|---:|---:|",
        ],
    )
    for group, algorithm, ancestry in GROUPS:
        path = run_dir / "populations" / f"{group}.npz"
        if not path.exists():
            continue
        with np.load(path) as data:
            F = np.array(data["F"])
        r = rows[group] = run_rows(F)
        with np.load(run_dir / "ancestors" / f"{ancestry}.npz") as data:
            union = int(data["union_fronts"]) if "union_fronts" in data else None
            nondominated = int(data["nondominated"]) if "nondominated" in data else None
        lines.append(
            f"| {group} | {algorithm} | {len(F)} | {np.median(r['hv']):.4f} "
            f"({r['hv'].min():.4f}–{r['hv'].max():.4f}) | {np.median(r['nd']):.0f} | "
            f"{np.median(r['f1']):.3f} | {np.median(r['f2']):.3f} | "
            f"{nondominated} / {union} |"
        )
    if len(rows) == 2:
        a, b = rows["source-EMO"]["hv"], rows["source-EMO-CMA"]["hv"]
        test = mann_whitney_u(b, a)
        lines += [
            "",
            f"MO-CMA-ES against NSGA-II, runs' hypervolumes: Mann-Whitney U = "
            f"{test.statistic:.1f}, p = {test.p_value:.3g}, effect (rank-biserial, > 0 "
            f"when MO-CMA-ES's are larger) {test.effect_size:+.2f}.",
            "",
        ]
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
