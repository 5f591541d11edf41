"""How other generation-0 relatedness scores would have chosen the ancestor set, on a finished
study: the library's score (shares reaching 4, 3, 2, 1 lights), the number of behaviourally
distinct genomes reaching 4, 3, 2, 1 lights (behaviour: lights reached, F2, steps survived), and
the mean number of lights reached. Prints, per score, on how many of the trails where one seeded
start turned out best the score's pick is that start, and how alike each set's genomes are
(mean pairwise Euclidean distance of the 55 genes). An exploratory check on the study's own
data: a score chosen by it would need another family to be tested on.

Usage: ./run python scripts/probe_alternatives.py STUDY_DIR
"""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from fb_evolution.library import AncestorLibrary, AncestorSet
from fb_sim.arena import TRAIL_LENGTH, Arena, load_arena
from fb_sim.engine import evaluate_genomes

LEVELS = tuple(range(TRAIL_LENGTH, 0, -1))


def scores(
    arena: Arena, sets: Sequence[AncestorSet], start_of: Mapping[str, str], task: str
) -> dict[str, dict[str, tuple]]:
    """start -> score name -> sortable key (larger = more related)."""
    out = {}
    for s in sets:
        r = evaluate_genomes(arena, task, s.X)
        behaviour = np.column_stack([r.lights_reached, np.round(r.f2, 9), r.steps_survived])
        shares = tuple(float(np.mean(r.lights_reached >= k)) for k in LEVELS)
        distinct = tuple(len(np.unique(behaviour[r.lights_reached >= k], axis=0)) for k in LEVELS)
        best = -float(r.target_time.min())
        out[start_of[s.name]] = {
            "library (shares)": (*shares, best),
            "distinct behaviours": (*distinct, best),
            "mean lights": (float(r.lights_reached.mean()), best),
        }
    return out


def main() -> int:
    root = Path(sys.argv[1])
    summary = json.loads((root / "summary.json").read_text())
    auto = summary["auto_choice"]
    arena = load_arena(root / "family.yaml")
    with AncestorLibrary(root / "library.sqlite", create=False) as library:
        sets = library.load_all()
    agree: dict[str, int] = {}
    decided = 0
    for trail, entry in auto["per_trail"].items():
        if entry["best_start"] is None:
            continue
        decided += 1
        by_start = scores(arena, sets, auto["starts"], trail)
        for name in next(iter(by_start.values())):
            pick = max(by_start, key=lambda start, n=name: by_start[start][n])
            agree[name] = agree.get(name, 0) + (pick == entry["best_start"])
    for name, count in agree.items():
        print(f"{name:>20}: picks the best seeded start on {count} of {decided} trails")
    for s in sets:  # how alike each set's genomes are
        gaps = np.sqrt(((s.X[:, np.newaxis] - s.X[np.newaxis]) ** 2).sum(axis=2))
        mean = gaps.sum() / (len(s.X) * (len(s.X) - 1))
        print(f"{auto['starts'][s.name]:>20}: mean pairwise genome distance {mean:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
