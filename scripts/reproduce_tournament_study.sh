#!/usr/bin/env bash
# Regenerate docs/results/superseded/old-math/tournament/: the source stage under both tournament rules, and the
# second study's family (frozen/study-seed1.yaml) at A's defaults (ties: random, ancestors:
# nondominated) with nsga2.tournament=dominance and the paper's three starts, compared with
# study A (docs/results/superseded/old-math/families/second-study, tournament rank).
# Usage: scripts/reproduce_tournament_study.sh   (about 45 min on a 2-core machine)
# SUPERSEDED: its results are kept under docs/results/superseded/old-math/tournament (made with the old math and one
# source seed each; docs/results/superseded/old-math/README.md says why). Run today, it writes
# there again and its numbers differ from the published ones. The current results:
# scripts/replicate_reproduction.sh and scripts/replicate_study.sh.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
FROZEN=docs/results/families/frozen
(cd "$FROZEN" && sha256sum --check --quiet SHA256SUMS)
D=docs/results/superseded/old-math/tournament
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
./run python scripts/compare_studies.py docs/results/superseded/old-math/families/second-study "$D/study-dominance" \
  "$D/study.md" --names rank dominance
