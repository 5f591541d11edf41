"""The hand-written baseline controllers: a reactive wall follower with light seeking
(`wall_follower`), driven under plans of hands on a trail (`hand_written`, `run_plans`) and on a
source task (`hand_written_source`). The acceptance test (fb_sim.acceptance) asks them whether a
trail can be finished and how many source lights a simple controller steps on.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from fb_common.drive import network_output_to_wheel_speed
from fb_controller.rover import RoverSpec, load_rover
from fb_sim.arena import TRAIL_LENGTH, Arena
from fb_sim.engine import BatchEpisode, EpisodeResults, Policy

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

    @property
    def finished(self) -> bool:
        return bool(self.results.target_time[0] < 1)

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
    results = run_plans(arena, task, plans)
    best = int(np.lexsort((results.target_time, -results.lights_reached))[0])
    return HandWrittenResult(
        task, plans[best], _row(results, best), int((results.target_time < 1).sum()), len(plans)
    )


def run_plans(
    arena: Arena, task: str, plans: Sequence[Sequence[str]], rover: RoverSpec | None = None
) -> EpisodeResults:
    """The wall follower under each plan of hands, one batch: plan p (K hands) follows the wall
    on hand p[min(c, K - 1)] after stepping on c lights. Results with trajectories, (P,) rows."""
    policies = {hand: wall_follower(hand) for hand in HANDS}
    episode = BatchEpisode(arena, task, len(plans), rover)
    hands = np.array([list(plan) for plan in plans])
    depth = hands.shape[1]
    paths = [episode.pose.copy()]
    while not episode.all_done:
        inputs = episode.observe().inputs
        current = hands[np.arange(len(plans)), np.minimum(episode.lights_reached, depth - 1)]
        outputs = np.zeros((len(plans), 2))
        for hand, policy in policies.items():
            mask = current == hand
            outputs[mask] = policy(inputs)[mask]
        episode.advance(network_output_to_wheel_speed(outputs))
        paths.append(episode.pose.copy())
    while len(paths) < arena.max_steps + 1:
        paths.append(paths[-1])
    return episode.results(np.stack(paths, axis=1))


def _row(results: EpisodeResults, k: int) -> EpisodeResults:
    """Row k of a batch's results, as a batch of one."""
    trajectories = None if results.trajectories is None else results.trajectories[k : k + 1]
    return EpisodeResults(
        **{
            name: getattr(results, name)[k : k + 1]
            for name in ("f1", "f2", "target_time", "lights_reached", "steps_survived", "crashed")
        },
        trajectories=trajectories,
    )


_EPISODE_STATE = (
    "pose",
    "lights_on",
    "next_light",
    "steps",
    "done",
    "crashed",
    "finished",
    "lights_reached",
    "f1_sum",
    "f2_sum",
    "finish_step",
    "wheel_speeds",
)
"""BatchEpisode's per-rover state arrays (its docstring's list): what a fork copies."""


def _episode_rows(episode: BatchEpisode, rows: np.ndarray) -> BatchEpisode:
    """A new batch holding copies of `rows` (M,) of `episode`, at the same step."""
    fork = BatchEpisode(episode.arena, episode.task, len(rows), episode.rover)
    for name in _EPISODE_STATE:
        setattr(fork, name, getattr(episode, name)[rows].copy())
    fork.step = episode.step
    return fork


@dataclass(frozen=True)
class SourceWallFollower:
    """The wall follower on a source task under every plan of hands.

    A plan gives the hand to follow after stepping on c lights, c = 0 .. L - 1 (2^L plans, the
    source-task version of `hand_written`'s plans for a trail). `plan`: the best plan's hands up to
    the count it reached (the rest never act); `results`: its episode (one row, with the path);
    `behaviours`: how many distinct episodes the plans make (plans that differ only in hands they
    never use drive alike); `one_hand`: lights stepped on with one hand throughout, by hand;
    `outcomes`: every distinct episode as (the hands it used, lights stepped on, the step of its
    last light), in the order they ended."""

    task: str
    plan: tuple[str, ...]
    results: EpisodeResults
    last_light_step: int
    behaviours: int
    plans: int
    one_hand: dict[str, int]
    outcomes: tuple[tuple[tuple[str, ...], int, int], ...] = field(default=(), repr=False)

    @property
    def lights(self) -> int:
        return int(self.results.lights_reached[0])

    def line(self) -> str:
        hands = ", ".join(f"{hand} {count}" for hand, count in self.one_hand.items())
        return (
            f"{self.task:>6}  best plan {'-'.join(self.plan)}: {self.lights} lights by step "
            f"{self.last_light_step}  (one hand throughout: {hands})"
        )


