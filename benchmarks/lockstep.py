"""Steps per second of the lockstep loop through DDS: simulator and controller nodes in their own
processes, this process driving episodes (load_genome, reset_episode, step_simulation) and
capturing every topic as evolve's recorder does. Compared in the same run with two in-process
baselines for the same single rovers: the batched evaluation (evaluate_genomes of one genome)
and the stepping episode the simulator node runs (BatchEpisode of one: observe, the network,
advance, one call each per step). Also the CPU time each process took per step (user + system,
Linux): on a loaded machine it varies less than the rate.

Usage: ./run python benchmarks/lockstep.py [--episodes 5]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import rclpy

from fb_common.drive import network_output_to_wheel_speed
from fb_common.isolation import isolated_ros_domain
from fb_controller.genome import random_genomes
from fb_controller.network import Network
from fb_evolution.nodes.lockstep import LockstepDriver
from fb_evolution.processes import ChildProcess, python_module
from fb_sim.arena import load_arena
from fb_sim.engine import BatchEpisode, evaluate_genomes, surviving_genomes


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of a process so far (0.0 where /proc is not there)."""
    try:
        fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--task", default="source")
    args = parser.parse_args()
    arena = load_arena()
    # Long-lived genomes: random ones that survive the whole episode.
    candidates = random_genomes(2000, np.random.default_rng(1))
    genomes = surviving_genomes(arena, args.task, candidates)[: args.episodes]
    print(f"{len(genomes)} genomes surviving all {arena.max_steps} steps of {args.task}")

    started = time.perf_counter()
    for genome in genomes:
        evaluate_genomes(arena, args.task, genome[np.newaxis])
    engine_rate = len(genomes) * arena.max_steps / (time.perf_counter() - started)
    BatchEpisode(arena, args.task, 1).observe()  # compiled (or loaded) before timing
    started = time.perf_counter()
    stepped = 0
    for genome in genomes:
        network = Network(genome)
        episode = BatchEpisode(arena, args.task, 1)
        while not episode.all_done:
            outputs = network(episode.observe().inputs[0])
            episode.advance(network_output_to_wheel_speed(outputs)[np.newaxis, :])
            stepped += 1
    stepping_rate = stepped / (time.perf_counter() - started)

    import tempfile
    from pathlib import Path

    logs = Path(tempfile.mkdtemp(prefix="fb-lockstep-bench-"))
    with isolated_ros_domain():
        sim = ChildProcess(python_module("fb_sim.nodes.sim"), logs / "sim.log")
        controller = ChildProcess(
            python_module("fb_controller.nodes.controller"), logs / "controller.log"
        )
        rclpy.init()
        node = rclpy.create_node("lockstep_benchmark")
        try:
            driver = LockstepDriver(node)
            driver.drive(genomes[0], args.task)  # discovery and warm-up
            pids = {"simulator": sim.pid, "controller": controller.pid, "driver": os.getpid()}
            cpu_before = {name: cpu_seconds(pid) for name, pid in pids.items()}
            steps = 0
            started = time.perf_counter()
            for genome in genomes:
                steps += driver.drive(genome, args.task).steps
            elapsed = time.perf_counter() - started
            cpu = {
                name: (cpu_seconds(pid) - cpu_before[name]) / steps for name, pid in pids.items()
            }
        finally:
            node.destroy_node()
            rclpy.shutdown()
            controller.stop()
            sim.stop()
    rate = steps / elapsed
    print(f"in-process batched engine, one rover: {engine_rate:9.0f} steps/s")
    print(f"in-process stepping episode, one rover: {stepping_rate:7.0f} steps/s")
    print(f"episode of {arena.max_steps} steps through DDS:  {elapsed / len(genomes):.3f} s")
    print(
        "CPU per step: "
        + ", ".join(f"{name} {1e3 * seconds:.2f} ms" for name, seconds in cpu.items())
    )
    print(
        f"lockstep: {rate:.0f} steps/s through DDS ({rate / stepping_rate:.2f}x the in-process "
        f"stepping episode, {rate / engine_rate:.4f}x the batched engine)"
    )


if __name__ == "__main__":
    main()
