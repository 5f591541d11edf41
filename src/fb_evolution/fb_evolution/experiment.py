"""The experiment's configuration: a preset, a partial override file and `key=value` overrides,
merged and validated into a frozen `ExperimentConfig`."""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from fb_common.config import ConfigError, ConfigReader, load_yaml
from fb_evolution.survival import TIE_RULES, TOURNAMENT_RULES

PRESETS = ("paper", "smoke")
ANCESTRIES = ("EMO", "ESO", "random", "auto", "EMO-CMA")
"""Target-stage starts: the run's own EMO or ESO ancestors, random genomes (the baseline),
`EMO-CMA` (the EMO ancestors of the MO-CMA-ES source runs: only with `mo-cma-es` in
source.algorithms), or `auto`: per task the most related ancestor set of the library
`ancestors.library` (fb_evolution.library, probed at generation 0 on the task)."""
SOURCE_SEEDED = ("EMO", "ESO", "EMO-CMA")
ALGORITHMS = ("nsga2", "mo-cma-es")
"""source.algorithms: the source stage's algorithms. `nsga2` (always: the paper's ESO and EMO
groups) and optionally `mo-cma-es`: a further EMO group `source-EMO-CMA` evolved with
MO-CMA-ES (fb_evolution.mocma) on the same objectives and budget, whose ancestors seed target
groups of ancestry `EMO-CMA`."""
CMA_ANCESTRY = "EMO-CMA"
NONDOMINATED = "nondominated"
"""source.ancestors: the paper's rule, the whole non-dominated set of the union of the EMO runs'
final fronts (its size also sizes the ESO set and, unless target.population is set, the target
population)."""
LEGACY_TIES = "parents"
"""The tie rule of a config file without nsga2.ties: every run made before the option existed
broke survival's ties by index, which keeps the parents (fb_evolution.survival)."""
DEFAULT_TOURNAMENT = "rank"
"""The tournament rule of a config file without nsga2.tournament (every run made before the
option existed compared ranks), and the shipped presets' (the NSGA-II paper's crowded comparison;
fb_evolution.survival.TOURNAMENT_RULES)."""


@dataclass(frozen=True)
class SourceStage:
    """Stage 1: `runs` ESO and `runs` EMO runs on the source task; `ancestors` kept per ancestry:
    "nondominated" (the paper's rule: the whole non-dominated set of the EMO union, and as many
    ESO genomes) or a number k (the k best by rank, then crowding; padded with dominated genomes
    when the non-dominated set is smaller)."""

    task: str
    runs: int
    population: int
    generations: int
    ancestors: int | str
    algorithms: tuple[str, ...] = ("nsga2",)
    """ALGORITHMS; a config file without the key (every run made before it) means [nsga2]."""

    @property
    def mocma(self) -> bool:
        """Whether the source stage also evolves the MO-CMA-ES EMO group (`source-EMO-CMA`)."""
        return "mo-cma-es" in self.algorithms

    @property
    def fixed_ancestors(self) -> int | None:
        """The fixed ancestor-set size, or None under the paper's "nondominated" rule."""
        return None if self.ancestors == NONDOMINATED else int(self.ancestors)


@dataclass(frozen=True)
class TargetStage:
    """Stage 2: `runs` runs per task and ancestry, the population seeded with the ancestors.
    `population` None: the size of the run's EMO ancestor set (known after the source stage).
    `ties` None: survival's tie rule of nsga2.ties; a rule instead changes the target stage's
    alone, so that two runs of one seed share their source stage (and ancestor sets) bit for bit
    and differ only in the target stage's rule."""

    tasks: tuple[str, ...]
    ancestries: tuple[str, ...]
    runs: int
    population: int | None
    generations: int
    ties: str | None = None


