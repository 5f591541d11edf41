"""Family Bootstrapping across many generated trails: the study (pure library; `study` is its node).

A study is one generated task family (fb_sim.families: N trails of 4 lights that pass the
acceptance test, on one maze, with one source task) and one FB experiment over all of its trails:
the source stage once (ESO, EMO), then every trail from EMO, ESO and random starts (the
experiment preset's numbers, `paper` by default). Then, per trail, the outcome per start and the
trail's relatedness to the source task and to each ancestor set; across trails, the paired tests
of the starts, the correlations of relatedness with convergence, and how often the automatic
choice of ancestors (fb_evolution.library: a generation-0 probe) picks the set that turns out best.

Study directory (every step resumes from its files):
  study.yaml, provenance.json   the study's config and where it came from (seeds, commit)
  family.yaml                   the family (an arena file, its generator seed inside)
  experiment/                   an evolve run directory over every trail (its own README layout)
  library.sqlite                the experiment's EMO and ESO ancestor sets (fb_evolution.library)
  trails/<trail>.md             one results table per trail (P, M, B and spread per start)
  summary.json, summary.md      the study summary (outcomes, tests, relatedness, auto choice)
  relatedness.csv               one row per trail and start: measures and outcomes
  auto-<rule>/                  with auto_rules: an evolve run directory per rule (auto starts)
  timing.json                   wall seconds per part of every `study` session (a resume adds one)
  figures/outcomes.png, figures/relatedness.png
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from fb_common.config import ConfigError, ConfigReader, load_yaml
from fb_common.files import atomic_write_text
from fb_evolution.experiment import ExperimentConfig, layered, merge, parse_experiment
from fb_evolution.experiment import preset_path as experiment_preset_path
from fb_evolution.pipeline import Pipeline
from fb_evolution.provenance import check_config_unchanged, code_state, config_record, numerics
from fb_evolution.stats import (
    format_table2_cell,
    spearman,
    table2_rows,
    wilcoxon_signed_rank,
)
from fb_sim.arena import Arena

STUDY_PRESETS = ("study", "study-quick")
STARTS = ("EMO", "ESO", "random")
PAIRS = (
    ("EMO", "ESO"),
    ("EMO", "random"),
    ("ESO", "random"),
    ("EMO-CMA", "EMO"),
    ("EMO-CMA", "ESO"),
    ("EMO-CMA", "random"),
)
METRICS = ("success_rate", "mean_P", "best_time")
"""Per trail and start: share of runs with a solver; mean over runs of P (%); best time found."""
OUTCOMES = ("first_solver_generation", "final_P")
"""Convergence per trail and start: median over runs of the generation of the first solver
(runs that never solve count as generations + 1); mean over runs of the final P (%)."""


# --------------------------------------------------------------------------- configuration


@dataclass(frozen=True)
class FamilySpec:
    """Where the study's trails come from: an existing family file, or generated."""

    file: str | None
    trails: int
    seed: int
    # fb_sim.families.GeneratorSettings overrides
    settings: dict[str, Any] = field(default_factory=dict)
    source: str = "arena"  # "arena": the base arena's source task; "generated": a new layout
    source_lights: int | None = None  # generated source layout: exactly this many lights


@dataclass(frozen=True)
class SourceSpec:
    """A further source task for the ancestor library: a generated light layout
    (fb_sim.families.generate_source_layout with this seed and number of lights)."""

    name: str
    seed: int
    lights: int | None = None


@dataclass(frozen=True)
class StudyConfig:
    """Everything that defines a study (recorded as study.yaml)."""

    seed: int
    arena_file: str | None  # the base maze (None: fb_sim's shipped arena)
    family: FamilySpec
    preset: str  # the experiment preset the trails are evolved with
    experiment: dict[str, Any]  # overrides merged over the preset (same layout as evolve --config)
    radius: float  # relatedness: m within which a route point counts as covered
    extra_sources: tuple[SourceSpec, ...] = ()
    auto_rules: tuple[str, ...] = ()
    """Rules of the automatic ancestor choice (fb_evolution.choice.RULES) to run as further
    starts `auto-<rule>` on every trail, from the study's library, at the budget of a fixed
    choice (ancestors.charge), after every other experiment is done."""

    def to_dict(self) -> dict[str, Any]:
        return {
            "seed": self.seed,
            "arena_file": self.arena_file,
            "family": asdict(self.family),
            "extra_sources": [asdict(x) for x in self.extra_sources],
            "auto_rules": list(self.auto_rules),
            "experiment": {"preset": self.preset, "overrides": self.experiment},
            "relatedness": {"radius": self.radius},
        }


def study_preset_path(name: str) -> Path:
    if name not in STUDY_PRESETS:
        raise ValueError(f"unknown study preset {name!r}; presets: {', '.join(STUDY_PRESETS)}")
    return Path(str(resources.files("fb_evolution") / "config" / f"{name}.yaml"))


def load_study(
    preset: str = "study",
    config_file: Path | None = None,
    assignments: Sequence[str] = (),
    seed: int | None = None,
) -> StudyConfig:
    """The study preset, then a partial config file, then each `key=value`, then `seed`."""
    data, source = layered(
        study_preset_path(preset), f"study preset {preset}", config_file, assignments, seed
    )
    return parse_study(data, source)