def hand_written_source(
    arena: Arena, task: str = "source", rover: RoverSpec | None = None
) -> SourceWallFollower:
    """Run the wall follower with light seeking on a source task under all 2^L plans of hands
    (switched by the count of lights stepped on, as `hand_written` does on a trail) and return
    the plan stepping on the most lights (ties: the earliest last light, then the first plan in
    the order right before left).

    The plans are explored as a tree: two rovers start (right hand, left hand), and a rover that
    steps on a light and goes on is replaced by two copies of itself, one per hand for what
    follows. Since the rovers of a batch do not interact, this drives exactly the episodes of all
    2^L plans run in one batch, each once however many plans share it (2^L episodes at most)."""
    rover = load_rover() if rover is None else rover
    source = arena.task(task)
    if not source.is_source:
        raise ValueError(f"{task!r} is a target task; the source check needs a source task")
    light_count = source.light_count
    policies = {hand: wall_follower(hand) for hand in HANDS}
    episode = BatchEpisode(arena, source, len(HANDS), rover)
    prefixes: list[tuple[str, ...]] = [(hand,) for hand in HANDS]
    last_step = np.zeros(len(HANDS), dtype=np.intp)
    ended: list[tuple[tuple[str, ...], int, int]] = []  # (hands, lights, last light's step)
    while True:
        rows = episode.active()
        observation = episode.sense(rows)
        current = np.array([prefixes[k][int(episode.lights_reached[k])] for k in rows])
        inputs = observation.inputs
        outputs = np.zeros((rows.size, 2))
        for hand, policy in policies.items():
            mask = current == hand
            if mask.any():
                outputs[mask] = policy(inputs[mask])
        before = episode.lights_reached.copy()
        episode.advance_rows(
            rows, network_output_to_wheel_speed(outputs), observation.ir.max(axis=1)
        )
        last_step[episode.lights_reached > before] = episode.step
        for k in np.flatnonzero(episode.done & (episode.steps == episode.step)).tolist():
            ended.append((prefixes[k], int(episode.lights_reached[k]), int(last_step[k])))
        if episode.all_done:
            break
        rows = episode.active()
        grown = episode.lights_reached[rows] > before[rows]
        if grown.any() or rows.size < episode.n:
            keep: list[int] = []
            new_prefixes: list[tuple[str, ...]] = []
            for k, fork in zip(rows.tolist(), grown.tolist(), strict=True):
                prefix = prefixes[k]
                if not fork:
                    keep.append(k)
                    new_prefixes.append(prefix)
                    continue
                # the hands for every count from here to the new one (more than one only when
                # a step lands on two lights at once: then the copies drive alike)
                added = int(episode.lights_reached[k]) + 1 - len(prefix)
                for hands in itertools.product(HANDS, repeat=added):
                    keep.append(k)
                    new_prefixes.append(prefix + hands)
            index = np.asarray(keep, dtype=np.intp)
            episode = _episode_rows(episode, index)
            last_step = last_step[index]
            prefixes = new_prefixes
    rank = {hand: i for i, hand in enumerate(HANDS)}
    hands, lights, step = min(ended, key=lambda e: (-e[1], e[2], [rank[h] for h in e[0]]))
    full_plan = hands + (hands[-1],) * (light_count - len(hands))  # the rest never act
    plans = [full_plan, *((hand,) * light_count for hand in HANDS)]
    results = run_plans(arena, task, plans, rover)
    if int(results.lights_reached[0]) != lights:  # the tree and the batch must agree
        raise RuntimeError("the wall follower's best source plan drove differently in a batch")
    one_hand = {hand: int(results.lights_reached[1 + i]) for i, hand in enumerate(HANDS)}
    return SourceWallFollower(
        task,
        hands,
        _row(results, 0),
        step,
        len(ended),
        len(HANDS) ** light_count,
        one_hand,
        tuple(ended),
    )
