"""`study` end to end as a real process through real simulator and controller nodes, on a tiny
generated family: every file the README promises, a summary that agrees with the experiment's
results, an ancestor library with provenance, and SIGINT + --resume giving the uninterrupted
result."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fb_evolution.fingerprints import run_fingerprints
from fb_evolution.library import AncestorLibrary
from fb_evolution.provenance import numerics
from fb_sim.arena import load_arena
from fb_system_tests.processes import wait_for
from fb_system_tests.runs import assert_same_populations, populations

TINY = """\
seed: 3
auto_rules: [probe, portfolio]  # racing needs more generations than these tiny runs have
family:
  trails: 3
  seed: 5
  settings: {genomes: 800}
experiment:
  preset: smoke
  overrides:
    source: {runs: 2, population: 12, generations: 5, ancestors: 12}
    target: {runs: 2, population: 12, generations: 6}
    record: {best_paths: false}
"""


def study(*args):
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "fb_evolution.nodes.study",
            "--preset",
            "study-quick",
            "--quiet",
            *args,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def finish(process, timeout=600):
    _, err = process.communicate(timeout=timeout)
    return process.returncode, err


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    config = root / "tiny.yaml"
    config.write_text(TINY)
    out = root / "whole"
    code, err = finish(study("--config", str(config), "--output", str(out)))
    assert code == 0, err
    return config, out


def test_the_study_directory_is_complete(tiny):
    _, out = tiny
    sessions = json.loads((out / "timing.json").read_text())
    assert [x["outcome"] for x in sessions] == ["done"]
    assert list(sessions[0]["seconds"]) == ["set-up", "experiments", "rules", "analysis"]
    assert sessions[0]["total_seconds"] == pytest.approx(
        sum(sessions[0]["seconds"].values()), abs=0.2
    )
    for name in (
        "study.yaml",
        "provenance.json",
        "family.yaml",
        "experiment/config.yaml",
        "library.sqlite",
        "summary.json",
        "summary.md",
        "relatedness.csv",
        "figures/outcomes.png",
        "figures/relatedness.png",
    ):
        assert (out / name).is_file(), name
    family = load_arena(out / "family.yaml")
    trails = family.target_task_names
    assert len(trails) == 3
    for trail in trails:
        table = (out / "trails" / f"{trail}.md").read_text()
        assert f"# Trail {trail}" in table and "| EMO |" in table and "| random |" in table
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trails"] == 3 and summary["family"]["generator_seed"] == 5
    assert summary["family"]["sha256"] == family.sha256
    for trail in trails:
        structural = summary["relatedness"][trail]["structural"]["source"]
        bootstrap = family.generator["trails"][trail]["acceptance"]["bootstrap"]
        assert structural["random_at_least_3"] == bootstrap["at_least_counts"][2] / 800
        assert 0 <= structural["route_overlap"] <= 1 and structural["route_length_m"] > 0.6


def test_the_summary_agrees_with_the_experiments_results(tiny):
    _, out = tiny
    summary = json.loads((out / "summary.json").read_text())
    for start, s in summary["starts"].items():
        rates = []
        for trail in summary["per_trail"]:
            ancestry, _, source = start.partition("@")
            run = f"experiment-{source}" if source else "experiment"
            if start.startswith("auto-"):  # a rule's experiment: auto-<rule>/, ancestry auto
                run, ancestry = start, "auto"
            result = json.loads(
                (out / run / "results" / f"target-{trail}-{ancestry}.json").read_text()
            )
            solved = np.array(result["solved_fraction_per_run"])
            rates.append(float((solved > 0).mean()))
            o = summary["per_trail"][trail][start]
            assert o["mean_P"] == pytest.approx(100 * solved.mean())
            assert o["best_time"] == min(result["best_per_run"])
        assert s["success_rate"] == pytest.approx(np.mean(rates))
    assert list(summary["starts"]) == [
        "EMO",
        "ESO",
        "random",
        "EMO@source-sparse",
        "ESO@source-sparse",
        "auto-portfolio",
        "auto-probe",
    ]
    tests = {(r["a"], r["b"], r["metric"]) for r in summary["paired_tests"]}
    assert ("EMO", "ESO", "success_rate") in tests and ("ESO", "random", "best_time") in tests
    assert ("EMO", "EMO@source-sparse", "mean_P") in tests


def test_the_summary_fingerprints_every_experiment_and_verify_reads_them(tiny):
    """Each experiment directory (the rules' too) writes no summary of its own: the study's
    records its fingerprints, every session in timing.json its machine, and `verify` of an
    experiment compares with the study's record."""
    _, out = tiny
    summary = json.loads((out / "summary.json").read_text())
    experiments = sorted(d.name for d in out.iterdir() if (d / "config.yaml").is_file())
    assert sorted(summary["fingerprints"]) == experiments
    assert {"experiment", "auto-probe"} <= set(experiments)
    for name in experiments:
        assert summary["fingerprints"][name] == run_fingerprints(out / name), name
    assert all(s["numerics"] == numerics() for s in json.loads((out / "timing.json").read_text()))
    trail = load_arena(out / "family.yaml").target_task_names[0]
    group = f"target-{trail}-auto"
    done = subprocess.run(
        [sys.executable, "-m", "fb_evolution.verify", str(out / "auto-probe"), group, "--quiet"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"ancestors/auto-{trail}.npz: as summary.json records" in done.stdout, done.stdout
    assert f"{group}: reproduced bit for bit" in done.stdout, done.stdout


def test_the_library_holds_the_studys_ancestors_and_auto_follows_the_probe(tiny):
    _, out = tiny
    with AncestorLibrary(out / "library.sqlite") as library:
        sets = library.load_all()
    # the preset's source task and the further generated one (study-quick: source-sparse)
    assert sorted((s.source_task, s.ancestry) for s in sets) == [
        ("source", "EMO"),
        ("source", "ESO"),
        ("source-sparse", "EMO"),
        ("source-sparse", "ESO"),
    ]
    family = load_arena(out / "family.yaml")
    assert family.source_task_names == ("source", "source-sparse")
    assert len(family.task("source-sparse").lights) == 5
    for s in sets:
        run = "experiment" if s.source_task == "source" else f"experiment-{s.source_task}"
        with np.load(out / run / "ancestors" / f"{s.ancestry}.npz") as data:
            np.testing.assert_array_equal(s.X, data["X"])
        assert s.seed == 3 and s.arena_sha256 == family.sha256
    auto = json.loads((out / "summary.json").read_text())["auto_choice"]
    assert auto["decided"] + auto["ties"] == 3 and 0 <= auto["agreed"] <= auto["decided"]
    for trail, entry in auto["per_trail"].items():
        keys = {
            name: (*p["at_least"][::-1], -p["best_time"]) for name, p in entry["probes"].items()
        }
        assert entry["picked"] == max(keys, key=keys.get), trail


def test_sigint_and_resume_give_the_uninterrupted_study(tiny):
    config, whole = tiny
    out = whole.parent / "interrupted"
    process = study("--config", str(config), "--output", str(out))
    wait_for(
        lambda: (
            any((out / "experiment" / "populations").glob("target-*.npz"))
            if (out / "experiment" / "populations").exists()
            else False
        ),
        300,
        "a finished target group",
    )
    process.send_signal(signal.SIGINT)
    code, err = finish(process)
    assert code in (0, 130), err  # 0: it finished before the signal landed
    if code == 130:
        assert "study --resume" in err
        assert not (out / "summary.json").exists()
        resumed = subprocess.run(
            [sys.executable, "-m", "fb_evolution.nodes.study", "--resume", str(out), "--quiet"],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert resumed.returncode == 0, resumed.stderr
    assert (out / "family.yaml").read_bytes() == (whole / "family.yaml").read_bytes()
    for run in ("experiment", "experiment-source-sparse"):
        assert_same_populations(populations(whole / run), populations(out / run))
    a = json.loads((whole / "summary.json").read_text())
    b = json.loads((out / "summary.json").read_text())
    assert a["starts"] == b["starts"] and a["auto_choice"] == b["auto_choice"]


def test_bad_input_is_refused_with_a_clear_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("family: {trails: 0}\n")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "fb_evolution.nodes.study",
            "--config",
            str(bad),
            "--output",
            str(tmp_path / "x"),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2 and "family.trails" in done.stderr
    done = subprocess.run(
        [sys.executable, "-m", "fb_evolution.nodes.study", "--resume", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2 and "not a study directory" in done.stderr
    assert len(done.stderr.splitlines()) == 1 and "Traceback" not in done.stderr
    done = subprocess.run(
        [sys.executable, "-m", "fb_evolution.nodes.study", "--trails", "x"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2
    assert done.stderr == (
        "study: error: --trails: expected a positive integer, got 'x' (see `study --help`)\n"
    )


def run_study(*args, env=None):
    return subprocess.run(
        [sys.executable, "-m", "fb_evolution.nodes.study", *args],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )


def one_error_line(done, *words):
    """The process failed with bad input (exit 2) in one line on stderr holding `words`."""
    assert done.returncode == 2, done.stdout + done.stderr
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("study: error: "), done.stderr
    for word in words:
        assert word in done.stderr, done.stderr


def test_bad_input_is_refused_in_one_line_before_the_family_is_made(tmp_path):
    out = tmp_path / "study"
    quick = ["--preset", "study-quick", "--quiet"]
    done = run_study(*quick, "--set", "experiment.overrides.source.task=T9", "--output", str(out))
    one_error_line(done, "unknown source task 'T9'", "source, source-sparse")
    done = run_study(*quick, "--set", "experiment.overrides.target.runs=0", "--output", str(out))
    one_error_line(done, "target.runs")
    (tmp_path / "file").write_text("")
    for output in (tmp_path / "file" / "study", Path("/proc/fb-study")):
        one_error_line(run_study(*quick, "--output", str(output)), str(output), "--output")
    one_error_line(run_study(*quick, "--workers", "0", "--output", str(out)), "--workers")
    one_error_line(run_study("--resume", str(out), "--preset", "study"), "--resume", "--preset")
    assert not out.exists()


def test_a_stopped_study_prints_the_resume_command_as_the_user_types_it(tmp_path):
    out = tmp_path / "study"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "fb_evolution.nodes.study",
            "--preset",
            "study-quick",
            "--output",
            str(out),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "FB_RUN": "./run"},  # as ./run starts it
    )
    wait_for(lambda: (out / "study.yaml").exists(), 60, "the study's directory")
    process.send_signal(signal.SIGINT)  # while the family is generated: it stops after that
    code, err = finish(process, timeout=300)
    assert code == 130, err
    assert err.splitlines()[-1] == f"study: resume with: ./run study --resume {out}", err
