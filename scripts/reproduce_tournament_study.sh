#!/usr/bin/env bash
# Regenerate docs/results/tournament/: the source stage under both tournament rules, and the
# second study's family (frozen/study-seed1.yaml) at A's defaults (ties: random, ancestors:
# nondominated) with nsga2.tournament=dominance and the paper's three starts, compared with
# study A (docs/results/families/second-study, tournament rank).
# Usage: scripts/reproduce_tournament_study.sh   (about 45 min on a 2-core machine)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
FROZEN=docs/results/families/frozen
(cd "$FROZEN" && sha256sum --check --quiet SHA256SUMS)
D=docs/results/tournament
./run python scripts/tournament_source.py runs/tournament-shipped
cp runs/tournament-shipped/tournament_source.md "$D/source_stage.md"
if [ -f runs/study2-dominance/study.yaml ]; then
  ./run study --resume runs/study2-dominance --scheduler local
else
  ./run study --preset study --scheduler local --output runs/study2-dominance \
    --family "$FROZEN/study-seed1.yaml" --set experiment.overrides.nsga2.tournament=dominance \
    --set 'experiment.overrides.source.algorithms=[nsga2]' --set 'extra_sources=[]' \
    --set 'auto_rules=[]'
fi
./run python scripts/publish_study.py runs/study2-dominance "$D/study-dominance" \
  --reproduce scripts/reproduce_tournament_study.sh
./run python scripts/compare_studies.py docs/results/families/second-study "$D/study-dominance" \
  "$D/study.md" --names rank dominance
