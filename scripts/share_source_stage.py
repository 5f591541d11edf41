"""Give a new study the finished source stages of another study on the same maze, instead of
evolving them again.

A source stage does not depend on the trails: its groups' generators come from the master seed
and the group's name (pipeline.run_seed), and its episodes from the maze, the start, the
episode rules and the source task's lights. So when two studies' experiments agree on all of
those and on every setting of the source stage and of NSGA-II, their source stages are the
same bit for bit, and copying the finished files (populations/, results/ and ancestors/ of the
source groups) gives the study what evolving them would. This script checks every one of those
conditions first and refuses otherwise; it writes `source_stage_from.json` in each experiment it
fills (what was copied from where, with sha256s).

Usage (the target study created, e.g. started and stopped with Ctrl-C after its first lines):
  ./run python scripts/share_source_stage.py FROM_STUDY TO_STUDY
then `./run study --resume TO_STUDY ...`.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import sys
from pathlib import Path

import numpy as np
import yaml

from fb_evolution.experiment import load_run_config
from fb_evolution.pipeline import load_config_arena


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def same_world(a: Path, b: Path) -> list[str]:
    """What differs between two experiments' source stages (empty: they are the same)."""
    ca, cb = load_run_config(a / "config.yaml"), load_run_config(b / "config.yaml")
    problems = []
    if ca.seed != cb.seed:
        problems.append(f"seed {ca.seed} != {cb.seed}")
    if ca.source != cb.source:
        problems.append(f"source settings differ: {ca.source} != {cb.source}")
    if ca.nsga2 != cb.nsga2:
        problems.append(f"nsga2 settings differ: {ca.nsga2} != {cb.nsga2}")
    if ca.target.population != cb.target.population:
        problems.append("target.population differs (it sizes the ESO set)")
    wa, wb = load_config_arena(ca), load_config_arena(cb)
    if not np.array_equal(wa.walls, wb.walls) or not np.array_equal(wa.start, wb.start):
        problems.append("the mazes or starts differ")
    if (wa.step_duration, wa.max_steps, wa.light_reward) != (
        wb.step_duration,
        wb.max_steps,
        wb.light_reward,
    ):
        problems.append("the episode rules differ")
    task = ca.source.task
    if task not in wb.task_names or not np.array_equal(wa.task(task).lights, wb.task(task).lights):
        problems.append(f"the source task {task!r} differs")
    return problems


def main() -> int:
    source_study, target_study = (Path(p) for p in sys.argv[1:3])
    shared = 0
    for experiment in sorted(p for p in target_study.glob("experiment*") if p.is_dir()):
        origin = source_study / experiment.name
        if not (origin / "config.yaml").exists():
            print(f"{experiment.name}: not in {source_study}; left to evolve")
            continue
        problems = same_world(origin, experiment)
        if problems:
            print(f"error: {experiment.name}: " + "; ".join(problems), file=sys.stderr)
            return 2
        files = [
            *sorted((origin / "populations").glob("source-*.npz")),
            *sorted((origin / "results").glob("source-*.json")),
            *sorted((origin / "ancestors").glob("*.npz")),
        ]
        files = [f for f in files if not f.name.startswith("auto-")]
        groups = {f.stem for f in (origin / "populations").glob("source-*.npz")}
        expected = {f"source-{a}" for a in ("ESO", "EMO")} | (
            {"source-EMO-CMA"} if load_run_config(origin / "config.yaml").source.mocma else set()
        )
        if groups != expected:
            print(
                f"error: {origin}: its source stage is not finished ({sorted(groups)})",
                file=sys.stderr,
            )
            return 2
        record = {"from": str(origin.resolve()), "files": {}}
        for path in files:
            to = experiment / path.parent.name / path.name
            to.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, to)
            record["files"][f"{path.parent.name}/{path.name}"] = sha256(path)
        for checkpoint in (experiment / "checkpoints").glob("source-*.npz"):
            checkpoint.unlink()
        (experiment / "source_stage_from.json").write_text(json.dumps(record, indent=1))
        shared += 1
        print(f"{experiment.name}: {len(files)} files of the source stage from {origin}")
    print(yaml.safe_dump({"experiments_shared": shared}).strip())
    return 0


if __name__ == "__main__":
    sys.exit(main())
