#!/usr/bin/env bash
# Regenerate the single-seed reproduction (docs/results/superseded/old-math/reproduction/) from scratch on the shipped family (fb-family-2, frozen: its SHA-256
# is docs/results/family.sha256, committed before any comparison ran on it):
#   1. the acceptance check (fb_sim) and the random-start runs of the bootstrap check;
#   2. the paper preset (ties: random, ancestors: nondominated, chosen before the runs) with
#      three evolution seeds, and each other combination of ties x ancestors with the first;
#   3. the published summary (scripts/publish_results.py).
# Usage: scripts/reproduce.sh [RUNS_DIR]   (default runs/; finished runs are reused, stopped
# ones resumed). About 45 minutes on a 2-core machine (its README: cost).
# The previous family's results: scripts/reproduce_fb_family_1.sh.
# SUPERSEDED: its results are kept under docs/results/superseded/old-math/reproduction (made with the old math and one
# source seed each; docs/results/superseded/old-math/README.md says why). Run today, it writes
# there again and its numbers differ from the published ones. The current results:
# scripts/replicate_reproduction.sh and scripts/replicate_study.sh.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
RUNS="${1:-runs}"
DOCS=docs/results/superseded/old-math/reproduction
FROZEN_SHA=docs/results/family.sha256
FAMILY=src/fb_sim/fb_sim/config/arena.yaml
SEEDS=(2015 2016 2017)
sha256sum --check --quiet "$FROZEN_SHA" || {
  echo "reproduce: $FAMILY is not the frozen family of $FROZEN_SHA" >&2; exit 1; }
mkdir -p "$DOCS" "$RUNS"

start=$(date +%s)
./run install/fb_sim/lib/fb_sim/acceptance --json "$DOCS/acceptance.json" \
  | tee "$DOCS/acceptance.txt"
./run python scripts/bootstrap_runs.py "$FAMILY" "$DOCS/bootstrap_runs.json" \
  "$RUNS/bootstrap-fb-family-2" --runs 10 | tee "$DOCS/bootstrap_runs.txt"
checked=$(date +%s)

evolve() {  # evolve LABEL SEED [--set ...]: one run directory per setting (a finished run's
  # resume only redoes its report)
  local dir="$RUNS/fb2-$1-seed$2" seed=$2; shift 2
  if [ -f "$dir/config.yaml" ]; then
    ./run evolve --resume "$dir"
  else
    ./run evolve --preset paper --seed "$seed" "$@" --output "$dir"
  fi
}
for SEED in "${SEEDS[@]}"; do evolve random-nondominated "$SEED"; done
SEED=${SEEDS[0]}
evolve random-k86 "$SEED" --set source.ancestors=86 --set target.population=86
evolve parents-nondominated "$SEED" --set nsga2.ties=parents
evolve parents-k86 "$SEED" --set nsga2.ties=parents --set source.ancestors=86 \
  --set target.population=86
done_at=$(date +%s)

./run python scripts/publish_results.py "$RUNS/fb2-random-nondominated-seed${SEEDS[0]}" "$DOCS" \
  --also "$RUNS/fb2-random-nondominated-seed${SEEDS[1]}" \
  "$RUNS/fb2-random-nondominated-seed${SEEDS[2]}" "$RUNS/fb2-random-k86-seed${SEEDS[0]}" \
  "$RUNS/fb2-parents-nondominated-seed${SEEDS[0]}" "$RUNS/fb2-parents-k86-seed${SEEDS[0]}"
{ echo "# the last line scripts/reproduce.sh printed (this machine):"
  echo "reproduce: checks $((checked - start)) s, runs $((done_at - checked)) s (reused runs count 0)"
} | tee "$DOCS/cost.txt"
