"""Acceptance checks of a task family (DESIGN.md), run before any long experiment.

(1) the bootstrap problem: random genomes essentially never reach 3 lights of a target trail;
(2) feasibility: a hand-written controller (wall following with light seeking) finishes each
    trail within the episode.
`python -m fb_sim.acceptance [--genomes 10000] [--seed 1] [--arena FILE]` prints both.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fb_controller.genome import random_genomes
from fb_sim.arena import TRAIL_LENGTH, Arena, load_arena
from fb_sim.engine import EpisodeResults, Policy, evaluate_genomes, run_episodes


@dataclass(frozen=True)
class ReachFractions:
    """Of `genomes` random genomes on a task: fraction reaching at least k lights, k = 1..4."""

    task: str
    genomes: int
    at_least: tuple[float, ...]
    seconds: float

    def line(self) -> str:
        cells = "  ".join(f">={k}: {f:.4%}" for k, f in enumerate(self.at_least, start=1))
        return f"{self.task:>6}  {cells}  ({self.genomes} genomes, {self.seconds:.1f} s)"


def random_reach_fractions(
    arena: Arena, task: str, genomes: int, rng: np.random.Generator
) -> ReachFractions:
    """Evaluate `genomes` uniform random genomes on `task` and count lights reached."""
    start = time.perf_counter()
    results = evaluate_genomes(arena, task, random_genomes(genomes, rng))
    at_least = tuple(
        float((results.lights_reached >= k).mean()) for k in range(1, TRAIL_LENGTH + 1)
    )
    return ReachFractions(task, genomes, at_least, time.perf_counter() - start)


SECTOR_ANGLES = np.array(
    [k * 2 * math.pi / 8 if k <= 4 else k * 2 * math.pi / 8 - 2 * math.pi for k in range(8)]
)
MIRROR = np.array([0, 7, 6, 5, 4, 3, 2, 1])


def wall_follower(hand: str = "right", corridor_reading: float = 0.3) -> Policy:
    """A reactive controller: seek the sensed light (keeping off walls), else follow the wall on
    `hand` ("right" or "left") at the IR reading of a centred rover in a 16 cm corridor.

    Inputs (N, 16) -> outputs (N, 2) in (-0.5, 0.5), like a network; no memory, like a network.
    """
    if hand not in ("right", "left"):
        raise ValueError(f"hand must be 'right' or 'left', got {hand!r}")

    def policy(inputs: np.ndarray) -> np.ndarray:
        ir, light = inputs[:, :8], inputs[:, 8:]
        if hand == "left":  # mirror left and right; turns are mirrored back at the end
            ir, light = ir[:, MIRROR], light[:, MIRROR]
        n = inputs.shape[0]
        front = np.maximum(ir[:, 0], 0.8 * np.maximum(ir[:, 1], ir[:, 7]))
        right_wall = np.maximum(ir[:, 6], ir[:, 7])
        turn = np.where(right_wall > 0, 0.9 * (right_wall - corridor_reading), 0.0)  # + = left
        speed = np.full(n, 0.5)
        lost = (ir[:, 5] == 0) & (ir[:, 6] == 0) & (ir[:, 7] == 0)
        turn = np.where(lost, -0.22, turn)
        speed = np.where(lost, 0.35, speed)
        blocked = front > 0.2
        turn = np.where(blocked, 0.45, turn)
        speed = np.where(blocked, 0.0, speed)
        seen = light.max(axis=1) > 0
        angle = SECTOR_ANGLES[light.argmax(axis=1)]
        seek = 0.55 * angle / (math.pi / 4) + 0.5 * (ir[:, 7] + ir[:, 6] - ir[:, 1] - ir[:, 2])
        seek_speed = np.where(np.abs(angle) < 0.1, 0.5, np.where(np.abs(angle) < 1.0, 0.25, 0.0))
        seek_speed = np.where(ir[:, 0] > 0.6, 0.0, seek_speed)
        turn = np.where(seen, seek, turn)
        speed = np.where(seen, seek_speed, speed)
        if hand == "left":
            turn = -turn
        return np.column_stack([speed - turn, speed + turn]).clip(-0.499, 0.499)

    return policy


def hand_written_results(arena: Arena, task: str) -> dict[str, EpisodeResults]:
    """One episode of each hand of the wall follower on `task`, with paths."""
    return {
        hand: run_episodes(arena, task, wall_follower(hand), 1, record_trajectories=True)
        for hand in ("right", "left")
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: print both checks for every target task."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--genomes", type=int, default=10000, help="random genomes per task")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--arena", default=None, help="arena YAML (default: the shipped one)")
    args = parser.parse_args(argv)
    arena = load_arena(args.arena)
    rng = np.random.default_rng(args.seed)
    print(f"arena {arena.name} ({arena.source_file}, sha256 {arena.sha256[:12]})")
    print("(1) random genomes reaching at least k lights of the trail:")
    for task in arena.target_task_names:
        print("   ", random_reach_fractions(arena, task, args.genomes, rng).line())
    print("(2) hand-written wall follower with light seeking (lights, normalised time):")
    for task in arena.target_task_names:
        results = hand_written_results(arena, task)
        cells = "  ".join(
            f"{hand}: {r.lights_reached[0]} lights, time {r.target_time[0]:.3f}"
            + (" (crashed)" if r.crashed[0] else "")
            for hand, r in results.items()
        )
        print(f"    {task:>6}  {cells}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
