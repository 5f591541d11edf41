"""The Family Bootstrapping pipeline: source stage (ESO, EMO) -> family ancestors -> target stage.

The work is a list of *groups*, each one setting (stage, task, ancestry) evolved as `runs`
independent NSGA-II runs. A group's runs advance in lockstep so that one generation of all of them
is one evaluation batch (runs x population genomes: few, large service calls). Runs stay
independent: each has its own NSGA-II state and random generator, derived from the master seed,
the group's name and the run index, so a seed reproduces every run whatever evaluates it.

A target group of ancestry `auto` is seeded not from this run's source stage but from the
ancestor library (fb_evolution.library): before it starts, every stored set of the run's maze is
probed on the task at generation 0, and the most related one is written to the run directory
(ancestors/auto-<task>.json and .npz), once: a resume reuses that choice.

Everything lands in a run directory (layout in the package README). After every generation the
group's states are checkpointed atomically; a finished group writes its final populations, and
an interrupted pipeline continues from the files (`resume`) to exactly the uninterrupted result.
Evaluation is injected (fb_evolution.evaluation.Evaluator): the evolve node sends batches to
simulator nodes over DDS, tests and benchmarks may evaluate in-process.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np
import yaml

from fb_common.config import ConfigError
from fb_common.files import atomic_write_bytes, atomic_write_text
from fb_controller.genome import GENE_LOWER, GENE_UPPER
from fb_evolution.ancestors import emo_ancestors, eso_ancestors, union_fronts
from fb_evolution.batch import RunStack, ask_stack, tell_stack
from fb_evolution.evaluation import Evaluator, Pending, stage_cut, submit
from fb_evolution.experiment import (
    CMA_ANCESTRY,
    SOURCE_SEEDED,
    ExperimentConfig,
    load_run_config,
)
from fb_evolution.library import (
    AncestorLibrary,
    AncestorSet,
    LibraryError,
    maze_sha256,
    no_sets_message,
)
from fb_evolution.nsga2 import NSGA2Config, NSGA2State, initialize
from fb_evolution.provenance import check_config_unchanged, config_record
from fb_sim.arena import Arena, default_arena_path, load_arena
from fb_sim.engine import EpisodeResults, evaluate_genomes

if TYPE_CHECKING:  # fb_evolution.mocma (DEAP) is imported only by a run with mo-cma-es
    from fb_evolution.choice import Choice
    from fb_evolution.mocma import MOCMAConfig, MOCMAState

OBJECTIVES = {
    "EMO": ("f1_obstacle_avoidance", "f2_light_reaching"),
    "ESO": ("f2_light_reaching",),
    CMA_ANCESTRY: ("f1_obstacle_avoidance", "f2_light_reaching"),
    "target": ("target_time",),
}
MAXIMISED = {"f1_obstacle_avoidance": True, "f2_light_reaching": True, "target_time": False}


CHECKPOINT_SECONDS = 5.0
"""Checkpoints are written at a generation boundary at most this often (and always on a stop):
a SIGKILL loses at most these seconds of evolution."""


class AncestorSetTooLarge(ValueError):
    """The non-dominated ancestor set turned out larger than the fixed target.population."""


class StopRequested(Exception):
    """The run was asked to stop (a signal); every finished generation is on disk."""


class LocalEvaluator:
    """In-process evaluation with fb_sim's fast engine (tests, benchmarks), the same numbers as
    the simulator node's evaluate_batch; `cut`: the engine's (fb_evolution.evaluation)."""

    accepts_cut = True

    def __init__(self, arena: Arena) -> None:
        self.arena = arena

    def evaluate(self, task: str, genomes: np.ndarray, cut: str | None = None) -> EpisodeResults:
        return evaluate_genomes(self.arena, task, genomes, cut=cut)


@dataclass(frozen=True)
class Group:
    """One evolution setting of the pipeline, evolved as `runs` independent runs."""

    name: str  # "source-ESO", "source-EMO", "target-T1-EMO", ...
    stage: str  # "source" | "target"
    task: str
    ancestry: str  # "EMO" | "ESO" | "random" | "auto"
    runs: int
    population: int | None  # None: a target group before the ancestor set's size is known
    generations: int

    @property
    def objectives(self) -> tuple[str, ...]:
        return OBJECTIVES[self.ancestry] if self.stage == "source" else OBJECTIVES["target"]

    @property
    def algorithm(self) -> str:
        """ "mo-cma-es" for the MO-CMA-ES source group (source-EMO-CMA), else "nsga2" (every
        target group too: EMO-CMA target groups are NSGA-II seeded with its ancestors)."""
        return "mo-cma-es" if self.stage == "source" and self.ancestry == CMA_ANCESTRY else "nsga2"


def plan(config: ExperimentConfig, target_population: int | None = None) -> list[Group]:
    """The groups in the order they run: source ESO, source EMO (unless the config needs no
    source stage: `ExperimentConfig.needs_source_stage`), source EMO-CMA (with mo-cma-es in
    source.algorithms), then every task x ancestry.

    The target groups' population is `target.population`, or when that is null (the size of the
    ancestor set) `target_population`; None while neither is known (before the source stage)."""
    src, tgt = config.source, config.target
    population = tgt.population if tgt.population is not None else target_population
    groups = (
        [
            Group(f"source-{a}", "source", src.task, a, src.runs, src.population, src.generations)
            for a in ("ESO", "EMO", CMA_ANCESTRY)
            if a != CMA_ANCESTRY or src.mocma
        ]
        if config.needs_source_stage
        else []
    )
    groups += [
        Group(f"target-{task}-{a}", "target", task, a, tgt.runs, population, tgt.generations)
        for task in tgt.tasks
        for a in tgt.ancestries
    ]
    return groups


def run_seed(master_seed: int, group: str, run: int) -> np.random.SeedSequence:
    """The seed of one run: independent of the order and place the runs are evaluated in."""
    return np.random.SeedSequence([master_seed, zlib.crc32(group.encode()), run])


def minimised_objectives(results: EpisodeResults, names: Sequence[str]) -> np.ndarray:
    """The objectives NSGA-II minimises, (N, m): maximised ones negated."""
    columns = [
        getattr(
            results,
            "f1" if n == "f1_obstacle_avoidance" else "f2" if n == "f2_light_reaching" else n,
        )
        for n in names
    ]
    return np.stack(
        [-c if MAXIMISED[n] else c for c, n in zip(columns, names, strict=True)], axis=1
    ).astype(np.float64)


def reported_objectives(F: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """Minimised objectives (..., m) in the paper's sign, and back: the function is its own
    inverse (maximised objectives change sign)."""
    signs = np.array([-1.0 if MAXIMISED[n] else 1.0 for n in names])
    reported: np.ndarray = F * signs
    return reported


@dataclass(frozen=True)
class GenerationReport:
    """What one generation of a group gives the outside (progress bar, statistics topic)."""

    group: Group
    generation: int  # 1-based: tells done
    best: np.ndarray  # (runs, m) best per objective per run, paper's sign
    mean: np.ndarray  # (runs, m)
    solved_fraction: np.ndarray  # (runs,) target stage: share with target_time < 1
    evaluated_solved: np.ndarray  # (runs,) target stage: that share of the genomes evaluated
    # in this generation (the offspring; at generation 0 the initial population)


HISTORY = ("best", "mean", "solved", "evaluated_solved")
"""A group's per-generation history, by name: best and mean (generations, runs, m) of the
population after survival, in the paper's sign; solved, the share of that population with
target time < 1, and evaluated_solved, the share of the genomes evaluated in the generation
(the offspring; at generation 0 the initial population), both (generations, runs) and 0 in the
source stage. The two shares are the two readings of the paper's P (docs/DESIGN.md)."""


