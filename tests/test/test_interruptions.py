"""Interruptions and failures lose nothing and stop nothing: SIGTERM in the source stage and
during recording, SIGKILL at a random moment, nodes that stop answering, two runs at once."""

import os
import re
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest
import rclpy

from fb_controller.genome import random_genomes
from fb_evolution.nodes.lockstep import LockstepDriver, LockstepError
from fb_evolution.recording import read_bag_poses
from fb_system_tests.processes import ChildProcess, python_module, wait_for
from fb_system_tests.runs import assert_same_populations, populations

SMALL = [
    "--set",
    "source.generations=6",
    "--set",
    "target.generations=6",
    "--set",
    "target.tasks=[T1, T3]",
]


def evolve(*args):
    """evolve with the smoke preset, or a --resume (which takes the run's recorded config and
    refuses a preset)."""
    preset = [] if "--resume" in args else ["--preset", "smoke"]
    return subprocess.Popen(
        [sys.executable, "-m", "fb_evolution.nodes.evolve", *preset, "--quiet", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def finish(process, timeout=300):
    _, err = process.communicate(timeout=timeout)
    return process.returncode, err


def loadable(run_dir, killed=False):
    """Every file evolve wrote opens: no half-written npz, JSON or bag (after SIGKILL a
    temporary file being written may remain: it is never read)."""
    for path in run_dir.rglob("*.npz"):
        with np.load(path) as data:
            for key in data.files:
                data[key]
    for path in run_dir.rglob("*.json"):
        import json

        json.loads(path.read_text())
    for bag in (run_dir / "bags").glob("*") if (run_dir / "bags").exists() else []:
        if bag.name.startswith("."):  # a bag being written (staged under a hidden name)
            assert killed, f"{bag} left behind"
            continue
        assert read_bag_poses(bag).shape[1] == 3, bag
    if not killed:
        assert not [
            p for p in run_dir.rglob("*") if p.name.startswith(".") and p.name.endswith(".tmp")
        ], "temporary files left"


def started_evolving(run_dir):
    """A generation has been saved: a checkpoint (transient: a group's is removed when the group
    finishes) or a finished group's population."""
    return any(
        (run_dir / sub).glob("*.npz")
        for sub in ("checkpoints", "populations")
        if (run_dir / sub).exists()
    )


def checkpoint_times(run_dir):
    """checkpoint file name -> its modification time (ns), for those there now."""
    times = {}
    for path in (run_dir / "checkpoints").glob("*.npz"):
        try:
            times[path.name] = path.stat().st_mtime_ns
        except FileNotFoundError:  # replaced or removed between glob and stat
            pass
    return times


def holders(directory):
    """Processes that hold a file of `directory` open (the nodes write their logs there)."""
    found = set()
    for fd_dir in os.scandir("/proc"):
        if not fd_dir.name.isdigit():
            continue
        try:
            for fd in os.scandir(f"/proc/{fd_dir.name}/fd"):
                if os.readlink(fd.path).startswith(str(directory)):
                    found.add(int(fd_dir.name))
        except OSError:
            continue
    return found


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("whole") / "run"
    code, err = finish(evolve("--output", str(run_dir), *SMALL))
    assert code == 0, err
    return run_dir


def assert_same_result(expected_dir, got_dir):
    assert_same_populations(populations(expected_dir), populations(got_dir))


def test_sigterm_in_the_source_stage_then_resume(tmp_path, uninterrupted):
    run_dir = tmp_path / "run"
    process = evolve("--output", str(run_dir), *SMALL)
    wait_for(lambda: started_evolving(run_dir), 120, "the first saved generation")
    process.send_signal(signal.SIGTERM)
    code, err = finish(process)
    assert code == 143 and "SIGTERM" in err and f"evolve --resume {run_dir}" in err, err
    loadable(run_dir)
    assert not (run_dir / "table2.csv").exists(), "the run went on to the end"
    code, err = finish(evolve("--resume", str(run_dir)))
    assert code == 0, err
    assert_same_result(uninterrupted, run_dir)
    for bag in (uninterrupted / "bags").iterdir():
        np.testing.assert_array_equal(
            read_bag_poses(bag), read_bag_poses(run_dir / "bags" / bag.name)
        )


def test_sigint_while_recording_leaves_only_complete_bags(tmp_path, uninterrupted):
    run_dir = tmp_path / "run"
    process = evolve("--output", str(run_dir), *SMALL)
    wait_for(
        lambda: (run_dir / "bags").exists() and any((run_dir / "bags").iterdir()),
        180,
        "the first bag",
    )
    process.send_signal(signal.SIGINT)
    code, err = finish(process)
    # The signal lands while bags are being recorded (the first is there, five more follow):
    # the bag in progress is finished, the run stops before the next (or, if it was the last,
    # before the report) and says how to resume. Never 0: that would mean it was not stopped.
    assert code == 130 and "SIGINT" in err and f"evolve --resume {run_dir}" in err, err
    assert not (run_dir / "table2.md").exists(), "the run went on to its report"
    loadable(run_dir)
    code, err = finish(evolve("--resume", str(run_dir)))
    assert code == 0, err
    assert sorted(p.name for p in (run_dir / "bags").iterdir()) == sorted(
        p.name for p in (uninterrupted / "bags").iterdir()
    )


def test_sigkill_at_a_random_moment_loses_only_the_generation_in_progress(tmp_path, uninterrupted):
    run_dir = tmp_path / "run"
    process = evolve("--output", str(run_dir), *SMALL)
    wait_for(lambda: started_evolving(run_dir), 120, "the first saved generation")
    # Killed just after a checkpoint has been replaced: mid-generation, with files being
    # written all the time (not after a sleep, whose moment would depend on the machine).
    first = checkpoint_times(run_dir)
    wait_for(lambda: checkpoint_times(run_dir).items() - first.items(), 120, "a later checkpoint")
    process.kill()
    process.communicate(timeout=30)
    loadable(run_dir, killed=True)
    wait_for(lambda: not holders(run_dir / "logs"), 20, "evolve's nodes to exit with it")
    code, err = finish(evolve("--resume", str(run_dir)))
    assert code == 0, err
    assert_same_result(uninterrupted, run_dir)
    assert sorted(p.name for p in (run_dir / "bags").iterdir()) == sorted(
        p.name for p in (uninterrupted / "bags").iterdir()
    ), "stale partial bags"


# The step at which the stalling controller stops answering (or stops the simulator): mid-way
# through the 200-step source episode, fixed by the test rather than by the machine's speed.
STALL_STEP = 20


def drive_catching(driver, genome, errors):
    try:
        driver.drive(genome, "source")
    except Exception as error:
        errors.append(error)


@pytest.mark.parametrize(
    ("stalled", "message"),
    [("controller", "no cmd_vel stamped"), ("simulator", "did not answer")],
)
def test_a_node_that_stops_answering_mid_episode_fails_the_episode_clearly(
    tmp_path, stalled, message
):
    sim = ChildProcess(python_module("fb_sim.nodes.sim"), tmp_path / "sim.log")
    stop = ["--stop-pid", str(sim.pid)] if stalled == "simulator" else []
    controller = ChildProcess(
        python_module("fb_system_tests.stalling_controller", "--answers", str(STALL_STEP), *stop),
        tmp_path / "controller.log",
    )
    rclpy.init()
    node = rclpy.create_node("stall_test")
    try:
        driver = LockstepDriver(node, timeout=2.0)
        # The driver's probe step takes one answer; the episode's step STALL_STEP is the last.
        errors = []
        thread = threading.Thread(
            target=drive_catching,
            args=(driver, random_genomes(1, np.random.default_rng(1))[0], errors),
        )
        thread.start()
        thread.join(120)  # the driver's own timeouts end it in about 12 s
        assert not thread.is_alive(), "the driver hangs"
        assert len(errors) == 1 and isinstance(errors[0], LockstepError), errors
        assert message in str(errors[0])
        stall = "stopped process" if stalled == "simulator" else "silent from now on"
        assert stall in controller.output(), "the episode failed before the stall"
        driver.destroy()
    finally:
        os.kill(sim.pid, signal.SIGCONT)
        node.destroy_node()
        rclpy.shutdown()
        controller.stop()
        sim.stop()


def test_a_worker_that_stops_answering_ends_evolve_with_a_clear_error(tmp_path):
    worker = ChildProcess(
        python_module("fb_sim.nodes.sim", "--ros-args", "-r", "__ns:=/stalled"), tmp_path / "w.log"
    )
    run_dir = tmp_path / "run"
    process = evolve(
        "--output", str(run_dir), "--external-workers", "/stalled", "--worker-timeout", "2", *SMALL
    )
    try:
        wait_for(lambda: started_evolving(run_dir), 120, "the first saved generation")
        os.kill(worker.pid, signal.SIGSTOP)
        code, err = finish(process, timeout=120)
        assert code == 1, err
        assert "every simulator worker has failed" in err
        assert f"evolve --resume {run_dir}" in err
        loadable(run_dir)
    finally:
        os.kill(worker.pid, signal.SIGCONT)
        worker.stop()


def test_two_runs_at_once_use_separate_graphs(tmp_path, uninterrupted):
    runs = [evolve("--output", str(tmp_path / name), *SMALL) for name in ("a", "b")]
    results = [finish(p) for p in runs]
    for code, err in results:
        assert code == 0, err
    domains = [re.search(r"private ROS domain (\d+)", err).group(1) for _, err in results]
    assert domains[0] != domains[1]
    for name in ("a", "b"):
        assert_same_result(uninterrupted, tmp_path / name)
        for bag in (uninterrupted / "bags").iterdir():
            np.testing.assert_array_equal(
                read_bag_poses(bag), read_bag_poses(tmp_path / name / "bags" / bag.name)
            )
