"""Scaling of `study --preset study-quick` on a local Dask cluster of 1 and of 2 workers.

Starts a real cluster on this machine for each size (`dask scheduler` and K `dask worker`
processes, one thread each, every server on 127.0.0.1: fb_evolution.distributed.LocalDaskCluster)
and times the study on it, the family generated once beforehand and given with --family to both
runs (so both time the same evolution). From the task stream of the 2-worker run it also prints
the measured per-task times, the scheduler's round-trip per task (measured with empty tasks) and
a projection for 10 and 100 workers: a list-scheduling simulation of the measured tasks (each
group's tasks one after another, an `auto` group's choice task first, a run's target groups
after its source groups and the rules' runs after every source group, each task costing its
measured compute time plus the measured round trip) plus the serial part of the study measured
here (start, the library, analysis). Figures printed, never asserted.

Usage: ./run python benchmarks/scaling.py [--workers 1 2] [--project 10 100]
Last line: `scaling: speedup S with 2 workers (efficiency E)`.
"""

from __future__ import annotations

import argparse
import heapq
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from fb_evolution.distributed import LocalDaskCluster, close_client, connect


def study(*args: str) -> float:
    started = time.perf_counter()
    subprocess.run(
        [
            sys.executable,
            "-m",
            "fb_evolution.nodes.study",
            "--preset",
            "study-quick",
            "--quiet",
            *args,
        ],
        check=True,
    )
    return time.perf_counter() - started


def task_stream(address: str, since: float | None = None) -> list[dict]:
    """The scheduler's record of every group task (its first call installs the recorder)."""
    client = connect(address)
    try:
        return [t for t in client.get_task_stream(start=since) if str(t["key"]).count("|") == 3]
    finally:
        close_client(client)


def busy_span(tasks: list[dict]) -> float:
    """Seconds from the first group task's start to the last one's end (the evolution)."""
    spans = [s for t in tasks for s in t["startstops"] if s["action"] == "compute"]
    return max(s["stop"] for s in spans) - min(s["start"] for s in spans)


def round_trip(address: str, n: int = 200) -> float:
    """Seconds per empty task, submitted one after another (scheduler + transport)."""
    client = connect(address)
    try:
        client.submit(int, 0, pure=False).result()
        started = time.perf_counter()
        for i in range(n):
            client.submit(int, i, pure=False).result()
        return (time.perf_counter() - started) / n
    finally:
        close_client(client)


def chains(tasks: list[dict]) -> dict[str, list[float]]:
    """group chain ("<group>|<run dir>") -> compute seconds of its tasks, in order."""
    out: dict[str, list[tuple[float, float]]] = defaultdict(list)
    for t in tasks:
        key = str(t["key"])
        name = "|".join(key.split("|")[:2])
        compute = [s for s in t["startstops"] if s["action"] == "compute"]
        for s in compute:
            out[name].append((s["start"], s["stop"] - s["start"]))
    return {k: [d for _, d in sorted(v)] for k, v in out.items()}