@dataclass(frozen=True)
class OperatorSettings:
    """NSGA-II settings: SBX and polynomial mutation, survival's tie rule (`ties`:
    fb_evolution.survival.TIE_RULES) and the mating tournament's rule (`tournament`:
    fb_evolution.survival.TOURNAMENT_RULES)."""

    eta_c: float
    eta_m: float
    p_crossover: float
    p_mutation: float | None
    ties: str = LEGACY_TIES
    tournament: str = DEFAULT_TOURNAMENT


@dataclass(frozen=True)
class ExperimentConfig:
    """Everything that defines a Family Bootstrapping experiment (recorded in the run directory)."""

    seed: int
    arena_file: str | None
    source: SourceStage
    target: TargetStage
    nsga2: OperatorSettings
    record_best_paths: bool
    ancestor_library: str | None = None
    """The ancestor library (SQLite file) that `auto` seeds from; evolve also stores the run's
    own source-stage ancestors in it (config key ancestors.library)."""
    ancestor_rule: str = "probe"
    """How `auto` chooses its seeds (ancestors.rule: fb_evolution.choice.RULES)."""
    charge_choice: bool = False
    """ancestors.charge: the rule's evaluations on the task count against the `auto` run (it
    evolves fb_evolution.choice.charged_generations fewer generations), so that it spends what a
    fixed choice spends. A config file without the key (every run made before it) means false."""

    @property
    def needs_source_stage(self) -> bool:
        """Whether the run evolves a source stage: when EMO or ESO seed a target task, and (as
        always before `auto` existed) whenever `auto` is not among the ancestries; so only a run
        of `auto` (with or without `random`) skips it."""
        ancestries = set(self.target.ancestries)
        return bool(ancestries & set(SOURCE_SEEDED)) or "auto" not in ancestries

    def to_dict(self) -> dict[str, Any]:
        """The plain data of the config file (loads back to the same config)."""
        data = asdict(self)
        data["target"]["tasks"] = list(self.target.tasks)
        data["target"]["ancestries"] = list(self.target.ancestries)
        data["source"]["algorithms"] = list(self.source.algorithms)
        data["record"] = {"best_paths": data.pop("record_best_paths")}
        data["ancestors"] = {
            "library": data.pop("ancestor_library"),
            "rule": data.pop("ancestor_rule"),
            "charge": data.pop("charge_choice"),
        }
        return data


def preset_path(name: str) -> Path:
    """The YAML file of a shipped preset."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; presets: {', '.join(PRESETS)}")
    return Path(str(resources.files("fb_evolution") / "config" / f"{name}.yaml"))


def merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """A deep merge: mappings merge key by key, anything else in `override` replaces."""
    merged = copy.deepcopy(dict(base))
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = merge(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def parse_assignment(text: str) -> dict[str, Any]:
    """`target.generations=50` -> {"target": {"generations": 50}} (the value is read as YAML)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ValueError(f"an override is key=value (e.g. target.generations=50), got {text!r}")
    value_data: Any = yaml.safe_load(value) if value.strip() else None
    *parents, leaf = key.strip().split(".")
    assignment: dict[str, Any] = {leaf: value_data}
    for part in reversed(parents):
        assignment = {part: assignment}
    return assignment


def load_experiment(
    preset: str = "paper",
    config_file: Path | None = None,
    assignments: Sequence[str] = (),
    seed: int | None = None,
) -> ExperimentConfig:
    """The preset, then the config file, then each `key=value`, then `seed` if given."""
    data, source = layered(preset_path(preset), f"preset {preset}", config_file, assignments, seed)
    return parse_experiment(data, source)


def layered(
    base: Path,
    base_name: str,
    config_file: Path | None = None,
    assignments: Sequence[str] = (),
    seed: int | None = None,
) -> tuple[dict[str, Any], str]:
    """A preset file's data with a partial config file, then each `key=value`, then `seed`
    merged over it; -> (data, the name of its source for error messages)."""
    data = load_yaml(base)
    source = base_name
    if config_file is not None:
        override = load_yaml(config_file)
        if override is not None:
            ConfigReader(config_file).mapping(override, "", any_keys=True)
            data = merge(data, override)
        source = str(config_file)
    for text in assignments:
        data = merge(data, parse_assignment(text))
        source = f"{source} with --set overrides"
    if seed is not None:
        data["seed"] = seed
    return data, source


