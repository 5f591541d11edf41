"""`evolve --preset smoke` end to end as a real process, through real simulator and controller
nodes: a complete run directory, a parsable Table 2, bags that rosbags and mcap_ros2 read, and
recorded poses equal to the batched engine's trajectory; its fingerprints and numerics, and
`verify` reproducing it bit for bit (and finding a flipped value). Then SIGINT mid-run and
--resume."""

import csv
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fb_evolution.fingerprints import run_fingerprints
from fb_evolution.provenance import code_state, git_commit, numerics
from fb_evolution.recording import read_bag_messages, read_bag_metadata, read_bag_poses
from fb_sim.arena import load_arena
from fb_sim.engine import evaluate_genomes
from fb_system_tests.processes import wait_for

TASKS = ["T1", "T2", "T3", "T4", "T5", "T6"]
ANCESTRIES = ["EMO", "ESO", "random"]


def evolve(*args, timeout=600):
    return subprocess.run(
        [sys.executable, "-m", "fb_evolution.nodes.evolve", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("evolve") / "smoke"
    done = evolve("--preset", "smoke", "--output", str(run_dir), "--quiet")
    assert done.returncode == 0, done.stdout + done.stderr
    return run_dir


def test_the_run_directory_is_complete(smoke_run):
    for name in (
        "config.yaml",
        "provenance.json",
        "table2.csv",
        "table2.md",
        "rank_tests.md",
        "summary.json",
        "figures/best_paths.png",
        "figures/convergence.png",
        "figures/source_fronts.png",
        "ancestors/EMO.npz",
        "ancestors/ESO.npz",
    ):
        assert (smoke_run / name).is_file(), name
    groups = ["source-ESO", "source-EMO"] + [f"target-{t}-{a}" for t in TASKS for a in ANCESTRIES]
    for group in groups:
        assert (smoke_run / "populations" / f"{group}.npz").is_file(), group
        assert (smoke_run / "results" / f"{group}.json").is_file(), group
    assert not list((smoke_run / "checkpoints").glob("*.npz"))
    with np.load(smoke_run / "ancestors" / "EMO.npz") as data:
        assert data["X"].shape == (12, 55)


def test_table2_has_the_papers_rows_and_columns(smoke_run):
    with open(smoke_run / "table2.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0].keys()) == ["ancestry", "row", *TASKS]
    for ancestry in ANCESTRIES:
        got = [r["row"] for r in rows if r["ancestry"] == ancestry]
        assert got[:3] == ["P", "M", "B"], got
        p = [
            float(r[t])
            for r in rows
            if r["ancestry"] == ancestry and r["row"] == "P"
            for t in TASKS
        ]
        assert all(0.0 <= v <= 100.0 for v in p)
        # P's second reading after the paper's rows: the results' evaluated shares, pooled
        assert got[3] == "P_evaluated", got
        (evaluated,) = [r for r in rows if r["ancestry"] == ancestry and r["row"] == "P_evaluated"]
        for task in TASKS:
            result = json.loads(
                (smoke_run / "results" / f"target-{task}-{ancestry}.json").read_text()
            )
            shares = result["evaluated_solved_fraction_per_run"]
            assert float(evaluated[task]) == pytest.approx(100.0 * np.mean(shares))


def test_bags_are_read_by_rosbags_and_mcap_ros2_and_match_the_engine(smoke_run):
    from mcap_ros2.reader import read_ros2_messages

    arena = load_arena()
    for task, ancestry in (("T1", "EMO"), ("T5", "random")):
        bag = smoke_run / "bags" / f"{task}-{ancestry}"
        assert (bag / "metadata.yaml").is_file()
        metadata = read_bag_metadata(bag)
        genome = np.array(eval(metadata["genome"]), dtype=float)  # a JSON list of floats
        assert metadata["task"] == task and metadata["ancestry"] == ancestry
        topics = {topic for topic, *_ in read_bag_messages(bag)}
        assert {
            "/ir_scan",
            "/light_scan",
            "/cmd_vel",
            "/odom",
            "/arena",
            "/episode_state",
            "/clock",
            "/tf",
            "/path",
        } <= topics
        poses = read_bag_poses(bag)
        expected = evaluate_genomes(
            arena, task, genome[np.newaxis], record_trajectories=True
        ).trajectories[0]
        np.testing.assert_allclose(poses[:, :2], expected[: len(poses), :2], atol=1e-9)
        mcap_file = next(bag.glob("*.mcap"))
        decoded = [m for m in read_ros2_messages(str(mcap_file), topics=["/odom"])]
        assert len(decoded) == len(poses)
        assert decoded[-1].ros_msg.pose.pose.position.x == pytest.approx(poses[-1, 0], abs=1e-12)


def test_report_rebuilds_the_same_table(smoke_run, tmp_path):
    before = (smoke_run / "table2.csv").read_text()
    (smoke_run / "table2.csv").unlink()
    done = subprocess.run(
        [sys.executable, "-m", "fb_evolution.report", str(smoke_run)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert (smoke_run / "table2.csv").read_text() == before


def test_the_summary_has_the_fingerprints_and_the_provenance_the_numerics(smoke_run):
    summary = json.loads((smoke_run / "summary.json").read_text())
    assert summary["fingerprints"] == run_fingerprints(smoke_run)
    assert set(summary["fingerprints"]["ancestors"]) == {"EMO", "ESO"}
    groups = ["source-ESO", "source-EMO"] + [f"target-{t}-{a}" for t in TASKS for a in ANCESTRIES]
    assert sorted(summary["fingerprints"]["populations"]) == sorted(groups)
    provenance = json.loads((smoke_run / "provenance.json").read_text())
    assert provenance["numerics"] == numerics()  # this machine's, as the run's process saw it


def verify(*args):
    return subprocess.run(
        [sys.executable, "-m", "fb_evolution.verify", *args],
        capture_output=True,
        text=True,
        timeout=600,
    )


def digests(root):
    return {
        p.relative_to(root): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def test_verify_reproduces_the_run_bit_for_bit_and_names_a_changed_generation(smoke_run, tmp_path):
    before = digests(smoke_run)
    done = verify(str(smoke_run))
    assert done.returncode == 0, done.stdout + done.stderr
    for group in [f"target-{t}-{a}" for t in TASKS for a in ANCESTRIES]:
        assert f"{group}: reproduced bit for bit" in done.stdout, done.stdout
        assert f"verify: {group}: generation 4/4" in done.stderr  # progress per group
    assert "ancestors/EMO.npz: reproduced bit for bit" in done.stdout
    assert done.stdout.splitlines()[-1] == "verify: nothing differs (20 checked)"
    assert digests(smoke_run) == before  # the run directory is only read
    # one bit of one saved value: run 1's best at generation 3 of target-T4-ESO
    copy = tmp_path / "copy"
    shutil.copytree(smoke_run, copy, ignore=shutil.ignore_patterns("bags", "figures"))
    path = copy / "populations" / "target-T4-ESO.npz"
    with np.load(path) as data:
        arrays = {k: np.array(data[k]) for k in data.files}
    arrays["history_best"].view(np.uint64)[2, 1, 0] ^= np.uint64(1)
    np.savez(path, **arrays)
    done = verify(str(copy), "target-T4-ESO", "target-T1-EMO", "--quiet")
    assert done.returncode == 1, done.stdout + done.stderr
    assert "target-T4-ESO: differs (run 1 from generation 3)" in done.stdout, done.stdout
    assert "target-T1-EMO: reproduced bit for bit" in done.stdout
    assert done.stdout.splitlines()[-1] == "verify: 1 of 4 differ: target-T4-ESO"
    assert done.stderr == ""
    done = verify(str(copy), "target-T7-EMO")
    assert done.returncode == 2 and done.stderr.startswith("verify: error: 'target-T7-EMO' is")
    assert done.stderr.count("\n") == 1


def test_bad_command_lines_fail_with_a_message(tmp_path):
    done = evolve(
        "--preset", "smoke", "--set", "target.population=2", "--output", str(tmp_path / "x")
    )
    assert done.returncode == 2 and "target.population" in done.stderr
    done = evolve("--resume", str(tmp_path / "nothing"))
    assert done.returncode == 2 and "no run to resume" in done.stderr
    done = evolve("--help")
    assert done.returncode == 0 and "--resume RUN_DIR" in done.stdout
    # every error is one line on stderr, an option's too (not argparse's usage text first)
    done = evolve("--seed", "x", "--output", str(tmp_path / "y"))
    assert done.returncode == 2
    assert done.stderr == "evolve: error: --seed: invalid int value: 'x' (see `evolve --help`)\n"
    assert not (tmp_path / "y").exists()


def one_error_line(done, *words):
    """The process failed with bad input (exit 2) in one line on stderr holding `words`."""
    assert done.returncode == 2, done.stdout + done.stderr
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("evolve: error: "), done.stderr
    for word in words:
        assert word in done.stderr, done.stderr


def test_bad_input_is_refused_in_one_line_before_any_work(tmp_path):
    # an unknown task: at once (not after the source stage), naming it and the known ones
    out = tmp_path / "t9"
    done = evolve("--preset", "smoke", "--set", "target.tasks=[T1, T9]", "--output", str(out))
    one_error_line(done, "target.tasks[1]", "unknown task 'T9'", "T1, T2, T3, T4, T5, T6")
    assert not out.exists()
    done = evolve("--preset", "smoke", "--set", "source.task=T0", "--output", str(out))
    one_error_line(done, "source.task", "unknown task 'T0'", "source")
    # an output that cannot be made or written: one line, no traceback
    (tmp_path / "file").write_text("")
    for output, reason in (
        (tmp_path / "file" / "run", "Not a directory"),
        (tmp_path / "file", "is a file"),
        (Path("/proc/fb-run"), "cannot be created or written"),
    ):
        done = evolve("--preset", "smoke", "--quiet", "--output", str(output))
        one_error_line(done, str(output), "--output", reason)
    done = evolve("--preset", "smoke", "--workers", "0", "--output", str(out))
    one_error_line(done, "--workers: expected a positive integer, got '0'")
    # --resume takes the run's recorded config: a preset too is refused, not ignored
    done = evolve("--resume", str(out), "--preset", "smoke")
    one_error_line(done, "--resume", "--preset")
    assert not out.exists()


def test_a_too_large_ancestor_set_is_one_line_without_a_resume_hint(tmp_path):
    """Found after the source stage (the non-dominated set of 2 x 12 genomes exceeds 4): the
    shared one-line rule of evolve and study, no traceback, and no resume (it would fail
    again): the message says which population to start a new run with."""
    done = evolve(
        "--preset",
        "smoke",
        "--quiet",
        "--no-record",
        "--set",
        "source.ancestors=nondominated",
        "--set",
        "target.population=4",
        "--output",
        str(tmp_path / "run"),
    )
    assert done.returncode == 1, done.stderr
    [error] = [line for line in done.stderr.splitlines() if "error" in line]
    assert error.startswith("evolve: error: the EMO ancestor set has "), done.stderr
    assert "--set target.population=" in error
    assert "Traceback" not in done.stderr and "resume with" not in done.stderr


def test_sigint_mid_run_then_resume_gives_the_uninterrupted_result(smoke_run, tmp_path):
    run_dir = tmp_path / "interrupted"
    args = ["--preset", "smoke", "--quiet", "--no-record"]
    process = subprocess.Popen(
        [sys.executable, "-m", "fb_evolution.nodes.evolve", *args, "--output", str(run_dir)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "FB_RUN": "./run"},  # as ./run starts it
    )
    wait_for(
        lambda: len(list((run_dir / "populations").glob("target-*.npz"))) >= 2,
        120,
        "two finished target groups",
    )
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    # the command as the user types it on the pip set-up (`evolve` alone is no command there)
    assert err.splitlines()[-1] == f"evolve: resume with: ./run evolve --resume {run_dir}", err
    assert not (run_dir / "table2.csv").exists()
    done = evolve("--resume", str(run_dir), "--quiet", "--no-record")
    assert done.returncode == 0, done.stderr
    # provenance.json records the resumed session and the code it ran, after the first's
    provenance = json.loads((run_dir / "provenance.json").read_text())
    assert provenance["commit"] == git_commit()
    [resumed] = provenance["resumed"]
    assert resumed["command"] == ["evolve", "--resume", str(run_dir), "--quiet", "--no-record"]
    assert {k: resumed[k] for k in ("commit", "uncommitted")} == code_state()
    assert resumed["started"] > provenance["started"]
    assert resumed["numerics"] == provenance["numerics"]  # each session records its machine
    for expected in sorted((smoke_run / "populations").glob("*.npz")):
        with np.load(expected) as a, np.load(run_dir / "populations" / expected.name) as b:
            for key in a.files:
                np.testing.assert_array_equal(a[key], b[key], err_msg=f"{expected.name} {key}")
