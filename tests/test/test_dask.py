"""`study --scheduler` on a real Dask cluster on this machine (a `dask scheduler` and `dask
worker` processes, every server bound to 127.0.0.1): the same tables and populations as the
local study through the simulator nodes; a worker killed mid-run changes nothing; the scheduler
gone gives one clear error line and the resume command, and the resumed study is the same."""

import json
import subprocess
import sys

import pytest

from fb_common.cli import user_command
from fb_evolution.distributed import LocalDaskCluster
from fb_system_tests.processes import wait_for
from fb_system_tests.runs import assert_same_populations, populations

TINY = """\
seed: 4
auto_rules: [probe, portfolio]  # racing needs more generations than these tiny runs have
family:
  trails: 2
  seed: 5
  settings: {genomes: 600}
experiment:
  preset: smoke
  overrides:
    source: {runs: 2, population: 12, generations: 12, ancestors: 12}
    target: {runs: 2, population: 12, generations: 15}
    record: {best_paths: false}
"""
EXPERIMENTS = ("experiment", "experiment-source-sparse")
RULE_RUNS = ("auto-probe", "auto-portfolio")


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


def finish(process, timeout=300):
    _, err = process.communicate(timeout=timeout)
    return process.returncode, err


def tables(root):
    """What the study reports: per-trail tables, relatedness rows, the summary (its paths under
    the study directory written relative to it; without the command line and start time)."""

    def text(name):
        return (root / name).read_text().replace(str(root), "STUDY")

    summary = json.loads(text("summary.json"))
    summary.pop("provenance", None)
    out = {"summary.json": summary, "relatedness.csv": text("relatedness.csv")}
    for path in sorted((root / "trails").glob("*.md")):
        out[path.name] = text(path.relative_to(root))
    out["summary.md"] = [
        line for line in text("summary.md").splitlines() if "command `" not in line
    ]
    return out


def choices(run_dir):
    """An automatic-choice run's choices (ancestors/auto-<trail>.json), without the library's
    path and hash (the library records when each set was added)."""
    out = {}
    for path in sorted((run_dir / "ancestors").glob("auto-*.json")):
        record = json.loads(path.read_text())
        out[path.name] = {k: v for k, v in record.items() if k not in ("library", "library_sha256")}
    return out


def assert_same_study(expected, got):
    assert tables(expected) == tables(got)
    for run in EXPERIMENTS + RULE_RUNS:
        assert_same_populations(populations(expected / run), populations(got / run))
    for run in RULE_RUNS:
        assert choices(expected / run) == choices(got / run) and choices(got / run)


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    """The tiny study run locally, through the simulator nodes."""
    root = tmp_path_factory.mktemp("dask")
    config = root / "tiny.yaml"
    config.write_text(TINY)
    code, err = finish(study("--config", str(config), "--output", str(root / "local")))
    assert code == 0, err
    return config, root / "local"


def checkpointed(root):
    """True once some group of the study has a checkpoint or a final population."""
    return any(root.glob("experiment*/checkpoints/*.npz")) or any(
        root.glob("experiment*/populations/*.npz")
    )


def test_a_study_on_the_cluster_equals_the_local_study(local, tmp_path):
    config, expected = local
    with LocalDaskCluster(workers=2, log_dir=tmp_path) as cluster:
        assert cluster.address.startswith("tcp://127.0.0.1:")
        out = tmp_path / "cluster"
        code, err = finish(
            study("--config", str(config), "--output", str(out), "--scheduler", cluster.address)
        )
    assert code == 0, err
    assert f"groups on the Dask cluster at {cluster.address}" in err
    assert_same_study(expected, out)
    # on a cluster the rules join the experiments once their source stages are done: one part
    sessions = json.loads((out / "timing.json").read_text())
    assert list(sessions[0]["seconds"]) == ["set-up", "experiments and rules", "analysis"]


