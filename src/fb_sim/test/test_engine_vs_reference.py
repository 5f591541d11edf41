"""The engine equals the scalar reference (the oracle) bit for bit on every task of the shipped
arena."""

import numpy as np
import pytest

from fb_controller.genome import random_genomes
from fb_sim.engine import evaluate_genomes
from fb_sim.reference import reference_evaluate_genome

TASKS = ("source", "T1", "T2", "T3", "T4", "T5", "T6")


@pytest.fixture(scope="module")
def genomes():
    return random_genomes(1000, np.random.default_rng(2024))


@pytest.mark.parametrize("task", TASKS)
def test_engine_matches_reference(shipped_arena, genomes, task):
    batched = evaluate_genomes(shipped_arena, task, genomes, record_trajectories=True)
    # the 6 that go farthest (most lights, then longest survival) and 6 arbitrary ones
    order = np.lexsort((-batched.steps_survived, -batched.lights_reached))
    chosen = list(order[:6]) + list(range(6))
    for i in chosen:
        ref = reference_evaluate_genome(shipped_arena, task, genomes[i])
        path = np.array(ref.trajectory)
        assert path.shape == batched.trajectories[i].shape
        assert np.array_equal(path, batched.trajectories[i])
        assert ref.f1 == batched.f1[i]
        assert ref.f2 == batched.f2[i]
        assert ref.target_time == batched.target_time[i]
        assert ref.lights_reached == batched.lights_reached[i]
        assert ref.steps_survived == batched.steps_survived[i]
        assert ref.crashed == batched.crashed[i]
    assert batched.lights_reached[order[0]] >= 1  # the comparison covers light switching
