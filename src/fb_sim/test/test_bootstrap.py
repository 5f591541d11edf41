"""The bootstrap problem exists: random genomes rarely get far along any target trail."""

import numpy as np
import pytest

from fb_sim.acceptance import random_reach_fractions
from fb_sim.baselines import hand_written

GENOMES = 2000
TASKS = ("T1", "T2", "T3", "T4", "T5", "T6")


@pytest.mark.parametrize("task", TASKS)
def test_random_genomes_rarely_reach_three_lights(shipped_arena, task):
    fractions = random_reach_fractions(shipped_arena, task, GENOMES, np.random.default_rng(7))
    print("\n" + fractions.line())
    at_least = fractions.at_least
    assert at_least[0] < 0.1  # a few random light-seekers reach the first light ...
    assert fractions.counts[2] == 0  # ... but none reach the third (the acceptance test's rule)
    assert fractions.counts[3] == 0  # ... or finish


@pytest.mark.parametrize("task", TASKS)
def test_a_hand_written_controller_finishes_every_trail(shipped_arena, task):
    """Feasibility: wall following with light seeking (a plan of hands) finishes well inside the
    episode, so the trails are not impossible, only hard to find from random genomes."""
    result = hand_written(shipped_arena, task)
    print("\n" + result.line())
    assert result.results.lights_reached[0] == 4
    assert result.results.target_time[0] < 0.85
    assert not result.results.crashed[0]