def parse_study(data: Any, source: str) -> StudyConfig:
    """Validate plain data into a StudyConfig; ConfigError names `source` and the field."""
    check = ConfigReader(source)
    top = check.mapping(
        data,
        "",
        required=("seed", "family", "experiment", "relatedness"),
        optional=("arena_file", "extra_sources", "auto_rules"),
    )
    fam = check.mapping(
        top["family"],
        "family",
        required=("file", "trails", "seed"),
        optional=("settings", "source", "source_lights"),
    )
    exp = check.mapping(
        top["experiment"], "experiment", required=("preset",), optional=("overrides",)
    )
    rel = check.mapping(top["relatedness"], "relatedness", required=("radius",))
    arena_file = top.get("arena_file")
    if arena_file is not None:
        arena_file = check.string(arena_file, "arena_file")
    file = fam["file"]
    if file is not None:
        file = check.string(file, "family.file")
    settings = fam.get("settings") or {}
    check.mapping(settings, "family.settings", any_keys=True)
    source_lights = fam.get("source_lights")
    if source_lights is not None:
        source_lights = check.integer(source_lights, "family.source_lights", 1, 1000)
    family = FamilySpec(
        file=file,
        trails=check.integer(fam["trails"], "family.trails", 1, 10_000),
        seed=check.integer(fam["seed"], "family.seed", 0, 2**63 - 1),
        settings=dict(settings),
        source=check.string(fam.get("source", "arena"), "family.source", ("arena", "generated")),
        source_lights=source_lights,
    )
    preset = check.string(exp["preset"], "experiment.preset", ("paper", "smoke"))
    overrides = exp.get("overrides") or {}
    check.mapping(overrides, "experiment.overrides", any_keys=True)
    for key in ("arena_file", "seed"):
        if key in overrides:
            raise check.error(
                f"experiment.overrides.{key}", f"is set by the study (top-level '{key}'), not here"
            )
    if "tasks" in (overrides.get("target") or {}):
        raise check.error(
            "experiment.overrides.target.tasks",
            "the study evolves every trail of its family: do not list tasks",
        )
    extra = []
    for i, item in enumerate(check.sequence(top.get("extra_sources") or [], "extra_sources")):
        path = f"extra_sources[{i}]"
        spec = check.mapping(item, path, required=("name", "seed"), optional=("lights",))
        lights = spec.get("lights")
        extra.append(
            SourceSpec(
                name=check.string(spec["name"], f"{path}.name"),
                seed=check.integer(spec["seed"], f"{path}.seed", 0, 2**63 - 1),
                lights=None if lights is None else check.integer(lights, f"{path}.lights", 1, 1000),
            )
        )
    names = [x.name for x in extra]
    if len(set(names)) != len(names):
        raise check.error("extra_sources", "must not name a source task twice")
    from fb_evolution.choice import RULES

    rules = tuple(
        check.string(r, f"auto_rules[{i}]", RULES)
        for i, r in enumerate(check.sequence(top.get("auto_rules") or [], "auto_rules"))
    )
    if len(set(rules)) != len(rules):
        raise check.error("auto_rules", "must not name a rule twice")
    return StudyConfig(
        extra_sources=tuple(extra),
        auto_rules=rules,
        seed=check.integer(top["seed"], "seed", 0, 2**63 - 1),
        arena_file=arena_file,
        family=family,
        preset=preset,
        experiment=dict(overrides),
        radius=check.number(rel["radius"], "relatedness.radius", 0.0, 1.0, min_inclusive=False),
    )


def experiment_config(
    study: StudyConfig,
    family_file: Path,
    trails: Sequence[str],
    source_task: str | None = None,
    ancestries: Sequence[str] | None = None,
    algorithms: Sequence[str] | None = None,
) -> ExperimentConfig:
    """The FB experiment over every trail of the family: the preset, the study's overrides, the
    family as the arena, the study's seed (and optionally another source task, starts and
    source algorithms)."""
    data = merge(load_yaml(experiment_preset_path(study.preset)), study.experiment)
    data["arena_file"] = str(Path(family_file).resolve())
    data["seed"] = study.seed
    data["target"]["tasks"] = list(trails)
    if source_task is not None:
        data["source"]["task"] = source_task
    if ancestries is not None:
        data["target"]["ancestries"] = list(ancestries)
    if algorithms is not None:
        data["source"]["algorithms"] = list(algorithms)
    return parse_experiment(data, f"study experiment (preset {study.preset} + overrides)")


def experiment_configs(
    study: StudyConfig, family_file: Path, arena: Arena
) -> dict[str, ExperimentConfig]:
    """One experiment per source task of the family, by directory name: "experiment" for the
    preset's source task (every start: EMO, ESO, random, and EMO-CMA when source.algorithms
    has mo-cma-es), "experiment-<source>" for each other source task (NSGA-II's seeded starts
    EMO and ESO only: random starts do not depend on the source task, and one MO-CMA-ES
    ancestry is the study's question about it)."""
    trails = arena.target_task_names
    main = experiment_config(study, family_file, trails)
    if main.source.task not in arena.source_task_names:
        raise ConfigError(
            str(family_file),
            "tasks",
            f"has no source task {main.source.task!r} (the experiment's "
            f"source.task); source tasks: {', '.join(arena.source_task_names)}",
        )
    configs = {"experiment": main}
    seeded = [a for a in main.target.ancestries if a in ("EMO", "ESO")]
    for source in arena.source_task_names:
        if source != main.source.task and seeded:
            configs[f"experiment-{source}"] = experiment_config(
                study, family_file, trails, source, seeded, ("nsga2",)
            )
    return configs


AUTO_PREFIX = "auto-"
"""The directory and start label of a rule's experiment: auto-<rule>."""


