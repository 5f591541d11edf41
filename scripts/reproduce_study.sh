#!/usr/bin/env bash
# Regenerate docs/results/superseded/old-math/families/first-study/ from scratch: the study preset (N = 30 generated trails,
# generator seed 1, evolution seed 2015, the paper's numbers), then the published summary.
# Usage: scripts/reproduce_study.sh [STUDY_DIR]   (default runs/study-n30; resumed if it exists)
# About an hour on a 2-core machine.
# SUPERSEDED: its results are kept under docs/results/superseded/old-math/families/first-study (made with the old math and one
# source seed each; docs/results/superseded/old-math/README.md says why). Run today, it writes
# there again and its numbers differ from the published ones. The current results:
# scripts/replicate_reproduction.sh and scripts/replicate_study.sh.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
STUDY="${1:-runs/study-n30}"
if [ -f "$STUDY/study.yaml" ]; then
  ./run study --resume "$STUDY"
else
  # made before nsga2.ties, the paper's ancestor rule and MO-CMA-ES existed: index ties
  # (parents), 86 ancestors by rank then crowding, NSGA-II alone, pinned here so it reproduces
  # and on the first shipped maze (fb-family-1; the family file then names that base file, so
  # its bytes differ from the published family.yaml, its trails do not)
  ./run study --preset study --set arena_file=src/fb_sim/fb_sim/config/fb-family-1.yaml \
    --set experiment.overrides.nsga2.ties=parents \
    --set experiment.overrides.source.ancestors=86 \
    --set experiment.overrides.target.population=86 \
    --set 'experiment.overrides.source.algorithms=[nsga2]' --output "$STUDY"
fi
./run python scripts/publish_study.py "$STUDY" docs/results/superseded/old-math/families/first-study
