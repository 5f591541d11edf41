"""Real processes for system tests (fb_evolution.processes) and waiting with deadlines."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from fb_evolution.processes import ChildProcess, python_module

REPO_ROOT = Path(__file__).resolve().parents[2]
__all__ = ["REPO_ROOT", "ChildProcess", "python_module", "wait_for"]


def wait_for(condition: Callable[[], bool], timeout: float, what: str, poll: float = 0.05) -> None:
    """Poll `condition` until true; fail with `what` after `timeout` seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(poll)
    raise TimeoutError(f"timed out after {timeout} s waiting for {what}")
