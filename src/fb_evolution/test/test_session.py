"""What evolve and study share when a run cannot start, stops or fails (nodes.session): the
resume command as the user types it, the one-line error rule, the output directory's checks,
the worker options' ranges."""

import argparse
import os
from pathlib import Path

import pytest

from fb_common.config import ConfigError
from fb_evolution.nodes.session import (
    add_worker_arguments,
    check_new_output,
    make_output,
    resume_command,
    run_failed,
    stopped,
)
from fb_evolution.nodes.workers import WorkerError
from fb_evolution.pipeline import AncestorSetTooLarge


def test_the_resume_command_is_the_one_the_user_types(monkeypatch, tmp_path):
    run = tmp_path / "my run"
    monkeypatch.setenv("FB_RUN", "./run")  # what ./run exports: the pip set-up
    assert resume_command("evolve", run, None) == f"./run evolve --resume '{run}'"
    assert resume_command("study", run, "local:2") == (
        f"./run study --resume '{run}' --scheduler local:2"
    )
    monkeypatch.delenv("FB_RUN")  # a ROS 2 install: the executables are ros2 run's
    assert resume_command("evolve", run, None) == (f"ros2 run fb_evolution evolve --resume '{run}'")


def test_a_failed_run_is_one_line_and_a_resume_hint_only_when_a_resume_can_help(
    monkeypatch, capsys
):
    monkeypatch.delenv("FB_DEBUG", raising=False)
    assert run_failed("evolve", WorkerError("worker /w0 died\nits log: x"), "R") == 1
    assert capsys.readouterr().err == (
        "evolve: error: worker /w0 died its log: x\nevolve: resume with: R\n"
    )
    too_large = AncestorSetTooLarge("the EMO ancestor set has 6 genomes, more than 4")
    assert run_failed("study", too_large, "R") == 1
    assert capsys.readouterr().err == (
        "study: error: the EMO ancestor set has 6 genomes, more than 4\n"
    )
    assert stopped("study", 15, "R") == 143
    assert capsys.readouterr().err.splitlines()[-2:] == [
        "study: SIGTERM received; every group's last checkpoint is saved.",
        "study: resume with: R",
    ]


def test_an_output_that_cannot_be_made_or_written_is_a_config_error(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(ConfigError, match=r"field '--output': cannot be created .*Not a dir"):
        make_output(tmp_path / "file" / "run")
    with pytest.raises(ConfigError, match=r"field '--output': cannot be created or written"):
        make_output(Path("/proc/fb-run"))
    with pytest.raises(ConfigError, match=r"is a file, not a directory"):
        check_new_output(tmp_path / "file")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("")
    with pytest.raises(ConfigError, match=r"exists and is not empty"):
        check_new_output(tmp_path / "full")
    check_new_output(tmp_path / "new")
    make_output(tmp_path / "new" / "deeper")
    assert (tmp_path / "new" / "deeper").is_dir()
    assert list((tmp_path / "new" / "deeper").iterdir()) == []  # the probe leaves nothing


@pytest.mark.parametrize(
    "option, value",
    [
        ("--workers", "0"),
        ("--workers", "-1"),
        ("--worker-timeout", "0"),
        ("--segment-seconds", "nan"),
    ],
)
def test_the_worker_options_refuse_what_cannot_run(option, value, capsys):
    parser = argparse.ArgumentParser(prog="evolve")
    add_worker_arguments(parser)
    with pytest.raises(SystemExit):
        parser.parse_args([option, value])
    assert f"{option}: expected a positive" in capsys.readouterr().err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes in a read-only directory")
def test_a_read_only_output_is_a_config_error(tmp_path):
    (tmp_path / "ro").mkdir()
    (tmp_path / "ro").chmod(0o555)
    try:
        for output in (tmp_path / "ro", tmp_path / "ro" / "run"):
            with pytest.raises(ConfigError, match=r"cannot be created or written .*Permission"):
                make_output(output)
    finally:
        (tmp_path / "ro").chmod(0o755)
