"""One owner per run and study directory (pure library, no rclpy).

A process that writes into a run directory (`evolve`, its `--resume`, `report`) or a study
directory (`study`, its `--resume`, `study --analyse`) first takes an exclusive lock on the file
`.owner.lock` inside it (`own`) and holds it for as long as it works there. The lock is the
kernel's (fcntl.flock on an open file), not a marker file: it ends when the process ends, however
it ends, SIGKILL included, so a killed run never leaves its directory locked. The lock file stays
behind (removing it would race with the next owner) and holds the owner's pid, command line and
start time, which a second process names when it is refused (`DirectoryInUse`). Read-only
commands (`verify`, `library add`, which only reads the run) take no lock.

An experiment directory of a study (a directory whose parent holds `study.yaml`) is owned with
its study: `own` locks the study directory first, then the experiment's, so an `evolve --resume`
or `report` of one experiment is refused while the study runs, and the other way round.
"""

from __future__ import annotations

import fcntl
import json
import os
import shlex
import sys
import time
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

LOCK_FILE = ".owner.lock"
"""The lock file inside an owned directory."""
STUDY_FILE = "study.yaml"
"""What makes a directory a study's (fb_evolution.study.StudyDirectory.config_file)."""


class DirectoryInUse(Exception):
    """Another live process owns the directory: the message names it and that process (pid,
    command, since when). The commands exit 2 with it, in one line."""

    def __init__(self, directory: Path, holder: dict[str, Any] | None) -> None:
        self.directory = Path(directory)
        self.holder = holder or {}
        pid = self.holder.get("pid", "unknown")
        about = [str(self.holder[k]) for k in ("command",) if self.holder.get(k)]
        about += [f"since {self.holder['since']}"] if self.holder.get("since") else []
        who = f"process {pid}" + (f" ({', '.join(about)})" if about else "")
        super().__init__(
            f"{self.directory} is in use by {who}: one process at a time works in a run or "
            f"study directory; wait for it to end, or stop it (kill {pid}) and try again"
        )


class Ownership:
    """The locks of the directories a process owns (`take`); `release` (or leaving the `with`
    block) gives them back, and so does the process's end."""

    def __init__(self) -> None:
        self.directories: list[Path] = []
        self._fds: list[int] = []

    def take(self, directory: Path, command: Sequence[str] | None = None) -> Ownership:
        """Own `directory` (module docstring): its study's directory first when it is a study's
        experiment directory, then itself. `command`: the command line to record (default this
        process's). DirectoryInUse if another process owns either (then neither is taken); an
        OSError if the lock file cannot be made (e.g. a read-only directory)."""
        directory = Path(directory)
        text = command_line(command)
        study = directory.resolve().parent
        wanted = [study, directory] if (study / STUDY_FILE).is_file() else [directory]
        taken: list[int] = []
        try:
            for path in wanted:
                taken.append(_lock(path, text))
        except BaseException:
            for fd in taken:
                os.close(fd)
            raise
        self.directories += wanted
        self._fds += taken
        return self

    def release(self) -> None:
        for fd in reversed(self._fds):
            try:
                os.close(fd)  # closing the file ends its lock
            except OSError:
                pass
        self._fds.clear()
        self.directories.clear()

    def __enter__(self) -> Ownership:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def holder(directory: Path) -> dict[str, Any] | None:
    """What the lock file of `directory` says of its owner (pid, command, since), or None
    without a readable record."""
    try:
        text = (Path(directory) / LOCK_FILE).read_text()
        record = json.loads(text)
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) else None


def _lock(directory: Path, command: str) -> int:
    """The locked descriptor of `directory`'s lock file, with this process's record written in
    it; DirectoryInUse if another process holds it."""
    path = directory / LOCK_FILE
    # not truncated before the lock is ours: the file names the current owner
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        # the owner writes its record just after taking the lock: give it a moment
        deadline = time.monotonic() + 1.0
        record = holder(directory)
        while record is None and time.monotonic() < deadline:
            time.sleep(0.05)
            record = holder(directory)
        raise DirectoryInUse(directory, record) from None
    except BaseException:
        os.close(fd)
        raise
    record = {
        "pid": os.getpid(),
        "command": command,
        "since": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    data = (json.dumps(record) + "\n").encode()
    os.ftruncate(fd, 0)
    os.pwrite(fd, data, 0)
    return fd


def command_line(argv: Sequence[str] | None = None) -> str:
    """This process's command as the lock file records it: the program's name and its
    arguments (default sys.argv)."""
    args = list(sys.argv if argv is None else argv)
    if args:
        args[0] = Path(args[0]).name
    return shlex.join(args)


def own(directory: Path, command: Sequence[str] | None = None) -> Ownership:
    """`Ownership().take(directory, command)`: use as `with own(run_dir): ...`."""
    return Ownership().take(directory, command)


__all__ = ["LOCK_FILE", "DirectoryInUse", "Ownership", "command_line", "holder", "own"]
