#!/usr/bin/env bash
# Re-runs a sample of the published replicated groups on this machine and reports whether each
# reproduced bit for bit (`./run verify` on a published run folder: its config.yaml, the
# ancestor sets it ships and the fingerprints its summary.json records; no populations needed).
# Usage: scripts/verify_published.sh [--quick]
#   default  the entries of SAMPLE below: rep-seed2015's source stage (--source: both source
#            groups, then both ancestor sets re-derived and compared with the shipped ones and
#            summary.json's) and two of its target groups, and one target group of another seed
#   --quick  the entries of QUICK: one target group
# An entry whose folder is not published yet is skipped with a message. Exit 0 when everything
# compared reproduced; 1 when a group or set differs, an entry fails, or nothing could be
# compared. PUBLISHED_ROOT (default docs/results/replicated) points at another copy of the tree.
#
# Measured here (2 cores, both kept busy by two other experiments, so an idle machine is faster:
# the CPU time is about its wall time) on published-style folders made, since the published ones
# did not exist yet, from the first two runs of scripts/replicate_reproduction.sh (commit
# d78f034; only the files a published folder holds were copied):
#   rep-seed2015 --source + 2 target groups   147-167 s wall, ~90 s CPU (the source stage of
#                                             2 x 10 runs x 56 x 300 generations, then 2 groups)
#   rep-seed2015 target-T4-ESO (--quick)      ~52 s wall, ~33 s CPU (10 runs x 96 x 500)
#   rep-seed2016 target-T2-EMO                ~38 s wall (10 runs x 66 x 500)
#   the default sample in all                 ~3 min 5 s wall, 2 min CPU
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# One entry a line: a folder under PUBLISHED_ROOT, then verify's arguments (groups, --source).
# PART/NAME is looked for as PART/NAME and as PART/runs/NAME (publish_replicated.py's layout);
# a study's folder may be named as the study (its experiment/ directory is verified), e.g.
#   "study/s1-seed2016 target-<trail>-EMO"
SAMPLE=(
  "reproduction/rep-seed2015 --source target-T4-ESO target-T1-random"
  "reproduction/rep-seed2016 target-T2-EMO"
)
QUICK=(
  "reproduction/rep-seed2015 target-T4-ESO"
)

ROOT="${PUBLISHED_ROOT:-docs/results/replicated}"
case "${1:-}" in
  "") entries=("${SAMPLE[@]}");;
  --quick) entries=("${QUICK[@]}");;
  -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0;;
  *) echo "verify_published: error: unknown argument '$1' (usage: $0 [--quick])" >&2; exit 2;;
esac
[ $# -le 1 ] || { echo "verify_published: error: too many arguments (usage: $0 [--quick])" >&2; exit 2; }

if ! sha256sum --check --quiet docs/results/family.sha256 2>/dev/null; then
  echo "verify_published: note: the arena is not the frozen family of docs/results/family.sha256;" \
    "the published groups will not reproduce with it" >&2
fi

log="$(mktemp)"
trap 'rm -f "$log"' EXIT
same=0 differ=0 rederived=0 as_recorded=0 unchecked=0 sets_differ=0 skipped=0 failed=0
for entry in "${entries[@]}"; do
  read -r folder args <<< "$entry"
  # the folder as named, or as scripts/publish_replicated.py writes it (<part>/runs/<name>);
  # a study's folder holds its experiment in experiment/
  dir=""
  for try in "$ROOT/$folder" "$ROOT/$(dirname "$folder")/runs/$(basename "$folder")"; do
    for run in "$try" "$try/experiment"; do
      if [ -z "$dir" ] && [ -f "$run/config.yaml" ]; then dir="$run"; fi
    done
  done
  if [ -z "$dir" ]; then
    echo "verify_published: $folder: skipped (not published yet: no $ROOT/$folder/config.yaml)"
    skipped=$((skipped + 1))
    continue
  fi
  echo "verify_published: $folder $args"
  start=$(date +%s)
  set +e
  # shellcheck disable=SC2086  # args: several words on purpose
  ./run verify "$dir" $args | tee "$log"
  rc=${PIPESTATUS[0]}
  set -e
  echo "verify_published: $folder $args: exit $rc, $(( $(date +%s) - start )) s"
  if [ "$rc" -ge 128 ]; then
    exit "$rc"  # stopped (Ctrl-C): verify has said so
  fi
  # verify prints one line per checked item: "NAME: reproduced bit for bit (...)",
  # "NAME: differs (...)", for an ancestor set not re-made "NAME: as summary.json records (...)"
  same=$((same + $(grep -cE '^[^ /]+: reproduced bit for bit' "$log" || true)))
  differ=$((differ + $(grep -cE '^[^ /]+: differs' "$log" || true)))
  rederived=$((rederived + $(grep -cE '^ancestors/[^ ]+: reproduced bit for bit' "$log" || true)))
  as_recorded=$((as_recorded + $(grep -cE '^ancestors/[^ ]+: as summary.json records' "$log" || true)))
  unchecked=$((unchecked + $(grep -cE '^ancestors/[^ ]+: not checked' "$log" || true)))
  sets_differ=$((sets_differ + $(grep -cE '^ancestors/[^ ]+: differs' "$log" || true)))
  if [ "$rc" -ne 0 ] && ! grep -qE '^[^ ]+: differs' "$log"; then
    failed=$((failed + 1))  # bad input (2) or a failure at run time: nothing compared
  fi
done

plural() { [ "$1" -eq 1 ] && echo "$1 $2" || echo "$1 $2s"; }
line="verify_published: $(plural "$same" group) reproduced bit for bit, $differ differ"
if [ $((rederived + as_recorded + unchecked + sets_differ)) -gt 0 ]; then
  line+="; ancestor sets: $rederived re-derived bit for bit, $as_recorded as summary.json"
  line+=" records, $sets_differ differ"
  [ "$unchecked" -eq 0 ] || line+=", $unchecked not checked (no fingerprint recorded)"
fi
[ "$skipped" -eq 0 ] || line+="; $(plural "$skipped" entry | sed 's/ys$/ies/') skipped (not published yet)"
[ "$failed" -eq 0 ] || line+="; $(plural "$failed" entry | sed 's/ys$/ies/') failed"
echo "$line"
if [ $((same + differ)) -eq 0 ]; then
  echo "verify_published: nothing could be compared" >&2
  exit 1
fi
[ $((differ + sets_differ + failed)) -eq 0 ]
