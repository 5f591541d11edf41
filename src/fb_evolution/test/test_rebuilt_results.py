"""A finished group's results/<group>.json that is missing is rebuilt from its
populations/<group>.npz (Pipeline.rebuild_results: the summary finish_group writes, without the
wall time), on resume, by `report` and by a study's analysis, instead of being skipped or
crashing."""

import json
import shutil
from pathlib import Path

import pytest
from tiny_runs import TINY

from fb_evolution import report
from fb_evolution.experiment import load_experiment
from fb_evolution.pipeline import LocalEvaluator, Pipeline, load_config_arena, write_config
from fb_evolution.study import (
    StudyDirectory,
    experiment_configs,
    load_study,
    prepare_family,
    write_study_config,
)
from fb_evolution.study_report import analyse_study
from fb_sim.arena import load_arena

LOST = ("source-EMO", "target-T1-EMO", "target-T5-random")
TIMING = ("seconds", "generations_timed")
"""What only the session that finished a group knew."""


def without_timing(result):
    return {k: v for k, v in result.items() if k not in (*TIMING, "rebuilt_from")}


def pipeline_of(run_dir):
    from fb_evolution.experiment import load_run_config

    config = load_run_config(run_dir / "config.yaml")
    return Pipeline(config, run_dir, LocalEvaluator(load_config_arena(config)))


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("rebuilt") / "run"
    config = load_experiment("smoke", assignments=TINY, seed=5)
    run_dir.mkdir()
    write_config(config, run_dir, {})
    Pipeline(config, run_dir, LocalEvaluator(load_config_arena(config))).run()
    return run_dir


def lose(run_dir: Path, tmp_path: Path, groups=LOST):
    """A copy of `run_dir` without the results files of `groups`; -> (copy, the originals)."""
    copy = tmp_path / "copy"
    shutil.copytree(run_dir, copy)
    originals = {}
    for group in groups:
        path = copy / "results" / f"{group}.json"
        originals[group] = json.loads(path.read_text())
        path.unlink()
    return copy, originals


def assert_rebuilt(run_dir, originals):
    for group, original in originals.items():
        rebuilt = json.loads((run_dir / "results" / f"{group}.json").read_text())
        assert rebuilt["rebuilt_from"] == f"populations/{group}.npz"
        assert not set(TIMING) & set(rebuilt)
        assert without_timing(rebuilt) == without_timing(original), group
        assert set(original) - set(TIMING) == set(rebuilt) - {"rebuilt_from"}


def test_a_resume_rebuilds_a_finished_groups_lost_results_and_evolves_nothing(finished, tmp_path):
    run_dir, originals = lose(finished, tmp_path)
    populations = {p.name: p.read_bytes() for p in (run_dir / "populations").glob("*.npz")}
    pipeline_of(run_dir).run()
    assert_rebuilt(run_dir, originals)
    assert {p.name: p.read_bytes() for p in (run_dir / "populations").glob("*.npz")} == populations
    assert not list((run_dir / "checkpoints").glob("*.npz"))


def test_rebuild_results_leaves_whole_runs_and_unfinished_groups_alone(finished, tmp_path):
    assert pipeline_of(finished).rebuild_results() == []
    run_dir, _ = lose(finished, tmp_path, groups=["target-T1-ESO"])
    (run_dir / "populations" / "target-T1-ESO.npz").unlink()  # not finished after all
    assert pipeline_of(run_dir).rebuild_results() == []
    assert not (run_dir / "results" / "target-T1-ESO.json").exists()


def test_report_rebuilds_a_lost_results_file(finished, tmp_path, capsys):
    run_dir, originals = lose(finished, tmp_path)
    (run_dir / "table2.md").unlink(missing_ok=True)
    assert report.main([str(run_dir)]) == 0, capsys.readouterr().err
    assert_rebuilt(run_dir, originals)
    assert (run_dir / "table2.md").is_file()
    expected = tmp_path / "whole"
    shutil.copytree(finished, expected)
    assert report.main([str(expected)]) == 0
    assert (run_dir / "table2.csv").read_text() == (expected / "table2.csv").read_text()


@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory):
    """A study of the shipped arena's trails with tiny experiments, evolved in-process."""
    root = tmp_path_factory.mktemp("study") / "study"
    root.mkdir()
    study = load_study(
        "study-quick",
        assignments=[
            f"family.file={load_arena().source_file}",
            "extra_sources=[]",
            "auto_rules=[]",
            "experiment.overrides={source: {runs: 2, population: 8, generations: 3, "
            "ancestors: 6}, target: {runs: 2, population: 8, generations: 3}, "
            "record: {best_paths: false}}",
        ],
    )
    files = StudyDirectory(root)
    write_study_config(study, files, {})
    family = prepare_family(study, files)
    for name, config in experiment_configs(study, family, load_arena(family)).items():
        run_dir = root / name
        run_dir.mkdir()
        write_config(config, run_dir, {})
        Pipeline(config, run_dir, LocalEvaluator(load_config_arena(config))).run()
    analyse_study(root)
    return root


def test_a_studys_analysis_rebuilds_a_lost_results_file(tiny_study, tmp_path):
    root = tmp_path / "study"
    shutil.copytree(tiny_study, root)
    experiment = root / "experiment"
    originals = {}
    for group in LOST:
        path = experiment / "results" / f"{group}.json"
        originals[group] = json.loads(path.read_text())
        path.unlink()
    analyse_study(root)
    assert_rebuilt(experiment, originals)
    summary = json.loads((root / "summary.json").read_text())
    whole = json.loads((tiny_study / "summary.json").read_text())
    assert summary["per_trail"] == whole["per_trail"]
    assert summary["starts"] == whole["starts"]
