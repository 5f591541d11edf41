"""Keep one run's ROS 2 graph apart from another's on the same machine.

Every test run, and every `evolve` that starts its own nodes, claims a ROS domain id nobody else on
this machine holds (an exclusive lock file per id) and limits discovery to this host, so two runs
never see each other's nodes or topics. The lock lives as long as the claiming process keeps the
claim open; child processes inherit the id through their environment.
"""

from __future__ import annotations

import fcntl
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO

# Domain ids 1..101 keep Fast DDS' default port mapping inside the unprivileged, non-ephemeral
# range on Linux; 0 is left to the user's own default graph.
DOMAIN_IDS = range(1, 102)


class NoFreeDomainError(RuntimeError):
    """Every candidate ROS domain id is held by another run on this machine."""


@dataclass
class DomainClaim:
    """A ROS domain id held by this process until `release()`."""

    domain_id: int
    lock_file: IO[str]

    def release(self) -> None:
        """Give the id back (closing the lock file releases the lock)."""
        self.lock_file.close()

    def environment(self) -> dict[str, str]:
        """The environment variables that put a process on this domain, host-local."""
        return {"ROS_DOMAIN_ID": str(self.domain_id), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


def claim_domain_id(lock_dir: Path | None = None, start: int | None = None) -> DomainClaim:
    """Claim the first free domain id, searching from `start` (default: spread by process id)."""
    lock_dir = Path(lock_dir or tempfile.gettempdir())
    ids = list(DOMAIN_IDS)
    offset = (os.getpid() if start is None else start - ids[0]) % len(ids)
    for domain_id in ids[offset:] + ids[:offset]:
        handle = open(lock_dir / f"fb-ros-domain-{domain_id}.lock", "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        handle.write(f"{os.getpid()}\n")
        handle.flush()
        return DomainClaim(domain_id, handle)
    raise NoFreeDomainError(f"all ROS domain ids {ids[0]}..{ids[-1]} are held by other runs")


@contextmanager
def isolated_ros_domain() -> Iterator[DomainClaim]:
    """Claim a free domain id and put this process (and its children) on it, host-local."""
    claim = claim_domain_id()
    saved = {key: os.environ.get(key) for key in claim.environment()}
    os.environ.update(claim.environment())
    try:
        yield claim
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
        claim.release()
