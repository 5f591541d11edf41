#!/usr/bin/env bash
# Regenerate the second study (docs/results/families/: second-study-*/, ties.md) from the frozen
# families (docs/results/families/frozen/, whose protocol this follows):
#   A  study2-random   the new defaults on study-seed1.yaml (every start, MO-CMA-ES, the rules)
#   B  study2-parents  the same family under survival's old tie rule, the paper's three starts
#   H  study2-heldout  the held-out family (heldout-seed2.yaml), seeded starts and the rules,
#                      its source stages taken from A (scripts/share_source_stage.py)
# then publishes each and compares A with B. Each study resumes if its directory exists.
# Usage: scripts/reproduce_second_study.sh   (about 2 h on a 2-core machine; --scheduler local)
# SUPERSEDED: its results are kept under docs/results/superseded/old-math/families (made with the old math and one
# source seed each; docs/results/superseded/old-math/README.md says why). Run today, it writes
# there again and its numbers differ from the published ones. The current results:
# scripts/replicate_reproduction.sh and scripts/replicate_study.sh.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
FROZEN=docs/results/families/frozen
(cd "$FROZEN" && sha256sum --check --quiet SHA256SUMS)
run() {  # run STUDY_DIR ARGS...: start it, or resume it
  local dir="$1"; shift
  if [ -f "$dir/study.yaml" ]; then
    ./run study --resume "$dir" --scheduler local
  else
    ./run study --preset study --scheduler local --output "$dir" "$@"
  fi
}
run runs/study2-random --family "$FROZEN/study-seed1.yaml"
run runs/study2-parents --family "$FROZEN/study-seed1.yaml" \
  --set experiment.overrides.nsga2.ties=parents \
  --set 'experiment.overrides.source.algorithms=[nsga2]' --set 'extra_sources=[]' \
  --set 'auto_rules=[]'
if [ ! -f runs/study2-heldout/study.yaml ]; then
  # create it, stop it at once, give it A's source stages, then let it run
  timeout -s INT 20 ./run study --preset study --scheduler local --output runs/study2-heldout \
    --family "$FROZEN/heldout-seed2.yaml" \
    --set 'experiment.overrides.target.ancestries=[EMO, ESO]' || true
  ./run python scripts/share_source_stage.py runs/study2-random runs/study2-heldout
fi
run runs/study2-heldout
D=docs/results/superseded/old-math/families
./run python scripts/publish_study.py runs/study2-random "$D/second-study" \
  --reproduce scripts/reproduce_second_study.sh
./run python scripts/publish_study.py runs/study2-parents "$D/second-study-parents" \
  --reproduce scripts/reproduce_second_study.sh
./run python scripts/publish_study.py runs/study2-heldout "$D/second-study-heldout" \
  --reproduce scripts/reproduce_second_study.sh
./run python scripts/compare_studies.py "$D/second-study" "$D/second-study-parents" "$D/ties.md" \
  --names random parents
