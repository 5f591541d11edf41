"""The bootstrap check's random-start runs (fb_evolution.bootstrap_check) on a task family.

Usage: ./run python scripts/bootstrap_runs.py ARENA_FILE OUT_JSON [RUN_DIR] [--runs N]
Evolves N (default 3) random-start runs per trail with the paper's target numbers (86 x 500)
under both tie rules; prints one line per trail and rule and writes OUT_JSON; exit status 1 if
any run found a solver. RUN_DIR (default runs/bootstrap-<arena name>) keeps the runs: a second
call resumes them.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

from fb_common.files import atomic_write_text
from fb_evolution.bootstrap_check import random_start_runs
from fb_sim.arena import load_arena


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("arena_file")
    parser.add_argument("out_json", type=Path)
    parser.add_argument("run_dir", type=Path, nargs="?")
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    arena = load_arena(args.arena_file)
    run_dir = args.run_dir or Path("runs") / f"bootstrap-{arena.name}"
    started = time.perf_counter()
    outcomes = random_start_runs(run_dir, args.arena_file, runs=args.runs)
    seconds = time.perf_counter() - started
    for outcome in outcomes:
        print(outcome.line())
    passed = all(o.passed for o in outcomes)
    print(
        f"{'PASS' if passed else 'FAIL'}: {sum(o.passed for o in outcomes)} of "
        f"{len(outcomes)} (trail, tie rule) pairs without a solver ({seconds:.0f} s)"
    )
    atomic_write_text(
        args.out_json,
        json.dumps(
            {
                "arena": arena.name,
                "arena_sha256": arena.sha256,
                "runs": args.runs,
                "population": 86,
                "generations": 500,
                "seconds": seconds,
                "passed": passed,
                "outcomes": [{**dataclasses.asdict(o), "passed": o.passed} for o in outcomes],
            },
            indent=1,
        ),
    )
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