def empty_history(group: Group) -> dict[str, np.ndarray]:
    """A group's history before its first generation: every name of HISTORY, 0 generations."""
    m = len(group.objectives)
    return {
        "best": np.zeros((0, group.runs, m)),
        "mean": np.zeros((0, group.runs, m)),
        "solved": np.zeros((0, group.runs)),
        "evaluated_solved": np.zeros((0, group.runs)),
    }


class _Evolution:
    """What every group's evolution has, whatever its algorithm: the group, its per-generation
    history (done before this object, and new in it), its batch size and its timing.
    Subclasses set `config` (with `pop_size`) and define `generation`, `ask`, `tell`,
    `states` and `checkpoint_arrays`."""

    group: Group
    config: Any
    first_generation: int

    def __init__(self, group: Group, history: dict[str, np.ndarray]) -> None:
        self.group = group
        self.history_done = {k: np.asarray(v) for k, v in history.items()}
        self.history_new: dict[str, list[np.ndarray]] = {k: [] for k in self.history_done}
        self.started = time.perf_counter()

    @property
    def generation(self) -> int:
        raise NotImplementedError

    @property
    def finished(self) -> bool:
        return self.generation >= self.group.generations

    @property
    def size(self) -> int:
        """Genomes per batch: runs x population."""
        size: int = self.group.runs * self.config.pop_size
        return size

    def history(self) -> dict[str, np.ndarray]:
        """best, mean (generations, runs, m) and solved (generations, runs) so far."""
        return {
            k: np.concatenate([v, np.stack(self.history_new[k])]) if self.history_new[k] else v
            for k, v in self.history_done.items()
        }

    def timing(self) -> dict[str, float]:
        """Wall time since this object was made, and the generations evolved in it."""
        return {
            "seconds": time.perf_counter() - self.started,
            "generations_timed": self.generation - self.first_generation,
        }


class GroupEvolution(_Evolution):
    """One group being evolved (no files): its runs as one RunStack (fb_evolution.batch), its
    per-generation history, and its state at the last generation boundary (what a checkpoint
    holds; still right while the next generation is being evaluated).

    `ask` gives the next batch (runs x population genomes, run by run), `tell` takes its
    episodes and gives the generation's report. Each run draws from its own generator exactly
    as the per-run `nsga2.ask`/`tell` do, so the results do not depend on what else is evolved
    or evaluated beside the group."""

    def __init__(
        self,
        group: Group,
        config: NSGA2Config,
        states: Sequence[NSGA2State],
        history: dict[str, np.ndarray],
    ) -> None:
        super().__init__(group, history)
        self.config = config
        self.stack = RunStack.from_states(states)
        self.boundary = [rng.bit_generator.state for rng in self.stack.rngs]
        self.asked: np.ndarray | None = None
        self.first_generation = self.stack.generation

    @classmethod
    def new(
        cls, group: Group, config: NSGA2Config, master_seed: int, seeds: np.ndarray | None
    ) -> GroupEvolution:
        """Generation 0 of every run: `run_seed`'s generator, the seed genomes first."""
        states = [
            initialize(config, run_seed(master_seed, group.name, r), X0=seeds)
            for r in range(group.runs)
        ]
        return cls(group, config, states, empty_history(group))

    @property
    def generation(self) -> int:
        return self.stack.generation

    def ask(self) -> np.ndarray:
        """The next generation's genomes, (runs x population, 55), run after run."""
        self.asked = ask_stack(self.stack, self.config)
        return self.asked.reshape(-1, self.config.n_var)

    def tell(self, F: np.ndarray) -> GenerationReport:
        """The minimised objectives (runs x population, m) of the asked genomes -> the report."""
        group, n = self.group, self.config.pop_size
        if self.asked is None:
            raise RuntimeError(f"group {group.name}: tell without ask")
        evaluated = F.reshape(group.runs, n, -1)
        self.stack = tell_stack(self.stack, self.config, self.asked, evaluated)
        self.asked = None
        self.boundary = [rng.bit_generator.state for rng in self.stack.rngs]
        return _record_generation(self, _told(self.stack.F), evaluated)

    def checkpoint_arrays(self) -> dict[str, np.ndarray]:
        """The arrays of the group's checkpoint file (states at the last boundary, history)."""
        return _states_to_npz(self.states(), self.history())

    def states(self) -> list[NSGA2State]:
        """Every run's state at the last generation boundary."""
        s = self.stack
        return [
            NSGA2State(
                s.generation,
                s.X[r],
                None if s.F is None else s.F[r],
                None if s.rank is None else s.rank[r],
                None if s.crowding is None else s.crowding[r],
                self.boundary[r],
            )
            for r in range(s.runs)
        ]