def load_run_config(path: Path) -> ExperimentConfig:
    """The config.yaml a run directory holds."""
    return parse_experiment(load_yaml(path), str(path))


def _ancestors_rule(check: ConfigReader, value: Any) -> int | str:
    if value == NONDOMINATED:
        return NONDOMINATED
    if isinstance(value, str):
        raise check.error(
            "source.ancestors", f"must be {NONDOMINATED} or an integer, got {value!r}"
        )
    return check.integer(value, "source.ancestors", 1, 100_000)


def _algorithms(check: ConfigReader, value: Any) -> tuple[str, ...]:
    names = tuple(
        check.string(a, f"source.algorithms[{i}]", ALGORITHMS)
        for i, a in enumerate(check.sequence(value, "source.algorithms", min_length=1))
    )
    if len(set(names)) != len(names):
        raise check.error("source.algorithms", "must not name an algorithm twice")
    if "nsga2" not in names:
        raise check.error(
            "source.algorithms",
            "must hold nsga2 (the paper's ESO and EMO source groups, whose EMO set "
            "sizes the target population); mo-cma-es adds a further EMO group",
        )
    return names


def parse_experiment(data: Any, source: str) -> ExperimentConfig:
    """Validate plain data into an ExperimentConfig; ConfigError names `source` and the field."""
    check = ConfigReader(source)
    top = check.mapping(
        data,
        "",
        required=("seed", "source", "target", "nsga2", "record"),
        optional=("arena_file", "ancestors"),
    )
    src = check.mapping(
        top["source"],
        "source",
        required=("task", "runs", "population", "generations", "ancestors"),
        optional=("algorithms",),
    )
    tgt = check.mapping(
        top["target"],
        "target",
        required=("tasks", "ancestries", "runs", "population", "generations"),
        optional=("ties",),
    )
    ops = check.mapping(
        top["nsga2"],
        "nsga2",
        required=("eta_c", "eta_m", "p_crossover", "p_mutation"),
        optional=("ties", "tournament"),
    )
    rec = check.mapping(top["record"], "record", required=("best_paths",))
    arena_file = top.get("arena_file")
    if arena_file is not None:
        arena_file = check.string(arena_file, "arena_file")
    anc = check.mapping(
        top.get("ancestors") or {}, "ancestors", optional=("library", "rule", "charge")
    )
    library = anc.get("library")
    if library is not None:
        library = check.string(library, "ancestors.library")
    from fb_evolution.choice import RULES

    rule = check.string(anc.get("rule", "probe"), "ancestors.rule", RULES)
    charge = check.boolean(anc.get("charge", False), "ancestors.charge")
    source_stage = SourceStage(
        task=check.string(src["task"], "source.task"),
        runs=check.integer(src["runs"], "source.runs", 1, 1000),
        population=check.integer(src["population"], "source.population", 4, 100_000),
        generations=check.integer(src["generations"], "source.generations", 1, 1_000_000),
        ancestors=_ancestors_rule(check, src["ancestors"]),
        algorithms=_algorithms(check, src.get("algorithms", ["nsga2"])),
    )
    tasks = tuple(
        check.string(t, f"target.tasks[{i}]")
        for i, t in enumerate(check.sequence(tgt["tasks"], "target.tasks", min_length=1))
    )
    ancestries = tuple(
        check.string(a, f"target.ancestries[{i}]", ANCESTRIES)
        for i, a in enumerate(check.sequence(tgt["ancestries"], "target.ancestries", min_length=1))
    )
    if CMA_ANCESTRY in ancestries and not source_stage.mocma:
        raise check.error(
            f"target.ancestries[{ancestries.index(CMA_ANCESTRY)}]",
            f"{CMA_ANCESTRY} needs the MO-CMA-ES source group: add mo-cma-es to "
            f"source.algorithms (e.g. --set source.algorithms=[nsga2,mo-cma-es])",
        )
    if source_stage.mocma and CMA_ANCESTRY not in ancestries:
        # mo-cma-es on: its ancestors seed every task, listed after the run's other seeded starts
        after = max((i + 1 for i, a in enumerate(ancestries) if a in ("EMO", "ESO")), default=0)
        ancestries = (*ancestries[:after], CMA_ANCESTRY, *ancestries[after:])
    target_stage = TargetStage(
        tasks=tasks,
        ancestries=ancestries,
        runs=check.integer(tgt["runs"], "target.runs", 1, 1000),
        population=None
        if tgt["population"] is None
        else check.integer(tgt["population"], "target.population", 4, 100_000),
        generations=check.integer(tgt["generations"], "target.generations", 1, 1_000_000),
        ties=None
        if tgt.get("ties") is None
        else check.string(tgt["ties"], "target.ties", TIE_RULES),
    )
    if len(set(tasks)) != len(tasks):
        raise check.error("target.tasks", "must not name a task twice")
    if len(set(ancestries)) != len(ancestries):
        raise check.error("target.ancestries", "must not name an ancestry twice")
    if "auto" in ancestries and library is None:
        raise check.error(
            "ancestors.library",
            "target.ancestries holds auto: name the ancestor library (an SQLite "
            "file of fb_evolution.library) that auto seeds from",
        )
    seeded = set(SOURCE_SEEDED) & set(ancestries)
    k = source_stage.fixed_ancestors
    if target_stage.population is None and k is None and not seeded and "auto" in ancestries:
        raise check.error(
            "target.population",
            "is null (the size of the run's ancestor set), but this run has no "
            "source stage: set it, e.g. --set target.population=86",
        )
    if target_stage.population is None and k is not None:
        target_stage = replace(target_stage, population=k)
    if (
        seeded
        and k is not None
        and target_stage.population is not None
        and k > target_stage.population
    ):
        raise check.error(
            "source.ancestors",
            f"must be <= target.population ({target_stage.population}): the "
            f"ancestors seed the target population, got {source_stage.ancestors}",
        )
    if seeded and k is not None and k > source_stage.runs * source_stage.population:
        raise check.error(
            "source.ancestors",
            f"must be <= source.runs x source.population "
            f"({source_stage.runs * source_stage.population}), "
            f"got {source_stage.ancestors}",
        )
    p_mutation = ops["p_mutation"]
    operators = OperatorSettings(
        eta_c=check.number(ops["eta_c"], "nsga2.eta_c", 0.0, 1000.0),
        eta_m=check.number(ops["eta_m"], "nsga2.eta_m", 0.0, 1000.0),
        p_crossover=check.number(ops["p_crossover"], "nsga2.p_crossover", 0.0, 1.0),
        p_mutation=None
        if p_mutation is None
        else check.number(p_mutation, "nsga2.p_mutation", 0.0, 1.0),
        ties=check.string(ops.get("ties", LEGACY_TIES), "nsga2.ties", TIE_RULES),
        tournament=check.string(
            ops.get("tournament", DEFAULT_TOURNAMENT), "nsga2.tournament", TOURNAMENT_RULES
        ),
    )
    seed = check.integer(top["seed"], "seed", 0, 2**63 - 1)
    return ExperimentConfig(
        seed=seed,
        arena_file=arena_file,
        source=source_stage,
        target=target_stage,
        nsga2=operators,
        record_best_paths=check.boolean(rec["best_paths"], "record.best_paths"),
        ancestor_library=library,
        ancestor_rule=rule,
        charge_choice=charge,
    )


__all__ = [
    "ALGORITHMS",
    "ANCESTRIES",
    "CMA_ANCESTRY",
    "LEGACY_TIES",
    "NONDOMINATED",
    "PRESETS",
    "SOURCE_SEEDED",
    "ConfigError",
    "ExperimentConfig",
    "load_experiment",
    "load_run_config",
    "parse_experiment",
    "preset_path",
]
