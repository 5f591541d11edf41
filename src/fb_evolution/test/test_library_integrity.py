"""The ancestor library never half-applies and never believes a damaged file: `library add`
stores a run's sets all or none (one transaction), the read commands open the file read-only
and write nothing (no schema into an empty file), and a truncated file is refused in one line
(SQLite alone reads its missing bytes as zeros: a wrong fitness, no error)."""

import sqlite3

import numpy as np
import pytest
from tiny_runs import TINY

from fb_evolution import library as library_module
from fb_evolution.experiment import load_experiment
from fb_evolution.library import AncestorLibrary, LibraryError, sets_from_run
from fb_evolution.library_cli import main
from fb_evolution.pipeline import LocalEvaluator, Pipeline, library_candidates, write_config
from fb_sim.arena import load_arena

READ_COMMANDS = (["list"], ["show", "x"], ["probe", "--task", "T1"])


@pytest.fixture(scope="module")
def source_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("source") / "run"
    config = load_experiment("smoke", assignments=TINY, seed=5)
    write_config(config, run_dir, {"commit": "feedbeef"})
    Pipeline(config, run_dir, LocalEvaluator(load_arena())).run_source()
    return run_dir


@pytest.fixture
def library(tmp_path, source_run):
    """A library holding the run's two sets."""
    db = tmp_path / "lib.sqlite"
    assert main(["add", str(db), str(source_run)]) == 0
    return db


def one_line_error(capsys, *parts):
    err = capsys.readouterr().err
    assert err.startswith("library: error: ") and len(err.splitlines()) == 1, err
    for part in parts:
        assert part in err, err
    return err


def test_add_stores_all_sets_or_none_when_one_name_is_taken(tmp_path, source_run, capsys):
    db = tmp_path / "lib.sqlite"
    emo, eso = sets_from_run(source_run)
    with AncestorLibrary(db) as lib:
        lib.add(eso)
    assert main(["add", str(db), str(source_run)]) == 2
    one_line_error(capsys, "already stored")
    with AncestorLibrary(db, readonly=True) as lib:
        assert lib.names() == [eso.name]  # the EMO set, first in the run, was not stored alone
    assert main(["add", str(db), str(source_run), "--replace"]) == 0
    with AncestorLibrary(db, readonly=True) as lib:
        assert lib.names() == [emo.name, eso.name]


def test_an_add_interrupted_in_its_second_set_leaves_none(tmp_path, source_run, monkeypatch):
    db = tmp_path / "lib.sqlite"
    emo, eso = sets_from_run(source_run)
    real = library_module._blob
    calls = []

    def failing_blob(array):
        calls.append(1)
        if len(calls) > 2 * len(emo) + 3:  # within the second set's genomes
            raise KeyboardInterrupt
        return real(array)

    monkeypatch.setattr(library_module, "_blob", failing_blob)
    with AncestorLibrary(db) as lib, pytest.raises(KeyboardInterrupt):
        lib.add_all([emo, eso])
    monkeypatch.setattr(library_module, "_blob", real)
    with sqlite3.connect(db) as raw:
        assert raw.execute("SELECT COUNT(*) FROM ancestor_sets").fetchone() == (0,)
        assert raw.execute("SELECT COUNT(*) FROM genomes").fetchone() == (0,)


@pytest.mark.parametrize("command", [*READ_COMMANDS, ["remove", "x"]])
def test_a_command_on_an_empty_file_refuses_and_writes_nothing(tmp_path, capsys, command):
    db = tmp_path / "empty.sqlite"
    db.write_bytes(b"")
    assert main([command[0], str(db), *command[1:]]) == 2
    one_line_error(capsys, f"{db}: an empty file (0 bytes), not an ancestor library")
    assert db.read_bytes() == b""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty.sqlite"]  # no journal either


def test_auto_on_an_empty_library_refuses_and_writes_nothing(tmp_path):
    db = tmp_path / "empty.sqlite"
    db.write_bytes(b"")
    config = load_experiment(
        "smoke", assignments=["target.ancestries=[auto]", f"ancestors.library={db}"]
    )
    with pytest.raises(LibraryError, match="an empty file"):
        library_candidates(config, 12)
    assert db.read_bytes() == b""


@pytest.mark.parametrize("cut", [1, 100, 4096])
def test_a_truncated_library_is_refused_by_every_command(library, capsys, cut):
    data = library.read_bytes()
    library.write_bytes(data[:-cut])
    before = library.read_bytes()
    for command in [*READ_COMMANDS, ["remove", "x"]]:
        assert main([command[0], str(library), *command[1:]]) == 2, command
        one_line_error(capsys, f"{library}: a damaged ancestor library", "truncated", "copy")
    with pytest.raises(LibraryError, match="truncated"):
        AncestorLibrary(library)  # add too
    assert library.read_bytes() == before


def test_the_read_commands_write_nothing_into_a_library(library, source_run, capsys):
    before = library.read_bytes()
    mtime = library.stat().st_mtime_ns
    library.chmod(0o444)  # and they work on a file that cannot be written
    try:
        assert main(["list", str(library)]) == 0
        assert main(["show", str(library), "fb-family-2/source/EMO/seed5"]) == 0
        assert "commit:        feedbeef" in capsys.readouterr().out
    finally:
        library.chmod(0o644)
    assert library.read_bytes() == before and library.stat().st_mtime_ns == mtime
    with AncestorLibrary(library, readonly=True) as lib:
        emo = lib.load("fb-family-2/source/EMO/seed5")
        with pytest.raises(sqlite3.OperationalError, match="readonly"):
            lib.remove(emo.name)
    assert np.array_equal(emo.X, sets_from_run(source_run)[0].X)
    assert library.read_bytes() == before
