"""The ancestor library (fb_evolution.library): exact round trips with provenance, refusals,
sets from a finished run, the generation-0 probe and choice checked by hand, and the pipeline's
`auto` ancestry (probe file, seeding from the chosen set, resume reusing the choice)."""

import json
import os
import sqlite3
import subprocess
import sys

import numpy as np
import pytest
import yaml
from tiny_runs import TINY

from fb_common.config import ConfigError
from fb_controller.genome import GENE_LOWER, GENE_UPPER
from fb_controller.rover import load_rover
from fb_evolution import library as library_module
from fb_evolution.choice import Probe, choose, probe_sets
from fb_evolution.experiment import load_experiment, parse_experiment
from fb_evolution.library import (
    SCHEMA_VERSION,
    AncestorLibrary,
    AncestorSet,
    LibraryError,
    maze_sha256,
    sets_from_run,
)
from fb_evolution.library_cli import main
from fb_evolution.pipeline import LocalEvaluator, Pipeline, plan, write_config
from fb_sim.arena import default_arena_path, load_arena, parse_arena
from fb_sim.engine import evaluate_genomes


@pytest.fixture(scope="module")
def arena():
    return load_arena()


def random_genomes(rng, n):
    lower, upper = np.asarray(GENE_LOWER), np.asarray(GENE_UPPER)
    return lower + rng.random((n, 55)) * (upper - lower)


def make_set(name, X, arena, F=None, ancestry="EMO", **changes):
    objectives = (
        ("f1_obstacle_avoidance", "f2_light_reaching")
        if ancestry == "EMO"
        else ("f2_light_reaching",)
    )
    if F is None:
        F = np.arange(len(X) * len(objectives), dtype=float).reshape(len(X), -1) / 7.0
    fields = dict(
        name=name,
        ancestry=ancestry,
        objectives=objectives,
        X=X,
        F=F,
        source_task="source",
        source_lights=arena.task("source").lights,
        arena_name=arena.name,
        arena_sha256=arena.sha256,
        maze_sha256=maze_sha256(arena),
        stage="source",
        seed=2015,
        commit="0123abcd",
        run_dir="/runs/x",
        config={"seed": 2015, "target": {"tasks": ["T1"]}},
        created="2026-01-02T03:04:05+00:00",
    )
    fields.update(changes)
    return AncestorSet(**fields)


def bits(array):
    return np.ascontiguousarray(array, dtype="<f8").view(np.uint64)


# --- the store -----------------------------------------------------------------------------


def test_round_trip_keeps_every_field_and_every_bit(tmp_path, arena):
    rng = np.random.default_rng(1)
    X = random_genomes(rng, 5)
    X[0, :3] = [np.nextafter(0.0, 1.0), -0.0, 0.1 + 0.2]  # subnormal, negative zero, inexact
    F = np.array([[-0.0, 1e-300], [np.pi, -np.e], [0.3, 50.0], [1 / 3, 2 / 3], [5e-324, 1.0]])
    original = make_set(
        "fb-family-1/source/EMO/seed2015",
        X,
        arena,
        F=F,
        seed=2**63 - 1,
        config={"seed": 1, "nested": {"list": [1, 2.5, None]}},
    )
    db = tmp_path / "lib.sqlite"
    with AncestorLibrary(db) as library:
        row_id = library.add(original)
        assert isinstance(row_id, int)
    with AncestorLibrary(db, create=False) as library:  # a new connection: from the file
        loaded = library.load(original.name)
        info = library.info()
    np.testing.assert_array_equal(bits(loaded.X), bits(X))
    np.testing.assert_array_equal(bits(loaded.F), bits(F))
    np.testing.assert_array_equal(bits(loaded.source_lights), bits(arena.task("source").lights))
    for name in (
        "name",
        "ancestry",
        "objectives",
        "source_task",
        "arena_name",
        "arena_sha256",
        "maze_sha256",
        "stage",
        "seed",
        "commit",
        "run_dir",
        "config",
        "created",
    ):
        assert getattr(loaded, name) == getattr(original, name), name
    assert loaded.objectives == ("f1_obstacle_avoidance", "f2_light_reaching")
    assert loaded.X.dtype == np.float64 and not loaded.X.flags.writeable
    assert len(info) == 1 and info[0]["count"] == 5 and info[0]["commit"] == "0123abcd"
    assert "X" not in info[0] and "config" not in info[0]
    with sqlite3.connect(db) as raw:
        assert raw.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone() == (
            str(SCHEMA_VERSION),
        )
        blob = raw.execute("SELECT x FROM genomes WHERE idx = 0").fetchone()[0]
    assert np.frombuffer(blob, "<f8")[1] == 0.0 and np.signbit(np.frombuffer(blob, "<f8")[1])


