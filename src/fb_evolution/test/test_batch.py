"""The loop around the engine gives exactly what the plain per-run loop gives: NSGA-II over a
stack of runs (fb_evolution.batch) against nsga2.ask/tell run by run, and the pipeline (groups
of a task co-advanced in one batch, cohorts in flight at once, throttled checkpoints, a stop and
a resume) against every group evolved alone with nsga2.ask/tell and each run evaluated alone."""

import numpy as np
import pytest

from fb_evolution.batch import RunStack, ask_stack, rank_and_crowding_stack, tell_stack
from fb_evolution.evaluation import Evaluated
from fb_evolution.experiment import load_experiment
from fb_evolution.nsga2 import NSGA2Config, ask, initialize, tell
from fb_evolution.pipeline import (
    LocalEvaluator,
    Pipeline,
    StopRequested,
    minimised_objectives,
    reported_objectives,
    run_seed,
    write_config,
)
from fb_evolution.survival import rank_and_crowding
from fb_sim.arena import load_arena

TIES = ["random", "parents"]


def coarse(X, m, generation):
    """Objectives with many equal values (ties everywhere) on even generations."""
    F = X[:, :m] + X[:, m : 2 * m] ** 2
    return np.round(F * 2) if generation % 2 == 0 else F


@pytest.mark.parametrize("tournament", ["rank", "dominance"])
@pytest.mark.parametrize("ties", TIES)
@pytest.mark.parametrize(("m", "pop"), [(1, 7), (2, 12), (3, 9)])
def test_stack_equals_per_run_ask_and_tell(ties, m, pop, tournament):
    cfg = NSGA2Config(
        pop_size=pop,
        xl=(-1.0,) * 8 + (0.0,),
        xu=(1.0,) * 8 + (2.0,),
        n_obj=m,
        ties=ties,
        tournament=tournament,
    )
    seeds = np.random.default_rng(0).uniform(-1, 1, (3, 9)).clip(0, None)
    states = [
        initialize(cfg, np.random.SeedSequence([3, r]), X0=seeds if r else None) for r in range(4)
    ]
    stack = RunStack.from_states(states)
    for generation in range(12):
        asked = [ask(s, cfg) for s in states]
        X = ask_stack(stack, cfg)
        F = np.stack([coarse(x, m, generation) for x, _ in asked])
        states = [tell(s, cfg, x, F[r]) for r, (x, s) in enumerate(asked)]
        stack = tell_stack(stack, cfg, X, F)
        for r, (state, again) in enumerate(zip(states, stack.to_states(), strict=True)):
            np.testing.assert_array_equal(X[r], asked[r][0])
            for name in ("X", "F", "rank", "crowding"):
                np.testing.assert_array_equal(
                    getattr(state, name),
                    getattr(again, name),
                    err_msg=f"{name} run {r} gen {generation}",
                )
            assert state.rng_state == again.rng_state
    assert stack.generation == 12


def test_rank_and_crowding_of_a_stack_equal_survivals():
    rng = np.random.default_rng(1)
    F = np.round(rng.random((5, 40, 2)) * 4)  # many equal points, fronts of every size
    F[0] = 1.0  # one front of 40 equal points
    rank, crowding = rank_and_crowding_stack(F)
    for r in range(5):
        expected = rank_and_crowding(F[r])
        np.testing.assert_array_equal(rank[r], expected[0])
        np.testing.assert_array_equal(crowding[r], expected[1])


TINY = [
    "source.runs=2",
    "source.population=8",
    "source.generations=4",
    "source.ancestors=6",
    "target.runs=2",
    "target.population=9",
    "target.generations=4",
    "target.tasks=[T1, T5]",
    "record.best_paths=false",
]


@pytest.fixture(scope="module")
def arena():
    return load_arena()


def config_of(ties):
    return load_experiment("smoke", assignments=[*TINY, f"nsga2.ties={ties}"], seed=11)


def plain_group(pipeline, group, seeds, arena):
    """A group evolved the plain way: each run alone, nsga2.ask/tell, one batch per run."""
    cfg = pipeline.nsga2_config(group)
    evaluator = LocalEvaluator(arena)
    states = [
        initialize(cfg, run_seed(pipeline.config.seed, group.name, r), X0=seeds)
        for r in range(group.runs)
    ]
    best = []
    for _ in range(group.generations):
        for r, state in enumerate(states):
            X, asked = ask(state, cfg)
            F = minimised_objectives(evaluator.evaluate(group.task, X), group.objectives)
            states[r] = tell(asked, cfg, X, F)
        F = reported_objectives(np.stack([s.F for s in states]), group.objectives)
        best.append(
            np.where([o != "target_time" for o in group.objectives], F.max(axis=1), F.min(axis=1))
        )
    return (
        np.stack([s.X for s in states]),
        reported_objectives(np.stack([s.F for s in states]), group.objectives),
        np.stack(best),
    )


