#!/usr/bin/env bash
# Regenerate docs/results/superseded/old-math/fb-family-1-parents/: the first published reproduction, on the first
# shipped family (fb-family-1), made before nsga2.ties and the paper's ancestor rule existed:
# survival's ties by index (ties: parents) and 86 EMO ancestors by rank, then crowding (padded
# with dominated genomes). Those choices are pinned here so it reproduces number for number.
# Usage: scripts/reproduce_fb_family_1.sh [RUN_DIR]   (default runs/paper-seed2015)
# SUPERSEDED: its results are kept under docs/results/superseded/old-math/fb-family-1-parents (made with the old math and one
# source seed each; docs/results/superseded/old-math/README.md says why). Run today, it writes
# there again and its numbers differ from the published ones. The current results:
# scripts/replicate_reproduction.sh and scripts/replicate_study.sh.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
RUN="${1:-runs/paper-seed2015}"
DOCS=docs/results/superseded/old-math/fb-family-1-parents
FAMILY=src/fb_sim/fb_sim/config/fb-family-1.yaml
mkdir -p "$DOCS"
./run install/fb_sim/lib/fb_sim/acceptance --arena "$FAMILY" --json "$DOCS/acceptance.json" \
  | tee "$DOCS/acceptance.txt" || true  # fb-family-1 fails today's stricter checks: recorded
if [ -f "$RUN/config.yaml" ]; then
  ./run evolve --resume "$RUN"
else
  ./run evolve --preset paper --seed 2015 --set arena_file="$FAMILY" --set nsga2.ties=parents \
    --set source.ancestors=86 --set target.population=86 --output "$RUN"
fi
./run python scripts/publish_results.py "$RUN" "$DOCS" --command scripts/reproduce_fb_family_1.sh \
  --title "Reproduction of the paper's experiment (Table 2) — fb-family-1, ties: parents, 86 padded ancestors"
