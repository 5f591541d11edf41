"""Stopping a run at a safe point: SIGINT and SIGTERM become a flag that the run polls (evolve,
study), and clean-up that a second Ctrl-C cannot cut short."""

from __future__ import annotations

import signal
from collections.abc import Callable

from fb_evolution.pipeline import StopRequested


class StopSignals:
    """SIGINT and SIGTERM ask the run to stop at the next safe point (after a checkpoint,
    between bags, while waiting for a worker); a second signal stops at once. A flag, not an
    exception raised from the handler: such an exception can land in a __del__ and be lost."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def __call__(self, signum: int, frame: object) -> None:
        if self.signum is not None:
            raise KeyboardInterrupt
        self.signum = signum

    def requested(self) -> bool:
        return self.signum is not None

    def check(self) -> None:
        """Raise StopRequested if a signal arrived."""
        if self.signum is not None:
            raise StopRequested(signal.Signals(self.signum).name)

    def install(self) -> None:
        signal.signal(signal.SIGTERM, self)
        signal.signal(signal.SIGINT, self)

    @staticmethod
    def shielded(close: Callable[[], None]) -> None:
        """Run the clean-up `close` with SIGINT and SIGTERM ignored (a second Ctrl-C cannot cut
        it short), then give both their default handlers back."""
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        try:
            close()
        finally:
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
