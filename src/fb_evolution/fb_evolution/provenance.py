"""Where a run came from: the commit of the code that made it (pure library)."""

from __future__ import annotations

import subprocess
from pathlib import Path


def git_commit(where: Path | None = None) -> str:
    """The commit checked out at `where` (default: this package's source, which a colcon
    symlink install resolves into the checkout), or "unknown" outside a git checkout."""
    here = Path(where) if where is not None else Path(__file__).resolve().parent
    try:
        return (
            subprocess.run(
                ["git", "-C", str(here), "rev-parse", "HEAD"],
                capture_output=True,
                text=True,
                timeout=5,
            ).stdout.strip()
            or "unknown"
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"


__all__ = ["git_commit"]
