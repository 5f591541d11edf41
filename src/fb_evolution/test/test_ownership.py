"""One owner per run and study directory (fb_evolution.ownership), with real processes: while
one process owns a directory, evolve --resume, report, study --resume and study --analyse of it
are refused in one line naming the directory and the owner's pid (exit 2), an experiment of a
study is owned with its study, read-only commands need no lock, and a SIGKILLed owner's lock
is gone at once."""

import json
import os
import signal
import subprocess
import sys
import textwrap

import pytest
from tiny_runs import TINY

from fb_evolution.experiment import load_experiment
from fb_evolution.ownership import LOCK_FILE, DirectoryInUse, Ownership, holder, own
from fb_evolution.pipeline import LocalEvaluator, Pipeline, load_config_arena, write_config
from fb_evolution.study import StudyDirectory, load_study, write_study_config

HOLD = textwrap.dedent(
    """
    import sys, time
    from fb_evolution.ownership import own
    with own(sys.argv[1], ["evolve", "--resume", sys.argv[1]]):
        print("held", flush=True)
        time.sleep(600)
    """
)


class Holder:
    """A separate process that owns `directory` until killed."""

    def __init__(self, directory):
        self.process = subprocess.Popen(
            [sys.executable, "-c", HOLD, str(directory)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        line = self.process.stdout.readline()
        assert line == "held\n", line + self.process.stderr.read()

    @property
    def pid(self):
        return self.process.pid

    def kill(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGKILL)
        self.process.wait(timeout=30)


@pytest.fixture
def holding():
    holders = []

    def hold(directory):
        holders.append(Holder(directory))
        return holders[-1]

    yield hold
    for h in holders:
        h.kill()


def command(module, *args):
    env = {k: v for k, v in os.environ.items() if k != "FB_DEBUG"}
    return subprocess.run(
        [sys.executable, "-m", module, *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )


def refused(done, program, directory, pid):
    """Exit 2 and one line naming the directory and the owner's pid, no traceback."""
    assert done.returncode == 2, done.stdout + done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"{program}: error: {directory} is in use by process {pid} ("), (
        lines[0]
    )
    assert "evolve --resume" in lines[0] and "Traceback" not in done.stderr


@pytest.fixture(scope="module")
def source_run(tmp_path_factory):
    """A tiny run stopped after its source stage."""
    run_dir = tmp_path_factory.mktemp("owned") / "run"
    config = load_experiment("smoke", assignments=TINY, seed=5)
    run_dir.mkdir()
    write_config(config, run_dir, {})
    Pipeline(config, run_dir, LocalEvaluator(load_config_arena(config))).run_source()
    return run_dir


def test_a_second_owner_in_this_process_is_refused_and_the_first_release_frees_it(tmp_path):
    with own(tmp_path, ["evolve", "--resume", "x"]):
        assert holder(tmp_path)["pid"] == os.getpid()
        assert holder(tmp_path)["command"] == "evolve --resume x"
        with pytest.raises(DirectoryInUse, match=rf"{tmp_path} is in use by process {os.getpid()}"):
            own(tmp_path)
    with own(tmp_path):  # released: free again
        pass


def test_evolve_resume_and_report_are_refused_while_another_process_owns_the_run(
    source_run, holding
):
    owner = holding(source_run)
    refused(
        command("fb_evolution.nodes.evolve", "--resume", source_run),
        "evolve",
        source_run,
        owner.pid,
    )
    refused(command("fb_evolution.report", source_run), "report", source_run, owner.pid)
    assert not (source_run / "summary.json").exists()  # report wrote nothing
    with pytest.raises(DirectoryInUse):
        own(source_run)


def test_a_read_only_command_needs_no_lock(source_run, holding, tmp_path):
    holding(source_run)
    done = command("fb_evolution.library_cli", "add", tmp_path / "lib.sqlite", source_run)
    assert done.returncode == 0, done.stderr


def test_a_sigkilled_owner_leaves_the_directory_free_at_once(source_run, holding):
    owner = holding(source_run)
    owner.kill()
    assert json.loads((source_run / LOCK_FILE).read_text())["pid"] == owner.pid  # stale record
    done = command("fb_evolution.report", source_run)
    assert done.returncode == 0, done.stderr
    assert "summary.json" in done.stdout


@pytest.fixture
def study_dir(tmp_path):
    root = tmp_path / "study"
    root.mkdir()
    write_study_config(load_study("study-quick"), StudyDirectory(root), {})
    (root / "experiment").mkdir()
    return root


def test_study_resume_and_analyse_are_refused_while_another_process_owns_the_study(
    study_dir, holding
):
    owner = holding(study_dir)
    study = "fb_evolution.nodes.study"
    refused(command(study, "--resume", study_dir), "study", study_dir, owner.pid)
    refused(command(study, "--analyse", study_dir), "study", study_dir, owner.pid)


def test_an_experiment_of_a_study_is_owned_with_its_study(study_dir, holding):
    experiment = study_dir / "experiment"
    owner = holding(study_dir)
    with pytest.raises(DirectoryInUse, match=rf"{study_dir} is in use by process {owner.pid}"):
        own(experiment)
    assert not (experiment / LOCK_FILE).exists()
    owner.kill()
    # and the other way round: an evolve in the experiment holds the study
    owner = holding(experiment)
    refused(
        command("fb_evolution.nodes.study", "--resume", study_dir), "study", study_dir, owner.pid
    )
    with Ownership() as mine:
        with pytest.raises(DirectoryInUse):
            mine.take(experiment)
        assert mine.directories == []
