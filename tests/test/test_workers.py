"""Scale-out: evolve over several simulator workers gives exactly the single-evaluator result,
also when a worker is killed mid-run (its share goes to another worker)."""

import signal
import subprocess
import sys

import pytest

from fb_evolution.experiment import load_experiment
from fb_evolution.pipeline import LocalEvaluator, Pipeline, load_config_arena, write_config
from fb_system_tests.processes import ChildProcess, python_module, wait_for
from fb_system_tests.runs import assert_same_populations, populations

SETTINGS = [
    "source.runs=2",
    "source.population=10",
    "source.generations=6",
    "source.ancestors=10",
    "target.runs=2",
    "target.population=10",
    "target.generations=6",
    "target.tasks=[T1, T2]",
]


@pytest.fixture(scope="module")
def in_process(tmp_path_factory):
    """The same experiment evaluated in-process by the engine: the reference result."""
    config = load_experiment("smoke", assignments=SETTINGS)
    run_dir = tmp_path_factory.mktemp("reference")
    write_config(config, run_dir, {})
    Pipeline(config, run_dir, LocalEvaluator(load_config_arena(config))).run()
    return populations(run_dir)


def evolve_args(run_dir, *extra):
    args = [
        sys.executable,
        "-m",
        "fb_evolution.nodes.evolve",
        "--preset",
        "smoke",
        "--quiet",
        "--no-record",
        "--output",
        str(run_dir),
        *extra,
    ]
    for setting in SETTINGS:
        args += ["--set", setting]
    return args


def test_two_worker_processes_give_the_single_evaluator_run(tmp_path, in_process):
    done = subprocess.run(
        evolve_args(tmp_path / "two", "--workers", "2"), capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "two" / "logs" / "sim1.log").exists()
    assert_same_populations(in_process, populations(tmp_path / "two"))


def test_killing_a_worker_mid_run_still_gives_the_same_result(tmp_path, in_process):
    workers = [
        ChildProcess(
            python_module("fb_sim.nodes.sim", "--ros-args", "-r", f"__ns:=/kill_test_{k}"),
            tmp_path / f"w{k}.log",
        )
        for k in range(2)
    ]
    run_dir = tmp_path / "killed"
    process = subprocess.Popen(
        evolve_args(
            run_dir, "--external-workers", "/kill_test_0,/kill_test_1", "--worker-timeout", "3"
        ),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        wait_for(
            lambda: (run_dir / "populations" / "source-ESO.npz").exists(),
            120,
            "the first finished group",
        )
        workers[1].popen.send_signal(signal.SIGKILL)
        _, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
        assert not workers[1].alive()
        assert "'/kill_test_1' did not answer" in err, err
    finally:
        if process.poll() is None:
            process.kill()
        for worker in workers:
            worker.stop()
    assert_same_populations(in_process, populations(run_dir))
