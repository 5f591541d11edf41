"""Child processes of fb (simulator and controller nodes started by `evolve`, and by tests):
output to a log file, own session (a terminal's Ctrl-C reaches only the parent, which stops
them in order), stopped with SIGINT and, after a grace period, SIGKILL; they get SIGTERM if the
parent dies without stopping them."""

from __future__ import annotations

import ctypes
import functools
import os
import signal
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path


def _die_with_parent(parent: int, signum: int) -> None:
    """In the child, before exec: `signum` when the parent dies, even by SIGKILL (Linux: the
    kernel's parent-death signal, kept across exec), so a killed evolve leaves no child behind.
    A parent that died between the fork and the prctl would never send it: then the child
    sends it to itself at once."""
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signum)
        if os.getppid() != parent:
            os.kill(os.getpid(), signum)


PR_SET_PDEATHSIG = 1


def die_with_parent(signum: int = signal.SIGTERM) -> Callable[[], None]:
    """A `preexec_fn` for subprocess.Popen: the child gets `signum` when this process ends,
    however it ends (`_die_with_parent`). The kernel sends it when the *thread* that started
    the child ends, so start such children from a thread that lives as long as the process
    (the main thread)."""
    return functools.partial(_die_with_parent, os.getpid(), signum)


class ChildProcess:
    """A child process whose output goes to a log file."""

    def __init__(
        self,
        argv: Sequence[str],
        log_path: Path,
        env: dict[str, str] | None = None,
        pass_fds: Sequence[int] = (),
    ):
        """`pass_fds`: file descriptors the child inherits (e.g. a ROS domain's lock, so the
        domain stays claimed while the child lives)."""
        self.argv = list(argv)
        self.log_path = Path(log_path)
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        self._log = open(self.log_path, "ab")
        self.popen = subprocess.Popen(
            self.argv,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env={**os.environ, **(env or {})},
            start_new_session=True,
            preexec_fn=die_with_parent(signal.SIGTERM),
            pass_fds=tuple(pass_fds),
        )

    @property
    def pid(self) -> int:
        return self.popen.pid

    def output(self) -> str:
        """What the process printed so far."""
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text(errors="replace")

    def alive(self) -> bool:
        return self.popen.poll() is None

    def stop(self, timeout: float = 10.0) -> int | None:
        """SIGINT (a node's clean exit), then SIGKILL after `timeout`; returns the exit code."""
        if self.alive():
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait(timeout)
        if not self._log.closed:
            self._log.close()
        return self.popen.returncode


def python_module(module: str, *args: str) -> list[str]:
    """argv running `module` with this interpreter."""
    return [sys.executable, "-m", module, *args]
