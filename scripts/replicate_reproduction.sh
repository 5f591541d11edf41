#!/usr/bin/env bash
# The replicated reproduction (docs/results/replicated/PROTOCOL.md, part R): the paper preset's
# defaults on the frozen fb-family-2 with ten source seeds, 2015-2024, each its own EMO and ESO
# ancestor sets and 6 tasks x 3 starts x 10 target runs; then the analysis
# (scripts/publish_replicated.py). One run directory per seed, RUNS_DIR/rep-seed<SEED>: a
# finished run is reused, a stopped one resumed (Ctrl-C loses at most a few seconds of work).
# Usage: scripts/replicate_reproduction.sh [RUNS_DIR]   (default runs/replicated)
# Run it from a checkout of one commit: every published number is then made by that code.
# About 5 minutes per seed on a 2-core machine (--scheduler local: two Dask workers).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
RUNS="${1:-runs/replicated}"
DOCS=docs/results
SEEDS=(2015 2016 2017 2018 2019 2020 2021 2022 2023 2024)
sha256sum --check --quiet "$DOCS/family.sha256" || {
  echo "replicate_reproduction: the arena is not the frozen family of $DOCS/family.sha256" >&2
  exit 1; }
mkdir -p "$RUNS"
COST="$RUNS/reproduction-cost.txt"
for SEED in "${SEEDS[@]}"; do
  dir="$RUNS/rep-seed$SEED"
  record=()
  [ "$SEED" = "${SEEDS[0]}" ] || record=(--no-record)  # best paths of the first seed only
  start=$(date +%s)
  if [ -f "$dir/config.yaml" ]; then
    ./run evolve --resume "$dir" --scheduler local --quiet "${record[@]}"
  else
    ./run evolve --preset paper --seed "$SEED" --scheduler local --quiet "${record[@]}" \
      --output "$dir"
  fi
  echo "rep-seed$SEED $(( $(date +%s) - start )) s (this call; 0 if it was finished)" | tee -a "$COST"
done
dirs=()
for SEED in "${SEEDS[@]}"; do dirs+=("$RUNS/rep-seed$SEED"); done
./run python scripts/publish_replicated.py reproduction "$DOCS/replicated" "${dirs[@]}"
