"""A run's (and a study's) config is recorded in provenance.json when the directory is made (its
sha256 and values); a resume, a report or a study's analysis whose config.yaml (study.yaml) no
longer has those values refuses, naming every changed field with both values, instead of
mixing seeds or generation counts into one run."""

import json
import os
import subprocess
import sys

import pytest
import yaml

from fb_common.config import ConfigError
from fb_evolution import report
from fb_evolution.experiment import load_experiment, load_run_config
from fb_evolution.pipeline import load_recorded_config, write_config
from fb_evolution.provenance import check_config_unchanged, config_changes
from fb_evolution.study import StudyDirectory, load_study, load_study_dir, write_study_config


@pytest.fixture
def run_dir(tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    write_config(load_experiment("smoke", seed=7), run_dir, {"command": ["evolve"]})
    return run_dir


def edit(path, change):
    data = yaml.safe_load(path.read_text())
    change(data)
    path.write_text(yaml.safe_dump(data, sort_keys=False))


def seed_and_generations(data):
    data["seed"] = 8
    data["target"]["generations"] = 20


def test_the_config_is_recorded_with_its_sha256_and_values(run_dir):
    import hashlib

    record = json.loads((run_dir / "provenance.json").read_text())
    config = run_dir / "config.yaml"
    assert record["config_sha256"] == hashlib.sha256(config.read_bytes()).hexdigest()
    assert record["config"] == json.loads(json.dumps(load_run_config(config).to_dict()))
    assert load_recorded_config(run_dir) == load_run_config(config)


def test_the_same_values_in_other_bytes_pass(run_dir):
    config = run_dir / "config.yaml"
    config.write_text("# a comment\n" + yaml.safe_dump(yaml.safe_load(config.read_text())))
    assert load_recorded_config(run_dir).seed == 7


def test_a_changed_seed_and_generation_count_are_refused_naming_both(run_dir):
    edit(run_dir / "config.yaml", seed_and_generations)
    with pytest.raises(ConfigError) as caught:
        load_recorded_config(run_dir)
    message = str(caught.value)
    assert message.startswith(f"{run_dir / 'config.yaml'}: fields seed, target.generations: ")
    assert "seed: recorded 7, now 8" in message
    assert "target.generations: recorded 4, now 20" in message


def test_changes_name_nested_added_and_removed_fields():
    recorded = {"seed": 7, "target": {"tasks": ["T1", "T2"], "runs": 2}, "old": 1}
    now = {"seed": 7, "target": {"tasks": ["T1"], "runs": 2}, "new": None}
    assert config_changes(recorded, now) == [
        'target.tasks: recorded ["T1", "T2"], now ["T1"]',
        "old: recorded 1, now absent",
        "new: recorded absent, now null",
    ]


def test_a_run_made_before_the_record_is_not_checked(run_dir):
    provenance = run_dir / "provenance.json"
    record = json.loads(provenance.read_text())
    del record["config"], record["config_sha256"]
    provenance.write_text(json.dumps(record))
    edit(run_dir / "config.yaml", seed_and_generations)
    assert load_recorded_config(run_dir).seed == 8
    provenance.unlink()
    check_config_unchanged(run_dir / "config.yaml", {}, provenance)


def test_evolve_resume_of_an_edited_config_exits_2_in_one_line_and_records_nothing(run_dir):
    edit(run_dir / "config.yaml", seed_and_generations)
    before = (run_dir / "provenance.json").read_bytes()
    env = {k: v for k, v in os.environ.items() if k != "FB_DEBUG"}
    done = subprocess.run(
        [sys.executable, "-m", "fb_evolution.nodes.evolve", "--resume", str(run_dir)],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("evolve: error: "), done.stderr
    assert "fields seed, target.generations" in lines[0]
    assert "seed: recorded 7, now 8" in lines[0]
    assert (run_dir / "provenance.json").read_bytes() == before  # no resumed session recorded
    assert not (run_dir / "checkpoints").exists()


def test_report_of_an_edited_config_refuses(run_dir, capsys, monkeypatch):
    monkeypatch.delenv("FB_DEBUG", raising=False)
    edit(run_dir / "config.yaml", seed_and_generations)
    assert report.main([str(run_dir)]) != 0
    assert "seed: recorded 7, now 8" in capsys.readouterr().err
    assert not (run_dir / "summary.json").exists()


def test_a_studys_edited_config_is_refused(tmp_path):
    root = tmp_path / "study"
    root.mkdir()
    write_study_config(load_study("study-quick"), StudyDirectory(root), {})
    assert load_study_dir(root).seed == 7
    edit(root / "study.yaml", lambda data: data.update(seed=8))
    with pytest.raises(ConfigError, match=r"field seed: .*seed: recorded 7, now 8"):
        load_study_dir(root)
