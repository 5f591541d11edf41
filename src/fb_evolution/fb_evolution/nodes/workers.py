"""The fault-tolerant batch scheduler of evolve and study: a batch of genomes cut into shares
over the evaluate_batch services of K simulator nodes, a share whose worker fails or times out
sent to another (ROS 2: service clients of the run's node)."""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import rclpy
from rclpy.client import Client
from rclpy.node import Node

from fb_controller.genome import GENOME_LENGTH
from fb_evolution.pipeline import StopRequested
from fb_msgs.srv import EvaluateBatch
from fb_sim.engine import EpisodeResults


class WorkerError(RuntimeError):
    """No simulator worker could evaluate a batch."""


class ServiceEvaluator:
    """Evaluates batches through the evaluate_batch service of K simulator nodes (an
    fb_evolution.evaluation.Evaluator with `submit`).

    A batch is cut into K contiguous shares, one per live worker, sent at once; a share whose
    worker fails (gone, timed out) goes to another worker. Each genome's episode does not depend
    on the batch it is in, so results do not depend on K or on failures. `cut`: the engine's
    (fb_evolution.evaluation), sent in the request.
    """

    accepts_cut = True

    def __init__(
        self,
        node: Node,
        namespaces: list[str],
        timeout: float,
        should_stop: Callable[[], bool] = lambda: False,
    ) -> None:
        self.node = node
        self.timeout = timeout
        self.should_stop = should_stop
        self.clients: dict[str, Client[Any, Any]] = {
            ns: node.create_client(EvaluateBatch, f"{ns.rstrip('/')}/evaluate_batch")
            for ns in namespaces
        }
        self.dead: set[str] = set()

    def wait_for_workers(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        for ns, client in self.clients.items():
            while not client.wait_for_service(timeout_sec=0.1):
                if self.should_stop():
                    raise StopRequested("stopped while waiting for the workers")
                if time.monotonic() > deadline:
                    raise WorkerError(
                        f"simulator worker {ns!r} has no evaluate_batch service after {timeout} s"
                    )

    def live(self) -> list[str]:
        return [ns for ns in self.clients if ns not in self.dead]

    def evaluate(self, task: str, genomes: np.ndarray, cut: str | None = None) -> EpisodeResults:
        return self.submit(task, genomes, cut).result()

    def submit(self, task: str, genomes: np.ndarray, cut: str | None = None) -> ServiceBatch:
        """Send a batch's shares now; `result()` waits for them (the pipeline evolves another
        batch meanwhile)."""
        return ServiceBatch(self, task, genomes, cut)

    def send(
        self,
        task: str,
        genomes: np.ndarray,
        shares: list[tuple[int, int]],
        cut: str | None = None,
    ) -> dict[tuple[int, int], tuple[str, Any]]:
        """Each share to a live worker, round robin: share -> (namespace, future)."""
        workers = self.live()
        if not workers:
            raise WorkerError("every simulator worker has failed; see the worker logs")
        calls = {}
        for i, (start, stop) in enumerate(shares):
            ns = workers[i % len(workers)]
            request = EvaluateBatch.Request(
                task=task,
                genome_length=GENOME_LENGTH,
                genomes=genomes[start:stop].reshape(-1),
                cut=cut or "",
            )
            calls[(start, stop)] = (ns, self.clients[ns].call_async(request))
        return calls

    @staticmethod
    def shares(n: int, k: int) -> list[tuple[int, int]]:
        """n genomes in k contiguous shares as equal as possible: [(start, stop), ...]."""
        k = max(1, min(k, n))
        bounds = np.linspace(0, n, k + 1).round().astype(int)
        return [(int(a), int(b)) for a, b in itertools.pairwise(bounds) if b > a]


class ServiceBatch:
    """One batch under way on the simulator workers (ServiceEvaluator.submit)."""

    def __init__(
        self, evaluator: ServiceEvaluator, task: str, genomes: np.ndarray, cut: str | None = None
    ) -> None:
        self.evaluator = evaluator
        self.task = task
        self.cut = cut
        self.genomes = np.ascontiguousarray(genomes, dtype=np.float64)
        shares = evaluator.shares(len(self.genomes), len(evaluator.live()))
        self.calls = evaluator.send(task, self.genomes, shares, cut)
        self.deadline = time.monotonic() + evaluator.timeout

    def result(self) -> EpisodeResults:
        """Wait for every share; a share whose worker fails or times out goes to another."""
        ev = self.evaluator
        parts: dict[int, EvaluateBatch.Response] = {}
        calls = self.calls
        while calls:
            while any(not f.done() for _, f in calls.values()) and time.monotonic() < self.deadline:
                rclpy.spin_once(ev.node, timeout_sec=0.05)
                if ev.should_stop():
                    raise StopRequested("stopped while a batch was being evaluated")
                for ns, future in calls.values():  # a worker that vanished will never answer
                    if not future.done() and not ev.clients[ns].service_is_ready():
                        ev.dead.add(ns)
                if all(f.done() or ns in ev.dead for ns, f in calls.values()):
                    break
            pending = []
            for share, (ns, future) in calls.items():
                if future.done() and future.result() is not None:
                    response = future.result()
                    if not response.success:
                        raise WorkerError(f"worker {ns!r} refused a batch: {response.message}")
                    parts[share[0]] = response
                else:
                    future.cancel()
                    ev.dead.add(ns)
                    ev.node.get_logger().warn(
                        f"worker {ns!r} did not answer; its share of "
                        f"{share[1] - share[0]} genomes goes elsewhere"
                    )
                    pending.append(share)
            calls = ev.send(self.task, self.genomes, pending, self.cut) if pending else {}
            self.deadline = time.monotonic() + ev.timeout
        ordered = [parts[start] for start in sorted(parts)]
        return EpisodeResults(
            f1=np.concatenate([r.f1_obstacle_avoidance for r in ordered]),
            f2=np.concatenate([r.f2_light_reaching for r in ordered]),
            target_time=np.concatenate([r.target_time for r in ordered]),
            lights_reached=np.concatenate([np.asarray(r.lights_reached, int) for r in ordered]),
            steps_survived=np.concatenate([np.asarray(r.steps_survived, int) for r in ordered]),
            crashed=np.concatenate([np.asarray(r.crashed, bool) for r in ordered]),
        )
