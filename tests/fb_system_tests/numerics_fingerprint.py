"""One hash of everything a seed turns into numbers, for comparing CPUs and math libraries.

    python -m fb_system_tests.numerics_fingerprint [--genomes N]

prints one JSON line: `result`, the sha256 over a fixed workload (the batched engine on the
default arena's source task and T1, T4 and T5, N seeded random genomes each: f1, f2,
target_time, lights_reached, steps_survived; a few recorded trajectories; the stepped engine
driven by the controller's network, as the nodes drive it; SBX and polynomial mutation; a short
NSGA-II run on the engine), and `libm`, a hash of the C library's own sin, cos, exp, log, pow,
atan2 and tanh on fixed arguments (which does follow the CPU: it shows that an environment
variable choosing another libm variant took effect). test_cpu_independence runs it under
environments that change glibc's, numba's and numpy's choice of CPU code and asserts one
`result`.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys

import numpy as np

from fb_controller.genome import GENOME_LENGTH, random_genomes
from fb_controller.network import BatchedNetwork
from fb_evolution import nsga2
from fb_evolution.operators import polynomial_mutation, sbx
from fb_sim.arena import load_arena
from fb_sim.engine import evaluate_genomes, run_episodes

TASKS = ("source", "T1", "T4", "T5")


def _update(h: hashlib._Hash, array: np.ndarray) -> None:
    a = np.ascontiguousarray(array)
    h.update(str((a.dtype.str, a.shape)).encode())
    h.update(a.tobytes())


def workload_hash(n_genomes: int) -> str:
    """sha256 (hex) of the fixed workload's numbers."""
    h = hashlib.sha256()
    arena = load_arena()
    rng = np.random.default_rng(20261221)
    genomes = random_genomes(n_genomes, rng)
    for task in TASKS:
        r = evaluate_genomes(arena, task, genomes)
        for values in (r.f1, r.f2, r.target_time, r.lights_reached, r.steps_survived):
            _update(h, np.asarray(values))
        recorded = evaluate_genomes(arena, task, genomes[:8], record_trajectories=True)
        assert recorded.trajectories is not None
        _update(h, recorded.trajectories)
        stepped = run_episodes(arena, task, BatchedNetwork(genomes[:16]), 16)
        _update(h, np.stack([stepped.f1, stepped.f2, stepped.target_time]))
    lo, hi = np.full(GENOME_LENGTH, -1.0), np.full(GENOME_LENGTH, 1.0)
    parents = rng.uniform(-1.0, 1.0, (400, GENOME_LENGTH))
    a, b = sbx(parents[:200], parents[200:], lo, hi, 15.0, rng)
    _update(h, a)
    _update(h, b)
    _update(h, polynomial_mutation(parents, lo, hi, 20.0, rng, p_gene=0.5))
    config = nsga2.NSGA2Config(pop_size=20, xl=tuple(lo * 5.0), xu=tuple(hi * 5.0), n_obj=2)

    def objectives(X: np.ndarray) -> np.ndarray:
        r = evaluate_genomes(arena, "source", X)
        return np.stack([-r.f1, -r.f2], axis=1)

    state = nsga2.minimize(objectives, config, generations=3, seed=7)
    _update(h, state.X)
    _update(h, state.F)
    return h.hexdigest()


def libm_hash() -> str:
    """sha256 (hex) of libm's own functions on fixed arguments (follows the CPU's variant)."""
    x = np.random.default_rng(5).uniform(-20.0, 20.0, 20000)
    values = [
        f(float(v))
        for v in x
        for f in (math.sin, math.cos, math.exp, math.tanh, lambda t: math.atan2(t, 1.5))
    ]
    values += [math.log(abs(float(v)) + 1e-3) for v in x]
    values += [math.pow(abs(float(v)), 0.37) for v in x]
    return hashlib.sha256(np.array(values).tobytes()).hexdigest()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--genomes", type=int, default=4000, help="genomes per task (4000)")
    args = parser.parse_args(argv)
    print(json.dumps({"result": workload_hash(args.genomes), "libm": libm_hash()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
