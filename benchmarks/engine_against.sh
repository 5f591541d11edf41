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
# Its benchmarks/engine.py must print the same per-batch lines ("fast :  X ms"). Each round also
# times the protocol's target batches with each checkout's evaluate_genomes: per target task
# T1-T6 one batch of the target stage's size, 2,580 genomes (a third random, two thirds
# long-lived on the source task, like the ancestors), and in a checkout with the finish cut the
# same batch with cut="finish" ("protocol-cut", compared with REV's batch without it). Last lines:
# per batch, the median over the rounds of this checkout's time over REV's, then the totals:
#   against REV: this/REV wall time <ratio> (total of every batch and round)
#   against REV: this with the cut / REV wall time <ratio> (the protocol's target batches)
set -euo pipefail
[ $# -ge 1 ] || { sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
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
protocol() {  # WHO DIR PYTHONPATH-PREFIX: "WHO protocol[-cut] TASK MS" per target task
  local who="$1" dir="$2" prefix="$3"
  (cd "$dir" && PYTHONPATH="$prefix${PYTHONPATH:-}" python - "$who" 2>&1 <<'PY'
import inspect
import sys
import time

import numpy as np

from fb_controller.genome import random_genomes
from fb_sim.arena import load_arena
from fb_sim.engine import evaluate_genomes
from fb_sim.fast import warm_up

warm_up()
arena = load_arena()
rng = np.random.default_rng(2580)
kept = []
while sum(len(k) for k in kept) < 1720:  # long-lived on the source task, like the ancestors
    g = random_genomes(20000, rng)
    kept.append(g[evaluate_genomes(arena, "source", g).steps_survived == arena.max_steps])
batch = np.concatenate([random_genomes(860, rng), np.concatenate(kept)[:1720]])
cuts = [None] + (["finish"] if "cut" in inspect.signature(evaluate_genomes).parameters else [])
for task in [name for name, t in arena.tasks.items() if not t.is_source]:
    for cut in cuts:
        options = {"cut": cut} if cut else {}
        evaluate_genomes(arena, task, batch, **options)  # the cut's tables are built once
        best = float("inf")
        for _ in range(3):
            start = time.perf_counter()
            evaluate_genomes(arena, task, batch, **options)
            best = min(best, time.perf_counter() - start)
        print(sys.argv[1], "protocol-cut" if cut else "protocol", task, f"{best * 1e3:.2f}")
PY
  ) | awk '$2 ~ /^protocol/'
}
for round in $(seq 1 "$ROUNDS"); do
  echo "round $round of $ROUNDS (load average $(cut -d' ' -f1 /proc/loadavg))" >&2
  run this "$ROOT" "" "$@" | tee -a "$LOG"
  run REV "$OLD" "$OLDPATH" "$@" | tee -a "$LOG"
  protocol this "$ROOT" "" | tee -a "$LOG"
  protocol REV "$OLD" "$OLDPATH" | tee -a "$LOG"
done
python - "$LOG" "$REV" <<'EOF'
import statistics, sys
from collections import defaultdict
times = defaultdict(lambda: defaultdict(list))
for line in open(sys.argv[1]):
    who, kind, task, ms = line.split()
    times[f"{kind} {task}"][who].append(float(ms))
total = {"this": 0.0, "REV": 0.0}
with_cut = {"this": 0.0, "REV": 0.0}
for batch, t in times.items():
    kind, task = batch.split()
    if kind == "protocol-cut":  # this checkout with the cut against REV without it
        ratios = [a / b for a, b in zip(t["this"], times[f"protocol {task}"]["REV"])]
        with_cut["this"] += sum(t["this"][: len(ratios)])
        with_cut["REV"] += sum(times[f"protocol {task}"]["REV"][: len(ratios)])
    else:
        ratios = [a / b for a, b in zip(t["this"], t["REV"])]
        total["this"] += sum(t["this"])
        total["REV"] += sum(t["REV"])
    if not ratios:
        print(f"{batch:18s} (not timed in both)")
        continue
    print(f"{batch:18s} this/REV median {statistics.median(ratios):.3f} "
          f"(rounds: {' '.join(f'{r:.2f}' for r in ratios)})")
print(f"against {sys.argv[2]}: this/REV wall time {total['this'] / total['REV']:.3f} "
      "(total of every batch and round)")
if with_cut["REV"]:
    print(f"against {sys.argv[2]}: this with the cut / REV wall time "
          f"{with_cut['this'] / with_cut['REV']:.3f} (the protocol's target batches)")
EOF
