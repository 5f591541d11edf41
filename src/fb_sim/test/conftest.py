"""Shared fixtures of the fb_sim tests: the shipped arena and rover."""

import pytest

from fb_controller.rover import load_rover
from fb_sim.arena import load_arena


@pytest.fixture(scope="session")
def rover():
    return load_rover()


@pytest.fixture(scope="session")
def shipped_arena():
    return load_arena()