def _told(array: np.ndarray | None) -> np.ndarray:
    """A state's array set by its first tell (F, rank, crowding): reports, checkpoints and
    results are made after one."""
    assert array is not None, "a state's F, rank and crowding are set by its first tell"
    return array


def solved_share(group: Group, minimised: np.ndarray) -> np.ndarray:
    """The share of each run's genomes that solve the target task (target time < 1), from their
    minimised objectives (runs, n, m) -> (runs,); zeros in the source stage."""
    if group.stage != "target":
        return np.zeros(group.runs)
    share: np.ndarray = (reported_objectives(minimised, group.objectives)[..., 0] < 1.0).mean(
        axis=1
    )
    return share


def _record_generation(
    evolution: _Evolution, minimised: np.ndarray, evaluated: np.ndarray
) -> GenerationReport:
    """The report of the generation just told (the populations' minimised objectives (runs, n,
    m), and those of the genomes evaluated in it (runs, n', m)), appended to the history."""
    group = evolution.group
    population_F = reported_objectives(minimised, group.objectives)  # (runs, n, m)
    best = np.where(
        [MAXIMISED[o] for o in group.objectives], population_F.max(axis=1), population_F.min(axis=1)
    )
    report = GenerationReport(
        group,
        evolution.generation,
        best,
        population_F.mean(axis=1),
        solved_share(group, minimised),
        solved_share(group, evaluated),
    )
    evolution.history_new["best"].append(best)
    evolution.history_new["mean"].append(report.mean)
    evolution.history_new["solved"].append(report.solved_fraction)
    evolution.history_new["evaluated_solved"].append(report.evaluated_solved)
    return report


class CMAGroupEvolution(_Evolution):
    """The MO-CMA-ES source group (source-EMO-CMA) being evolved: the interface of
    GroupEvolution (ask, tell, states, history, checkpoint_arrays, ...), each run a
    :class:`~fb_evolution.mocma.MOCMAState` moved on by ``mocma.ask``/``tell`` (DEAP's strategy
    seeded from the run's own generator), so the results do not depend on what else is in the
    batch. `states()` are the states at the last generation boundary (after a tell; an ask from
    them repeats the same genomes, so a resume is bit-identical)."""

    def __init__(
        self,
        group: Group,
        config: MOCMAConfig,
        states: Sequence[MOCMAState],
        history: dict[str, np.ndarray],
    ) -> None:
        super().__init__(group, history)
        self.config = config
        self.boundary = list(states)
        self.pending: list[MOCMAState] | None = None
        self.asked: np.ndarray | None = None
        self.first_generation = self.generation

    @classmethod
    def new(cls, group: Group, config: MOCMAConfig, master_seed: int) -> CMAGroupEvolution:
        """Generation 0 of every run from `run_seed`'s generator (uniform in the bounds)."""
        from fb_evolution import mocma

        states = [
            mocma.initialize(config, run_seed(master_seed, group.name, r))
            for r in range(group.runs)
        ]
        return cls(group, config, states, empty_history(group))

    @property
    def generation(self) -> int:
        return self.boundary[0].generation

    def ask(self) -> np.ndarray:
        """The next generation's genomes, (runs x population, 55), run after run."""
        from fb_evolution import mocma

        asked = [mocma.ask(state, self.config) for state in self.boundary]
        self.pending = [state for _, state in asked]
        self.asked = np.stack([X for X, _ in asked])
        return self.asked.reshape(-1, len(self.config.xl))

    def tell(self, F: np.ndarray) -> GenerationReport:
        """The minimised objectives (runs x population, 2) of the asked genomes -> the report."""
        from fb_evolution import mocma

        if self.asked is None or self.pending is None:
            raise RuntimeError(f"group {self.group.name}: tell without ask")
        F = F.reshape(self.group.runs, self.config.pop_size, -1)
        self.boundary = [
            mocma.tell(state, self.config, X, f)
            for state, X, f in zip(self.pending, self.asked, F, strict=True)
        ]
        self.asked = self.pending = None
        return _record_generation(self, np.stack([_told(s.F) for s in self.boundary]), F)

    def states(self) -> list[MOCMAState]:
        return list(self.boundary)

    def checkpoint_arrays(self) -> dict[str, np.ndarray]:
        return _cma_states_to_npz(self.states(), self.history())


Evolution: TypeAlias = GroupEvolution | CMAGroupEvolution
"""A group's evolution, whatever its algorithm (the two share their interface)."""


def evolution_for(
    group: Group,
    config: NSGA2Config | MOCMAConfig,
    states: Sequence[Any],
    history: dict[str, np.ndarray],
) -> Evolution:
    """A group's evolution from its runs' states at a generation boundary (its algorithm's)."""
    if group.algorithm == "mo-cma-es":
        return CMAGroupEvolution(group, config, states, history)  # type: ignore[arg-type]
    return GroupEvolution(group, config, states, history)  # type: ignore[arg-type]


def evolve_step(cohort: Sequence[Evolution], results: EpisodeResults) -> list[GenerationReport]:
    """Tell every group of a cohort its share of one batch's episodes (the groups' asks laid end
    to end, in cohort order) -> their reports."""
    reports, start = [], 0
    for evolution in cohort:
        stop = start + evolution.size
        F = minimised_objectives(results, evolution.group.objectives)[start:stop]
        reports.append(evolution.tell(F))
        start = stop
    return reports


def cohort_batch(cohort: Sequence[Evolution]) -> np.ndarray:
    """Every group's next genomes, end to end: (sum of runs x population, 55)."""
    return np.concatenate([evolution.ask() for evolution in cohort])


def cohorts(groups: Sequence[Group]) -> list[list[Group]]:
    """Groups sharing a task, in order of first appearance: each list is evaluated as one batch
    per generation."""
    by_task: dict[str, list[Group]] = {}
    for group in groups:
        by_task.setdefault(group.task, []).append(group)
    return list(by_task.values())


# --- files of a run directory ------------------------------------------------------------------


def atomic_write_npz(path: Path, **arrays: np.ndarray) -> None:
    """np.savez to a file, atomically."""
    import io

    buffer = io.BytesIO()
    # allow_pickle: numpy's default, spelled out (its stub would match **arrays against it)
    np.savez(buffer, allow_pickle=True, **arrays)
    atomic_write_bytes(path, buffer.getvalue())


