"""Where a run came from: the commit of the code that made it, and the tracked files that
differed from that commit when it ran (pure library)."""

from __future__ import annotations

import json
import subprocess
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from fb_common.files import atomic_write_text


def _git(here: Path, *args: str) -> str | None:
    """git's stdout at `here`, or None outside a git checkout (or without git)."""
    try:
        done = subprocess.run(
            ["git", "-C", str(here), *args], capture_output=True, text=True, timeout=5
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout if done.returncode == 0 else None


def _here(where: Path | None) -> Path:
    return Path(where) if where is not None else Path(__file__).resolve().parent


def git_commit(where: Path | None = None) -> str:
    """The commit checked out at `where` (default: this package's source, which a colcon
    symlink install resolves into the checkout), or "unknown" outside a git checkout."""
    out = _git(_here(where), "rev-parse", "HEAD")
    return (out or "").strip() or "unknown"


def uncommitted_files(where: Path | None = None) -> list[str] | None:
    """The tracked files of the checkout at `where` (default: as git_commit's) that differ
    from its commit, staged or not, as paths from the checkout's root, sorted; [] for a clean
    tree, None outside a git checkout. Untracked files are not listed: a run's code is
    tracked, its outputs (runs/) are not."""
    out = _git(_here(where), "status", "--porcelain", "--untracked-files=no", "-z")
    if out is None:
        return None
    # -z: entries "XY path\0", a rename's "XY new\0old\0"
    entries = out.split("\0")
    paths: list[str] = []
    skip = False
    for entry in entries:
        if skip:
            skip = False
            continue
        if len(entry) > 3:
            paths.append(entry[3:])
            skip = entry[0] in "RC"
    return sorted(paths)


def code_state(where: Path | None = None) -> dict[str, Any]:
    """{"commit": git_commit(where), "uncommitted": uncommitted_files(where)}: what a run's
    provenance (and each session of a resumed study) records of the code that ran."""
    return {"commit": git_commit(where), "uncommitted": uncommitted_files(where)}


def session(command: list[str], **fields: Any) -> dict[str, Any]:
    """What a run's provenance records of one session: its command line, `fields` (e.g. the
    preset), its code (code_state()) and its start time (UTC, ISO 8601)."""
    return {
        "command": command,
        **fields,
        **code_state(),
        "started": datetime.now(UTC).isoformat(),
    }


def record_resume(provenance_file: Path, resumed: dict[str, Any]) -> None:
    """Append a resumed session (`session(...)`) to the run's provenance.json, under
    "resumed", in order: a run continued on other code says so. The file is rewritten
    atomically; a run without one (made before provenance) gets none."""
    path = Path(provenance_file)
    if not path.exists():
        return
    data = json.loads(path.read_text())
    data["resumed"] = [*data.get("resumed", []), resumed]
    atomic_write_text(path, json.dumps(data, indent=1))


__all__ = ["code_state", "git_commit", "record_resume", "session", "uncommitted_files"]