def test_names_order_duplicates_unknown_names_and_remove(tmp_path, arena):
    rng = np.random.default_rng(2)
    db = tmp_path / "lib.sqlite"
    other_maze = "f" * 64
    with AncestorLibrary(db) as library:
        for name in ("b", "a", "c"):
            library.add(
                make_set(
                    name,
                    random_genomes(rng, 3),
                    arena,
                    maze_sha256=other_maze if name == "a" else maze_sha256(arena),
                )
            )
        assert library.names() == ["b", "a", "c"]
        assert library.names(maze=maze_sha256(arena)) == ["b", "c"]
        assert [s.name for s in library.load_all(maze=other_maze)] == ["a"]
        with pytest.raises(LibraryError, match="'b' is already stored"):
            library.add(make_set("b", random_genomes(rng, 2), arena))
        replacement = random_genomes(rng, 4)
        library.add(make_set("b", replacement, arena), replace=True)
        assert library.names() == ["a", "c", "b"]
        np.testing.assert_array_equal(library.load("b").X, replacement)
        with pytest.raises(LibraryError, match=r"no ancestor set named 'zz'; known sets: a, c, b"):
            library.load("zz")
        library.remove("a")
        with pytest.raises(LibraryError, match="known sets: c, b"):
            library.remove("a")
        library.remove("c")
        library.remove("b")
        with pytest.raises(LibraryError, match="the library is empty"):
            library.load("b")
    with sqlite3.connect(db) as raw:  # the genomes went with their sets (foreign keys on)
        assert raw.execute("SELECT COUNT(*) FROM genomes").fetchone() == (0,)


def test_an_interrupted_add_leaves_nothing(tmp_path, arena, monkeypatch):
    db = tmp_path / "lib.sqlite"
    calls = []
    real = library_module._blob

    def failing_blob(array):
        calls.append(1)
        if len(calls) > 5:
            raise KeyboardInterrupt  # a Ctrl-C in the middle of writing the genomes
        return real(array)

    with AncestorLibrary(db) as library:
        monkeypatch.setattr(library_module, "_blob", failing_blob)
        with pytest.raises(KeyboardInterrupt):
            library.add(make_set("half", random_genomes(np.random.default_rng(3), 6), arena))
        monkeypatch.setattr(library_module, "_blob", real)
        assert library.names() == []
    with sqlite3.connect(db) as raw:
        assert raw.execute("SELECT COUNT(*) FROM genomes").fetchone() == (0,)
        assert raw.execute("SELECT COUNT(*) FROM ancestor_sets").fetchone() == (0,)


def test_files_that_are_not_libraries_or_too_new_are_refused(tmp_path, arena):
    text = tmp_path / "notes.txt"
    text.write_text("not a database at all, just some text that is long enough " * 20)
    with pytest.raises(LibraryError, match="not an ancestor library"):
        AncestorLibrary(text)
    other = tmp_path / "other.sqlite"
    with sqlite3.connect(other) as raw:
        raw.execute("CREATE TABLE things (x)")
    with pytest.raises(LibraryError, match="not an ancestor library"):
        AncestorLibrary(other)
    with pytest.raises(LibraryError, match="no such ancestor library"):
        AncestorLibrary(tmp_path / "missing.sqlite", create=False)
    assert not (tmp_path / "missing.sqlite").exists()
    newer = tmp_path / "newer.sqlite"
    AncestorLibrary(newer).close()
    with sqlite3.connect(newer) as raw:
        raw.execute(
            "UPDATE meta SET value = ? WHERE key = 'schema_version'", (str(SCHEMA_VERSION + 1),)
        )
    with pytest.raises(LibraryError, match=rf"schema version {SCHEMA_VERSION + 1} is newer"):
        AncestorLibrary(newer)
    with pytest.raises(LibraryError, match=r"X must be \(n >= 1, 55\)"):
        make_set("bad", np.zeros((3, 54)), arena)