def auto_config(
    main: ExperimentConfig, rule: str, library: Path, population: int
) -> ExperimentConfig:
    """The experiment of one automatic-choice rule: every trail of `main` from `auto` alone
    (no source stage), seeded from the study's library by `rule`, at `population` (the main
    experiment's, so the budget of a fixed choice) with the rule's evaluations charged."""
    data = main.to_dict()
    data["target"]["ancestries"] = ["auto"]
    data["target"]["population"] = population
    data["source"]["algorithms"] = ["nsga2"]
    data["ancestors"] = {"library": str(Path(library).resolve()), "rule": rule, "charge": True}
    return parse_experiment(data, f"study experiment {AUTO_PREFIX}{rule}")


def check_rule_budgets(study: StudyConfig) -> None:
    """Before anything is made: every rule of study.auto_rules must leave its runs generations
    to evolve once charged. The library will hold one set per seeded ancestry of each source
    task (EMO, ESO; EMO-CMA of the main one with mo-cma-es), none larger than the population;
    a rule costs at most that many full-size sets' generations
    (fb_evolution.choice.charged_generations). ConfigError naming the rule otherwise."""
    from fb_evolution.choice import charged_generations

    data = merge(load_yaml(experiment_preset_path(study.preset)), study.experiment)
    seeded = [a for a in data["target"]["ancestries"] if a in ("EMO", "ESO")]
    sets = len(seeded) * (1 + len(study.extra_sources)) + (
        "mo-cma-es" in data["source"].get("algorithms", ["nsga2"])
    )
    generations = int(data["target"]["generations"])
    for rule in study.auto_rules:
        cost = charged_generations(rule, [1] * sets, 1)
        if cost >= generations:
            raise ConfigError(
                "study",
                "auto_rules",
                f"the {rule} rule over {sets} ancestor sets costs up to {cost} "
                f"generations, not fewer than target.generations {generations}: "
                f"raise them or leave the rule out",
            )


def family_source_tasks(study: StudyConfig) -> tuple[str, ...]:
    """The source tasks the study's family will have, known before it is made: a given family
    file's own (the file is read and validated), or a generated family's one source task
    (fb_sim.families.SOURCE_TASK); then the study's extra_sources."""
    from fb_sim.arena import load_arena
    from fb_sim.families import SOURCE_TASK

    if study.family.file is not None:
        names: tuple[str, ...] = load_arena(study.family.file).source_task_names
    else:
        names = (SOURCE_TASK,)
    return (*names, *(x.name for x in study.extra_sources if x.name not in names))


def check_experiment(study: StudyConfig) -> None:
    """Before anything is made (the family is generated first, which takes a while): the
    experiment's settings (its preset and study.experiment's overrides, as experiment_config
    reads them) and its source task among the family's source tasks. ConfigError otherwise."""
    from fb_sim.families import trail_names

    config = experiment_config(study, Path("family.yaml"), trail_names(study.family.trails))
    sources = family_source_tasks(study)
    if config.source.task not in sources:
        raise ConfigError(
            f"study experiment (preset {study.preset} + overrides)",
            "source.task",
            f"unknown source task {config.source.task!r}: the study's family has the source "
            f"task(s) {', '.join(sources)}",
        )


def auto_experiment_configs(
    study: StudyConfig, files: StudyDirectory, provenance: Mapping[str, Any]
) -> dict[Path, ExperimentConfig]:
    """Run directory -> config of every rule's experiment (study.auto_rules), once the other
    experiments are done: the library is filled with their sets first, and a directory's
    recorded config is kept (a resume). The population is the main experiment's."""
    if not study.auto_rules:
        return {}
    from fb_evolution.pipeline import load_recorded_config, write_config
    from fb_evolution.study_report import fill_library

    fill_library(files)
    # Only read (its target population): it evaluates nothing, so it is given no evaluator.
    main = Pipeline(
        load_recorded_config(files.experiment),
        files.experiment,
        evaluator=None,  # type: ignore[arg-type]
    )
    population = main.target_population()
    if population is None:
        raise ValueError(f"{files.experiment}: no ancestors yet; the rules run after it")
    configs = {}
    for rule in study.auto_rules:
        run_dir = files.auto_experiment(rule)
        if (run_dir / "config.yaml").exists():
            configs[run_dir] = load_recorded_config(run_dir)
            continue
        config = auto_config(main.config, rule, files.library, population)
        run_dir.mkdir(parents=True, exist_ok=True)
        write_config(config, run_dir, dict(provenance))
        configs[run_dir] = config
    return configs


def start_label(ancestry: str, source_task: str, main_source: str) -> str:
    """How a start is named in the study: "EMO", "ESO", "random" for the main source task,
    "EMO@<source>" for ancestors of another source task."""
    return (
        ancestry
        if source_task == main_source or ancestry == "random"
        else f"{ancestry}@{source_task}"
    )


# --------------------------------------------------------------------------- files