def simulate(chain_times: dict[str, list[float]], workers: int, overhead: float) -> float:
    """Makespan of the chains on `workers` workers: a chain's tasks in order (an `auto` group's
    choice task first), each task its compute time + overhead; the target chains of a run ready
    when its source chains are done, those of the rules' runs (auto-<rule>) when every other
    run's are (the study adds them then); the next ready task goes to the first free worker
    (Dask's own order is close to this)."""
    runs: dict[str, dict[str, list[str]]] = defaultdict(lambda: {"source": [], "target": []})
    for name in chain_times:
        run = name.split("|")[1]
        runs[run]["source" if name.startswith("source-") else "target"].append(name)
    rules = {run for run in runs if run.startswith("auto-")}
    free = [0.0] * workers
    heapq.heapify(free)
    ready: list[tuple[float, str, int]] = []  # (ready time, chain, next task index)
    source_left = {run: len(groups["source"]) for run, groups in runs.items()}
    source_done = dict.fromkeys(runs, 0.0)
    sources_left = sum(source_left[run] for run in runs if run not in rules)
    sources_done = 0.0
    for run, groups in runs.items():
        if run not in rules or sources_left == 0:
            for name in groups["source"] or groups["target"]:
                heapq.heappush(ready, (0.0, name, 0))
    end = 0.0
    while ready:
        at, name, index = heapq.heappop(ready)
        worker = heapq.heappop(free)
        start = max(at, worker)
        stop = start + chain_times[name][index] + overhead
        heapq.heappush(free, stop)
        end = max(end, stop)
        if index + 1 < len(chain_times[name]):
            heapq.heappush(ready, (stop, name, index + 1))
        elif name.startswith("source-"):
            run = name.split("|")[1]
            source_left[run] -= 1
            source_done[run] = max(source_done[run], stop)
            if source_left[run] == 0:
                for target in runs[run]["target"]:
                    heapq.heappush(ready, (source_done[run], target, 0))
            sources_left -= 1
            sources_done = max(sources_done, stop)
            if sources_left == 0:
                for rule in rules:
                    for target in runs[rule]["target"]:
                        heapq.heappush(ready, (sources_done, target, 0))
    return end


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs=2, default=[1, 2])
    parser.add_argument("--project", type=int, nargs="+", default=[10, 100])
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp(prefix="fb-scaling-"))
    # the family once (generation is not part of the comparison)
    with LocalDaskCluster(workers=1) as cluster:
        study(
            "--output",
            str(root / "family"),
            "--scheduler",
            cluster.address,
            "--set",
            "experiment.overrides.target.generations=1",
            "--set",
            "experiment.overrides.source.generations=1",
            "--set",
            "auto_rules=[]",
        )
    family = root / "family" / "family.yaml"
    seconds: dict[int, float] = {}
    evolution: dict[int, float] = {}
    stream: list[dict] = []
    work: dict[int, float] = {}
    overhead = 0.0
    for k in args.workers:
        with LocalDaskCluster(workers=k) as cluster:
            task_stream(cluster.address)
            since = time.time()
            seconds[k] = study(
                "--family",
                str(family),
                "--output",
                str(root / f"w{k}"),
                "--scheduler",
                cluster.address,
            )
            tasks = task_stream(cluster.address, since)
            evolution[k] = busy_span(tasks)
            work[k] = sum(d for v in chains(tasks).values() for d in v)
            if k == args.workers[1]:
                stream = tasks
                overhead = round_trip(cluster.address)
        print(
            f"{k} worker(s): {seconds[k]:.1f} s wall, of which {evolution[k]:.1f} s from the "
            f"first group task's start to the last one's end",
            flush=True,
        )
    times = chains(stream)
    every = [d for v in times.values() for d in v]
    k1, k2 = args.workers
    busy = sum(every)
    serial = seconds[k2] - simulate(times, k2, overhead)
    print(
        f"tasks: {len(every)} in {len(times)} group chains; compute per task median "
        f"{sorted(every)[len(every) // 2]:.2f} s, max {max(every):.2f} s; total "
        f"{busy:.1f} worker-s; scheduler round trip {overhead * 1e3:.1f} ms per task; "
        f"serial part (client: start, library, analysis) {serial:.1f} s"
    )
    for k in args.project:
        projected = serial + simulate(times, k, overhead)
        print(
            f"projected with {k} workers: {projected:.1f} s "
            f"(speedup {seconds[k1] / projected:.2f} over {k1} worker(s))"
        )
    print(
        f"work: {work[k1]:.1f} worker-s with {k1} worker(s), {work[k2]:.1f} with {k2} (the same "
        f"tasks: x{work[k2] / work[k1]:.2f}, what running side by side costs each task here)"
    )
    inner = evolution[k1] / evolution[k2]
    print(
        f"evolution on the cluster: speedup {inner:.2f} with {k2} workers (efficiency "
        f"{inner / (k2 / k1):.2f})"
    )
    speedup = seconds[k1] / seconds[k2]
    print(
        f"scaling: speedup {speedup:.2f} with {k2} workers (efficiency {speedup / (k2 / k1):.2f})"
    )


if __name__ == "__main__":
    main()