def test_the_maze_hash_ignores_the_tasks_but_not_the_maze(arena):
    data = yaml.safe_load(default_arena_path().read_text())
    rover = load_rover()
    fewer_tasks = dict(
        data, tasks={k: v for k, v in data["tasks"].items() if k != "T6"}, name="another-family"
    )
    assert maze_sha256(parse_arena(fewer_tasks, "x", rover)) == maze_sha256(arena)
    turned = dict(data, start=dict(data["start"], theta=data["start"]["theta"] + 1e-9))
    assert maze_sha256(parse_arena(turned, "x", rover)) != maze_sha256(arena)
    longer = dict(data, episode=dict(data["episode"], max_steps=201))
    assert maze_sha256(parse_arena(longer, "x", rover)) != maze_sha256(arena)


# --- sets of a finished run ----------------------------------------------------------------


@pytest.fixture(scope="module")
def source_run(tmp_path_factory, arena):
    """A tiny finished source stage (seed 5) with a recorded commit."""
    run_dir = tmp_path_factory.mktemp("source") / "run"
    config = load_experiment("smoke", assignments=[*TINY, "target.ancestries=[EMO]"], seed=5)
    write_config(config, run_dir, {"commit": "feedbeef"})
    Pipeline(config, run_dir, LocalEvaluator(arena)).run_source()
    return run_dir


def test_sets_from_run_have_the_runs_ancestors_and_provenance(source_run, arena, tmp_path):
    sets = sets_from_run(source_run)
    assert [s.name for s in sets] == [
        "fb-family-2/source/EMO/seed5",
        "fb-family-2/source/ESO/seed5",
    ]
    config = yaml.safe_load((source_run / "config.yaml").read_text())
    for s in sets:
        with np.load(source_run / "ancestors" / f"{s.ancestry}.npz") as data:
            np.testing.assert_array_equal(s.X, data["X"])
            np.testing.assert_array_equal(s.F, data["F"])
            assert s.objectives == tuple(data["objectives"])
        assert s.X.shape == (6, 55) and s.seed == 5 and s.stage == "source"
        assert s.commit == "feedbeef" and s.run_dir == str(source_run.resolve())
        assert s.arena_sha256 == arena.sha256 and s.maze_sha256 == maze_sha256(arena)
        np.testing.assert_array_equal(s.source_lights, arena.task("source").lights)
        assert s.config == config and s.source_task == "source" and s.created
    assert [s.name for s in sets_from_run(source_run, prefix="mine")] == [
        "mine/EMO/seed5",
        "mine/ESO/seed5",
    ]
    empty = tmp_path / "not-yet"
    write_config(load_experiment("smoke", assignments=TINY), empty, {})
    with pytest.raises(LibraryError, match="no family ancestors yet"):
        sets_from_run(empty)
    with pytest.raises(LibraryError, match="not a run directory"):
        sets_from_run(tmp_path)


# --- probe and choice ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def hand_genomes(arena):
    """Random genomes sorted by how many T5 lights they reach: (none, one light, two lights)."""
    X = random_genomes(np.random.default_rng(2), 8000)  # fb-family-2: 1 reaches two in 6,813
    reached = evaluate_genomes(arena, "T5", X).lights_reached
    assert reached.max() == 2  # a random genome never gets further on a target trail
    return X[reached == 0], X[reached == 1], X[reached == 2]


def hand_shares(arena, task, X):
    """Shares reaching >= 1..4 lights and the best time, by the numpy reference engine."""
    results = evaluate_genomes(arena, task, X)
    return (
        [float(np.mean(results.lights_reached >= k)) for k in (1, 2, 3, 4)],
        float(results.target_time.min()),
    )