class StudyDirectory:
    """The files of one study (module docstring)."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    @property
    def config_file(self) -> Path:
        return self.root / "study.yaml"

    @property
    def provenance(self) -> Path:
        return self.root / "provenance.json"

    @property
    def family(self) -> Path:
        return self.root / "family.yaml"

    @property
    def experiment(self) -> Path:
        return self.root / "experiment"

    def experiments(self) -> list[Path]:
        """The experiment directories: "experiment" first, then one per further source task."""
        others = sorted(p for p in self.root.glob("experiment-*") if p.is_dir())
        return [self.experiment, *others] if self.experiment.exists() else others

    def auto_experiment(self, rule: str) -> Path:
        """The directory of a rule's experiment (StudyConfig.auto_rules)."""
        return self.root / f"{AUTO_PREFIX}{rule}"

    @property
    def library(self) -> Path:
        return self.root / "library.sqlite"

    @property
    def summary_json(self) -> Path:
        return self.root / "summary.json"

    @property
    def summary_md(self) -> Path:
        return self.root / "summary.md"

    @property
    def relatedness_csv(self) -> Path:
        return self.root / "relatedness.csv"

    @property
    def timing(self) -> Path:
        return self.root / "timing.json"

    @property
    def figures(self) -> Path:
        return self.root / "figures"

    def trail_table(self, trail: str) -> Path:
        return self.root / "trails" / f"{trail}.md"


class SessionTiming:
    """Wall time of one `study` invocation, part by part (`lap`), appended to the study's
    timing.json (`append_to`: a list with one entry per invocation, so a resumed study shows
    every session)."""

    def __init__(self, evaluation: str) -> None:
        import time
        from datetime import UTC, datetime

        self.evaluation = evaluation
        self.started = datetime.now(UTC).isoformat()
        self.clock = time.perf_counter
        self.last = self.clock()
        self.parts: dict[str, float] = {}
        self.outcome = "stopped"

    def lap(self, part: str) -> None:
        """The seconds since the last lap, as `part` (nothing for an empty name)."""
        now = self.clock()
        if part:
            self.parts[part] = round(self.parts.get(part, 0.0) + now - self.last, 1)
        self.last = now

    def append_to(self, path: Path) -> None:
        sessions = json.loads(path.read_text()) if path.exists() else []
        sessions.append(
            {
                "started": self.started,
                **code_state(),  # each session's code: a resumed study may run other code
                "numerics": numerics(),  # and its machine: it may run on another one
                "evaluation": self.evaluation,
                "outcome": self.outcome,
                "seconds": self.parts,
                "total_seconds": round(sum(self.parts.values()), 1),
            }
        )
        atomic_write_text(path, json.dumps(sessions, indent=1))


def write_study_config(
    study: StudyConfig, files: StudyDirectory, provenance: dict[str, Any]
) -> None:
    """The study's study.yaml and provenance.json, which records the config too (its sha256 and
    values, provenance.config_record) for `load_study_dir` to check."""
    atomic_write_text(files.config_file, yaml.safe_dump(study.to_dict(), sort_keys=False))
    provenance = {**provenance, **config_record(files.config_file, study.to_dict())}
    atomic_write_text(files.provenance, json.dumps(provenance, indent=1))


def load_study_dir(root: Path) -> StudyConfig:
    """The study.yaml of a study directory, refused (ConfigError naming the fields) when its
    values are no longer those recorded when the study was made
    (provenance.check_config_unchanged)."""
    files = StudyDirectory(root)
    if not files.config_file.exists():
        raise ConfigError(str(root), "study.yaml", "no study here (not a study directory)")
    study = parse_study(load_yaml(files.config_file), str(files.config_file))
    check_config_unchanged(files.config_file, study.to_dict(), files.provenance)
    return study


def prepare_family(
    study: StudyConfig, files: StudyDirectory, progress: Callable[[str], None] | None = None
) -> Path:
    """The study's family file: copied from family.file, or generated (once; kept on resume)."""
    if files.family.exists():
        return files.family
    from fb_sim.arena import load_arena
    from fb_sim.families import (
        generate_family,
        generate_source_layout,
        load_generator_settings,
        trail_names,
    )
    from fb_sim.family_file import write_family

    if study.family.file is not None:
        arena = load_arena(study.family.file)  # validates it
        if not arena.target_task_names or not arena.source_task_names:
            raise ConfigError(
                study.family.file, "tasks", "a study's family needs a source task and target trails"
            )
        text = Path(study.family.file).read_text()
        missing = [x for x in study.extra_sources if x.name not in arena.task_names]
        if missing:
            text = with_extra_sources(
                text,
                arena,
                missing,
                load_generator_settings(overrides=study.family.settings),
                generate_source_layout,
            )
            load_arena_text(text, str(files.family))
        atomic_write_text(files.family, text)
        return files.family

    base = load_arena(study.arena_file)
    settings = load_generator_settings(overrides=study.family.settings)
    source_lights = None
    if study.family.source == "generated":
        source_lights = generate_source_layout(
            base, study.family.seed, settings, lights=study.family.source_lights
        )
    taken = [*base.task_names, *trail_names(study.family.trails)]
    clashes = [x.name for x in study.extra_sources if x.name in taken]
    if clashes:
        raise ConfigError(
            "study",
            "extra_sources",
            f"{', '.join(clashes)} clashes with a task "
            f"of the arena or a trail ({taken[0]}, ..., {taken[-1]})",
        )
    family = generate_family(
        base,
        study.family.trails,
        study.family.seed,
        settings,
        source_lights=source_lights,
        progress=progress,
    )
    if study.extra_sources:
        family = dataclasses.replace(
            family,
            extra_sources=tuple(
                (x.name, generate_source_layout(base, x.seed, settings, lights=x.lights))
                for x in study.extra_sources
            ),
        )
    write_family(files.family, family)
    return files.family