def assert_equals_plain(run_dir, config, arena):
    pipeline = Pipeline(config, run_dir, LocalEvaluator(arena))
    groups = pipeline.groups
    assert [g.name for g in groups] == [
        "source-ESO",
        "source-EMO",
        "target-T1-EMO",
        "target-T1-ESO",
        "target-T1-random",
        "target-T5-EMO",
        "target-T5-ESO",
        "target-T5-random",
    ]
    for group in groups:
        seeds_file = pipeline.files.seeds(group)
        seeds = None
        if seeds_file is not None:
            with np.load(seeds_file) as data:
                seeds = np.array(data["X"])
        X, F, best = plain_group(pipeline, group, seeds, arena)
        with np.load(pipeline.files.population(group.name)) as data:
            np.testing.assert_array_equal(data["X"], X, err_msg=group.name)
            np.testing.assert_array_equal(data["F"], F, err_msg=group.name)
            np.testing.assert_array_equal(data["history_best"], best, err_msg=group.name)


class Deferred:
    """An evaluator that can submit: the batch is evaluated only when its result is asked for
    (so the pipeline has two cohorts in flight), every batch kept."""

    def __init__(self, arena):
        self.inner, self.batches = LocalEvaluator(arena), []

    def evaluate(self, task, genomes):
        return self.inner.evaluate(task, genomes)

    def submit(self, task, genomes):
        self.batches.append((task, len(genomes)))
        outer = self

        class Later:
            def result(self):
                return Evaluated(outer.inner.evaluate(task, genomes)).result()

        return Later()


@pytest.mark.parametrize("ties", TIES)
def test_the_pipeline_equals_each_group_evolved_alone(tmp_path, arena, ties):
    config = config_of(ties)
    run_dir = tmp_path / "run"
    write_config(config, run_dir, {})
    evaluator = Deferred(arena)
    Pipeline(config, run_dir, evaluator).run()
    # the source groups share one batch, each task's three groups one batch, two tasks at once
    assert evaluator.batches[:4] == [("source", 32)] * 4
    assert evaluator.batches[4:6] == [("T1", 54), ("T5", 54)]
    assert len(evaluator.batches) == 4 + 2 * 4
    assert_equals_plain(run_dir, config, arena)


class StopAfter:
    """should_stop: True after the n-th generation report."""

    def __init__(self, n):
        self.n = n

    def report(self, report):
        self.n -= 1

    def __call__(self):
        return self.n <= 0


@pytest.mark.parametrize("ties", TIES)
@pytest.mark.parametrize("reports", [3, 9, 15])
def test_stopped_and_resumed_equals_each_group_evolved_alone(tmp_path, arena, ties, reports):
    """Stopped in the source stage (3 reports), in the first target cohorts (9) and later (15),
    checkpoints throttled (none written but the stop's); resumed with another lane count."""
    config = config_of(ties)
    run_dir = tmp_path / "run"
    write_config(config, run_dir, {})
    stop = StopAfter(reports)
    with pytest.raises(StopRequested):
        Pipeline(
            config,
            run_dir,
            Deferred(arena),
            on_generation=stop.report,
            should_stop=stop,
            checkpoint_seconds=3600.0,
        ).run()
    assert list((run_dir / "checkpoints").glob("*.npz")), "the stop wrote no checkpoint"
    Pipeline(config, run_dir, LocalEvaluator(arena), lanes=1).run()
    assert not list((run_dir / "checkpoints").glob("*.npz"))
    assert_equals_plain(run_dir, config, arena)


def test_run_group_alone_writes_the_groups_files(tmp_path, arena):
    config = config_of("random")
    run_dir = tmp_path / "run"
    write_config(config, run_dir, {})
    pipeline = Pipeline(config, run_dir, LocalEvaluator(arena))
    group = next(g for g in pipeline.groups if g.name == "target-T5-random")
    pipeline.run_group(group)
    assert sorted(p.name for p in (run_dir / "populations").iterdir()) == ["target-T5-random.npz"]
    assert (run_dir / "results" / "target-T5-random.json").exists()
    X, F, _ = plain_group(pipeline, group, None, arena)
    with np.load(pipeline.files.population(group.name)) as data:
        np.testing.assert_array_equal(data["X"], X)
        np.testing.assert_array_equal(data["F"], F)
