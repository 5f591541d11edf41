"""MO-CMA-ES ancestors in the pipeline (source.algorithms: [nsga2, mo-cma-es]): the groups, the
EMO-CMA ancestors by the EMO rule, target groups seeded with them, interrupt + resume identical,
config errors, and the default config unchanged."""

import json

import numpy as np
import pytest

pytest.importorskip("deap")
from fb_common.config import ConfigError
from fb_evolution.experiment import load_experiment, load_run_config
from fb_evolution.pipeline import LocalEvaluator, Pipeline, plan, write_config
from fb_evolution.report import write_report
from fb_evolution.survival import non_dominated_rank
from fb_sim.arena import load_arena

TINY = [
    "source.runs=2",
    "source.population=10",
    "source.generations=4",
    "source.ancestors=nondominated",
    "target.runs=2",
    "target.population=10",
    "target.generations=3",
    "target.tasks=[T1, T5]",
]
CMA = ["source.algorithms=[nsga2, mo-cma-es]"]


@pytest.fixture(scope="module")
def arena():
    return load_arena()


def config(extra=(), seed=4):  # seed 4: 4 NSGA-II and 4 MO-CMA-ES EMO ancestors
    return load_experiment("smoke", assignments=[*TINY, *CMA, *extra], seed=seed)


def read_all(run_dir):
    arrays = {}
    for path in sorted((run_dir / "populations").glob("*.npz")) + sorted(
        (run_dir / "ancestors").glob("*.npz")
    ):
        with np.load(path) as data:
            arrays.update({f"{path.stem}/{k}": np.array(data[k]) for k in data.files})
    return arrays


class InterruptAfter:
    """KeyboardInterrupt at the evaluator's n-th call (a Ctrl-C mid-run)."""

    def __init__(self, inner, calls):
        self.inner, self.calls = inner, calls

    def evaluate(self, task, genomes):
        self.calls -= 1
        if self.calls < 0:
            raise KeyboardInterrupt
        return self.inner.evaluate(task, genomes)


class Counting:
    def __init__(self, inner):
        self.inner, self.batches = inner, []

    def evaluate(self, task, genomes):
        self.batches.append((task, len(genomes)))
        return self.inner.evaluate(task, genomes)


def run(cfg, run_dir, evaluator):
    write_config(cfg, run_dir, {})
    Pipeline(cfg, run_dir, evaluator).run()


@pytest.fixture(scope="module")
def whole(tmp_path_factory, arena):
    run_dir = tmp_path_factory.mktemp("cma")
    evaluator = Counting(LocalEvaluator(arena))
    run(config(), run_dir, evaluator)
    return run_dir, read_all(run_dir), evaluator.batches


def test_the_groups_and_the_same_budget(whole):
    run_dir, got, batches = whole
    cfg = config()
    assert cfg.source.algorithms == ("nsga2", "mo-cma-es")
    assert cfg.target.ancestries == ("EMO", "ESO", "EMO-CMA", "random")
    names = [g.name for g in plan(cfg)]
    assert names[:3] == ["source-ESO", "source-EMO", "source-EMO-CMA"]
    assert {"target-T1-EMO-CMA", "target-T5-EMO-CMA"} <= set(names)
    # the CMA runs evolve the EMO objectives with the NSGA-II EMO group's runs x population x
    # generations, co-advanced in the source stage's batches (ESO + EMO + EMO-CMA)
    assert got["source-EMO-CMA/X"].shape == got["source-EMO/X"].shape == (2, 10, 55)
    assert list(got["source-EMO-CMA/objectives"]) == list(got["source-EMO/objectives"])
    assert got["source-EMO-CMA/history_best"].shape == (4, 2, 2)
    assert batches[:4] == [("source", 3 * 2 * 10)] * 4
    assert not np.array_equal(got["source-EMO-CMA/X"], got["source-EMO/X"])
    summary = json.loads((run_dir / "results" / "source-EMO-CMA.json").read_text())
    assert summary["ancestry"] == "EMO-CMA" and summary["generations"] == 4
    # config.yaml round-trips the key
    again = load_run_config(run_dir / "config.yaml")
    assert again.source.algorithms == cfg.source.algorithms
    assert again.target.ancestries == cfg.target.ancestries


def test_the_ancestors_are_the_nondominated_set_of_the_cma_fronts(whole):
    _, got, _ = whole
    X, F = got["source-EMO-CMA/X"], -got["source-EMO-CMA/F"]  # minimised
    fronts = [non_dominated_rank(f) == 0 for f in F]
    union_X = np.vstack([x[m] for x, m in zip(X, fronts, strict=True)])
    union_F = np.vstack([f[m] for f, m in zip(F, fronts, strict=True)])
    nondominated = non_dominated_rank(union_F) == 0
    expected = {tuple(x) for x in union_X[nondominated]}
    chosen = got["EMO-CMA/X"]
    assert {tuple(x) for x in chosen} == expected and len(chosen) == len(expected)
    assert int(got["EMO-CMA/nondominated"]) == len(chosen) and int(got["EMO-CMA/cut_to"]) == 0
    # every chosen genome is non-dominated in the union of the CMA runs' final fronts
    for f in -got["EMO-CMA/F"]:
        assert not np.any(np.all(union_F <= f, axis=1) & np.any(union_F < f, axis=1))