def with_extra_sources(
    text: str,
    arena: Arena,
    extra: Sequence[SourceSpec],
    settings: Any,
    layout: Callable[..., npt.NDArray[np.float64]],
) -> str:
    """A family file's text with further source tasks added after its own source tasks (each a
    generated layout, `layout` = fb_sim.families.generate_source_layout, as for a generated
    family); the file's header comments are kept and one line says what was added."""
    data = yaml.safe_load(text)
    header = [line for line in text.splitlines() if line.startswith("#")]
    tasks: dict[str, Any] = {}
    for name, task in data["tasks"].items():
        if task.get("kind") == "target" and extra:
            for x in extra:
                lights = layout(arena, x.seed, settings, lights=x.lights)
                tasks[x.name] = {
                    "kind": "source",
                    "description": f"{len(lights)} lights on "
                    f"(a further generated source layout, seed {x.seed}; added by "
                    f"the study)",
                    "lights": [[round(float(v), 6) for v in p] for p in lights],
                }
            extra = ()
        tasks[name] = task
    data["tasks"] = tasks
    added = ", ".join(x for x in tasks if x not in arena.task_names)
    header.append(
        f"# The study added the source task(s) {added} to the family file it was given "
        f"(the trails are unchanged)."
    )
    return "\n".join(header) + "\n" + yaml.safe_dump(data, sort_keys=False, default_flow_style=None)


def load_arena_text(text: str, name: str) -> Arena:
    """An arena from a file's text (validated as load_arena validates a file)."""
    import tempfile

    from fb_sim.arena import load_arena

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / Path(name).name
        path.write_text(text)
        return load_arena(path)


# --------------------------------------------------------------------------- outcomes


@dataclass(frozen=True)
class TrailOutcome:
    """One start on one trail, over its runs (from the experiment's results files)."""

    trail: str
    start: str
    runs: int
    generations: int
    success_rate: float  # share of runs with at least one solver at the end
    mean_P: float  # mean over runs of the % of the final population solving
    best_time: float  # best target time over all runs (1: never solved)
    first_solver_generation: float  # median over runs; runs never solving count generations + 1
    first_solver_per_run: tuple[int | None, ...]

    @property
    def final_P(self) -> float:
        return self.mean_P


def trail_outcome(result: Mapping[str, Any]) -> TrailOutcome:
    """A TrailOutcome from a target group's results JSON (pipeline.finish_group)."""
    solved = np.asarray(result["solved_fraction_per_run"], dtype=np.float64)
    best = np.asarray(result["best_per_run"], dtype=np.float64)
    firsts = tuple(result["first_solver_generation_per_run"])
    generations = int(result["generations"])
    censored = [generations + 1 if g is None else int(g) for g in firsts]
    return TrailOutcome(
        trail=result["task"],
        start=result["ancestry"],
        runs=int(result["runs"]),
        generations=generations,
        success_rate=float((solved > 0).mean()),
        mean_P=float(100.0 * solved.mean()),
        best_time=float(best.min()),
        first_solver_generation=float(np.median(censored)),
        first_solver_per_run=firsts,
    )


def collect_outcomes(
    pipeline: Pipeline,
    main_source: str | None = None,
    into: dict[str, dict[str, TrailOutcome]] | None = None,
    label: str | None = None,
) -> dict[str, dict[str, TrailOutcome]]:
    """start label -> trail -> outcome, for every finished target group of one experiment
    (labels by start_label against `main_source`, default the experiment's own source task,
    or `label` for all of them), added to `into` if given."""
    out = {} if into is None else into
    main = pipeline.config.source.task if main_source is None else main_source
    for group in pipeline.groups:
        if group.stage != "target" or not pipeline.done(group):
            continue
        result = json.loads(pipeline.files.results(group.name).read_text())
        name = label or start_label(group.ancestry, pipeline.config.source.task, main)
        out.setdefault(name, {})[group.task] = dataclasses.replace(
            trail_outcome(result), start=name
        )
    return out


def start_summary(outcomes: Mapping[str, TrailOutcome]) -> dict[str, float | int]:
    """Across trails, for one start: the mean of each per-trail metric and trail counts."""
    values = list(outcomes.values())
    return {
        "trails": len(values),
        "trails_solved_in_some_run": sum(o.success_rate > 0 for o in values),
        "trails_solved_in_every_run": sum(o.success_rate == 1 for o in values),
        "success_rate": float(np.mean([o.success_rate for o in values])),
        "mean_P": float(np.mean([o.mean_P for o in values])),
        "median_best_time": float(np.median([o.best_time for o in values])),
    }


def paired_tests(
    outcomes: Mapping[str, Mapping[str, TrailOutcome]],
    pairs: Sequence[tuple[str, str]] = PAIRS,
    metrics: Sequence[str] = METRICS,
) -> list[dict[str, Any]]:
    """Wilcoxon signed-rank across trails (paired by trail), per pair of starts and metric.

    Effect size: matched-pairs rank-biserial correlation, > 0 when the first start's values
    are larger (for best_time: slower). Trails missing a start are left out of that pair."""
    rows = []
    for a, b in pairs:
        if a not in outcomes or b not in outcomes:
            continue
        trails = [t for t in outcomes[a] if t in outcomes[b]]
        if not trails:
            continue
        for metric in metrics:
            va = [getattr(outcomes[a][t], metric) for t in trails]
            vb = [getattr(outcomes[b][t], metric) for t in trails]
            test = wilcoxon_signed_rank(va, vb)
            rows.append(
                {
                    "a": a,
                    "b": b,
                    "metric": metric,
                    "trails": len(trails),
                    "mean_a": float(np.mean(va)),
                    "mean_b": float(np.mean(vb)),
                    "a_better": sum(_better(metric, x, y) for x, y in zip(va, vb, strict=True)),
                    "b_better": sum(_better(metric, y, x) for x, y in zip(va, vb, strict=True)),
                    "W": test.statistic,
                    "p_value": test.p_value,
                    "effect_size": test.effect_size,
                }
            )
    return rows