def file_sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class RunDirectory:
    """The files of one experiment (layout in the fb_evolution README)."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    @property
    def config_file(self) -> Path:
        return self.root / "config.yaml"

    def checkpoint(self, group: str) -> Path:
        return self.root / "checkpoints" / f"{group}.npz"

    def population(self, group: str) -> Path:
        return self.root / "populations" / f"{group}.npz"

    def ancestors(self, ancestry: str) -> Path:
        return self.root / "ancestors" / f"{ancestry}.npz"

    def auto_ancestors(self, task: str) -> Path:
        """The library set chosen for `task` (X, F, objectives), seeds of target-<task>-auto."""
        return self.root / "ancestors" / f"auto-{task}.npz"

    def auto_choice(self, task: str) -> Path:
        """The probe of every library set on `task` and the choice (JSON)."""
        return self.root / "ancestors" / f"auto-{task}.json"

    def seeds(self, group: Group) -> Path | None:
        """The ancestors a target group starts from (None: random starts)."""
        if group.stage != "target" or group.ancestry == "random":
            return None
        if group.ancestry == "auto":
            return self.auto_ancestors(group.task)
        return self.ancestors(group.ancestry)

    def results(self, group: str) -> Path:
        return self.root / "results" / f"{group}.json"

    def best_genome(self, task: str, ancestry: str) -> Path:
        return self.root / "best" / f"{task}-{ancestry}.json"

    def bag(self, task: str, ancestry: str) -> Path:
        return self.root / "bags" / f"{task}-{ancestry}"

    @property
    def figures(self) -> Path:
        return self.root / "figures"


def _states_to_npz(
    states: Sequence[NSGA2State], history: dict[str, np.ndarray]
) -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {
        "generation": np.array([s.generation for s in states]),
        "X": np.stack([s.X for s in states]),
        "F": np.stack([_told(s.F) for s in states]),
        "rank": np.stack([_told(s.rank) for s in states]),
        "crowding": np.stack([_told(s.crowding) for s in states]),
        # Large Python ints in the bit generator's state survive JSON exactly.
        "rng_states": np.array(json.dumps([s.rng_state for s in states])),
    }
    arrays.update({f"history_{k}": v for k, v in history.items()})
    return arrays


def _states_from_npz(data: Any) -> tuple[list[NSGA2State], dict[str, np.ndarray]]:
    rng_states = json.loads(str(data["rng_states"]))
    states = [
        NSGA2State(
            int(data["generation"][i]),
            data["X"][i],
            data["F"][i],
            data["rank"][i],
            data["crowding"][i],
            rng_states[i],
        )
        for i in range(len(rng_states))
    ]
    return states, _history_from_npz(data)


def _history_from_npz(data: Any) -> dict[str, np.ndarray]:
    """A checkpoint's per-generation history (its `history_<name>` arrays), by name. A
    checkpoint written before evaluated_solved existed gets NaN for its generations (unknown,
    not zero)."""
    history = {
        k.removeprefix("history_"): np.array(data[k])
        for k in data.files
        if k.startswith("history_")
    }
    if "evaluated_solved" not in history and "solved" in history:
        history["evaluated_solved"] = np.full(history["solved"].shape, np.nan)
    return history


def _bytes_array(data: bytes) -> np.ndarray:
    return np.frombuffer(data, dtype=np.uint8)


def _cma_states_to_npz(
    states: Sequence[MOCMAState], history: dict[str, np.ndarray]
) -> dict[str, np.ndarray]:
    """An MO-CMA-ES group's checkpoint: per run generation, X, F, rng_state (as NSGA-II's) and
    DEAP's pickled strategy (`strategy_<run>`, bytes as uint8) and the last ask's offspring if
    any (`asked_<run>`; none at a generation boundary)."""
    arrays: dict[str, np.ndarray] = {
        "algorithm": np.array("mo-cma-es"),
        "generation": np.array([s.generation for s in states]),
        "X": np.stack([s.X for s in states]),
        "F": np.stack([_told(s.F) for s in states]),
        "rng_states": np.array(json.dumps([s.rng_state for s in states])),
    }
    for r, state in enumerate(states):
        if state.strategy is not None:
            arrays[f"strategy_{r}"] = _bytes_array(state.strategy)
        if state.asked is not None:
            arrays[f"asked_{r}"] = _bytes_array(state.asked)
    arrays.update({f"history_{k}": v for k, v in history.items()})
    return arrays


def _cma_states_from_npz(data: Any) -> tuple[list[MOCMAState], dict[str, np.ndarray]]:
    from fb_evolution.mocma import MOCMAState

    rng_states = json.loads(str(data["rng_states"]))

    def blob(key: str) -> bytes | None:
        return bytes(np.asarray(data[key], dtype=np.uint8)) if key in data.files else None

    states = [
        MOCMAState(
            int(data["generation"][i]),
            np.array(data["X"][i]),
            np.array(data["F"][i]),
            blob(f"strategy_{i}"),
            blob(f"asked_{i}"),
            rng_states[i],
        )
        for i in range(len(rng_states))
    ]
    return states, _history_from_npz(data)


# --- the pipeline ------------------------------------------------------------------------------


class Pipeline:
    """Runs (or resumes) the whole experiment in a run directory."""

    def __init__(
        self,
        config: ExperimentConfig,
        run_dir: Path,
        evaluator: Evaluator,
        on_generation: Callable[[GenerationReport], None] | None = None,
        on_group_start: Callable[[Group, int], None] | None = None,
        should_stop: Callable[[], bool] | None = None,
        checkpoint_seconds: float = CHECKPOINT_SECONDS,
        lanes: int = 2,
    ) -> None:
        """`should_stop` is asked after every generation; True writes the checkpoints and raises
        StopRequested there. Checkpoints are written at generation boundaries: after the first
        generation, then at most every `checkpoint_seconds` (0: after every generation), and
        always when the run stops (a signal, an error). `lanes`: how many cohorts (groups
        sharing a task) are in flight at once when the evaluator can `submit` (one is evaluated
        while the next is evolved)."""
        self.config = config
        self.files = RunDirectory(run_dir)
        self.evaluator = evaluator
        self.on_generation = on_generation or (lambda report: None)
        self.on_group_start = on_group_start or (lambda group, done: None)
        self.should_stop = should_stop or (lambda: False)
        self.checkpoint_seconds = checkpoint_seconds
        self.lanes = max(1, lanes)
        self._charges: dict[tuple[int, str], int] = {}

    @property
    def groups(self) -> list[Group]:
        """The groups of the run (`plan`), target populations resolved once they are known;
        with ancestors.charge, each `auto` group evolves the generations its rule's evaluations
        are worth fewer (`auto_charge`)."""
        groups = plan(self.config, self.target_population())
        if not self.config.charge_choice:
            return groups
        return [
            dataclasses.replace(g, generations=g.generations - self.auto_charge(g))
            if g.ancestry == "auto" and g.population is not None
            else g
            for g in groups
        ]

    def candidate_sets(self, population: int) -> tuple[list[AncestorSet], list[AncestorSet]]:
        """`library_candidates` of this run's config."""
        return library_candidates(self.config, population)

    def auto_charge(self, group: Group) -> int:
        """Generations an `auto` group gives up for its rule's evaluations (ancestors.charge;
        fb_evolution.choice.charged_generations of the candidate sets' sizes)."""
        from fb_evolution.choice import charged_generations

        population = int(group.population or 0)
        key = (population, self.config.ancestor_rule)
        if key not in self._charges:
            sets, _ = self.candidate_sets(population)
            charge = charged_generations(
                self.config.ancestor_rule, [len(s) for s in sets], population
            )
            if charge >= self.config.target.generations:
                raise LibraryError(
                    f"the {self.config.ancestor_rule} rule over {len(sets)} sets costs {charge} "
                    f"generations of {population}, not fewer than target.generations "
                    f"{self.config.target.generations}: raise it or set ancestors.charge=false"
                )
            self._charges[key] = charge
        return self._charges[key]

    def target_population(self) -> int | None:
        """target.population, or (when null) the size of the run's EMO ancestor set; None
        while that set does not exist yet."""
        if self.config.target.population is not None:
            return self.config.target.population
        return self.emo_set_size()

    def emo_set_size(self) -> int | None:
        """The number of EMO ancestors (None before they are chosen)."""
        path = self.files.ancestors("EMO")
        if not path.exists():
            return None
        with np.load(path) as data:
            return int(data["X"].shape[0])

    def nsga2_config(self, group: Group) -> NSGA2Config:
        ops = self.config.nsga2
        if group.population is None:
            raise ValueError(
                f"group {group.name}: its population is the ancestor set's size, "
                f"not known before the source stage"
            )
        return NSGA2Config(
            pop_size=group.population,
            xl=tuple(GENE_LOWER),
            xu=tuple(GENE_UPPER),
            n_obj=len(group.objectives),
            eta_c=ops.eta_c,
            eta_m=ops.eta_m,
            p_crossover=ops.p_crossover,
            p_mutation=ops.p_mutation,
            ties=(self.config.target.ties or ops.ties) if group.stage == "target" else ops.ties,
            tournament=ops.tournament,
        )

    def mocma_config(self, group: Group) -> MOCMAConfig:
        """The MO-CMA-ES of the source-EMO-CMA group: mu = lambda = source.population, the gene
        bounds, fb_evolution.mocma's defaults (sigma 0.3 of the gene range, penalty 1)."""
        from fb_evolution.mocma import MOCMAConfig

        return MOCMAConfig(
            pop_size=group.population or 0,
            xl=tuple(GENE_LOWER),
            xu=tuple(GENE_UPPER),
            n_obj=len(group.objectives),
        )

    def run(self) -> None:
        """Every group not yet finished: the source stage, its ancestors, then the target
        groups (each task's groups co-advanced; the library's choice before an `auto` group)."""
        self.run_source()
        target = [g for g in self.groups if g.stage == "target"]
        if any(g.ancestry in SOURCE_SEEDED for g in target):
            self.ensure_ancestors()
        self.run_groups(target)

    def run_source(self) -> None:
        """The source groups not yet finished (co-advanced: they share the source task), then
        the family ancestors (if there is a source stage; a no-op when it is done)."""
        source = [g for g in self.groups if g.stage == "source"]
        self.run_groups(source)
        if source:
            self.ensure_ancestors()

    def done(self, group: Group) -> bool:
        return self.files.population(group.name).exists()

    def run_group(self, group: Group) -> None:
        """Evolve a group to its last generation (from its checkpoint if there is one)."""
        self.run_groups([group])

    def open_group(self, group: Group) -> Evolution:
        """A group's evolution from its checkpoint, or at generation 0 (seeded from its
        ancestors: the run's, or for `auto` the library's choice, made here if not yet)."""
        checkpoint = self.files.checkpoint(group.name)
        if group.algorithm == "mo-cma-es":
            config = self.mocma_config(group)
            if checkpoint.exists():
                with np.load(checkpoint) as data:
                    evolution: Evolution = CMAGroupEvolution(
                        group, config, *_cma_states_from_npz(data)
                    )
            else:
                evolution = CMAGroupEvolution.new(group, config, self.config.seed)
            self.on_group_start(group, evolution.generation)
            return evolution
        cfg = self.nsga2_config(group)
        if checkpoint.exists():
            with np.load(checkpoint) as data:
                states, history = _states_from_npz(data)
            evolution = GroupEvolution(group, cfg, states, history)
        else:
            if group.ancestry == "auto":
                self.ensure_auto_ancestors(group)
            seeds = None
            seeds_file = self.files.seeds(group)
            if seeds_file is not None:
                with np.load(seeds_file) as data:
                    seeds = np.array(data["X"])
            evolution = GroupEvolution.new(group, cfg, self.config.seed, seeds)
        self.on_group_start(group, evolution.generation)
        return evolution

    def checkpoint(self, evolutions: Sequence[Evolution]) -> None:
        """Every group's state at its last generation boundary, each file atomically."""
        for evolution in evolutions:
            if evolution.generation > 0:
                atomic_write_npz(
                    self.files.checkpoint(evolution.group.name), **evolution.checkpoint_arrays()
                )

    def finish(self, evolution: Evolution) -> None:
        """A group at its last generation: its results and population files; no checkpoint."""
        self.finish_group(
            evolution.group, evolution.states(), evolution.history(), evolution.timing()
        )
        self.files.checkpoint(evolution.group.name).unlink(missing_ok=True)

    def run_groups(self, groups: Sequence[Group]) -> None:
        """Evolve every unfinished group of `groups` to its last generation, each from its
        checkpoint if there is one. Groups sharing a task advance together, one evaluation batch
        per generation (`cohorts`); with an evaluator that can `submit`, `lanes` cohorts are in
        flight at once, so one is evaluated while another is evolved. Results do not depend on
        either: each run draws from its own generator, and an episode does not depend on its
        batch. Checkpoints: see __init__; whatever ends the loop early (a stop, an error, a
        KeyboardInterrupt) first writes every open group's last boundary state."""
        self.rebuild_results(groups)
        queue = cohorts([g for g in groups if not self.done(g)])
        lanes = self.lanes if hasattr(self.evaluator, "submit") else 1
        running: list[tuple[list[Evolution], Pending]] = []
        open_groups: list[Evolution] = []
        written = -float("inf")  # the first generation is checkpointed at once
        try:
            while queue or running:
                while queue and len(running) < lanes:
                    cohort = [self.open_group(g) for g in queue.pop(0)]
                    for evolution in [e for e in cohort if e.finished]:
                        self.finish(evolution)  # its last checkpoint was written, not its files
                    cohort = [e for e in cohort if not e.finished]
                    open_groups += cohort
                    if cohort:
                        running.append((cohort, self.submit_cohort(cohort)))
                cohort, pending = running.pop(0)
                for report in evolve_step(cohort, pending.result()):
                    self.on_generation(report)
                for evolution in [e for e in cohort if e.finished]:
                    self.finish(evolution)
                    open_groups.remove(evolution)
                cohort = [e for e in cohort if not e.finished]
                stop = self.should_stop()
                if stop or time.monotonic() - written >= self.checkpoint_seconds:
                    self.checkpoint(open_groups)
                    written = time.monotonic()
                if stop:
                    where = ", ".join(
                        f"{e.group.name} after generation {e.generation}" for e in open_groups
                    )
                    raise StopRequested(f"stopped in {where or 'a finished group'}")
                if cohort:
                    running.append((cohort, self.submit_cohort(cohort)))
        except StopRequested:
            raise
        except BaseException:
            self.checkpoint(open_groups)
            raise

    def submit_cohort(self, cohort: Sequence[Evolution]) -> Pending:
        """Start evaluating a cohort's next genomes; a batch of target groups with the engine's
        cut (fb_evolution.evaluation.stage_cut: NSGA-II reads only their target time)."""
        cut = stage_cut(evolution.group.stage for evolution in cohort)
        return submit(self.evaluator, cohort[0].group.task, cohort_batch(cohort), cut=cut)

    def finish_group(
        self,
        group: Group,
        states: Sequence[NSGA2State] | Sequence[MOCMAState],
        history: dict[str, np.ndarray],
        timing: dict[str, float],
    ) -> None:
        X = np.stack([s.X for s in states])
        F = np.stack([reported_objectives(_told(s.F), group.objectives) for s in states])
        summary = self.group_summary(group, F, history, timing)
        atomic_write_text(self.files.results(group.name), json.dumps(summary, indent=1))
        # Written last: its presence marks the group done.
        atomic_write_npz(
            self.files.population(group.name),
            X=X,
            F=F,
            objectives=np.array(group.objectives),
            **{f"history_{k}": v for k, v in history.items()},
        )

    def group_summary(
        self,
        group: Group,
        F: np.ndarray,
        history: dict[str, np.ndarray],
        timing: dict[str, Any],
    ) -> dict[str, Any]:
        """A finished group's results/<group>.json: its plan, `timing`, and per run its best
        objective, and for a target group its share solving (both readings of P) and first
        solver's generation; F (runs, population, m) in the paper's sign, `history` as the
        population file holds it."""
        summary: dict[str, Any] = {
            "group": group.name,
            "stage": group.stage,
            "task": group.task,
            "ancestry": group.ancestry,
            "objectives": list(group.objectives),
            "runs": group.runs,
            "population": group.population,
            "generations": group.generations,
            # Wall time of the generations evolved in the session that finished the group.
            **timing,
            "best_per_run": F.max(axis=1).tolist()
            if group.stage == "source"
            else F[..., 0].min(axis=1).tolist(),
        }
        if group.ancestry == "auto":
            choice = json.loads(self.files.auto_choice(group.task).read_text())
            summary["ancestor_set"] = choice["chosen"]
            summary["ancestor_library"] = choice["library"]
        if group.stage == "target":
            summary["solved_fraction_per_run"] = (F[..., 0] < 1.0).mean(axis=1).tolist()
            solved_at = [
                int(np.argmax(h > 0)) + 1 if (h > 0).any() else None for h in history["solved"].T
            ]
            summary["first_solver_generation_per_run"] = solved_at
            # P's second reading: the share of the last generation's evaluated offspring
            summary["evaluated_solved_fraction_per_run"] = history["evaluated_solved"][-1].tolist()
        return summary

    def rebuild_results(self, groups: Sequence[Group] | None = None) -> list[str]:
        """The results file of every finished group of `groups` (default: the run's) that has
        none, rebuilt from its population file: `group_summary` of its F and history, with
        `rebuilt_from` naming that file in place of the wall time, which only the session that
        finished the group knew. A finished group's results are written before its population,
        so a missing one was lost afterwards (deleted, a restored copy). -> the groups rebuilt.
        Called wherever a run directory is worked in: a run and its resume (`run_groups`,
        distributed.ClusterRunner), `report`, a study's analysis."""
        rebuilt: list[str] = []
        for group in self.groups if groups is None else groups:
            path = self.files.results(group.name)
            if not self.done(group) or path.exists():
                continue
            population = self.files.population(group.name)
            with np.load(population) as data:
                F = np.array(data["F"])
                history = _history_from_npz(data)
            timing = {"rebuilt_from": str(population.relative_to(self.files.root))}
            summary = self.group_summary(group, F, history, timing)
            atomic_write_text(path, json.dumps(summary, indent=1))
            rebuilt.append(group.name)
        return rebuilt

    def ensure_ancestors(self) -> None:
        """Family ancestors from the finished source groups (docs/DESIGN.md's definitions): the
        NSGA-II ones (`ensure_nsga2_ancestors`), then the MO-CMA-ES ones if the run has them."""
        self.ensure_nsga2_ancestors()
        if self.config.source.mocma:
            self.ensure_cma_ancestors()

    def ancestries_ready(self, done: set[str]) -> set[str]:
        """The target ancestries that can start once the source groups named in `done` are
        finished, in a run with a source stage: EMO, ESO and random once source-EMO and
        source-ESO are (the ancestors, and with target.population null the population, come
        from them), EMO-CMA once source-EMO-CMA is too; `auto` once the whole stage is."""
        ready = {"auto"} if {g.name for g in self.groups if g.stage == "source"} <= done else set()
        if {"source-EMO", "source-ESO"} <= done:
            ready |= {"EMO", "ESO", "random"}
            if f"source-{CMA_ANCESTRY}" in done:
                ready.add(CMA_ANCESTRY)
        return ready

    def ensure_nsga2_ancestors(self) -> None:
        """The EMO and ESO ancestors from the finished NSGA-II source groups: EMO first
        (source.ancestors "nondominated": its whole non-dominated set; a number k: the k best),
        then ESO of the same size. The EMO file also records the sizes of the union of the run
        fronts and of its non-dominated set (`union_fronts`, `nondominated`)."""
        k = self.config.source.fixed_ancestors
        for ancestry in ("EMO", "ESO"):
            path = self.files.ancestors(ancestry)
            if path.exists():
                continue
            with np.load(self.files.population(f"source-{ancestry}")) as data:
                X, F = np.array(data["X"]), np.array(data["F"])
            # The paper's sign back to minimised (the conversion is its own inverse).
            minimised = [reported_objectives(f, OBJECTIVES[ancestry]) for f in F]
            extra: dict[str, np.ndarray] = {}
            if ancestry == "EMO":
                chosen_X, chosen_F = emo_ancestors(list(X), minimised, k=k)
                sizes = union_fronts(list(X), minimised)
                extra = {
                    "union_fronts": np.array(sizes.union),
                    "nondominated": np.array(sizes.nondominated),
                }
            else:
                size = k if k is not None else self.emo_set_size()
                assert size is not None, "the EMO ancestors are written before the ESO ones"
                chosen_X, chosen_F = eso_ancestors(list(X), minimised, k=size)
            population = self.config.target.population
            if population is not None and len(chosen_X) > population:
                raise AncestorSetTooLarge(
                    f"the {ancestry} ancestor set has {len(chosen_X)} genomes, more than "
                    f"target.population {population}: start a new run with --set "
                    f"target.population={len(chosen_X)} (or null: the set's size)"
                )
            atomic_write_npz(
                path,
                X=chosen_X,
                F=reported_objectives(chosen_F, OBJECTIVES[ancestry]),
                objectives=np.array(OBJECTIVES[ancestry]),
                **extra,
            )

    def ensure_cma_ancestors(self) -> None:
        """The EMO-CMA ancestors (ancestors/EMO-CMA.npz) from the MO-CMA-ES source runs, by the
        EMO rule (`emo_ancestors`, source.ancestors). They seed target groups of the run's target
        population (target.population, or the NSGA-II EMO set's size): a non-dominated set
        larger than that is cut to its best by crowding (`cut_to` in the file records the size
        it was cut to, 0 when it was not), a smaller one is filled with random genomes as the
        other seeded starts are."""
        path = self.files.ancestors(CMA_ANCESTRY)
        if path.exists():
            return
        objectives = OBJECTIVES[CMA_ANCESTRY]
        with np.load(self.files.population(f"source-{CMA_ANCESTRY}")) as data:
            X, F = np.array(data["X"]), np.array(data["F"])
        minimised = [reported_objectives(f, objectives) for f in F]
        sizes = union_fronts(list(X), minimised)
        k = self.config.source.fixed_ancestors
        population = self.target_population()
        cut = 0
        if k is None and population is not None and sizes.nondominated > population:
            k = cut = population
        chosen_X, chosen_F = emo_ancestors(list(X), minimised, k=k)
        atomic_write_npz(
            path,
            X=chosen_X,
            F=reported_objectives(chosen_F, objectives),
            objectives=np.array(objectives),
            union_fronts=np.array(sizes.union),
            nondominated=np.array(sizes.nondominated),
            cut_to=np.array(cut),
        )

    def ensure_auto_ancestors(self, group: Group) -> dict[str, Any]:
        """The library set seeding an `auto` group: the one written before (a resume: not
        probed again), or the rule's choice among the run's candidate sets (`auto_candidates`)
        made with this pipeline's evaluator and written by `write_auto_choice`. -> the JSON's
        data. LibraryError as auto_candidates."""
        written = self.auto_choice_made(group)
        if written is not None:
            return written
        from fb_evolution.choice import choose_by_rule

        sets, too_large = self.auto_candidates(group)
        choice = choose_by_rule(
            self.config.ancestor_rule,
            sets,
            group.task,
            self.evaluator,
            self.nsga2_config(group),
            self.config.seed,
        )
        return self.write_auto_choice(group, choice, sets, too_large)

    def auto_choice_made(self, group: Group) -> dict[str, Any] | None:
        """The choice of an `auto` group written before (ancestors/auto-<task>.json and .npz),
        or None when it is still to be made."""
        choice_file = self.files.auto_choice(group.task)
        if choice_file.exists() and self.files.auto_ancestors(group.task).exists():
            written: dict[str, Any] = json.loads(choice_file.read_text())
            return written
        return None

    def auto_candidates(self, group: Group) -> tuple[list[AncestorSet], list[AncestorSet]]:
        """(the library sets of the run's maze an `auto` group may start from, those larger
        than its population). LibraryError if the library is missing, holds no set of this
        maze, or every set is larger than the population."""
        population = int(group.population or 0)
        try:
            sets, too_large = self.candidate_sets(population)
        except LibraryError as error:
            raise LibraryError(f"group {group.name}: {error}") from error
        if not sets:
            sizes = ", ".join(f"{s.name!r} {len(s)}" for s in too_large)
            raise LibraryError(
                f"group {group.name}: every ancestor set of this maze has more genomes than "
                f"target.population {group.population} ({sizes}): start a new run with --set "
                f"target.population={min(len(s) for s in too_large)} (or more)"
            )
        return sets, too_large

    def write_auto_choice(
        self,
        group: Group,
        choice: Choice,
        sets: Sequence[AncestorSet],
        too_large: Sequence[AncestorSet],
    ) -> dict[str, Any]:
        """Write an `auto` group's choice among `sets` (the rule's, however it was evaluated):
        ancestors/auto-<task>.npz (X, F, objectives) and then auto-<task>.json (every probe,
        the choice, the library and its sha256), each atomically. -> the JSON's data."""
        library_path = Path(self.config.ancestor_library or "")
        arena = load_config_arena(self.config)
        by_name = {s.name: s for s in sets}
        chosen_set = by_name.get(choice.chosen)
        record = {
            "group": group.name,
            "task": group.task,
            "rule": self.config.ancestor_rule,
            "chosen": choice.chosen,
            "chosen_ancestry": chosen_set.ancestry if chosen_set else "portfolio",
            "chosen_size": len(choice.seeds),
            "evaluations": choice.evaluations,
            "charged_generations": self.auto_charge(group) if self.config.charge_choice else 0,
            "library": str(library_path.resolve()),
            "library_sha256": file_sha256(library_path),
            "maze_sha256": maze_sha256(arena),
            "arena_sha256": arena.sha256,
            "probes": choice.record.get("probes", []),
            **{k: v for k, v in choice.record.items() if k != "probes"},
            "skipped_larger_than_population": [s.name for s in too_large],
        }
        objectives = chosen_set.objectives if chosen_set else ()
        atomic_write_npz(
            self.files.auto_ancestors(group.task),
            X=choice.seeds,
            F=chosen_set.F if chosen_set else np.zeros((len(choice.seeds), 0)),
            objectives=np.array(objectives),
        )
        # Written last: its presence (with the npz) marks the choice made.
        atomic_write_text(self.files.auto_choice(group.task), json.dumps(record, indent=1))
        return record

    # --- results ---------------------------------------------------------------------------

    def final_target_times(self) -> dict[str, dict[str, list[np.ndarray]]]:
        """ancestry -> task -> per run the final population's target times (for Table 2)."""
        times: dict[str, dict[str, list[np.ndarray]]] = {}
        for group in self.groups:
            if group.stage != "target" or not self.done(group):
                continue
            with np.load(self.files.population(group.name)) as data:
                F = np.array(data["F"])
            times.setdefault(group.ancestry, {})[group.task] = [f[:, 0] for f in F]
        return times

    def best_genomes(self) -> list[tuple[Group, np.ndarray, float]]:
        """Per finished target group: its best genome over all runs and its target time."""
        best = []
        for group in self.groups:
            if group.stage != "target" or not self.done(group):
                continue
            with np.load(self.files.population(group.name)) as data:
                X, F = np.array(data["X"]), np.array(data["F"])
            run, index = np.unravel_index(np.argmin(F[..., 0]), F.shape[:2])
            best.append((group, X[run, index], float(F[run, index, 0])))
        return best