def test_target_groups_are_seeded_with_them(tmp_path, arena, whole):
    _, got, _ = whole
    from fb_evolution.nsga2 import NSGA2Config, initialize
    from fb_evolution.pipeline import run_seed

    pipeline = Pipeline(config(), tmp_path, LocalEvaluator(arena))
    group = next(g for g in pipeline.groups if g.name == "target-T1-EMO-CMA")
    seeds = got["EMO-CMA/X"]
    assert len(seeds) >= 2 and group.population == 10
    start = initialize(pipeline.nsga2_config(group), run_seed(4, group.name, 0), X0=seeds)
    np.testing.assert_array_equal(start.X[: len(seeds)], seeds)
    assert isinstance(pipeline.nsga2_config(group), NSGA2Config)
    assert got["target-T1-EMO-CMA/X"].shape == (2, 10, 55)
    assert got["target-T5-EMO-CMA/history_best"].shape == (3, 2, 1)


@pytest.mark.parametrize("calls", [2, 4, 6])
def test_interrupted_and_resumed_gives_the_identical_files(tmp_path, arena, whole, calls):
    """Interrupted in the source stage (2: after a checkpoint of the CMA group), at the stage
    boundary (4) and in the target stage (6)."""
    _, expected, _ = whole
    resumed = tmp_path / "resumed"
    with pytest.raises(KeyboardInterrupt):
        run(config(), resumed, InterruptAfter(LocalEvaluator(arena), calls))
    if calls == 2:
        with np.load(resumed / "checkpoints" / "source-EMO-CMA.npz") as data:
            assert str(data["algorithm"]) == "mo-cma-es"
            assert {"strategy_0", "strategy_1", "rng_states"} <= set(data.files)
    Pipeline(config(), resumed, LocalEvaluator(arena)).run()
    got = read_all(resumed)
    assert expected.keys() == got.keys()
    for key in expected:
        np.testing.assert_array_equal(expected[key], got[key], err_msg=key)
    assert not list((resumed / "checkpoints").glob("*.npz"))


def test_a_cma_set_larger_than_the_population_is_cut_by_crowding(tmp_path, arena):
    """Population null (the NSGA-II EMO set's size, here 3) and a CMA non-dominated set of 7:
    the 3 best by crowding (emo_ancestors with k = 3), cut_to recorded."""
    from fb_evolution.ancestors import emo_ancestors
    from fb_evolution.pipeline import atomic_write_npz

    cfg = config(["target.population=null"])
    pipeline = Pipeline(cfg, tmp_path, LocalEvaluator(arena))
    rng = np.random.default_rng(0)
    atomic_write_npz(pipeline.files.ancestors("EMO"), X=rng.random((3, 55)), F=rng.random((3, 2)))
    t = np.linspace(0.0, 1.0, 7)
    front = np.column_stack([t, 1.0 - t**2])  # maximised F1, F2: 7 non-dominated points
    F = np.stack([np.vstack([front, front[:3] - 0.5]), np.vstack([front - 0.5, front[:3] - 1.0])])
    X = rng.random((2, 10, 55))
    atomic_write_npz(pipeline.files.population("source-EMO-CMA"), X=X, F=F)
    pipeline.ensure_cma_ancestors()
    got = read_all(tmp_path)
    assert int(got["EMO-CMA/nondominated"]) == 7 and int(got["EMO-CMA/cut_to"]) == 3
    expected, _ = emo_ancestors(list(X), [-f for f in F], k=3)
    np.testing.assert_array_equal(got["EMO-CMA/X"], expected)
    assert {tuple(x) for x in got["EMO-CMA/X"]} <= {tuple(x) for x in X[0, :7]}


def test_report_lists_the_emo_cma_start(whole):
    run_dir, _, _ = whole
    summary = write_report(run_dir)
    assert "EMO-CMA" in summary["table2"] and "EMO-CMA" in summary["ancestor_light_shares"]
    sets = summary["ancestor_sets"]
    assert sets["EMO-CMA"] == len(read_all(run_dir)["EMO-CMA/X"])
    assert "EMO-CMA_nondominated" in sets
    assert "| EMO-CMA |" in (run_dir / "table2.md").read_text()
    assert any(r["a"] == "EMO-CMA" for r in summary["rank_tests"])