def _better(metric: str, x: float, y: float) -> bool:
    return x < y if metric == "best_time" else x > y


def best_start(
    outcomes: Mapping[str, Mapping[str, TrailOutcome]], trail: str, starts: Sequence[str]
) -> str | None:
    """The start that turned out best on a trail: most runs solving, then higher mean P, then
    the faster best time; None when the leading starts tie on all three."""
    keyed = sorted(
        (
            (
                outcomes[s][trail].success_rate,
                outcomes[s][trail].mean_P,
                -outcomes[s][trail].best_time,
            ),
            s,
        )
        for s in starts
        if s in outcomes and trail in outcomes[s]
    )
    if not keyed:
        return None
    if len(keyed) > 1 and keyed[-1][0] == keyed[-2][0]:
        return None
    return keyed[-1][1]


def best_fixed(
    outcomes: Mapping[str, Mapping[str, TrailOutcome]], fixed: Sequence[str]
) -> str | None:
    """The fixed choice that did best across trails: the highest mean success rate, then the
    higher mean P, then the earlier in `fixed`."""
    ranked = sorted(
        (-start_summary(outcomes[s])["success_rate"], -start_summary(outcomes[s])["mean_P"], i, s)
        for i, s in enumerate(fixed)
        if outcomes.get(s)
    )
    return ranked[0][3] if ranked else None


def rule_summary(
    rule: str,
    outcomes: Mapping[str, Mapping[str, TrailOutcome]],
    choices: Mapping[str, Mapping[str, Any]],
    set_starts: Mapping[str, str],
    fixed: Sequence[str],
) -> dict[str, Any]:
    """How one automatic-choice rule did against the fixed choices (`fixed`: the starts that
    are library sets): its paired test against the best fixed choice (`best_fixed`, every
    metric), and on how many trails its pick was the best fixed start (`best_start`; trails
    where the leading fixed starts tie are not counted). `choices`: trail -> the rule's
    auto-<trail>.json; a portfolio's pick is the set that gave it the most seeds."""
    label = f"{AUTO_PREFIX}{rule}"
    best = best_fixed(outcomes, fixed)
    per_trail, agreed, decided = {}, 0, 0
    for trail, choice in sorted(choices.items()):
        if "counts" in choice:
            names = [p["name"] for p in choice["probes"]]
            picked = names[int(np.argmax(choice["counts"]))]
        else:
            picked = choice["chosen"]
        picked_start = set_starts.get(picked, picked)
        winner = best_start(outcomes, trail, fixed)
        per_trail[trail] = {
            "chosen": choice["chosen"],
            "picked_start": picked_start,
            "best_start": winner,
            "evaluations": choice.get("evaluations"),
            "charged_generations": choice.get("charged_generations"),
        }
        if winner is not None:
            decided += 1
            agreed += picked_start == winner
    return {
        "rule": rule,
        "start": label,
        "best_fixed": best,
        "summary": start_summary(outcomes[label]) if label in outcomes else {},
        "tests_vs_best_fixed": paired_tests(outcomes, [(label, best)]) if best else [],
        "decided": decided,
        "picked_best": agreed,
        "picks": {
            s: sum(e["picked_start"] == s for e in per_trail.values())
            for s in dict.fromkeys(e["picked_start"] for e in per_trail.values())
        },
        "per_trail": per_trail,
    }


# --------------------------------------------------------------------------- relatedness


def correlation_rows(
    measures: Mapping[str, Mapping[str, Any]],
    outcomes: Mapping[str, Mapping[str, TrailOutcome]],
    sources: Mapping[str, str],
) -> list[dict[str, Any]]:
    """Spearman correlation across trails of each measure with each convergence outcome, per
    start: the structural measures against the start's source task, and for a seeded start its
    own set's behavioural measures.

    measures: trail -> {"structural": {source task: {name: value}}, "behavioural": {start:
    {name: value}}} (relatedness.trail_measures); sources: start -> its source task."""
    rows = []
    for start in outcomes:
        trails = [t for t in outcomes[start] if t in measures]
        if len(trails) < 3 or start not in sources:
            continue
        columns: dict[str, list[float]] = {}
        structural = [measures[t]["structural"][sources[start]] for t in trails]
        for name in structural[0]:
            columns[name] = [m[name] for m in structural]
        if start in measures[trails[0]]["behavioural"]:
            for name in measures[trails[0]]["behavioural"][start]:
                columns[name] = [measures[t]["behavioural"][start][name] for t in trails]
        for outcome in OUTCOMES:
            ys = [getattr(outcomes[start][t], outcome) for t in trails]
            for name, xs in columns.items():
                c = spearman(xs, ys)
                rows.append(
                    {
                        "start": start,
                        "measure": name,
                        "outcome": outcome,
                        "rho": c.rho,
                        "p_value": c.p_value,
                        "trails": c.n,
                    }
                )
    return rows