def test_probe_and_choice_agree_with_a_hand_check(arena, hand_genomes):
    none, one, two = hand_genomes
    sets = [
        make_set("random", random_genomes(np.random.default_rng(9), 10), arena),
        make_set("wide", np.vstack([one[:5], none[:5]]), arena),  # half reach one light
        make_set("deep", np.vstack([two[:1], none[5:14]]), arena),  # one reaches two lights
    ]
    batches = []

    class Recording:
        def evaluate(self, task, genomes):
            batches.append(genomes.copy())
            return evaluate_genomes(arena, task, genomes)

    probes = probe_sets(sets, "T5", Recording())
    assert len(batches) == 1 and batches[0].shape == (30, 55)  # one batch for every set
    hand = {s.name: hand_shares(arena, "T5", s.X) for s in sets}
    for probe in probes:
        assert probe.task == "T5"
        assert list(probe.at_least) == hand[probe.name][0]
        assert probe.best_time == hand[probe.name][1] == 1.0  # nobody finishes from gen 0
    assert hand["wide"][0][0] == 0.5 and hand["deep"][0][:2] == [0.1, 0.1]
    # By hand: more genomes getting further along the trail beats more genomes starting it.
    expected = max(hand, key=lambda n: (*hand[n][0][::-1], -hand[n][1]))
    assert expected == "deep" and choose(probes).name == "deep"


def test_choose_breaks_ties_by_best_time_then_order():
    a = Probe("a", "T1", (0.5, 0.2, 0.0, 0.0), 1.0)
    b = Probe("b", "T1", (0.5, 0.2, 0.0, 0.0), 0.9)
    c = Probe("c", "T1", (0.5, 0.2, 0.0, 0.0), 0.9)
    d = Probe("d", "T1", (0.9, 0.1, 0.0, 0.0), 0.5)
    assert choose([a, b, c, d]).name == "b"
    assert choose([a]).name == "a" and a.score == (0.0, 0.0, 0.2, 0.5, -1.0)
    with pytest.raises(ValueError, match="no probes"):
        choose([])
    assert probe_sets([], "T1", lambda task, X: None) == []


# --- configs and plans ---------------------------------------------------------------------


def test_auto_in_the_config_and_the_plans_it_gives(tmp_path):
    paper = load_experiment("paper")
    assert [g.name for g in plan(paper)][:2] == ["source-ESO", "source-EMO"]
    assert paper.ancestor_library is None
    only_random = load_experiment("paper", assignments=["target.ancestries=[random]"])
    assert [g.name for g in plan(only_random)][:2] == ["source-ESO", "source-EMO"]  # as before
    with pytest.raises(ConfigError, match=r"ancestors\.library.*holds auto"):
        load_experiment("paper", assignments=["target.ancestries=[auto, random]"])
    auto = load_experiment(
        "paper",
        assignments=[
            "target.ancestries=[auto, random]",
            f"ancestors.library={tmp_path / 'l.sqlite'}",
            "target.tasks=[T2]",
            "source.ancestors=500",
        ],
    )
    assert [g.name for g in plan(auto)] == ["target-T2-auto", "target-T2-random"]
    assert parse_experiment(auto.to_dict(), "round trip") == auto
    mixed = load_experiment(
        "paper", assignments=["target.ancestries=[auto, EMO]", "ancestors.library=x.sqlite"]
    )
    assert [g.name for g in plan(mixed)][:2] == ["source-ESO", "source-EMO"]


# --- the pipeline with `auto` --------------------------------------------------------------


class Recorder:
    """Evaluates in-process and keeps every batch: (task, genomes)."""

    def __init__(self, arena, fail_after=None):
        self.inner, self.calls, self.fail_after = LocalEvaluator(arena), [], fail_after

    def evaluate(self, task, genomes):
        if self.fail_after is not None and len(self.calls) >= self.fail_after:
            raise KeyboardInterrupt
        self.calls.append((task, np.array(genomes)))
        return self.inner.evaluate(task, genomes)


