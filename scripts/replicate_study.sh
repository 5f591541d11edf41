#!/usr/bin/env bash
# The replicated study (docs/results/replicated/PROTOCOL.md, part S): six source seeds,
# 2015-2020, each on
#   S1  the 30 frozen trails (docs/results/families/frozen/study-seed1.yaml),
#   SH  the 24 held-out trails (heldout-seed2.yaml),
#   S2  the 30 frozen trails with the target stage's tie rule alone changed (target.ties=parents;
#       the source stage and the ancestor sets are S1's bit for bit),
#   S3  the 30 frozen trails with 33 ancestors (source.ancestors=33: subsets of S1's sets) in a
#       population of S1's size, the rest random genomes; EMO and ESO starts only,
# the paper's three starts (EMO, ESO, random), 2 target runs per trail, start and seed; then the
# analysis (scripts/publish_replicated.py). One study directory per (part, seed) under RUNS_DIR:
# finished ones are reused, stopped ones resumed. Parts run in the order S1, SH, S2, S3, seed by seed
# within each, so that a cut-off leaves whole parts.
# Usage: scripts/replicate_study.sh [RUNS_DIR]   (default runs/replicated)
# Run it from a checkout of one commit. About 4 minutes per (part, seed) on a 2-core machine.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
RUNS="${1:-runs/replicated}"
FROZEN=docs/results/families/frozen
SEEDS=(2015 2016 2017 2018 2019 2020)
(cd "$FROZEN" && sha256sum --check --quiet SHA256SUMS)
mkdir -p "$RUNS"
COST="$RUNS/study-cost.txt"
COMMON=(--set 'experiment.overrides.target.ancestries=[EMO, ESO, random]'
  --set experiment.overrides.target.runs=2
  --set 'experiment.overrides.source.algorithms=[nsga2]'
  --set 'extra_sources=[]' --set 'auto_rules=[]')
study() {  # study NAME SEED FAMILY [--set ...]: start it, or resume it
  local name=$1 seed=$2 family=$3; shift 3
  local dir="$RUNS/$name-seed$seed" start; start=$(date +%s)
  if [ -f "$dir/study.yaml" ]; then
    ./run study --resume "$dir" --scheduler local --quiet
  else
    ./run study --preset study --seed "$seed" --family "$family" --scheduler local --quiet \
      "${COMMON[@]}" "$@" --output "$dir"
  fi
  echo "$name-seed$seed $(( $(date +%s) - start )) s (this call; 0 if it was finished)" | tee -a "$COST"
}
for SEED in "${SEEDS[@]}"; do study s1 "$SEED" "$FROZEN/study-seed1.yaml"; done
for SEED in "${SEEDS[@]}"; do study sh "$SEED" "$FROZEN/heldout-seed2.yaml"; done
for SEED in "${SEEDS[@]}"; do
  study s2 "$SEED" "$FROZEN/study-seed1.yaml" --set experiment.overrides.target.ties=parents
done
for SEED in "${SEEDS[@]}"; do  # S1's target population of this seed: its EMO set's size
  N=$(./run python -c "import numpy as np, sys; print(np.load(sys.argv[1])['X'].shape[0])" \
    "$RUNS/s1-seed$SEED/experiment/ancestors/EMO.npz" | tail -n 1)
  study s3 "$SEED" "$FROZEN/study-seed1.yaml" --set experiment.overrides.source.ancestors=33 \
    --set "experiment.overrides.target.population=$N" \
    --set 'experiment.overrides.target.ancestries=[EMO, ESO]'
done
part() { local out=(); for SEED in "${SEEDS[@]}"; do out+=("$RUNS/$1-seed$SEED"); done; echo "${out[@]}"; }
# shellcheck disable=SC2046
./run python scripts/publish_replicated.py study docs/results/replicated \
  --s1 $(part s1) --sh $(part sh) --s2 $(part s2) --s3 $(part s3)
