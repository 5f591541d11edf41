"""The Dask task of a group (fb_evolution.distributed.evolve_segment) without a cluster: a group
evolved as a chain of segments, each started from the states the previous one returned (as the
client resubmits them, or as Dask reruns one on another worker), is the group the local pipeline
evolves. The cluster itself is tested in tests/test/test_dask.py."""

import json
import pickle

import numpy as np
import pytest

from fb_evolution.distributed import evolve_segment
from fb_evolution.experiment import load_experiment
from fb_evolution.pipeline import HISTORY, GroupEvolution, LocalEvaluator, Pipeline, write_config
from fb_sim.arena import load_arena

TINY = [
    "source.runs=2",
    "source.population=8",
    "source.generations=5",
    "source.ancestors=6",
    "target.runs=3",
    "target.population=7",
    "target.generations=5",
    "target.tasks=[T2]",
    "target.ancestries=[random]",
    "record.best_paths=false",
]


@pytest.mark.parametrize("ties", ["random", "parents"])
def test_a_chain_of_segments_is_the_local_pipelines_group(tmp_path, ties):
    arena = load_arena()
    config = load_experiment("smoke", assignments=[*TINY, f"nsga2.ties={ties}"], seed=3)
    write_config(config, tmp_path, {})
    pipeline = Pipeline(config, tmp_path, LocalEvaluator(arena))
    pipeline.run()
    for group in pipeline.groups:
        if group.name not in ("source-EMO", "target-T2-random"):
            continue
        cfg = pipeline.nsga2_config(group)
        start = GroupEvolution.new(group, cfg, config.seed, None)
        states, history, reports = start.states(), start.history(), []
        while states[0].generation < group.generations:
            # what goes to a worker and back is pickled
            sent = pickle.loads(pickle.dumps((group, cfg, states, history, arena)))
            states, history, got = evolve_segment(*sent, seconds=0.0)
            assert len(got) == 1  # seconds=0: one generation per task
            reports += got
        assert [r.generation for r in reports] == list(range(1, group.generations + 1))
        with np.load(pipeline.files.population(group.name)) as data:
            np.testing.assert_array_equal(data["X"], np.stack([s.X for s in states]))
            for key in HISTORY:
                np.testing.assert_array_equal(data[f"history_{key}"], history[key])
        # a long segment evolves the group to its end in one task
        states, history, got = evolve_segment(
            group, cfg, start.states(), start.history(), arena, seconds=3600.0
        )
        assert len(got) == group.generations
        with np.load(pipeline.files.population(group.name)) as data:
            np.testing.assert_array_equal(data["X"], np.stack([s.X for s in states]))


@pytest.mark.parametrize("rule", ["probe", "portfolio", "racing"])
def test_a_choice_made_in_a_worker_is_the_clients(rule):
    """choose_task (an `auto` group's choice as a Dask task), given its arguments pickled as a
    worker gets them, chooses what the rule chooses with the client's own evaluator."""
    from test_choice import config, library_sets

    from fb_evolution.choice import choose_by_rule
    from fb_evolution.distributed import choose_task

    arena = load_arena()
    sets = library_sets([6, 5, 6, 4, 3])
    args = (rule, sets, "T1", arena, config(6), 11)
    got = choose_task(*pickle.loads(pickle.dumps(args)))
    got = pickle.loads(pickle.dumps(got))  # and what comes back
    expected = choose_by_rule(rule, sets, "T1", LocalEvaluator(arena), config(6), 11)
    assert (got.rule, got.chosen, got.evaluations) == (
        expected.rule,
        expected.chosen,
        expected.evaluations,
    )
    np.testing.assert_array_equal(got.seeds, expected.seeds)
    assert json.dumps(got.record, sort_keys=True) == json.dumps(expected.record, sort_keys=True)
