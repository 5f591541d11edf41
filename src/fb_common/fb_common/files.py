"""Files written so that a reader sees either the old or the new one, never half of one: a
temporary file in the same directory, flushed and fsynced, then `os.replace`d, then the
directory fsynced. Every package's results, checkpoints and data files are written this way.

The file gets the permissions of any file the process creates (0666 less the umask: 0644 under
the usual umask 022), not tempfile.mkstemp's 0600: a shared results folder stays readable."""

from __future__ import annotations

import os
import secrets
from pathlib import Path

FILE_MODE = 0o666
"""The mode asked for a new file; the kernel takes the process's umask off it (as open() does)."""


def _create_temporary(directory: Path, name: str) -> tuple[int, Path]:
    """A new, empty file beside `name` in `directory` under a hidden random name (O_EXCL, so
    never one that exists), opened for writing; -> (its descriptor, its path)."""
    while True:
        tmp = directory / f".{name}.{secrets.token_hex(6)}.tmp"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, FILE_MODE)
        except FileExistsError:
            continue
        return fd, tmp


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write `data` to `path` atomically (its directory is created if missing); on any error,
    KeyboardInterrupt included, the temporary file is removed and `path` is left as it was."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = _create_temporary(path.parent, path.name)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    dir_fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)


def atomic_write_text(path: Path, text: str) -> None:
    """atomic_write_bytes of the UTF-8 text."""
    atomic_write_bytes(path, text.encode("utf-8"))


__all__ = ["FILE_MODE", "atomic_write_bytes", "atomic_write_text"]
