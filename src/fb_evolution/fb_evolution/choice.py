"""The automatic choice of ancestors for a target task from an ancestor library: the rules.

A rule takes the candidate sets (fb_evolution.library.AncestorSet, each no larger than the run's
population), the task, an evaluator and the run's NSGA-II settings, and gives a `Choice`: the
genomes that seed generation 0 of the run proper (at most `population`; the rest random, as for
every seeded start), the evaluations it spent on the task first, and a record of what it saw.
What a rule costs is known before it runs (`rule_evaluations`: it depends on the sets' sizes and
the population only), so a run can be given the same total budget as a fixed choice: with
`ancestors.charge` it evolves `charged_generations` fewer generations.

- `probe` (the baseline): every set's genomes once on the task (`probe_sets`); the set whose
  genomes get furthest along the trail (`Probe.score`, `choose`) seeds the run.
- `racing`: successive halving. Every set seeds a short NSGA-II run on the task (one run of
  `population`, its generator from the rule's seed and the set's place); after RACE_GENERATIONS
  generations the better half (at least one) by the probe score of the last generation's
  offspring goes on for twice as many; and so on until one set is left, which seeds the run
  proper (a new run: the race's populations are not carried over).
- `portfolio`: the generation-0 probe, then the seeds drawn from every set in proportion to its
  genomes that reach the most lights any probed genome reached (largest remainder; when none
  gets past light 0, equal shares), each set's best genomes first (most lights, then the
  earlier target time, then the set's order), `population` seeds in all.

Shapes: genomes (n, 55); an evaluator is fb_evolution.evaluation's `Evaluator`:
`evaluator.evaluate(task, genomes) -> EpisodeResults`.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fb_evolution.evaluation import Evaluator
from fb_evolution.library import AncestorSet
from fb_evolution.nsga2 import NSGA2Config, NSGA2State, ask, initialize, tell
from fb_sim.arena import TRAIL_LENGTH
from fb_sim.engine import EpisodeResults

RULES = ("probe", "racing", "portfolio")
"""ancestors.rule: how `auto` chooses its seeds (the module's docstring)."""

RACE_GENERATIONS = 8
"""racing: generations of the first round (then 16, 32, ...: successive halving)."""

# --- the generation-0 probe: which stored set is most related to a task ---------------------


@dataclass(frozen=True)
class Probe:
    """How far one set's genomes get on a task at generation 0.

    at_least: share of the set's genomes reaching >= k trail lights, k = 1..4; best_time: the
    best target time in the set (1: nobody finished)."""

    name: str
    task: str
    at_least: tuple[float, ...]
    best_time: float

    @property
    def score(self) -> tuple[float, ...]:
        """The relatedness key, larger = more related: the share finishing (>= 4 lights), then
        >= 3, >= 2, >= 1, then the best time (lower is better): a seeded run succeeds when some
        ancestors already get far along the trail (docs/DESIGN.md), so depth outranks breadth."""
        a = self.at_least
        return (a[3], a[2], a[1], a[0], -self.best_time)


def probes_of(
    results: EpisodeResults, names: Sequence[str], sizes: Sequence[int], task: str
) -> list[Probe]:
    """One Probe per part of a batch's results (the parts' sizes in order), as `probe_sets`
    makes them."""
    reached = np.asarray(results.lights_reached)
    times = np.asarray(results.target_time, dtype=np.float64)
    if reached.shape != (sum(sizes),) or times.shape != (sum(sizes),):
        raise ValueError(f"the evaluator gave {reached.shape[0]} results for {sum(sizes)} genomes")
    probes, start = [], 0
    for name, size in zip(names, sizes, strict=True):
        r, t = reached[start : start + size], times[start : start + size]
        probes.append(
            Probe(
                name,
                task,
                tuple(float(np.mean(r >= k)) for k in range(1, TRAIL_LENGTH + 1)),
                float(t.min()),
            )
        )
        start += size
    return probes


def probe_sets(sets: Sequence[AncestorSet], task: str, evaluator: Evaluator) -> list[Probe]:
    """Probe every set on `task` with one batch evaluation of all their genomes (sum of n_i,
    55); `evaluator.evaluate(task, genomes)` -> EpisodeResults (lights_reached, target_time used).
    -> one Probe per set, in the sets' order."""
    if not sets:
        return []
    results = evaluator.evaluate(task, np.vstack([s.X for s in sets]))
    return probes_of(results, [s.name for s in sets], [len(s) for s in sets], task)


def choose(probes: Sequence[Probe]) -> Probe:
    """The most related probe: the largest `score`, the earliest one on ties. ValueError if
    there is none."""
    if not probes:
        raise ValueError("no probes to choose from: the library holds no set for this maze")
    best = probes[0]
    for probe in probes[1:]:
        if probe.score > best.score:
            best = probe
    return best


def probe_table(probes: Sequence[Probe], sizes: Sequence[int] | None = None) -> str:
    """The probes as an aligned text table (name, n, shares >= 1..4 lights, best time)."""
    width = max([len("set"), *(len(p.name) for p in probes)])
    lines = [
        f"{'set':<{width}}  {'n':>4}  "
        + "  ".join(f"{f'>={k}':>6}" for k in range(1, 5))
        + "  best time"
    ]
    for i, p in enumerate(probes):
        n = "" if sizes is None else str(sizes[i])
        lines.append(
            f"{p.name:<{width}}  {n:>4}  "
            + "  ".join(f"{v:6.3f}" for v in p.at_least)
            + f"  {p.best_time:9.3f}"
        )
    return "\n".join(lines)


# --- the rules -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Choice:
    """What a rule chose: `seeds` (k <= population, 55), the set(s) they came from (`chosen`: one
    name, or for a portfolio each set's name and count), the evaluations spent, its record."""

    rule: str
    seeds: np.ndarray
    chosen: str
    evaluations: int
    record: dict[str, Any] = field(default_factory=dict)


def race_rounds(n_sets: int) -> list[tuple[int, int]]:
    """racing's schedule: (sets in the round, generations of the round), until one is left.
    5 sets -> [(5, 8), (2, 16)]; 1 set -> [] (nothing to race)."""
    rounds, sets, generations = [], n_sets, RACE_GENERATIONS
    while sets > 1:
        rounds.append((sets, generations))
        sets, generations = max(1, sets // 2), generations * 2
    return rounds


def rule_evaluations(rule: str, sizes: Sequence[int], population: int) -> int:
    """Evaluations a rule spends on the task before the run proper, from the candidate sets'
    sizes and the population alone (no evaluation needed)."""
    if rule in ("probe", "portfolio"):
        return int(sum(sizes))
    if rule == "racing":
        return sum(sets * generations * population for sets, generations in race_rounds(len(sizes)))
    raise ValueError(f"unknown rule {rule!r}; rules: {', '.join(RULES)}")


def charged_generations(rule: str, sizes: Sequence[int], population: int) -> int:
    """Generations of the run proper the rule's evaluations are worth (rounded up)."""
    return math.ceil(rule_evaluations(rule, sizes, population) / population)


def _probe_record(probes: Sequence[Probe], sets: Sequence[AncestorSet]) -> list[dict[str, Any]]:
    return [
        {
            "name": p.name,
            "ancestry": s.ancestry,
            "size": len(s),
            "at_least": list(p.at_least),
            "best_time": p.best_time,
            "score": list(p.score),
        }
        for p, s in zip(probes, sets, strict=True)
    ]


def choose_probe(
    sets: Sequence[AncestorSet], task: str, evaluator: Evaluator, population: int
) -> Choice:
    """The generation-0 probe's most related set."""
    probes = probe_sets(sets, task, evaluator)
    chosen = choose(probes)
    chosen_set = sets[probes.index(chosen)]
    return Choice(
        "probe",
        chosen_set.X,
        chosen_set.name,
        sum(len(s) for s in sets),
        {"probes": _probe_record(probes, sets)},
    )


def portfolio_counts(best_counts: Sequence[int], sizes: Sequence[int], slots: int) -> list[int]:
    """Seeds per set: `slots` shared in proportion to `best_counts` (equal shares if all are 0)
    by largest remainder (ties: the earlier set), no set given more than its size (the excess
    goes round again to the others). -> counts summing to min(slots, sum(sizes))."""
    weights = np.array(best_counts, dtype=np.float64)
    if weights.sum() == 0:
        weights = np.ones(len(sizes))
    counts = np.zeros(len(sizes), dtype=np.int64)
    capacity = np.array(sizes, dtype=np.int64)
    left = min(slots, int(capacity.sum()))
    while left > 0:
        open_ = (counts < capacity) & (weights > 0)
        if not open_.any():
            open_ = counts < capacity
            weights = np.ones(len(sizes))
        w = np.where(open_, weights, 0.0)
        quota = left * w / w.sum()
        share = np.minimum(np.floor(quota).astype(np.int64), capacity - counts)
        remainder = np.where(open_ & (counts + share < capacity), quota - np.floor(quota), -1.0)
        extra = left - int(share.sum())
        for index in sorted(range(len(sizes)), key=lambda i: (-remainder[i], i))[:extra]:
            if remainder[index] >= 0:
                share[index] += 1
        if share.sum() == 0:  # every open set is full of its quota's floor: one more each
            share[int(np.flatnonzero(open_)[0])] = 1
        counts += share
        left -= int(share.sum())
    return counts.tolist()


def choose_portfolio(
    sets: Sequence[AncestorSet], task: str, evaluator: Evaluator, population: int
) -> Choice:
    """Seeds from every set in proportion to its genomes at the best level the probe saw."""
    batch = np.vstack([s.X for s in sets])
    results = evaluator.evaluate(task, batch)
    reached = np.asarray(results.lights_reached)
    times = np.asarray(results.target_time, dtype=np.float64)
    best = int(reached.max())
    parts, start = [], 0
    for s in sets:
        parts.append((reached[start : start + len(s)], times[start : start + len(s)]))
        start += len(s)
    best_counts = [int((r == best).sum()) if best > 0 else 0 for r, _ in parts]
    counts = portfolio_counts(best_counts, [len(s) for s in sets], population)
    seeds = []
    for s, (r, t), count in zip(sets, parts, counts, strict=True):
        order = np.lexsort((np.arange(len(s)), t, -r))  # most lights, earlier time, set order
        seeds.append(s.X[order[:count]])
    mix = ", ".join(f"{s.name} {c}" for s, c in zip(sets, counts, strict=True) if c)
    probes = probes_of(results, [s.name for s in sets], [len(s) for s in sets], task)
    return Choice(
        "portfolio",
        np.vstack(seeds),
        mix,
        len(batch),
        {
            "best_level": best,
            "best_counts": best_counts,
            "counts": counts,
            "probes": _probe_record(probes, sets),
        },
    )


def race_seed(seed: int, task: str, index: int) -> np.random.SeedSequence:
    """The generator of set `index`'s race run on `task` (independent of the other sets)."""
    return np.random.SeedSequence([seed, zlib.crc32(f"race-{task}".encode()), index])


def choose_racing(
    sets: Sequence[AncestorSet], task: str, evaluator: Evaluator, config: NSGA2Config, seed: int
) -> Choice:
    """Successive halving of short seeded NSGA-II runs (see the module); the runs of a round are
    evaluated in one batch. Needs the target time as NSGA-II's one objective (config.n_obj 1)."""
    states: dict[int, NSGA2State] = {
        i: initialize(config, race_seed(seed, task, i), X0=s.X) for i, s in enumerate(sets)
    }
    alive = list(range(len(sets)))
    rounds_record, spent = [], 0
    for _, generations in race_rounds(len(sets)):
        scores: dict[int, tuple[float, ...]] = {}
        for _ in range(generations):
            asked = {i: ask(states[i], config) for i in alive}
            batch = np.vstack([asked[i][0] for i in alive])
            results = evaluator.evaluate(task, batch)
            spent += len(batch)
            times = np.asarray(results.target_time, dtype=np.float64)
            start = 0
            for i in alive:
                X, pending = asked[i]
                stop = start + len(X)
                states[i] = tell(pending, config, X, times[start:stop, None])
                start = stop
            probes = probes_of(
                results, [sets[i].name for i in alive], [len(asked[i][0]) for i in alive], task
            )
            scores = {i: p.score for i, p in zip(alive, probes, strict=True)}
        ranked = sorted(alive, key=lambda i: (*(-v for v in scores[i]), i))
        keep = ranked[: max(1, len(alive) // 2)]
        rounds_record.append(
            {
                "generations": generations,
                "sets": [sets[i].name for i in alive],
                "scores": {sets[i].name: list(scores[i]) for i in alive},
                "kept": [sets[i].name for i in keep],
            }
        )
        alive = sorted(keep)
    winner = sets[alive[0]]
    return Choice("racing", winner.X, winner.name, spent, {"rounds": rounds_record})


def choose_by_rule(
    rule: str,
    sets: Sequence[AncestorSet],
    task: str,
    evaluator: Evaluator,
    config: NSGA2Config,
    seed: int,
) -> Choice:
    """The rule's choice of seeds for `task` (ValueError for an unknown rule or no sets)."""
    if not sets:
        raise ValueError("no ancestor sets to choose from")
    if rule == "probe":
        return choose_probe(sets, task, evaluator, config.pop_size)
    if rule == "portfolio":
        return choose_portfolio(sets, task, evaluator, config.pop_size)
    if rule == "racing":
        if len(sets) == 1:
            return Choice("racing", sets[0].X, sets[0].name, 0, {"rounds": []})
        return choose_racing(sets, task, evaluator, config, seed)
    raise ValueError(f"unknown rule {rule!r}; rules: {', '.join(RULES)}")


__all__ = [
    "RACE_GENERATIONS",
    "RULES",
    "Choice",
    "charged_generations",
    "choose_by_rule",
    "choose_portfolio",
    "choose_probe",
    "choose_racing",
    "portfolio_counts",
    "probes_of",
    "race_rounds",
    "race_seed",
    "rule_evaluations",
]
