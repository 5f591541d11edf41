"""`report` on runs that are not finished or not whole: it says what it wrote and what it could
not make yet, and a damaged run file is one line naming it."""

import json

import pytest
from tiny_runs import TINY

from fb_evolution import report
from fb_evolution.experiment import load_experiment
from fb_evolution.pipeline import LocalEvaluator, Pipeline, load_config_arena, write_config


@pytest.fixture(scope="module")
def source_only(tmp_path_factory):
    """A tiny run stopped after its source stage (no target group has finished)."""
    run_dir = tmp_path_factory.mktemp("report") / "run"
    config = load_experiment("smoke", assignments=TINY, seed=5)
    run_dir.mkdir()
    write_config(config, run_dir, {})
    Pipeline(config, run_dir, LocalEvaluator(load_config_arena(config))).run_source()
    return run_dir


def test_report_on_a_run_in_its_source_stage_names_only_what_it_wrote(
    source_only, capsys, monkeypatch
):
    monkeypatch.setenv("FB_RUN", "./run")
    assert report.main([str(source_only)]) == 0
    wrote, not_yet = capsys.readouterr().out.splitlines()
    assert wrote == f"report: wrote summary.json, figures/source_fronts.png in {source_only}"
    assert not (source_only / "table2.md").exists() and not (source_only / "table2.csv").exists()
    assert not_yet.startswith(
        "report: not yet made: table2.md, table2.csv, comparison.md, rank_tests.md, "
        "figures/best_paths.png, figures/convergence.png (the groups they need"
    ), not_yet
    assert not_yet.endswith(f"./run evolve --resume {source_only} continues it)"), not_yet


@pytest.mark.parametrize(
    "name, damage, problem",
    [
        ("populations/source-EMO.npz", lambda b: b"not an archive", "not an .npz archive"),
        ("populations/source-ESO.npz", lambda b: b[: len(b) // 2], "a damaged .npz archive"),
        ("ancestors/EMO.npz", lambda b: b[:-40], "a damaged .npz archive"),
        ("results/source-EMO.json", lambda b: b[:-3], "not valid JSON"),
    ],
)
def test_a_damaged_run_file_is_one_line_naming_it(
    source_only, tmp_path, capsys, monkeypatch, name, damage, problem
):
    import shutil

    monkeypatch.delenv("FB_DEBUG", raising=False)
    run_dir = tmp_path / "copy"
    shutil.copytree(source_only, run_dir)
    path = run_dir / name
    path.write_bytes(damage(path.read_bytes()))
    assert report.main([str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith(f"report: error: {path}: cannot be read: {problem}"), err
    assert "pickle" not in err


def test_a_finished_runs_report_lists_every_file(source_only, tmp_path, capsys):
    import shutil

    run_dir = tmp_path / "whole"
    shutil.copytree(source_only, run_dir)
    config = load_experiment("smoke", assignments=TINY, seed=5)
    Pipeline(config, run_dir, LocalEvaluator(load_config_arena(config))).run()
    assert report.main([str(run_dir)]) == 0
    [wrote] = capsys.readouterr().out.splitlines()
    listed = wrote.removeprefix("report: wrote ").removesuffix(f" in {run_dir}").split(", ")
    assert sorted(listed) == sorted(report.expected_files(run_dir))
    for name in listed:
        assert (run_dir / name).is_file(), name
    assert json.loads((run_dir / "summary.json").read_text())["figures"]