def test_a_worker_killed_mid_run_changes_nothing(local, tmp_path):
    config, expected = local
    with LocalDaskCluster(workers=2, log_dir=tmp_path) as cluster:
        out = tmp_path / "cluster"
        process = study(
            "--config",
            str(config),
            "--output",
            str(out),
            "--scheduler",
            cluster.address,
            "--segment-seconds",
            "0.2",
        )
        wait_for(lambda: checkpointed(out), 120, "a checkpoint of the study")
        cluster.kill_worker(0)
        code, err = finish(process)
        assert cluster.workers[0].poll() is not None
    assert code == 0, err
    assert_same_study(expected, out)


def test_the_scheduler_gone_one_line_and_the_resume_command(local, tmp_path):
    config, expected = local
    out = tmp_path / "cluster"
    with LocalDaskCluster(workers=1, log_dir=tmp_path) as cluster:
        process = study(
            "--config",
            str(config),
            "--output",
            str(out),
            "--scheduler",
            cluster.address,
            "--segment-seconds",
            "0.2",
        )
        wait_for(lambda: checkpointed(out), 120, "a checkpoint of the study")
        cluster.kill_scheduler()
        code, err = finish(process, timeout=120)
    assert code == 1, err
    lines = err.strip().splitlines()
    assert lines[-2].startswith(f"study: error: lost the Dask scheduler at {cluster.address}")
    resume = user_command("study", "--resume", str(out), "--scheduler", cluster.address)
    assert lines[-1] == f"study: resume with: {resume}"
    assert "Traceback" not in err and all(line.startswith("study: ") for line in lines), err
    assert not (out / "summary.json").exists()
    # a new cluster, and the resume: the uninterrupted study
    with LocalDaskCluster(workers=2, log_dir=tmp_path) as again:
        code, err = finish(
            subprocess.Popen(
                [
                    sys.executable,
                    "-m",
                    "fb_evolution.nodes.study",
                    "--resume",
                    str(out),
                    "--quiet",
                    "--scheduler",
                    again.address,
                ],
                stderr=subprocess.PIPE,
                text=True,
            )
        )
    assert code == 0, err
    assert_same_study(expected, out)


def test_no_scheduler_there(local, tmp_path):
    config, _ = local
    from fb_evolution.distributed import free_port

    address = f"tcp://127.0.0.1:{free_port()}"
    out = tmp_path / "nowhere"
    code, err = finish(
        study("--config", str(config), "--output", str(out), "--scheduler", address), timeout=120
    )
    assert code == 1, err
    lines = err.strip().splitlines()
    assert lines[-2].startswith(f"study: error: no Dask scheduler answers at {address}")
    resume = user_command("study", "--resume", str(out), "--scheduler", address)
    assert lines[-1] == f"study: resume with: {resume}"


def evolve(*args):
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "fb_evolution.nodes.evolve",
            "--preset",
            "smoke",
            "--quiet",
            "--set",
            "target.tasks=[T2]",
            *args,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_evolve_on_the_cluster_equals_evolve_through_the_nodes(tmp_path):
    """evolve --scheduler: the same populations; the best paths still recorded through the
    simulator and controller nodes (started for that only)."""
    code, err = finish(evolve("--output", str(tmp_path / "local")))
    assert code == 0, err
    with LocalDaskCluster(workers=2, log_dir=tmp_path) as cluster:
        code, err = finish(
            evolve("--output", str(tmp_path / "cluster"), "--scheduler", cluster.address)
        )
    assert code == 0, err
    assert_same_populations(populations(tmp_path / "local"), populations(tmp_path / "cluster"))
    bags = sorted(p.name for p in (tmp_path / "local" / "bags").iterdir())
    assert bags == sorted(p.name for p in (tmp_path / "cluster" / "bags").iterdir())
    assert len(bags) == 3
    assert (tmp_path / "cluster" / "table2.csv").read_text() == (
        tmp_path / "local" / "table2.csv"
    ).read_text()