@pytest.fixture(scope="module")
def library_file(tmp_path_factory, source_run, arena, hand_genomes):
    """The tiny run's EMO and ESO sets and a hand-made set holding a T5 two-light genome."""
    none, _, two = hand_genomes
    db = tmp_path_factory.mktemp("library") / "lib.sqlite"
    with AncestorLibrary(db) as library:
        for s in sets_from_run(source_run):
            library.add(s)
        library.add(make_set("hand/T5-two-lights", np.vstack([two[:1], none[:5]]), arena))
    return db


def auto_config(db, *extra):
    return load_experiment(
        "smoke",
        assignments=[*TINY, "target.ancestries=[auto, random]", f"ancestors.library={db}", *extra],
        seed=5,
    )


@pytest.fixture(scope="module")
def auto_run(tmp_path_factory, library_file, arena):
    run_dir = tmp_path_factory.mktemp("auto") / "run"
    config = auto_config(library_file)
    write_config(config, run_dir, {})
    recorder = Recorder(arena)
    Pipeline(config, run_dir, recorder).run()
    return run_dir, recorder


def test_auto_probes_the_library_writes_the_choice_and_seeds_from_it(auto_run, library_file, arena):
    run_dir, recorder = auto_run
    with AncestorLibrary(library_file) as library:
        sets = library.load_all()
    assert [p.stem for p in sorted((run_dir / "populations").glob("*.npz"))] == [
        "target-T1-auto",
        "target-T1-random",
        "target-T5-auto",
        "target-T5-random",
    ]
    for task in ("T1", "T5"):
        choice = json.loads((run_dir / "ancestors" / f"auto-{task}.json").read_text())
        hand = {s.name: hand_shares(arena, task, s.X) for s in sets}
        assert [p["name"] for p in choice["probes"]] == [s.name for s in sets]
        for probe in choice["probes"]:
            assert probe["at_least"] == hand[probe["name"]][0]
            assert probe["best_time"] == hand[probe["name"]][1]
        expected = max(hand, key=lambda n: (*hand[n][0][::-1], -hand[n][1]))
        assert choice["chosen"] == expected
        assert choice["library"] == str(library_file.resolve())
        assert len(choice["library_sha256"]) == 64
        chosen = next(s for s in sets if s.name == expected)
        with np.load(run_dir / "ancestors" / f"auto-{task}.npz") as data:
            np.testing.assert_array_equal(data["X"], chosen.X)
            np.testing.assert_array_equal(data["F"], chosen.F)
        # The probe is one batch of every set's genomes; then generation 1 of every run of the
        # auto group starts with the chosen set's genomes (the task's groups share one batch,
        # the auto group's 2 runs x 8 first).
        calls = [X for t, X in recorder.calls if t == task]
        np.testing.assert_array_equal(calls[0], np.vstack([s.X for s in sets]))
        assert calls[1].shape == (32, 55)
        first_generation = calls[1][:16].reshape(2, 8, 55)
        for run in first_generation:
            np.testing.assert_array_equal(run[: len(chosen)], chosen.X)
        result = json.loads((run_dir / "results" / f"target-{task}-auto.json").read_text())
        assert result["ancestor_set"] == expected
    t5 = json.loads((run_dir / "ancestors" / "auto-T5.json").read_text())
    assert t5["chosen"] == "hand/T5-two-lights"


def test_resume_reuses_the_written_choice(tmp_path, auto_run, library_file, arena):
    whole, _ = auto_run
    db = tmp_path / "copy.sqlite"
    db.write_bytes(library_file.read_bytes())
    run_dir = tmp_path / "run"
    config = auto_config(db)
    write_config(config, run_dir, {})
    # Calls: T1 probe, 3 generations of T1-auto and T1-random (one batch each), T5 probe, 1
    # generation of T5-auto and T5-random.
    with pytest.raises(KeyboardInterrupt):
        Pipeline(config, run_dir, Recorder(arena, fail_after=6)).run()
    assert (run_dir / "ancestors" / "auto-T5.json").exists()
    db.unlink()  # a resume must not need the library again
    recorder = Recorder(arena)
    Pipeline(config, run_dir, recorder).run()
    # generations 2 and 3 of T5's two groups only, no probe
    assert [X.shape for _, X in recorder.calls] == [(32, 55)] * 2
    for group in ("target-T1-auto", "target-T5-auto", "target-T5-random"):
        with (
            np.load(whole / "populations" / f"{group}.npz") as a,
            np.load(run_dir / "populations" / f"{group}.npz") as b,
        ):
            for key in a.files:
                np.testing.assert_array_equal(a[key], b[key], err_msg=f"{group} {key}")