def study_pairs(starts: Sequence[str]) -> list[tuple[str, str]]:
    """The pairs the study tests: EMO vs ESO, each vs random, EMO vs ESO of every other source
    task, and each seeded start of the main source task vs the same ancestry from another."""
    pairs = [p for p in PAIRS if p[0] in starts and p[1] in starts]
    others = sorted({s.split("@")[1] for s in starts if "@" in s})
    pairs += [
        (f"EMO@{x}", f"ESO@{x}") for x in others if f"EMO@{x}" in starts and f"ESO@{x}" in starts
    ]
    pairs += [(s.split("@")[0], s) for s in starts if "@" in s and s.split("@")[0] in starts]
    return pairs


def ordered_starts(starts: Sequence[str]) -> list[str]:
    """EMO, ESO, random first, then the other source tasks' starts in name order, then the
    automatic choice's rules."""
    fixed = sorted(s for s in starts if s not in STARTS and not s.startswith(AUTO_PREFIX))
    return (
        [s for s in STARTS if s in starts]
        + fixed
        + sorted(s for s in starts if s.startswith(AUTO_PREFIX))
    )


# --------------------------------------------------------------------------- writing


def trail_table_markdown(
    times: Mapping[str, Mapping[str, Sequence[Any]]],
    trail: str,
    outcomes: Mapping[str, Mapping[str, TrailOutcome]],
) -> str:
    """The per-trail results table: Table 2's rows and spread for each start (times: start ->
    trail -> per-run final target times, as Pipeline.final_target_times), and the convergence
    figures."""
    times = {a: {trail: per_task[trail]} for a, per_task in times.items() if trail in per_task}
    rows = table2_rows(times, [trail])
    names = list(dict.fromkeys(str(r["row"]) for r in rows))
    by_start: dict[str, dict[str, Any]] = {}
    for r in rows:
        by_start.setdefault(str(r["ancestry"]), {})[str(r["row"])] = r[trail]
    lines = [
        f"# Trail {trail}",
        "",
        "Table 2's figures per start (P, M, B pooled over the runs' final populations; "
        "spread of the per-run P; runs with a solver), then the convergence.",
        "",
        "| start | " + " | ".join(names) + " |",
        "|---|" + "---:|" * len(names),
    ]
    for start in ordered_starts(list(by_start)):
        lines.append(
            f"| {start} | "
            + " | ".join(format_table2_cell(n, by_start[start].get(n)) for n in names)
            + " |"
        )
    lines += [
        "",
        "| start | runs solving | mean P % | best time | first solver: median generation "
        "(never-solving runs count generations + 1) | first solver in the solving runs |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for start in ordered_starts(list(outcomes)):
        o = outcomes[start].get(trail)
        if o is None:
            continue
        first = "never" if o.success_rate == 0 else f"{o.first_solver_generation:g}"
        solving = (
            ", ".join(str(g) for g in sorted(g for g in o.first_solver_per_run if g is not None))
            or "–"
        )
        best = "–" if o.best_time >= 1 else f"{o.best_time:.3f}"
        lines.append(
            f"| {start} | {round(o.success_rate * o.runs)}/{o.runs} | {o.mean_P:.1f} | "
            f"{best} | {first} | {solving} |"
        )
    return "\n".join(lines) + "\n"


def _fmt(value: Any, digits: int = 3) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        if math.isnan(value):
            return "–"
        return f"{value:.{digits}g}"
    return str(value)


OUTCOME_TITLES = {
    "first_solver_generation": "generation of the first solver (median over runs)",
    "final_P": "final P (mean over runs)",
}


def correlation_tables(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """The correlation rows as one markdown matrix per outcome: measures x starts."""
    lines: list[str] = []
    for outcome, title in OUTCOME_TITLES.items():
        chosen = [r for r in rows if r["outcome"] == outcome]
        if not chosen:
            continue
        starts = ordered_starts(list(dict.fromkeys(r["start"] for r in chosen)))
        measures = list(dict.fromkeys(r["measure"] for r in chosen))
        cell = {(r["measure"], r["start"]): r for r in chosen}
        lines += [
            f"**{title}**",
            "",
            "| measure | " + " | ".join(starts) + " |",
            "|---|" + "---:|" * len(starts),
        ]
        for measure in measures:
            cells = []
            for start in starts:
                r = cell.get((measure, start))
                cells.append(
                    ""
                    if r is None
                    else "–"
                    if r["rho"] is None
                    else f"{r['rho']:+.2f} ({_fmt(r['p_value'], 2)})"
                )
            lines.append(f"| {measure} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def summary_markdown(summary: Mapping[str, Any]) -> str:
    """The study summary in words and tables (summary.md)."""
    lines = [f"# Study over {summary['trails']} generated trails", ""]
    p = summary["provenance"]
    lines += [
        f"Family `{summary['family']['name']}` (sha256 `{summary['family']['sha256'][:12]}…`"
        f", generator seed {summary['family']['generator_seed']}); evolution seed "
        f"{summary['seed']}; commit `{p.get('commit', 'unknown')}`; command "
        f"`{' '.join(p.get('command', []))}`.",
        "",
    ]
    lines += [
        "## Outcomes per start, across trails",
        "",
        "| start | trails | solved in some run | solved in every run | mean success rate "
        "| mean P % | median best time |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for start, s in summary["starts"].items():
        lines.append(
            f"| {start} | {s['trails']} | {s['trails_solved_in_some_run']} | "
            f"{s['trails_solved_in_every_run']} | {s['success_rate']:.2f} | "
            f"{s['mean_P']:.1f} | {s['median_best_time']:.3f} |"
        )
    lines += [
        "",
        "## Paired tests across trails (Wilcoxon signed-rank, two-sided)",
        "",
        "Effect: matched-pairs rank-biserial correlation, > 0 when the first start's value "
        "is larger (for best time: slower). Wins: trails where each start is better.",
        "",
        "| a | b | metric | mean a | mean b | wins a | wins b | W | p | effect |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in summary["paired_tests"]:
        lines.append(
            f"| {r['a']} | {r['b']} | {r['metric']} | {r['mean_a']:.3g} | "
            f"{r['mean_b']:.3g} | {r['a_better']} | {r['b_better']} | "
            f"{r['W']:.1f} | {r['p_value']:.3g} | {r['effect_size']:+.2f} |"
        )
    auto = summary["auto_choice"]
    share = f" ({auto['agreed'] / auto['decided']:.0%})" if auto["decided"] else ""
    lines += [
        "",
        "## Automatic choice of ancestors (generation-0 probe)",
        "",
        f"Sets in the library: {', '.join(f'`{n}`' for n in auto['sets'])}. On "
        f"{auto['decided']} trails one seeded start turned out best (most runs solving, "
        f"then mean P, then best time); the probe's pick was that start on "
        f"{auto['agreed']} of them{share}. Trails where the best seeded starts tie: "
        f"{auto['ties']}. Picks per start: "
        + ", ".join(f"{k} {v}" for k, v in auto.get("picks", {}).items())
        + ". "
        "For comparison, a fixed choice is right on as many trails as that start was "
        "best: " + ", ".join(f"{k} {v}" for k, v in auto.get("best_counts", {}).items()) + ".",
        "",
    ]
    for r in summary.get("auto_rules", []):
        lines += [f"## Automatic choice: rule `{r['rule']}` (start `{r['start']}`)", ""]
        if not r["summary"]:
            lines += ["Not evolved yet.", ""]
            continue
        evaluations = sorted({e["evaluations"] for e in r["per_trail"].values()})
        charged = sorted({e["charged_generations"] for e in r["per_trail"].values()})
        lines += [
            f"Evaluations before the run proper per trail: "
            f"{', '.join(str(e) for e in evaluations)} (charged: "
            f"{', '.join(str(c) for c in charged)} generations fewer). Mean success "
            f"rate {r['summary']['success_rate']:.2f}; the best fixed choice across "
            f"these trails is `{r['best_fixed']}`. The rule's pick was the best fixed "
            f"start on {r['picked_best']} of {r['decided']} trails where one fixed start "
            f"was best. Picks: " + ", ".join(f"{k} {v}" for k, v in r["picks"].items()) + ".",
            "",
            "| metric | mean rule | mean best fixed | wins rule | wins fixed | W | p | effect |",
            "|---|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for t in r["tests_vs_best_fixed"]:
            lines.append(
                f"| {t['metric']} | {t['mean_a']:.3g} | {t['mean_b']:.3g} | "
                f"{t['a_better']} | {t['b_better']} | {t['W']:.1f} | "
                f"{t['p_value']:.3g} | {t['effect_size']:+.2f} |"
            )
        lines.append("")
    lines += [
        "## Relatedness and convergence (Spearman across trails)",
        "",
        "rho (p) of each measure with the convergence of each start, across trails; – "
        "where a column is constant (rho undefined). Structural measures are against "
        "the start's own source task; behavioural ones are its own ancestor set's.",
        "",
    ]
    lines += correlation_tables(summary["correlations"])
    lines += ["", "Figures: " + ", ".join(f"`{f}`" for f in summary["figures"]), ""]
    return "\n".join(lines)


def write_relatedness_csv(
    path: Path,
    measures: Mapping[str, Mapping[str, Any]],
    outcomes: Mapping[str, Mapping[str, TrailOutcome]],
    sources: Mapping[str, str],
) -> None:
    """One row per trail and start: its structural measures (against the start's source task),
    its set's behavioural ones (seeded starts) and its outcome."""
    rows = []
    for start in ordered_starts(list(outcomes)):
        for trail, o in outcomes[start].items():
            row: dict[str, Any] = {
                "trail": trail,
                "start": start,
                "source_task": sources.get(start, ""),
            }
            row |= measures[trail]["structural"].get(sources.get(start, ""), {})
            row |= measures[trail]["behavioural"].get(start, {})
            row |= {
                "success_rate": o.success_rate,
                "mean_P": o.mean_P,
                "best_time": o.best_time,
                "first_solver_generation": o.first_solver_generation,
            }
            rows.append(row)
    names = list(dict.fromkeys(k for row in rows for k in row))
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=names)
        writer.writeheader()
        writer.writerows(rows)


__all__ = [
    "AUTO_PREFIX",
    "METRICS",
    "OUTCOMES",
    "PAIRS",
    "STARTS",
    "STUDY_PRESETS",
    "FamilySpec",
    "SessionTiming",
    "SourceSpec",
    "StudyConfig",
    "StudyDirectory",
    "TrailOutcome",
    "auto_config",
    "auto_experiment_configs",
    "best_fixed",
    "best_start",
    "check_rule_budgets",
    "collect_outcomes",
    "correlation_rows",
    "experiment_config",
    "experiment_configs",
    "load_study",
    "load_study_dir",
    "ordered_starts",
    "paired_tests",
    "parse_study",
    "prepare_family",
    "rule_summary",
    "start_label",
    "start_summary",
    "study_pairs",
    "summary_markdown",
    "trail_outcome",
    "trail_table_markdown",
    "write_relatedness_csv",
    "write_study_config",
]
