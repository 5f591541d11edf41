"""Projected wall time of the paper's full protocol on this machine.

Runs `evolve --preset paper` for real (simulator node, services, checkpoints) on a stated
fraction of the protocol: the whole source stage (2 x 10 runs of 56 x 300) and the target stage
of ONE task (3 ancestries x 10 runs of 86 x 500); the projection counts the measured target
task six times (the six tasks differ in how long their evolved rovers survive, so the figure is
an estimate; `--tasks T1 T2 ...` measures more of them). Recording and the report are excluded
(a few seconds).

Usage: ./run python benchmarks/protocol.py [--tasks T1] [--workers 1]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=["T1"])
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--seed", type=int, default=2015)
    args = parser.parse_args()
    run_dir = Path(tempfile.mkdtemp(prefix="fb-protocol-")) / "run"
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "fb_evolution.nodes.evolve", "--preset", "paper",
                    "--seed", str(args.seed), "--output", str(run_dir), "--no-record",
                    "--quiet", "--workers", str(args.workers),
                    "--set", f"target.tasks=[{', '.join(args.tasks)}]"], check=True)
    total = time.perf_counter() - started
    groups = {p.stem: json.loads(p.read_text()) for p in (run_dir / "results").glob("*.json")}
    source = sum(g["seconds"] for name, g in groups.items() if name.startswith("source-"))
    per_task = {t: sum(g["seconds"] for g in groups.values() if g["task"] == t)
                for t in args.tasks}
    for name in sorted(groups):
        print(f"{name:20s} {groups[name]['seconds']:7.1f} s")
    overhead = total - source - sum(per_task.values())
    mean_task = sum(per_task.values()) / len(per_task)
    projected = source + 6 * mean_task + overhead
    print(f"measured: {total:.1f} s wall ({source:.1f} s source stage, "
          f"{sum(per_task.values()):.1f} s for {len(per_task)} target task(s), "
          f"{overhead:.1f} s start-up and report)")
    print(f"protocol: {projected:.0f} s projected for the full paper preset "
          f"({projected / 60:.1f} min)")


if __name__ == "__main__":
    main()