def test_auto_errors_no_set_for_the_maze_and_too_small_a_population(tmp_path, library_file, arena):
    elsewhere = tmp_path / "elsewhere.sqlite"
    with AncestorLibrary(elsewhere) as library:
        library.add(
            make_set(
                "other-maze",
                random_genomes(np.random.default_rng(4), 3),
                arena,
                maze_sha256="0" * 64,
            )
        )
    config = auto_config(elsewhere)
    with pytest.raises(
        LibraryError,
        match=r"holds no ancestor set for the maze.*000000000000 "
        r"\(1 sets\)",
    ):
        Pipeline(config, tmp_path / "a", LocalEvaluator(arena)).run()
    small = auto_config(library_file, "target.population=4")
    with pytest.raises(LibraryError, match=r"more genomes than target\.population 4 \(.* 6"):
        Pipeline(small, tmp_path / "b", LocalEvaluator(arena)).run()
    assert not (tmp_path / "b" / "ancestors" / "auto-T1.json").exists()
    missing = auto_config(tmp_path / "missing.sqlite")
    with pytest.raises(LibraryError, match="no such ancestor library"):
        Pipeline(missing, tmp_path / "c", LocalEvaluator(arena)).run()


def test_the_report_of_an_auto_and_random_run(auto_run):
    from fb_evolution.report import write_report

    run_dir, _ = auto_run
    summary = write_report(run_dir)
    rows = (run_dir / "table2.csv").read_text().splitlines()
    assert rows[0] == "ancestry,row,T1,T5"
    assert [r.split(",")[:2] for r in rows[1:4]] == [["auto", "P"], ["auto", "M"], ["auto", "B"]]
    assert any(r.startswith("random,P,") for r in rows)
    table = (run_dir / "table2.md").read_text()
    assert "| auto | P |" in table and "hand/T5-two-lights | **yes**" in table
    assert summary["auto_ancestors"]["T5"]["chosen"] == "hand/T5-two-lights"
    assert set(summary["ancestor_light_shares"]) == {"auto"}
    assert "figures/source_fronts.png" not in summary["figures"]
    assert {r["a"] for r in summary["rank_tests"]} == {"auto"}


# --- the `library` executable --------------------------------------------------------------


