#!/usr/bin/env bash
# Regenerate docs/results/ from scratch: the acceptance check of the frozen task family, the
# paper preset with the stated seed, the report, and the published summary.
# Usage: scripts/reproduce.sh [RUN_DIR]   (default runs/paper-seed2015; resumed if it exists)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
RUN="${1:-runs/paper-seed2015}"
SEED=2015
mkdir -p docs/results
./run install/fb_sim/lib/fb_sim/acceptance --json docs/results/acceptance.json \
  | tee docs/results/acceptance.txt
if [ -f "$RUN/config.yaml" ]; then
  ./run evolve --resume "$RUN"
else
  ./run evolve --preset paper --seed "$SEED" --output "$RUN"
fi
./run python scripts/publish_results.py "$RUN" docs/results