def test_library_stores_the_emo_cma_set(whole, tmp_path):
    from fb_evolution.library import AncestorLibrary, sets_from_run

    run_dir, got, _ = whole
    sets = {s.ancestry: s for s in sets_from_run(run_dir)}
    assert set(sets) == {"EMO", "ESO", "EMO-CMA"}
    assert sets["EMO-CMA"].name.endswith("/EMO-CMA/seed4")
    with AncestorLibrary(tmp_path / "lib.sqlite") as library:
        for s in sets.values():
            library.add(s)
        back = library.load(sets["EMO-CMA"].name)
    np.testing.assert_array_equal(back.X, got["EMO-CMA/X"])


def test_evolve_refuses_a_library_whose_emo_cma_name_another_run_holds(whole, tmp_path):
    """evolve's early check (before any node starts) covers every set the run will store."""
    import dataclasses

    from fb_evolution.library import AncestorLibrary, LibraryError, sets_from_run
    from fb_evolution.library_runs import check_library

    run_dir, _, _ = whole
    cma = next(s for s in sets_from_run(run_dir) if s.ancestry == "EMO-CMA")
    db = tmp_path / "lib.sqlite"
    with AncestorLibrary(db) as library:
        library.add(dataclasses.replace(cma, run_dir=str(tmp_path / "another-run")))
    cfg = dataclasses.replace(load_run_config(run_dir / "config.yaml"), ancestor_library=str(db))
    with pytest.raises(LibraryError, match=r"EMO-CMA/seed4' is already stored"):
        check_library(cfg, tmp_path / "new-run")
    check_library(cfg, tmp_path / "another-run")  # the run that holds it: a resume, fine


def test_config_errors_and_the_default_is_unchanged():
    for preset in ("paper", "smoke"):
        default = load_experiment(preset)
        assert default.source.algorithms == ("nsga2",)
        assert "EMO-CMA" not in default.target.ancestries
        assert not any("EMO-CMA" in g.name for g in plan(default))
    # a config file written before the key existed: [nsga2]
    data = load_experiment("smoke").to_dict()
    del data["source"]["algorithms"]
    from fb_evolution.experiment import parse_experiment

    assert parse_experiment(data, "old config.yaml").source.algorithms == ("nsga2",)
    with pytest.raises(ConfigError, match=r"target\.ancestries\[3\].*mo-cma-es"):
        load_experiment("smoke", assignments=["target.ancestries=[EMO, ESO, random, EMO-CMA]"])
    with pytest.raises(ConfigError, match=r"source\.algorithms\[1\].*nsga2, mo-cma-es"):
        load_experiment("smoke", assignments=["source.algorithms=[nsga2, cma]"])
    with pytest.raises(ConfigError, match=r"source\.algorithms.*must hold nsga2"):
        load_experiment("smoke", assignments=["source.algorithms=[mo-cma-es]"])
    with pytest.raises(ConfigError, match=r"source\.algorithms.*twice"):
        load_experiment("smoke", assignments=["source.algorithms=[nsga2, nsga2]"])
    # listed explicitly, EMO-CMA keeps its place
    explicit = load_experiment("smoke", assignments=[*CMA, "target.ancestries=[EMO-CMA, random]"])
    assert explicit.target.ancestries == ("EMO-CMA", "random")
    assert [g.name for g in plan(explicit)][:3] == ["source-ESO", "source-EMO", "source-EMO-CMA"]


def test_turning_it_on_changes_no_nsga2_group(tmp_path, arena, whole):
    """The default config's groups (same seed) are bit for bit the groups of the CMA run."""
    _, with_cma, _ = whole
    run(load_experiment("smoke", assignments=TINY, seed=4), tmp_path, LocalEvaluator(arena))
    default = read_all(tmp_path)
    assert not any("EMO-CMA" in key for key in default)
    assert {k for k in with_cma if "EMO-CMA" not in k} == set(default)
    for key in default:
        np.testing.assert_array_equal(default[key], with_cma[key], err_msg=key)


def test_the_cma_group_as_a_chain_of_dask_segments(whole, arena):
    """distributed.evolve_segment (what a Dask worker runs) on pickled MO-CMA-ES states gives
    the local pipeline's source-EMO-CMA group."""
    import pickle

    from fb_evolution.distributed import evolve_segment
    from fb_evolution.pipeline import CMAGroupEvolution

    run_dir, got, _ = whole
    pipeline = Pipeline(config(), run_dir, LocalEvaluator(arena))
    group = next(g for g in pipeline.groups if g.name == "source-EMO-CMA")
    cfg = pipeline.mocma_config(group)
    start = CMAGroupEvolution.new(group, cfg, 4)
    states, history = start.states(), start.history()
    while states[0].generation < group.generations:
        sent = pickle.loads(pickle.dumps((group, cfg, states, history, arena)))
        states, history, reports = evolve_segment(*sent, seconds=0.0)
        assert len(reports) == 1
    np.testing.assert_array_equal(np.stack([s.X for s in states]), got["source-EMO-CMA/X"])
    np.testing.assert_array_equal(history["best"], got["source-EMO-CMA/history_best"])