def test_the_library_command(tmp_path, source_run, capsys):
    db = tmp_path / "cli.sqlite"
    assert main(["add", str(db), str(source_run)]) == 0
    assert "added fb-family-2/source/EMO/seed5 (6 genomes, EMO)" in capsys.readouterr().out
    assert main(["add", str(db), str(source_run), "--prefix", "again"]) == 0
    capsys.readouterr()
    assert main(["list", str(db)]) == 0
    out = capsys.readouterr().out
    assert "fb-family-2/source/ESO/seed5" in out and "again/EMO/seed5" in out
    assert main(["show", str(db), "again/ESO/seed5"]) == 0
    out = capsys.readouterr().out
    assert "commit:        feedbeef" in out and "f2_light_reaching: min" in out
    assert main(["probe", str(db), "--task", "T5"]) == 0
    out = capsys.readouterr().out
    assert "choice: fb-family-2/source/" in out and ">=4" in out
    assert main(["remove", str(db), "again/ESO/seed5"]) == 0
    capsys.readouterr()
    not_sqlite = tmp_path / "notes.sqlite"
    not_sqlite.write_text("not a database\n" * 100)
    for argv, message in (
        (["add", str(db), str(source_run)], "already stored"),
        (["show", str(db), "nope"], "known sets: fb-family-2/source/EMO/seed5"),
        (["probe", str(db), "--task", "T9"], "unknown task 'T9'"),
        (["list", str(tmp_path / "none.sqlite")], "no such ancestor library"),
        (["show", str(tmp_path / "none.sqlite"), "x"], "no such ancestor library"),
        (["list", str(not_sqlite)], f"{not_sqlite}: not an ancestor library"),
        (["show", str(not_sqlite), "x"], f"{not_sqlite}: not an ancestor library"),
        (["remove", str(db), "nope"], "known sets: fb-family-2/source/EMO/seed5"),
        (["add", str(db), str(tmp_path)], "not a run directory"),
    ):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("library: error: ") and message in err, err
        assert len(err.splitlines()) == 1 and err.endswith("\n"), err
    for argv, message in (  # argparse's errors: one line too, not the usage text first
        (
            ["probe", str(db)],
            "the following arguments are required: --task (see `library probe --help`)",
        ),
        (["show", "NAME"], "the following arguments are required: NAME"),
        (["frob"], "invalid choice: 'frob'"),
    ):
        with pytest.raises(SystemExit) as exit_info:
            main(argv)
        assert exit_info.value.code == 2
        err = capsys.readouterr().err
        assert err.startswith("library: error: ") and message in err, err
        assert len(err.splitlines()) == 1 and err.endswith("\n"), err


def test_an_sqlite_failure_at_run_time_exits_1_with_one_line(tmp_path, arena, capsys, monkeypatch):
    db = tmp_path / "lib.sqlite"
    with AncestorLibrary(db) as library:
        library.add(make_set("a", random_genomes(np.random.default_rng(3), 2), arena))

    def locked(self):
        raise sqlite3.OperationalError("database is locked")

    monkeypatch.setattr(AncestorLibrary, "info", locked)
    assert main(["list", str(db)]) == 1
    assert capsys.readouterr().err == f"library: error: {db}: database is locked\n"


def test_fb_debug_shows_the_traceback_of_a_library_error(tmp_path):
    """Without FB_DEBUG a missing library is one line and exit 2; FB_DEBUG=1 shows the
    traceback of the LibraryError instead."""
    argv = [sys.executable, "-m", "fb_evolution.library_cli", "list", str(tmp_path / "none.db")]
    plain = subprocess.run(
        argv, capture_output=True, text=True, env={**os.environ, "FB_DEBUG": "0"}, check=False
    )
    assert plain.returncode == 2
    assert plain.stderr.startswith("library: error: ") and len(plain.stderr.splitlines()) == 1
    assert "Traceback" not in plain.stderr
    debug = subprocess.run(
        argv, capture_output=True, text=True, env={**os.environ, "FB_DEBUG": "1"}, check=False
    )
    assert debug.returncode != 0
    assert "Traceback (most recent call last)" in debug.stderr
    assert "LibraryError" in debug.stderr and "no such ancestor library" in debug.stderr


def test_auto_leaves_out_sets_larger_than_the_population(tmp_path, library_file, arena):
    """A set that cannot seed the population is no candidate: the choice is among the rest and
    the record names what was left out."""
    db = tmp_path / "with-a-big-set.sqlite"
    db.write_bytes(library_file.read_bytes())
    with AncestorLibrary(db) as library:
        # 9 copies of the T5 two-light genome: the most related by far, but 9 > population 8
        two = library.load("hand/T5-two-lights").X[:1]
        library.add(make_set("hand/too-big", np.repeat(two, 9, axis=0), arena))
    run_dir = tmp_path / "run"
    config = auto_config(db, "target.tasks=[T5]", "target.ancestries=[auto]")
    Pipeline(config, run_dir, LocalEvaluator(arena)).run()
    record = json.loads((run_dir / "ancestors" / "auto-T5.json").read_text())
    assert record["skipped_larger_than_population"] == ["hand/too-big"]
    assert "hand/too-big" not in [p["name"] for p in record["probes"]]
    assert record["chosen"] == "hand/T5-two-lights"