def library_candidates(
    config: ExperimentConfig, population: int
) -> tuple[list[AncestorSet], list[AncestorSet]]:
    """The sets of config's ancestor library on config's maze that can seed a population of
    this size (the candidates of `auto`), and those too large to: a set larger than the
    population is not a candidate. LibraryError if the library holds no set of this maze."""
    if config.ancestor_library is None:
        raise LibraryError("ancestors.library names no ancestor library")
    arena = load_config_arena(config)
    with AncestorLibrary(Path(config.ancestor_library), create=False, readonly=True) as library:
        stored = library.load_all(maze=maze_sha256(arena))
        if not stored:
            raise LibraryError(no_sets_message(library, arena))
    return ([s for s in stored if len(s) <= population], [s for s in stored if len(s) > population])


def write_config(config: ExperimentConfig, run_dir: Path, provenance: dict[str, Any]) -> None:
    """The run's config.yaml and provenance.json (seed, arena file and hash, commit, command,
    and the config itself: its sha256 and values, which `load_recorded_config` checks)."""
    files = RunDirectory(run_dir)
    atomic_write_text(files.config_file, yaml.safe_dump(config.to_dict(), sort_keys=False))
    arena_path = Path(config.arena_file) if config.arena_file else default_arena_path()
    provenance = {
        **provenance,
        "seed": config.seed,
        "arena_file": str(arena_path),
        "arena_sha256": file_sha256(arena_path),
        **config_record(files.config_file, config.to_dict()),
    }
    atomic_write_text(run_dir / "provenance.json", json.dumps(provenance, indent=1))


