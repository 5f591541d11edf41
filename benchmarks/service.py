"""Service overhead: one generation of 86 genomes (and a lockstep batch of 10 runs, 860)
evaluated through the simulator node's evaluate_batch service versus the same engine called
in-process, in the same run. Genomes are "evolved-like" (random genomes that survive long), so
the episode work is realistic.

Usage: ./run python benchmarks/service.py [--repeats 20]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import rclpy

from fb_common.isolation import isolated_ros_domain
from fb_controller.genome import random_genomes
from fb_evolution.nodes.workers import ServiceEvaluator
from fb_evolution.processes import ChildProcess, python_module
from fb_sim.arena import load_arena
from fb_sim.engine import evaluate_genomes as evaluate


def best_of(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--task", default="T1")
    args = parser.parse_args()
    arena = load_arena()
    pool = random_genomes(20000, np.random.default_rng(2))
    survived = evaluate(arena, args.task, pool).steps_survived
    long_lived = pool[np.argsort(-survived, kind="stable")]
    with isolated_ros_domain():
        sim = ChildProcess(
            python_module("fb_sim.nodes.sim"),
            Path(tempfile.mkdtemp(prefix="fb-service-bench-")) / "sim.log",
        )
        rclpy.init()
        node = rclpy.create_node("service_benchmark")
        try:
            evaluator = ServiceEvaluator(node, ["/"], timeout=60.0)
            evaluator.wait_for_workers(30.0)
            for n in (86, 860):
                genomes = long_lived[:n]
                evaluate(arena, args.task, genomes)
                evaluator.evaluate(args.task, genomes)  # warm-up both
                local = best_of(lambda g=genomes: evaluate(arena, args.task, g), args.repeats)
                remote = best_of(lambda g=genomes: evaluator.evaluate(args.task, g), args.repeats)
                steps = int(evaluate(arena, args.task, genomes).steps_survived.sum())
                print(
                    f"{n:4d} genomes ({steps / n:.0f} steps each on average): in-process "
                    f"{local * 1e3:7.2f} ms, through the service {remote * 1e3:7.2f} ms, "
                    f"overhead {100 * (remote / local - 1):+.1f}%"
                )
        finally:
            node.destroy_node()
            rclpy.shutdown()
            sim.stop()


if __name__ == "__main__":
    main()
