"""The node processes of a run: K simulator workers and the controller, each a child process
(fb_evolution.processes), on a private ROS domain claimed for the run (fb_common.isolation), or
beside simulator nodes already running under given namespaces. No rclpy: the ROS node that talks
to them is fb_evolution.nodes.session's."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from fb_common.isolation import DomainClaim, claim_domain_id
from fb_evolution.processes import ChildProcess, python_module


def worker_namespaces(workers: int) -> list[str]:
    """The namespaces of `workers` simulator workers started by a run: /, /worker1, ..."""
    return ["/"] + [f"/worker{k}" for k in range(1, max(1, workers))]


class NodeProcesses:
    """The child processes of one run (simulators, controller, and whatever else is `add`ed),
    and the ROS domain they share."""

    def __init__(self) -> None:
        self.children: list[ChildProcess] = []
        self.claim: DomainClaim | None = None
        self.inherit: tuple[int, ...] = ()
        self.namespaces: list[str] = []
        self.lockstep_namespace = "/"

    def start(
        self,
        logs: Path,
        workers: int = 1,
        external_workers: Sequence[str] | None = None,
        arena_file: str | None = None,
    ) -> None:
        """Start `workers` simulators (unless `external_workers`: the namespaces of simulator
        nodes already running) and a controller beside the first simulator, the one the best
        paths are driven in (`lockstep_namespace`). Without external workers a private ROS
        domain is claimed first and put into this process's environment (os.environ), which
        the children and a later rclpy.init take."""
        if external_workers is not None:
            self.namespaces = list(external_workers)
        else:
            # A private ROS domain: two evolve runs on one machine never see each other.
            self.claim = claim_domain_id()
            os.environ.update(self.claim.environment())
            self.namespaces = worker_namespaces(workers)
            # The children inherit the domain's lock: the id stays claimed while any lives.
            self.inherit = (self.claim.lock_file.fileno(),)
            arena = ["-p", f"arena_file:={arena_file}"] if arena_file else []
            for k, ns in enumerate(self.namespaces):
                self.add(
                    ChildProcess(
                        python_module(
                            "fb_sim.nodes.sim", "--ros-args", "-r", f"__ns:={ns}", *arena
                        ),
                        logs / f"sim{k}.log",
                        pass_fds=self.inherit,
                    )
                )
        self.lockstep_namespace = self.namespaces[0]
        self.add(
            ChildProcess(
                python_module(
                    "fb_controller.nodes.controller",
                    "--ros-args",
                    "-r",
                    f"__ns:={self.lockstep_namespace}",
                ),
                logs / "controller.log",
                pass_fds=self.inherit,
            )
        )

    def add(self, child: ChildProcess) -> None:
        """One more child, stopped with the others (the last added first)."""
        self.children.append(child)

    def stop_children(self) -> None:
        for child in reversed(self.children):
            child.stop()

    def release(self) -> None:
        """Give the ROS domain back (after the children and the run's own node are gone)."""
        if self.claim is not None:
            self.claim.release()