def load_recorded_config(run_dir: Path) -> ExperimentConfig:
    """The config.yaml of a run that a session continues or reports (evolve --resume, a study's
    experiments, report), refused with a ConfigError naming every changed field when its
    values are no longer those recorded in provenance.json when the run was made
    (provenance.check_config_unchanged): a hand-edited seed or generation count must not mix
    into a run."""
    files = RunDirectory(run_dir)
    config = load_run_config(files.config_file)
    check_config_unchanged(files.config_file, config.to_dict(), files.root / "provenance.json")
    return config


def load_config_arena(config: ExperimentConfig) -> Arena:
    """The arena the config names (the shipped one if none), with the config's task names
    checked against it (`check_tasks`)."""
    arena = load_arena(config.arena_file) if config.arena_file else load_arena()
    check_tasks(config, arena)
    return arena


def check_tasks(config: ExperimentConfig, arena: Arena, source: str = "the run's config") -> None:
    """Every task the config names is one of the arena's: target.tasks, and source.task when
    the run has a source stage. ConfigError naming the task and the arena's tasks otherwise,
    before any evolution (an unknown trail would fail only when its target stage begins)."""
    known = (
        f"the arena {arena.name!r} has the target tasks {', '.join(arena.target_task_names)} "
        f"and the source task(s) {', '.join(arena.source_task_names)}"
    )
    if config.needs_source_stage and config.source.task not in arena.task_names:
        raise ConfigError(source, "source.task", f"unknown task {config.source.task!r}: {known}")
    for i, task in enumerate(config.target.tasks):
        if task not in arena.task_names:
            raise ConfigError(source, f"target.tasks[{i}]", f"unknown task {task!r}: {known}")
