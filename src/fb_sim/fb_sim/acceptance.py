"""Acceptance checks of a task family (DESIGN.md), run before any long experiment.

(1) the bootstrap problem: random genomes essentially never reach 3 lights of a target trail;
(2) feasibility: a hand-written controller (wall following with light seeking, switching the
    followed wall at each light by a plan) finishes each trail within the episode.
`python -m fb_sim.acceptance [--genomes 10000] [--seed 1] [--arena FILE]` prints both.
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fb_controller.drive import network_output_to_wheel_speed
from fb_controller.genome import random_genomes
from fb_sim.arena import TRAIL_LENGTH, Arena, load_arena
from fb_sim.engine import BatchEpisode, EpisodeResults, Policy, evaluate_genomes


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


SECTOR_ANGLES = np.array([0, 1, 2, 3, 4, -3, -2, -1]) * (math.pi / 4)
"""Each sensor's direction relative to the heading, in (-pi, pi]."""
MIRROR = np.array([0, 7, 6, 5, 4, 3, 2, 1])
"""Sensor k seen in a mirror (left <-> right)."""
HANDS = ("right", "left")


def wall_follower(hand: str = "right", corridor_reading: float = 0.37) -> Policy:
    """A reactive controller: seek the sensed light (walls push it off), else follow the wall on
    `hand` ("right" or "left") at `corridor_reading`, the IR reading of a rover centred in a
    15 cm corridor. Inputs (N, 16) -> outputs (N, 2) in (-0.5, 0.5), like a network.
    """
    if hand not in HANDS:
        raise ValueError(f"hand must be 'right' or 'left', got {hand!r}")

    def policy(inputs: np.ndarray) -> np.ndarray:
        ir, light = inputs[:, :8], inputs[:, 8:]
        if hand == "left":  # mirror the sensors; the turn is mirrored back at the end
            ir, light = ir[:, MIRROR], light[:, MIRROR]
        n = inputs.shape[0]
        side, diagonal, front = ir[:, 6], ir[:, 7], ir[:, 0]
        # follow the right wall; turn > 0 is counter-clockwise
        turn = 0.8 * (side - corridor_reading) + 0.8 * diagonal
        speed = np.full(n, 0.45)
        lost = (ir[:, 5] + side + diagonal) == 0  # no wall on the right: arc right to find it
        turn = np.where(lost, -0.12, turn)
        speed = np.where(lost, 0.4, speed)
        blocked = (front > 0.15) | (diagonal > 0.55)  # a wall ahead: turn left on the spot
        turn = np.where(blocked, 0.35, turn)
        speed = np.where(blocked, 0.0, speed)
        # a light in sight: turn towards its cone, drive only when it is ahead and clear
        seen = light.max(axis=1) > 0
        angle = SECTOR_ANGLES[light.argmax(axis=1)]
        push = 0.6 * (ir[:, 7] + 0.5 * ir[:, 6] - ir[:, 1] - 0.5 * ir[:, 2])
        seek = 0.45 * angle / (math.pi / 4) + push
        clear = 1.0 - np.maximum(front, 0.7 * np.maximum(ir[:, 1], ir[:, 7]))
        seek_speed = np.where(np.abs(angle) < 0.1, 0.45 * clear, 0.0)
        turn = np.where(seen, seek, turn)
        speed = np.where(seen, seek_speed, speed)
        if hand == "left":
            turn = -turn
        return np.column_stack([speed - turn, speed + turn]).clip(-0.499, 0.499)

    return policy


@dataclass(frozen=True)
class HandWrittenResult:
    """The best plan of the hand-written controller on a task (`plan[k]`: the hand followed
    while looking for trail light k + 1) and its episode (with its path)."""

    task: str
    plan: tuple[str, ...]
    results: EpisodeResults
    plans_finishing: int
    plans_tried: int

    def line(self) -> str:
        r = self.results
        outcome = f"time {r.target_time[0]:.3f}" if r.target_time[0] < 1 else "not finished"
        return (
            f"{self.task:>6}  best plan {'-'.join(self.plan)}: {r.lights_reached[0]} lights, "
            f"{outcome}  ({self.plans_finishing} of {self.plans_tried} plans finish)"
        )


def hand_written(arena: Arena, task: str) -> HandWrittenResult:
    """Run the wall follower with light seeking on a target task under every plan of hands
    (right or left for each of the 4 trail lights: 16 plans, one batch). The controller counts
    the lights it has stepped on (a button press a real rover feels) to switch hands; otherwise
    it is reactive. Returns the fastest plan (or the one reaching most lights)."""
    plans = list(itertools.product(HANDS, repeat=TRAIL_LENGTH))
    policies = {hand: wall_follower(hand) for hand in HANDS}
    episode = BatchEpisode(arena, task, len(plans))
    hands = np.array(plans)
    paths = [episode.pose.copy()]
    while not episode.all_done:
        inputs = episode.observe().inputs
        current = hands[np.arange(len(plans)), np.minimum(episode.lights_reached, TRAIL_LENGTH - 1)]
        outputs = np.zeros((len(plans), 2))
        for hand, policy in policies.items():
            mask = current == hand
            outputs[mask] = policy(inputs)[mask]
        episode.advance(network_output_to_wheel_speed(outputs))
        paths.append(episode.pose.copy())
    while len(paths) < arena.max_steps + 1:
        paths.append(paths[-1])
    results = episode.results(np.stack(paths, axis=1))
    best = int(np.lexsort((results.target_time, -results.lights_reached))[0])
    chosen = EpisodeResults(
        **{
            name: getattr(results, name)[best : best + 1]
            for name in ("f1", "f2", "target_time", "lights_reached", "steps_survived", "crashed")
        },
        trajectories=results.trajectories[best : best + 1],
    )
    return HandWrittenResult(
        task, plans[best], chosen, int((results.target_time < 1).sum()), len(plans)
    )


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
    print("(2) hand-written wall follower with light seeking, best plan of hands:")
    for task in arena.target_task_names:
        print("   ", hand_written(arena, task).line())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
