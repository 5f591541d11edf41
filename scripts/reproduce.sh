#!/usr/bin/env bash
# Regenerate docs/results/ from scratch: the acceptance check of the frozen task family, the
# paper preset with the stated seed, the report, and the published summary.
# Usage: scripts/reproduce.sh [RUN_DIR]   (default runs/paper-seed2015; resumed if it exists)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
RUN="${1:-runs/paper-seed2015}"
SEED=2015
# docs/results was made before nsga2.ties and the paper's ancestor rule existed: index ties
# (parents) and 86 ancestors by rank then crowding (padded), pinned here so it reproduces.
PINNED=(--set nsga2.ties=parents --set source.ancestors=86 --set target.population=86)
mkdir -p docs/results
./run install/fb_sim/lib/fb_sim/acceptance --json docs/results/acceptance.json \
  | tee docs/results/acceptance.txt
if [ -f "$RUN/config.yaml" ]; then
  ./run evolve --resume "$RUN"
else
  ./run evolve --preset paper --seed "$SEED" "${PINNED[@]}" --output "$RUN"
fi
./run python scripts/publish_results.py "$RUN" docs/results
