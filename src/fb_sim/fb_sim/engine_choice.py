"""The one place an engine is chosen: `pick_engine(name)` gives the function that evaluates a
batch of genomes, `engine(arena, task, genomes, record_trajectories=False, rover=None) ->
EpisodeResults`. Used by the acceptance test, the family generator and fb_evolution's
in-process evaluator.

There is one engine, fb_sim.engine.evaluate_genomes (the compiled rules of fb_sim.rules). The
names "fast" and "numpy" stay for the `--engine` option of `acceptance` and the settings it
records ("auto" records "fast"); every name runs that engine.
"""

from __future__ import annotations

from collections.abc import Callable

from fb_sim.engine import EpisodeResults, evaluate_genomes

ENGINES = ("auto", "fast", "numpy")
"""The names `pick_engine` takes."""

Engine = Callable[..., EpisodeResults]
"""An engine's batch evaluation: (arena, task, genomes (N, 55), record_trajectories=False,
rover=None) -> EpisodeResults (N,)."""


def pick_engine(name: str = "auto") -> tuple[Engine, str]:
    """The engine for `name` ("auto", "fast" or "numpy") and the name it is recorded under;
    ValueError for another name."""
    if name not in ENGINES:
        raise ValueError(f"engine must be 'auto', 'fast' or 'numpy', got {name!r}")
    return evaluate_genomes, "numpy" if name == "numpy" else "fast"
