"""`verify RUN_DIR [GROUP ...]`: does a finished run reproduce bit for bit on this machine?

Re-runs the named groups (default: every finished target group) of a run directory from its
own config.yaml (seed included) with the pipeline's own code (`Pipeline.run_groups`, the fast
engine in-process: the numbers the simulator nodes and Dask workers give), in a temporary
directory, never writing to RUN_DIR. Target groups start from the run's saved ancestor sets (and
its saved `auto` choices); the source stage, the expensive part, is re-run only with
`--source`, and then the target groups start from the re-derived ancestors.

Per group it compares the saved populations/<group>.npz with the re-run's: the per-generation
history (best, mean, solved per run) and the final genomes X and objectives F, bit for bit, and
prints "reproduced bit for bit" or, per run that differs, the first generation it differs at.
The ancestor sets are checked too: re-derived from the saved source populations (or from the
re-run ones with --source) by the run's own rule, and their fingerprints
(fb_evolution.fingerprints) compared with the saved sets'; every saved file is also compared
with the fingerprint summary.json recorded, when it has one.

A *published* run folder (docs/results/...: config.yaml, provenance.json, summary.json with its
`fingerprints`, results/*.json, ancestors/*.npz, and no populations/ directory) is verified by
fingerprint: a group is finished when summary.json records its population's fingerprint, and
its re-run's fingerprint is compared with that one (with, when they differ, the runs whose
results/<group>.json values differ). Without --source the saved ancestor sets, which cannot be
re-derived there, are compared with summary.json's fingerprints; with --source they are
re-derived from the re-run source stage and compared with the saved sets and summary.json's.

Exit 0: everything reproduced; 1: something differs (or a failure at run time); 2: bad input
(not a run directory, an unknown or unfinished group, a group of a published folder whose
fingerprint summary.json does not record, a source group without --source), one line on
stderr. Ctrl-C stops cleanly (the temporary directory is removed). No ROS needed.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shutil
import signal
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fb_common.cli import RUNTIME_ERROR, USAGE_ERROR, OneLineParser, report_error
from fb_common.config import ConfigError
from fb_evolution.evaluation import Evaluator
from fb_evolution.experiment import ExperimentConfig, load_run_config
from fb_evolution.fingerprints import ANCESTOR_FILES, ancestor_files, file_fingerprint
from fb_evolution.pipeline import (
    HISTORY,
    GenerationReport,
    Group,
    LocalEvaluator,
    Pipeline,
    RunDirectory,
    StopRequested,
    cohorts,
    file_sha256,
    load_config_arena,
)
from fb_evolution.provenance import code_state, numerics
from fb_evolution.stop_signals import StopSignals

PROG = "verify"


class BadInput(ValueError):
    """The command line names no run, or a group verify cannot re-run (exit 2)."""


class _NoEvaluation:
    def evaluate(self, task: str, genomes: np.ndarray) -> Any:
        raise RuntimeError("verify reads the saved run here; it does not evaluate")


class RecordedPipeline(Pipeline):
    """A Pipeline whose `auto` groups take the generations charged for their choice from the
    run's recorded choice (RUN_DIR/ancestors/auto-<task>.json), so neither reading the run's
    plan nor re-running it needs the ancestor library."""

    def __init__(
        self,
        config: ExperimentConfig,
        run_dir: Path,
        recorded: Path,
        evaluator: Evaluator,
        **kw: Any,
    ) -> None:
        super().__init__(config, run_dir, evaluator, **kw)
        self.recorded = RunDirectory(recorded)

    def auto_charge(self, group: Group) -> int:
        choice = self.recorded.auto_choice(group.task)
        if choice.exists():
            return int(json.loads(choice.read_text()).get("charged_generations", 0))
        return super().auto_charge(group)


@dataclass
class Outcome:
    """What verify found for one thing it checked (a group or an ancestor set)."""

    name: str
    same: bool
    detail: str
    notes: list[str] = field(default_factory=list)
    verdict: str = "reproduced bit for bit"
    """What `same` is called (a set that is not re-made is only compared with the record)."""

    def line(self) -> str:
        verdict = self.verdict if self.same else "differs"
        return (
            f"{self.name}: {verdict}"
            + (f" ({self.detail})" if self.detail else "")
            + "".join(f"; {note}" for note in self.notes)
        )


def _bits(array: np.ndarray) -> np.ndarray:
    """`array` as bytes per leading index: (n0, n1, bytes) for an array (n0, n1, ...), so that
    two arrays compare bit for bit (NaNs by their bits, -0.0 unlike 0.0)."""
    contiguous = np.ascontiguousarray(array)
    return contiguous.view(np.uint8).reshape(*contiguous.shape[:2], -1)


def compare_populations(saved: Path, rerun: Path) -> tuple[bool, str]:
    """Compare two population files (populations/<group>.npz) bit for bit: the history of each
    run, generation by generation, then the final X and F. -> (all the same, what differs: per
    run the first generation (1-based) whose best, mean or solved differ, and the runs whose
    final genomes or objectives differ)."""
    with np.load(saved) as a, np.load(rerun) as b:
        mine = {k: np.array(a[k]) for k in a.files}
        theirs = {k: np.array(b[k]) for k in b.files}
    problems: list[str] = []
    first: dict[int, int] = {}
    for name in HISTORY:
        key = f"history_{name}"
        if key not in mine or key not in theirs:
            continue
        x, y = mine[key], theirs[key]  # (generations, runs, ...)
        if x.shape != y.shape or x.dtype != y.dtype:
            problems.append(f"{key} is {x.dtype}{x.shape} saved, {y.dtype}{y.shape} re-run")
            continue
        differs = (_bits(x) != _bits(y)).any(axis=2)  # (generations, runs)
        for r in map(int, np.flatnonzero(differs.any(axis=0))):
            generation = int(np.argmax(differs[:, r])) + 1
            first[r] = min(first.get(r, generation), generation)
    final: dict[int, list[str]] = {}
    for key in ("X", "F"):
        x, y = mine[key], theirs[key]  # (runs, population, ...)
        if x.shape != y.shape or x.dtype != y.dtype:
            problems.append(f"{key} is {x.dtype}{x.shape} saved, {y.dtype}{y.shape} re-run")
            continue
        for r in map(int, np.flatnonzero((_bits(x) != _bits(y)).any(axis=(1, 2)))):
            final.setdefault(r, []).append(key)
    for run in sorted(set(first) | set(final)):
        verb = "differs" if len(final.get(run, [])) == 1 else "differ"
        ends = f"final {' and '.join(final[run])} {verb}" if run in final else ""
        if run in first:
            problems.append(
                f"run {run} from generation {first[run]}" + (f", {ends}" if ends else "")
            )
        else:
            problems.append(f"run {run}: {ends}, its history does not")
    return not problems, "; ".join(problems)


def _fingerprint_entry(fingerprints: Any, name: str) -> dict[str, Any] | None:
    """The run's entry of a summary's `fingerprints`: the section itself for a run's summary
    ({"rule", "ancestors", "populations"}), or for a study's (one such section per experiment
    directory, by name) the one named `name`, or its only one; None if there is none."""
    if not isinstance(fingerprints, dict):
        return None
    if "ancestors" in fingerprints or "populations" in fingerprints:
        return fingerprints
    entries = {k: v for k, v in fingerprints.items() if isinstance(v, dict)}
    if name in entries:
        return entries[name]
    return next(iter(entries.values())) if len(entries) == 1 else None


def _recorded_fingerprints(run_dir: Path) -> dict[str, dict[str, str]]:
    """The fingerprints (ancestors, populations) recorded for the run: its summary.json's, or
    for an experiment of a study (which writes no summary of its own) the study summary's
    entry for it, by the directory's name (also when the study's summary.json was published
    beside the experiment's files); empty ones for a run whose summary predates them (or has
    none yet)."""
    recorded: dict[str, Any] | None = None
    own, parent = run_dir / "summary.json", run_dir.parent / "summary.json"
    if own.exists():
        recorded = _fingerprint_entry(
            json.loads(own.read_text()).get("fingerprints"), run_dir.resolve().name
        )
    elif parent.exists():
        fingerprints = json.loads(parent.read_text()).get("fingerprints")
        if isinstance(fingerprints, dict) and isinstance(fingerprints.get(run_dir.name), dict):
            recorded = fingerprints[run_dir.name]
    recorded = recorded or {}
    return {k: dict(recorded.get(k, {})) for k in ("ancestors", "populations")}


def compare_results(saved: Path, rerun: Path) -> str:
    """The runs whose per-run values (every `*_per_run` list) differ between two results files
    (results/<group>.json; JSON keeps a float's every bit), e.g. "runs 0, 3 differ in
    best_per_run, solved_fraction_per_run"; "" when none do or either file is missing."""
    if not (saved.is_file() and rerun.is_file()):
        return ""
    mine, theirs = json.loads(saved.read_text()), json.loads(rerun.read_text())
    runs: set[int] = set()
    keys: list[str] = []
    for key in sorted(k for k in mine if k.endswith("_per_run") and k in theirs):
        x, y = list(mine[key]), list(theirs[key])
        differ = {
            r
            for r in range(max(len(x), len(y)))
            if r >= min(len(x), len(y)) or json.dumps(x[r]) != json.dumps(y[r])
        }
        if differ:
            runs |= differ
            keys.append(key)
    if not runs:
        return ""
    which = ", ".join(map(str, sorted(runs)))
    return f"run{'s' if len(runs) > 1 else ''} {which} differ{'' if len(runs) > 1 else 's'} in " + (
        ", ".join(keys)
    )


def _against_summary(kind: str, name: str, saved: Path, recorded: dict[str, str]) -> list[str]:
    """A note if the saved file no longer has the fingerprint summary.json recorded for it."""
    if name not in recorded:
        return []
    now = file_fingerprint(saved, kind)
    if now == recorded[name]:
        return []
    return [f"the saved file's sha256 {now[:12]}… is not summary.json's {recorded[name][:12]}…"]


def _arena_here(run_dir: Path, config: ExperimentConfig) -> Path | None:
    """Where the run's arena file is on this machine when the path its config.yaml names is
    not (a published study's experiment names the study's family.yaml by its absolute path on
    the machine that ran it): the first of RUN_DIR/family.yaml, the study's family.yaml one
    level up and the family file its study.yaml names whose sha256 is the one provenance.json
    recorded for the run's arena; None if the named file exists or no candidate matches."""
    if config.arena_file is None or Path(config.arena_file).is_file():
        return None
    provenance = run_dir / "provenance.json"
    if not provenance.is_file():
        return None
    recorded = json.loads(provenance.read_text()).get("arena_sha256")
    candidates = [run_dir / "family.yaml", run_dir.parent / "family.yaml"]
    study = run_dir.parent / "study.yaml"
    if study.is_file():
        family = (yaml.safe_load(study.read_text()) or {}).get("family") or {}
        if isinstance(family, dict) and isinstance(family.get("file"), str):
            candidates.append(Path(family["file"]))
    for candidate in candidates:
        if recorded and candidate.is_file() and file_sha256(candidate) == recorded:
            return candidate
    return None


class Verification:
    """One `verify` of a run directory: the plan (`select`), the ancestor check and the re-run
    (`run`), with progress on stderr and one line per checked item on stdout."""

    def __init__(self, run_dir: Path, source: bool, quiet: bool, stop: StopSignals) -> None:
        self.run_dir = Path(run_dir)
        self.source = source
        self.quiet = quiet
        self.stop = stop
        if not (self.run_dir / "config.yaml").is_file():
            inside = sorted(p.parent for p in self.run_dir.glob("*/config.yaml"))
            if (self.run_dir / "study.yaml").is_file() and inside:
                raise BadInput(
                    f"{self.run_dir} is a study: verify its experiment directories, "
                    + ", ".join(map(str, inside))
                )
            raise BadInput(f"{self.run_dir} has no config.yaml: not a run directory")
        self.config = load_run_config(self.run_dir / "config.yaml")
        arena = _arena_here(self.run_dir, self.config)
        if arena is not None:
            self.say(
                f"the run's arena file {self.config.arena_file} is not here; using {arena} "
                f"(the sha256 provenance.json records)"
            )
            self.config = dataclasses.replace(self.config, arena_file=str(arena))
        load_config_arena(self.config)  # a missing or broken arena file is bad input
        self.saved = RecordedPipeline(self.config, self.run_dir, self.run_dir, _NoEvaluation())
        self.recorded = _recorded_fingerprints(self.run_dir)
        self.published = not (self.run_dir / "populations").is_dir()
        """A published folder: no populations/, its groups are compared by fingerprint."""
        self.outcomes: list[Outcome] = []

    def finished(self, group: Group) -> bool:
        """The group has something to compare a re-run with: its saved population, or in a
        published folder the fingerprint summary.json records for it."""
        if self.published:
            return group.name in self.recorded["populations"]
        return self.saved.done(group)

    def unfinished(self, names: Sequence[str]) -> BadInput:
        """The error for groups that are not `finished`."""
        which = ", ".join(names)
        if self.published:
            return BadInput(
                f"{self.run_dir} is a published folder (no populations/) and its summary.json "
                f"records no fingerprint for {which}: nothing to compare the re-run with"
            )
        return BadInput(
            f"group {which} of {self.run_dir} is not finished (no populations/{names[0]}.npz): "
            f"resume the run first (evolve --resume)"
        )

    def say(self, text: str) -> None:
        if not self.quiet:
            print(f"{PROG}: {text}", file=sys.stderr, flush=True)

    def select(self, names: Sequence[str]) -> list[Group]:
        """The groups to re-run, in the run's order: `names`, or every finished target group;
        with --source every source group too (the ancestors come from all of them). BadInput
        for an unknown or unfinished group, a source group without --source, --source on an
        unfinished source stage or a run without one, or nothing to verify."""
        planned = self.saved.groups
        by_name = {g.name: g for g in planned}
        for name in names:
            if name not in by_name:
                raise BadInput(
                    f"{name!r} is not a group of {self.run_dir}; its groups: " + ", ".join(by_name)
                )
            if not self.finished(by_name[name]):
                raise self.unfinished([name])
            if by_name[name].stage == "source" and not self.source:
                raise BadInput(
                    f"{name} is a source group: re-running the source stage needs --source"
                )
        if names:
            chosen = [g for g in planned if g.name in set(names)]
        else:
            chosen = [g for g in planned if g.stage == "target" and self.finished(g)]
            if self.published:  # a group with results but no fingerprint is not left out
                missing = [
                    g.name
                    for g in planned
                    if g.stage == "target"
                    and not self.finished(g)
                    and self.saved.files.results(g.name).exists()
                ]
                if missing:
                    raise self.unfinished(missing)
        if self.source:
            source = [g for g in planned if g.stage == "source"]
            if not source:
                raise BadInput(
                    f"--source: {self.run_dir} has no source stage (its ancestors come from "
                    f"the library)"
                )
            unfinished = [g.name for g in source if not self.finished(g)]
            if unfinished and self.published:
                raise self.unfinished(unfinished)
            if unfinished:
                raise BadInput(
                    f"--source: the source stage of {self.run_dir} is not finished "
                    f"({', '.join(unfinished)})"
                )
            chosen = source + [g for g in chosen if g.stage == "target"]
        else:
            for group in chosen:
                seeds = self.saved.files.seeds(group)
                if group.ancestry in ANCESTOR_FILES and seeds and not seeds.exists():
                    raise BadInput(
                        f"{self.run_dir} has no ancestors/{seeds.name}, which {group.name} "
                        f"starts from"
                    )
        if not chosen:
            raise BadInput(f"{self.run_dir} has no finished group to verify")
        return chosen

    def context(self) -> None:
        """Notes on stderr: the run's code and machine beside this one's, a changed arena."""
        provenance_file = self.run_dir / "provenance.json"
        if not provenance_file.exists():
            return
        provenance = json.loads(provenance_file.read_text())
        sessions = [provenance, *provenance.get("resumed", [])]
        here = {**code_state(), "numerics": numerics()}
        commits = sorted({str(s.get("commit", "unknown")) for s in sessions})
        self.say(
            f"the run's code: commit {', '.join(c[:12] for c in commits)}; here: commit "
            f"{str(here['commit'])[:12]}"
            + (
                f" with {len(here['uncommitted'])} uncommitted file(s)"
                if here["uncommitted"]
                else ""
            )
        )
        machines = [s["numerics"] for s in sessions if "numerics" in s]
        if machines and any(m != here["numerics"] for m in machines):
            self.say("the run was made on other numerics (provenance.json `numerics`) than here's")
        arena = Path(provenance.get("arena_file", ""))
        then = provenance.get("arena_sha256")
        if then and arena.is_file() and file_sha256(arena) != then:
            self.say(f"{arena} changed since the run: its groups will not reproduce")

    def progress(self, report: GenerationReport) -> None:
        generations = report.group.generations
        step = max(1, generations // 10)
        if report.generation % step == 0 or report.generation == generations:
            self.say(f"{report.group.name}: generation {report.generation}/{generations}")

    def start(self, group: Group, done: int) -> None:
        self.say(
            f"{group.name}: re-running {group.runs} runs of {group.population} x "
            f"{group.generations} generations"
        )

    def pipeline(self, where: Path) -> RecordedPipeline:
        return RecordedPipeline(
            self.config,
            where,
            self.run_dir,
            LocalEvaluator(load_config_arena(self.config)),
            on_generation=self.progress,
            on_group_start=self.start,
            should_stop=self.stop.requested,
            checkpoint_seconds=float("inf"),
        )

    def check_ancestors(self, derived: RunDirectory | None, how: str) -> None:
        """The run's own ancestor sets against those `derived` holds, by fingerprint; a set not
        re-made (the `auto` sets, the library's choice; every set of a published folder without
        --source, which has no source populations) against summary.json only."""
        for name, saved in ancestor_files(self.run_dir).items():
            notes = _against_summary("ancestors", name, saved, self.recorded["ancestors"])
            mine = file_fingerprint(saved, "ancestors")
            again = derived.ancestors(name) if derived and name in ANCESTOR_FILES else None
            if again is not None and again.exists():
                theirs = file_fingerprint(again, "ancestors")
                same = theirs == mine and not notes
                detail = f"{how}; sha256 {theirs[:12]}…" + (
                    "" if theirs == mine else f", saved {mine[:12]}…"
                )
                self.report(Outcome(f"ancestors/{name}.npz", same, detail, notes))
                continue
            if name in ANCESTOR_FILES and not self.published:
                continue  # a run without a source stage: its sets come from the library
            why = (
                "the library's choice, not re-made"
                if name not in ANCESTOR_FILES
                else "not re-derived: no source populations (--source re-runs them)"
            )
            recorded = name in self.recorded["ancestors"]
            self.report(
                Outcome(
                    f"ancestors/{name}.npz",
                    not notes,
                    f"{why}; sha256 {mine[:12]}…",
                    notes,
                    "as summary.json records" if recorded else "not checked",
                )
            )

    def check_group(self, group: Group, rerun: RunDirectory) -> None:
        if self.published:
            self.check_fingerprint(group, rerun)
            return
        saved = self.saved.files.population(group.name)
        same, detail = compare_populations(saved, rerun.population(group.name))
        notes = _against_summary("population", group.name, saved, self.recorded["populations"])
        if same:
            detail = f"sha256 {file_fingerprint(saved, 'population')[:12]}…"
        self.report(Outcome(group.name, same and not notes, detail, notes))

    def check_fingerprint(self, group: Group, rerun: RunDirectory) -> None:
        """A group of a published folder: its re-run's fingerprint against summary.json's."""
        recorded = self.recorded["populations"][group.name]
        theirs = file_fingerprint(rerun.population(group.name), "population")
        if theirs == recorded:
            detail = f"sha256 {theirs[:12]}…, as summary.json records"
            self.report(Outcome(group.name, True, detail))
            return
        detail = f"re-run sha256 {theirs[:12]}…, summary.json records {recorded[:12]}…"
        where = compare_results(self.saved.files.results(group.name), rerun.results(group.name))
        self.report(Outcome(group.name, False, detail, [where] if where else []))

    def report(self, outcome: Outcome) -> None:
        self.outcomes.append(outcome)
        print(outcome.line(), flush=True)

    def run(self, groups: Sequence[Group], scratch: Path) -> bool:
        """Check the ancestors and re-run `groups` under `scratch`; -> whether all reproduced."""
        self.context()
        rerun_dir = scratch / "run"
        rerun = self.pipeline(rerun_dir)
        names = {g.name for g in groups}
        if self.source:
            source = [g for g in rerun.groups if g.stage == "source"]
            for cohort in cohorts(source):
                rerun.run_groups(cohort)
                for group in cohort:  # every source group: the ancestors come from all
                    self.check_group(group, rerun.files)
            rerun.ensure_ancestors()
            self.check_ancestors(rerun.files, "from the re-run source stage")
            for path in (self.run_dir / "ancestors").glob("auto-*"):
                shutil.copy2(path, rerun_dir / "ancestors" / path.name)
        else:
            derive_dir = scratch / "derived"
            derived = self.pipeline(derive_dir)
            sources = [g for g in derived.groups if g.stage == "source" and self.saved.done(g)]
            if sources and len(sources) == len([g for g in derived.groups if g.stage == "source"]):
                for group in sources:
                    target = derived.files.population(group.name)
                    target.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(self.saved.files.population(group.name), target)
                derived.ensure_ancestors()
            self.check_ancestors(
                None if self.published else derived.files, "from the saved source populations"
            )
            if (self.run_dir / "ancestors").is_dir():
                shutil.copytree(self.run_dir / "ancestors", rerun_dir / "ancestors")
        targets = [g for g in rerun.groups if g.stage == "target" and g.name in names]
        for cohort in cohorts(targets):
            self.stop.check()
            rerun.run_groups(cohort)
            for group in cohort:
                self.check_group(group, rerun.files)
        return all(o.same for o in self.outcomes)


def main(argv: list[str] | None = None) -> int:
    """Entry point of `ros2 run fb_evolution verify`."""
    parser = OneLineParser(
        prog=PROG,
        description="Re-run the groups of a finished run from its own config, seed and saved "
        "ancestor sets, in a temporary directory (RUN_DIR is only read), and say for each "
        "whether it reproduced bit for bit, or which runs differ and from which generation. "
        "Exit 0: all reproduced; 1: something differs; 2: bad input.",
        epilog="Examples:\n"
        "  verify runs/smoke-seed7-20261221-120000      every finished target group\n"
        "  verify RUN_DIR target-T1-EMO target-T1-random  those two\n"
        "  verify --source RUN_DIR                       the source stage too\n"
        "  verify docs/results/replicated/reproduction/runs/rep-seed2015 target-T4-ESO\n"
        "                                                a published folder, by fingerprint",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "run_dir",
        type=Path,
        metavar="RUN_DIR",
        help="the run directory, or a published run folder (no populations/: its groups are "
        "compared with the fingerprints its summary.json records)",
    )
    parser.add_argument(
        "groups",
        nargs="*",
        default=[],
        metavar="GROUP",
        help="groups to re-run, e.g. target-T1-EMO (default: every finished target group; "
        "with --source every source group too)",
    )
    parser.add_argument(
        "--source",
        action="store_true",
        help="re-run the source stage too (the expensive part) and start the target groups "
        "from the ancestors derived from it; without it the target groups start from the "
        "saved ancestor sets, which are re-derived from the saved source populations",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = parser.parse_intermixed_args(argv)  # options may follow the groups
    stop = StopSignals()
    try:
        verification = Verification(args.run_dir, args.source, args.quiet, stop)
        groups = verification.select(args.groups)
    except (BadInput, ConfigError, ValueError, OSError) as error:
        return report_error(PROG, error, USAGE_ERROR)
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    stop.install()
    scratch = Path(tempfile.mkdtemp(prefix="fb-verify-"))
    try:
        verification.say(
            f"re-running {len(groups)} group(s) of {args.run_dir} in {scratch} "
            f"(seed {verification.config.seed})"
        )
        same = verification.run(groups, scratch)
    except (StopRequested, KeyboardInterrupt):
        signum = stop.signum or signal.SIGINT
        print(
            f"\n{PROG}: {signal.Signals(signum).name} received; stopped "
            f"({len(verification.outcomes)} checked, {args.run_dir} untouched)",
            file=sys.stderr,
        )
        return 128 + signum
    except (ConfigError, ValueError, OSError, RuntimeError) as error:
        return report_error(PROG, error, RUNTIME_ERROR)
    finally:
        StopSignals.shielded(lambda: shutil.rmtree(scratch, ignore_errors=True))
        for signum, handler in previous.items():  # the caller's (main called in-process)
            signal.signal(signum, handler)
    differ = [o.name for o in verification.outcomes if not o.same]
    total = len(verification.outcomes)
    if differ:
        print(f"{PROG}: {len(differ)} of {total} differ: {', '.join(differ)}")
        return 1
    print(f"{PROG}: nothing differs ({total} checked)")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())


__all__ = [
    "Outcome",
    "RecordedPipeline",
    "Verification",
    "compare_populations",
    "compare_results",
    "main",
]
