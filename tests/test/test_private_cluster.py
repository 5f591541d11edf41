"""`evolve --scheduler local:2` SIGKILLed once its private Dask cluster is up leaves no process
of that cluster behind (scheduler, the two `dask worker` nannies, their worker processes and
multiprocessing's resource trackers: 7 in all), and `--resume` then starts a cluster of its own
and finishes the run."""

import re
import signal
import subprocess
import sys
from pathlib import Path

from fb_system_tests.processes import wait_for

PROC = Path("/proc")

SMALL = [
    "--set",
    "source.generations=40",
    "--set",
    "target.tasks=[T1]",
]


def evolve(*args, stderr=subprocess.PIPE):
    return subprocess.Popen(
        [sys.executable, "-m", "fb_evolution.nodes.evolve", "--quiet", "--no-record", *args],
        stdout=subprocess.DEVNULL,
        stderr=stderr,
        text=True,
    )


def pids():
    """Every process id in /proc now (Linux)."""
    return [int(p.name) for p in PROC.iterdir() if p.name.isdigit()]


def stat(pid):
    """(state, parent pid) of a process from /proc/PID/stat, or None once it is gone."""
    try:
        text = (PROC / str(pid) / "stat").read_text()
    except OSError:
        return None
    fields = text.rsplit(")", 1)[1].split()  # after "pid (comm)": state ppid ...
    return fields[0], int(fields[1])


def cmdline(pid):
    try:
        return (PROC / str(pid) / "cmdline").read_bytes().replace(b"\0", b" ").decode().strip()
    except OSError:
        return ""


def descendants(pid):
    """Every process below `pid` (children, their children, ...)."""
    parents = {p: s[1] for p in pids() if (s := stat(p)) is not None}
    found, frontier = [], [pid]
    while frontier:
        here = frontier.pop()
        children = [p for p, parent in parents.items() if parent == here]
        found += children
        frontier += children
    return found


def running(processes):
    """Those of `processes` (pids) still running (a zombie runs nothing: it only waits to be
    reaped)."""
    return [p for p in processes if (s := stat(p)) is not None and s[0] != "Z"]


def naming(address):
    """Every running process whose command line names the scheduler's port (the scheduler's
    --port, the workers' address)."""
    port = address.rsplit(":", 1)[1]
    found = []
    for pid in pids():
        line = cmdline(pid)
        if "dask" in line and (address in line or f"--port {port}" in line):
            found.append(pid)
    return running(found)


def test_a_sigkilled_evolve_leaves_no_process_of_its_private_cluster(tmp_path):
    run_dir = tmp_path / "run"
    log = tmp_path / "evolve.err"
    with open(log, "w") as err:
        first = evolve(
            "--preset",
            "smoke",
            *SMALL,
            "--output",
            str(run_dir),
            "--scheduler",
            "local:2",
            stderr=err,
        )
    try:
        wait_for(
            lambda: "private Dask cluster" in log.read_text() or first.poll() is not None,
            120,
            "evolve to start its private cluster",
        )
        assert first.poll() is None, log.read_text()
        address = re.search(r"at (tcp://127\.0\.0\.1:\d+)", log.read_text()).group(1)
        cluster = descendants(first.pid)
        lines = [cmdline(p) for p in cluster]
        assert sum("dask scheduler" in line for line in lines) == 1, lines
        assert sum("dask worker" in line for line in lines) == 2, lines
        assert len(cluster) == 7, lines  # + 2 worker processes, 2 resource trackers
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait(timeout=30)
    wait_for(lambda: not running(cluster), 30, "the killed run's cluster to end")
    assert not naming(address)

    resumed = evolve("--resume", str(run_dir), "--scheduler", "local:2")
    _, err = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, err
    assert "private Dask cluster" in err and address not in err
    assert (run_dir / "populations" / "target-T1-EMO.npz").is_file()
    assert (run_dir / "table2.md").is_file()
    wait_for(lambda: not naming(address), 5, "nothing of the first cluster")
