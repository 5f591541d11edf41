"""The ancestor library end to end with real processes: `evolve --library` stores a run's
ancestors after its source stage, `library` lists them, and `evolve --ancestors auto --library`
seeds every target task from the library set the generation-0 probe says is most related,
through real simulator and controller nodes, with a Table 2 holding the auto row."""

import csv
import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from fb_controller.genome import GENE_LOWER, GENE_UPPER
from fb_evolution.experiment import load_experiment
from fb_evolution.library import AncestorLibrary, AncestorSet, maze_sha256, sets_from_run
from fb_evolution.pipeline import LocalEvaluator, Pipeline, write_config
from fb_sim.arena import load_arena
from fb_sim.engine import evaluate_genomes

TASKS = ["T1", "T5"]


def evolve(*args, timeout=300):
    return subprocess.run(
        [sys.executable, "-m", "fb_evolution.nodes.evolve", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def library_command(*args):
    return subprocess.run(
        [sys.executable, "-m", "fb_evolution.library_cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def hand_set(arena):
    """12 random genomes, one of which reaches two T5 lights (found among random genomes)."""
    lower, upper = np.asarray(GENE_LOWER), np.asarray(GENE_UPPER)
    X = lower + np.random.default_rng(2).random((8000, 55)) * (upper - lower)  # 1 in 6,813
    reached = evaluate_genomes(arena, "T5", X).lights_reached
    X = np.vstack([X[reached == 2][:1], X[reached == 0][:11]])
    return AncestorSet(
        name="hand/T5",
        ancestry="EMO",
        objectives=("f1_obstacle_avoidance", "f2_light_reaching"),
        X=X,
        F=np.zeros((12, 2)),
        source_task="source",
        source_lights=arena.task("source").lights,
        arena_name=arena.name,
        arena_sha256=arena.sha256,
        maze_sha256=maze_sha256(arena),
        stage="source",
        seed=0,
        commit="hand-made",
        run_dir="-",
        config={},
        created="2026-01-01T00:00:00+00:00",
    )


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    """A library filled by a real `evolve --library` (seed 11), an in-process source stage
    (seed 12) added with `library add`, and a hand-made set."""
    root = tmp_path_factory.mktemp("library")
    db = root / "lib.sqlite"
    done = evolve(
        "--preset",
        "smoke",
        "--seed",
        "11",
        "--library",
        str(db),
        "--set",
        "target.tasks=[T1]",
        "--set",
        "target.ancestries=[EMO]",
        "--no-record",
        "--quiet",
        "--output",
        str(root / "fill"),
    )
    assert done.returncode == 0, done.stderr
    arena = load_arena()
    config = load_experiment("smoke", seed=12)
    write_config(config, root / "seed12", {"commit": "c0ffee"})
    Pipeline(config, root / "seed12", LocalEvaluator(arena)).run_source()
    done = library_command("add", str(db), str(root / "seed12"))
    assert done.returncode == 0, done.stderr
    with AncestorLibrary(db) as lib:
        lib.add(hand_set(arena))
    return db, root


def test_evolve_stored_its_ancestors_with_provenance(library):
    db, root = library
    done = library_command("list", str(db))
    assert done.returncode == 0, done.stderr
    for name in (
        "fb-family-2/source/EMO/seed11",
        "fb-family-2/source/ESO/seed11",
        "fb-family-2/source/EMO/seed12",
        "fb-family-2/source/ESO/seed12",
        "hand/T5",
    ):
        assert name in done.stdout
    provenance = json.loads((root / "fill" / "provenance.json").read_text())
    with AncestorLibrary(db) as lib:
        stored = {s.name: s for s in lib.load_all()}
    for s in sets_from_run(root / "fill"):
        got = stored[s.name]
        np.testing.assert_array_equal(got.X, s.X)
        assert got.commit == provenance["commit"] != "unknown"
        assert got.run_dir == str((root / "fill").resolve())
        assert got.config["ancestors"]["library"] == str(db.resolve())


@pytest.fixture(scope="module")
def auto_run(library):
    db, root = library
    run_dir = root / "auto"
    done = evolve(
        "--preset",
        "smoke",
        "--ancestors",
        "auto",
        "--library",
        str(db),
        "--set",
        f"target.tasks=[{', '.join(TASKS)}]",
        "--quiet",
        "--output",
        str(run_dir),
    )
    assert done.returncode == 0, done.stderr
    return run_dir


def test_auto_chooses_the_set_the_probe_numbers_say(auto_run, library):
    db, _ = library
    arena = load_arena()
    with AncestorLibrary(db) as lib:
        sets = lib.load_all(maze=maze_sha256(arena))
    assert not (auto_run / "populations" / "source-EMO.npz").exists()  # no source stage
    for task in TASKS:
        choice = json.loads((auto_run / "ancestors" / f"auto-{task}.json").read_text())
        probes = {p["name"]: p for p in choice["probes"]}
        assert list(probes) == [s.name for s in sets]
        for s in sets:  # the numbers, recomputed with the numpy reference engine
            results = evaluate_genomes(arena, task, s.X)
            assert probes[s.name]["at_least"] == [
                float(np.mean(results.lights_reached >= k)) for k in (1, 2, 3, 4)
            ]
            assert probes[s.name]["best_time"] == float(results.target_time.min())
        keys = [(*p["at_least"][::-1], -p["best_time"]) for p in probes.values()]
        first_best = list(probes)[keys.index(max(keys))]  # ties: the earlier set
        assert choice["chosen"] == first_best
        result = json.loads((auto_run / "results" / f"target-{task}-auto.json").read_text())
        assert result["ancestor_set"] == first_best
        chosen = next(s for s in sets if s.name == first_best)
        with np.load(auto_run / "ancestors" / f"auto-{task}.npz") as data:
            np.testing.assert_array_equal(data["X"], chosen.X)
    assert json.loads((auto_run / "ancestors" / "auto-T5.json").read_text())["chosen"] == "hand/T5"


def test_auto_run_has_table2_with_the_auto_row_and_its_bags(auto_run):
    with open(auto_run / "table2.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert [r["row"] for r in rows if r["ancestry"] == "auto"][:3] == ["P", "M", "B"]
    assert {r["ancestry"] for r in rows} == {"auto", "random"}
    table = (auto_run / "table2.md").read_text()
    assert "| auto | P |" in table and "| T5 | hand/T5 | **yes** |" in table
    for task in TASKS:
        assert (auto_run / "bags" / f"{task}-auto" / "metadata.yaml").is_file()
        assert (auto_run / "best" / f"{task}-auto.json").is_file()


def test_library_errors_exit_2_before_any_node_starts(library, tmp_path):
    db, _ = library
    done = evolve("--preset", "smoke", "--ancestors", "auto", "--output", str(tmp_path / "a"))
    assert done.returncode == 2 and "add --library FILE" in done.stderr
    done = evolve(
        "--preset",
        "smoke",
        "--ancestors",
        "auto",
        "--library",
        str(tmp_path / "none.sqlite"),
        "--output",
        str(tmp_path / "b"),
    )
    assert done.returncode == 2 and "no such file" in done.stderr
    elsewhere = tmp_path / "elsewhere.sqlite"
    arena = load_arena()
    with AncestorLibrary(elsewhere) as lib:
        lib.add(dataclasses.replace(hand_set(arena), maze_sha256="0" * 64))
    done = evolve(
        "--preset",
        "smoke",
        "--ancestors",
        "auto",
        "--library",
        str(elsewhere),
        "--output",
        str(tmp_path / "c"),
    )
    assert done.returncode == 2 and "holds no ancestor set for the maze" in done.stderr
    done = evolve(
        "--preset", "smoke", "--seed", "11", "--library", str(db), "--output", str(tmp_path / "d")
    )
    assert done.returncode == 2 and "is already stored" in done.stderr
    assert not (tmp_path / "d").exists()
    done = library_command("show", str(db), "nothing")
    assert done.returncode == 2 and done.stderr.startswith("library: error: ")
    assert "no ancestor set named 'nothing'; known sets: fb-family-2/" in done.stderr


def test_a_library_path_given_by_set_is_made_absolute(tmp_path, monkeypatch):
    """--set ancestors.library=relative.sqlite names a file relative to where evolve starts;
    the recorded config holds it absolute, so --resume works from anywhere."""
    from fb_evolution.library_runs import library_config
    from fb_evolution.nodes.evolve import build_parser

    monkeypatch.chdir(tmp_path)
    args = build_parser().parse_args(["--preset", "smoke", "--set", "ancestors.library=lib.sqlite"])
    config = library_config(args)
    assert config.ancestor_library == str(tmp_path / "lib.sqlite")
