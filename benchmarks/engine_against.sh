#!/usr/bin/env bash
# The engine of this checkout against the engine of an earlier commit, on the same machine at the
# same time: benchmarks/engine.py of each, run in turn, ROUNDS times (the runs alternate, so that
# the machine's other load falls on both alike). For a change that must not slow the engine.
#
#   ./run bash benchmarks/engine_against.sh REV [ROUNDS] [engine.py options...]
#   e.g. ./run bash benchmarks/engine_against.sh 5ca8954^ 4
#
# REV is checked out as a detached worktree under ${TMPDIR:-/tmp} (kept for the next call: numba
# compiles its kernels once); its packages are imported from its src/ ahead of this workspace's.
# Its benchmarks/engine.py must print the same per-batch lines ("fast :  X ms"). Last lines: per
# batch, the median over the rounds of this checkout's time over REV's, then the total's ratio:
#   against REV: this/REV wall time <ratio> (total of every batch and round)
set -euo pipefail
[ $# -ge 1 ] || { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
REV="$1"; ROUNDS="${2:-4}"; shift $(( $# >= 2 ? 2 : 1 ))
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SHA="$(git -C "$ROOT" rev-parse --verify --quiet "$REV^{commit}")" ||
  { echo "engine_against: error: no commit $REV" >&2; exit 2; }
OLD="${TMPDIR:-/tmp}/fb-engine-$SHA"
[ -d "$OLD" ] || git -C "$ROOT" worktree add --detach "$OLD" "$SHA" >/dev/null 2>&1 ||
  { echo "engine_against: error: cannot check out $REV into $OLD" >&2; exit 1; }
OLDPATH="$(ls -d "$OLD"/src/fb_* | tr '\n' ':')"
LOG="$(mktemp)"
trap 'rm -f "$LOG"' EXIT

run() {  # WHO DIR PYTHONPATH-PREFIX [engine.py options...]: "WHO BATCH TASK MS" per batch
  local who="$1" dir="$2" prefix="$3"
  shift 3
  (cd "$dir" && PYTHONPATH="$prefix${PYTHONPATH:-}" python benchmarks/engine.py "$@" 2>&1) |
    awk -v who="$who" '/^(random|survivors) /{batch=$1" "$2} /fast :/{print who, batch, $3}'
}
for round in $(seq 1 "$ROUNDS"); do
  echo "round $round of $ROUNDS (load average $(cut -d' ' -f1 /proc/loadavg))" >&2
  run this "$ROOT" "" "$@" | tee -a "$LOG"
  run REV "$OLD" "$OLDPATH" "$@" | tee -a "$LOG"
done
python - "$LOG" "$REV" <<'EOF'
import statistics, sys
from collections import defaultdict
times = defaultdict(lambda: defaultdict(list))
for line in open(sys.argv[1]):
    who, kind, task, ms = line.split()
    times[f"{kind} {task}"][who].append(float(ms))
total = {"this": 0.0, "REV": 0.0}
for batch, t in times.items():
    ratios = [a / b for a, b in zip(t["this"], t["REV"])]
    total["this"] += sum(t["this"])
    total["REV"] += sum(t["REV"])
    print(f"{batch:18s} this/REV median {statistics.median(ratios):.3f} "
          f"(rounds: {' '.join(f'{r:.2f}' for r in ratios)})")
print(f"against {sys.argv[2]}: this/REV wall time {total['this'] / total['REV']:.3f} "
      "(total of every batch and round)")
EOF
