"""The one place an engine is chosen: `pick_engine(name)` gives the function that evaluates a
batch of genomes, `engine(arena, task, genomes, record_trajectories=False, rover=None) ->
EpisodeResults`, of the compiled engine (fb_sim.fast) or the numpy engine (fb_sim.engine); both
give the same results bit for bit. Used by the acceptance test, the family generator and
fb_evolution's in-process evaluator."""

from __future__ import annotations

from collections.abc import Callable

from fb_sim.engine import EpisodeResults, evaluate_genomes

ENGINES = ("auto", "fast", "numpy")
"""The names `pick_engine` takes ("auto": fast if it imports, else numpy)."""

Engine = Callable[..., EpisodeResults]
"""An engine's batch evaluation: (arena, task, genomes (N, 55), record_trajectories=False,
rover=None) -> EpisodeResults (N,)."""


def pick_engine(name: str = "auto") -> tuple[Engine, str]:
    """The genome evaluator: "fast" (fb_sim.fast, numba), "numpy" (fb_sim.engine), or "auto"
    (fast if it imports, else numpy). Both give the same results; returns (function, name)."""
    if name not in ENGINES:
        raise ValueError(f"engine must be 'auto', 'fast' or 'numpy', got {name!r}")
    if name in ("auto", "fast"):
        try:
            from fb_sim.engine import evaluate_genomes as evaluate_genomes_fast
        except Exception as error:  # any failure to import means: not available
            if name == "fast":
                raise RuntimeError(
                    f"the fast engine (fb_sim.fast) is not available: {error}"
                ) from error
        else:
            return evaluate_genomes_fast, "fast"
    return evaluate_genomes, "numpy"
