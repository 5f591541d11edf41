"""The engine's finish cut in evolution: only the target stage's batches are cut (NSGA-II reads
their target time alone), an evaluator that cannot cut evaluates them in full, and a run is the
same bit for bit either way."""

import numpy as np
import pytest
from tiny_runs import TINY

from fb_evolution.evaluation import TARGET_CUT, stage_cut, submit
from fb_evolution.experiment import load_experiment
from fb_evolution.pipeline import LocalEvaluator, Pipeline, write_config
from fb_sim import engine
from fb_sim.arena import load_arena


@pytest.fixture(scope="module")
def arena():
    return load_arena()


class Cutting(LocalEvaluator):
    """The in-process engine, every batch's task and cut kept, and how many episodes the cut
    ended early."""

    def __init__(self, arena):
        super().__init__(arena)
        self.batches, self.cut_episodes = [], 0

    def evaluate(self, task, genomes, cut=None):
        self.batches.append((task, cut))
        results, counts = engine._evaluate_counts(
            self.arena, task, genomes, False, None, False, cut
        )
        self.cut_episodes += int((counts[:, 1] > 0).sum())
        return results


class Whole:
    """An evaluator that cannot cut (no accepts_cut, no cut parameter): every episode in full."""

    def __init__(self, arena):
        self.inner, self.batches = LocalEvaluator(arena), []

    def evaluate(self, task, genomes):
        self.batches.append(task)
        return self.inner.evaluate(task, genomes)


def test_only_target_batches_are_cut():
    assert stage_cut(["target"]) == stage_cut(["target", "target"]) == TARGET_CUT == "finish"
    assert stage_cut(["source"]) is None
    assert stage_cut(["target", "source"]) is None
    assert stage_cut([]) is None


def test_submit_gives_the_cut_only_to_an_evaluator_that_takes_it(arena):
    genomes = np.zeros((3, 55))
    cutting, whole = Cutting(arena), Whole(arena)
    a = submit(cutting, "T1", genomes, cut="finish").result()
    b = submit(whole, "T1", genomes, cut="finish").result()
    submit(cutting, "T1", genomes).result()
    assert cutting.batches == [("T1", "finish"), ("T1", None)] and whole.batches == ["T1"]
    np.testing.assert_array_equal(a.target_time, b.target_time)


def read_all(run_dir):
    arrays = {}
    for path in sorted((run_dir / "populations").glob("*.npz")) + sorted(
        (run_dir / "ancestors").glob("*.npz")
    ):
        with np.load(path) as data:
            arrays.update({f"{path.stem}/{k}": np.array(data[k]) for k in data.files})
    return arrays


def test_a_run_with_the_cut_equals_a_run_without(tmp_path, arena):
    config = load_experiment("smoke", assignments=TINY, seed=5)
    cutting, whole = Cutting(arena), Whole(arena)
    for name, evaluator in (("cut", cutting), ("whole", whole)):
        write_config(config, tmp_path / name, {})
        Pipeline(config, tmp_path / name, evaluator).run()
    assert {cut for task, cut in cutting.batches if task == "source"} == {None}
    assert {cut for task, cut in cutting.batches if task != "source"} == {"finish"}
    assert cutting.cut_episodes > 0
    assert [task for task, _ in cutting.batches] == whole.batches
    cut_run, whole_run = read_all(tmp_path / "cut"), read_all(tmp_path / "whole")
    assert cut_run.keys() == whole_run.keys() and any("target-T5" in k for k in cut_run)
    for key, value in cut_run.items():
        np.testing.assert_array_equal(value, whole_run[key], err_msg=key)
