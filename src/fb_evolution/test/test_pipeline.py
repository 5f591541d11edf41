"""The FB pipeline in-process: config validation, determinism, and interrupt + resume giving
exactly the uninterrupted result."""

import json

import numpy as np
import pytest
from tiny_runs import TINY

from fb_common.config import ConfigError
from fb_evolution.experiment import load_experiment, parse_assignment, parse_experiment
from fb_evolution.pipeline import LocalEvaluator, Pipeline, plan, write_config
from fb_sim.arena import default_arena_path, load_arena


@pytest.fixture(scope="module")
def arena():
    return load_arena()


def tiny_config(seed=5):
    return load_experiment("smoke", assignments=TINY, seed=seed)


def test_the_paper_preset_has_table_1s_numbers():
    config = load_experiment("paper")
    assert (config.source.runs, config.source.population, config.source.generations) == (
        10,
        56,
        300,
    )
    assert (config.target.runs, config.target.generations) == (10, 500)
    # the paper's ancestor rule (the whole non-dominated set), whose size sizes the population;
    # survival's ties broken at random (pymoo, Deb's code): chosen before any run (docs/DESIGN.md)
    assert config.source.ancestors == "nondominated" and config.target.population is None
    assert config.nsga2.ties == "random" and config.nsga2.p_crossover == 1.0
    # the mating tournament compares ranks (the NSGA-II paper's crowded comparison)
    assert config.nsga2.tournament == "rank"
    assert config.target.tasks == ("T1", "T2", "T3", "T4", "T5", "T6")
    assert config.target.ancestries == ("EMO", "ESO", "random")
    names = [g.name for g in plan(config)]
    assert names[:2] == ["source-ESO", "source-EMO"] and len(names) == 2 + 18


def test_overrides_and_their_errors(tmp_path):
    assert parse_assignment("target.generations=50") == {"target": {"generations": 50}}
    config = load_experiment("paper", assignments=["target.generations=50"], seed=9)
    assert config.target.generations == 50 and config.seed == 9
    override = tmp_path / "mine.yaml"
    override.write_text("source:\n  runs: 3\n")
    assert load_experiment("paper", override).source.runs == 3
    with pytest.raises(ConfigError, match=r"target\.population.*must be in \[4"):
        load_experiment("paper", assignments=["target.population=1"])
    with pytest.raises(ConfigError, match=r"target\.ancestries\[0\].*EMO, ESO, random"):
        load_experiment("paper", assignments=["target.ancestries=[best]"])
    with pytest.raises(ConfigError, match=r"source\.ancestors.*<= target\.population"):
        load_experiment("paper", assignments=["source.ancestors=100", "target.population=86"])
    # a fixed k with a null population: the population is k
    assert load_experiment("paper", assignments=["source.ancestors=100"]).target.population == 100
    with pytest.raises(ConfigError, match=r"source\.ancestors.*nondominated or an integer"):
        load_experiment("paper", assignments=["source.ancestors=all"])
    with pytest.raises(ConfigError, match=r"nsga2\.ties.*random, parents.*'index'"):
        load_experiment("paper", assignments=["nsga2.ties=index"])
    assert load_experiment("paper", assignments=["nsga2.ties=parents"]).nsga2.ties == "parents"
    with pytest.raises(ConfigError, match=r"nsga2\.tournament.*rank, dominance.*'pareto'"):
        load_experiment("paper", assignments=["nsga2.tournament=pareto"])
    by_dominance = load_experiment("paper", assignments=["nsga2.tournament=dominance"])
    assert by_dominance.nsga2.tournament == "dominance"
    override.write_text("source: {runs: two}\n")
    with pytest.raises(ConfigError, match=rf"{override}.*source\.runs.*must be an integer"):
        load_experiment("paper", override)
    with pytest.raises(ValueError, match="key=value"):
        parse_assignment("generations")


def read_all(run_dir):
    """Every array of every final population and ancestor file."""
    arrays = {}
    for path in sorted((run_dir / "populations").glob("*.npz")) + sorted(
        (run_dir / "ancestors").glob("*.npz")
    ):
        with np.load(path) as data:
            arrays.update({f"{path.stem}/{k}": np.array(data[k]) for k in data.files})
    return arrays


class InterruptAfter:
    """An evaluator that raises KeyboardInterrupt at its n-th call (a Ctrl-C mid-run)."""

    def __init__(self, inner, calls):
        self.inner, self.calls = inner, calls

    def evaluate(self, task, genomes):
        self.calls -= 1
        if self.calls < 0:
            raise KeyboardInterrupt
        return self.inner.evaluate(task, genomes)


def run(config, run_dir, evaluator):
    write_config(config, run_dir, {})
    Pipeline(config, run_dir, evaluator).run()


def test_same_seed_same_run_and_another_seed_another(tmp_path, arena, uninterrupted):
    run(tiny_config(), tmp_path / "b", LocalEvaluator(arena))
    run(tiny_config(seed=6), tmp_path / "c", LocalEvaluator(arena))
    a, b, c = uninterrupted, read_all(tmp_path / "b"), read_all(tmp_path / "c")
    assert a.keys() == b.keys() and len(a) > 0
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert not np.array_equal(a["source-EMO/X"], c["source-EMO/X"])
    assert a["EMO/X"].shape == (6, 55) and a["ESO/X"].shape == (6, 55)
    # The target populations start from the ancestors: ancestors are members of generation 1.
    assert a["target-T1-EMO/X"].shape == (2, 8, 55)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory, arena):
    run_dir = tmp_path_factory.mktemp("uninterrupted")
    run(tiny_config(), run_dir, LocalEvaluator(arena))
    return read_all(run_dir)


@pytest.mark.parametrize("calls", [1, 3, 5, 6])
def test_interrupted_and_resumed_equals_uninterrupted(tmp_path, arena, uninterrupted, calls):
    """Interrupted in the source stage (1), at the stage boundary (3), in a target task's groups
    (5) and between two tasks (6): 3 source batches (ESO and EMO together), then 3 per task."""
    resumed = tmp_path / "resumed"
    with pytest.raises(KeyboardInterrupt):
        run(tiny_config(), resumed, InterruptAfter(LocalEvaluator(arena), calls))
    assert not list(resumed.rglob("*.tmp")), "a half-written file was left behind"
    Pipeline(tiny_config(), resumed, LocalEvaluator(arena)).run()
    expected, got = uninterrupted, read_all(resumed)
    assert expected.keys() == got.keys()
    for key in expected:
        np.testing.assert_array_equal(expected[key], got[key], err_msg=key)
    assert not list((resumed / "checkpoints").glob("*.npz")), "checkpoints of finished groups"


PAPER_RULE = ["source.ancestors=nondominated", "target.population=null"]


@pytest.mark.parametrize("ties", ["random", "parents"])
def test_nondominated_ancestors_size_the_target_population_and_resume(tmp_path, arena, ties):
    config = load_experiment(
        "smoke", assignments=TINY + PAPER_RULE + [f"nsga2.ties={ties}"], seed=5
    )
    assert config.target.population is None and config.nsga2.ties == ties
    whole = tmp_path / "whole"
    run(config, whole, LocalEvaluator(arena))
    got = read_all(whole)
    sizes = Pipeline(config, whole, LocalEvaluator(arena))
    k = got["EMO/X"].shape[0]
    # the whole non-dominated set of the union of fronts, as many ESO genomes, and every
    # target group (random starts too) of that size
    assert int(got["EMO/nondominated"]) == k and int(got["EMO/union_fronts"]) >= k
    assert got["ESO/X"].shape == (k, 55) and sizes.target_population() == k
    for group in ("target-T1-EMO", "target-T5-ESO", "target-T5-random"):
        assert got[f"{group}/X"].shape == (2, k, 55)
    # interrupted at the stage boundary (before the size is known) and resumed: the same
    resumed = tmp_path / "resumed"
    with pytest.raises(KeyboardInterrupt):
        run(config, resumed, InterruptAfter(LocalEvaluator(arena), 6))
    Pipeline(config, resumed, LocalEvaluator(arena)).run()
    again = read_all(resumed)
    assert got.keys() == again.keys()
    for key in got:
        np.testing.assert_array_equal(got[key], again[key], err_msg=key)


def test_ties_change_the_run_and_a_file_without_ties_means_parents(tmp_path, arena, uninterrupted):
    # TINY's smoke preset breaks ties at random; the same run under parents differs
    parents = tiny_config()
    parents_dir = tmp_path / "parents"
    run(
        load_experiment("smoke", assignments=[*TINY, "nsga2.ties=parents"], seed=5),
        parents_dir,
        LocalEvaluator(arena),
    )
    assert not np.array_equal(read_all(parents_dir)["source-EMO/X"], uninterrupted["source-EMO/X"])
    # a config.yaml written before nsga2.ties existed was run with index ties: parents
    data = parents.to_dict()
    del data["nsga2"]["ties"]
    assert parse_experiment(data, "old config.yaml").nsga2.ties == "parents"


def test_bootstrap_check_random_start_runs_and_resume(tmp_path):
    from fb_evolution.bootstrap_check import random_start_runs

    first = random_start_runs(
        tmp_path, None, tasks=["T1", "T2"], runs=2, population=8, generations=3
    )
    assert [(o.task, o.ties) for o in first] == [
        ("T1", "random"),
        ("T2", "random"),
        ("T1", "parents"),
        ("T2", "parents"),
    ]
    for outcome in first:
        result = tmp_path / outcome.ties / "results" / f"target-{outcome.task}-random.json"
        solved = json.loads(result.read_text())["solved_fraction_per_run"]
        assert list(outcome.solved_fraction_per_run) == solved and len(solved) == 2
        assert outcome.passed == (outcome.runs_with_a_solver == 0 == sum(x > 0 for x in solved))
    # a second call finds the groups done and reports the same outcomes
    again = random_start_runs(
        tmp_path, None, tasks=["T1", "T2"], runs=2, population=8, generations=3
    )
    assert [o.solved_fraction_per_run for o in again] == [o.solved_fraction_per_run for o in first]
    # runs of one arena are never reused for another
    other = str(default_arena_path().with_name("fb-family-1.yaml"))
    with pytest.raises(ValueError, match="another arena"):
        random_start_runs(tmp_path, other, tasks=["T1"], runs=2, population=8, generations=3)


def test_the_two_shares_of_solvers_survivors_and_evaluated(tmp_path):
    """P's two readings per generation: `solved` is the share of the population after survival
    with target time < 1, `evaluated_solved` the share of the genomes evaluated in that
    generation. With solvers only among the offspring of generation 1, the survivors keep every
    one of them (each beats a non-solver), so the two shares differ in a known way."""
    from fb_evolution.pipeline import Group, GroupEvolution

    config = load_experiment("smoke", assignments=TINY, seed=5)
    pipeline = Pipeline(config, tmp_path, LocalEvaluator(load_arena()))
    group = Group("target-T1-random", "target", "T1", "random", 2, 8, 3)
    evolution = GroupEvolution.new(group, pipeline.nsga2_config(group), config.seed, None)
    evolution.ask()
    first = evolution.tell(np.ones((16, 1)))  # generation 0: nobody solves
    np.testing.assert_array_equal(first.evaluated_solved, [0.0, 0.0])
    evolution.ask()
    times = np.ones((2, 8, 1))
    times[0, :3] = 0.5  # run 0: 3 of its 8 offspring solve; run 1: all 8 do
    times[1, :] = 0.7
    report = evolution.tell(times.reshape(16, 1))
    np.testing.assert_array_equal(report.evaluated_solved, [3 / 8, 1.0])
    np.testing.assert_array_equal(report.solved_fraction, [3 / 8, 1.0])
    evolution.ask()
    times = np.ones((16, 1))  # generation 2: no offspring solves; the survivors keep theirs
    report = evolution.tell(times)
    np.testing.assert_array_equal(report.evaluated_solved, [0.0, 0.0])
    np.testing.assert_array_equal(report.solved_fraction, [3 / 8, 1.0])
    history = evolution.history()
    assert history["evaluated_solved"].shape == history["solved"].shape == (3, 2)
    np.testing.assert_array_equal(history["evaluated_solved"][:, 0], [0.0, 3 / 8, 0.0])


def test_results_hold_the_last_generations_evaluated_share(tmp_path):
    """A finished target group's results file holds both shares per run: the survivors'
    (solved_fraction_per_run) and the last generation's evaluated genomes'
    (evaluated_solved_fraction_per_run), the latter equal to the population file's history."""
    config = load_experiment("smoke", assignments=TINY, seed=3)
    write_config(config, tmp_path, {})
    pipeline = Pipeline(config, tmp_path, LocalEvaluator(load_arena()))
    pipeline.run()
    targets = [g for g in pipeline.groups if g.stage == "target"]
    assert targets
    for group in targets:
        result = json.loads(pipeline.files.results(group.name).read_text())
        with np.load(pipeline.files.population(group.name)) as data:
            evaluated = np.array(data["history_evaluated_solved"])
            survivors = np.array(data["history_solved"])
        assert evaluated.shape == survivors.shape == (group.generations, group.runs)
        assert result["evaluated_solved_fraction_per_run"] == evaluated[-1].tolist()
        assert result["solved_fraction_per_run"] == survivors[-1].tolist()


def test_target_ties_change_the_target_stage_alone(tmp_path, arena, uninterrupted):
    """target.ties=parents beside nsga2.ties=random (TINY's smoke preset): the source stage and
    the ancestor sets are the uninterrupted run's bit for bit, the target groups are evolved
    under the other rule (their populations differ), and the target groups' NSGA-II settings
    name it."""
    config = load_experiment("smoke", assignments=[*TINY, "target.ties=parents"], seed=5)
    assert config.nsga2.ties == "random" and config.target.ties == "parents"
    run_dir = tmp_path / "target-parents"
    run(config, run_dir, LocalEvaluator(arena))
    got = read_all(run_dir)
    assert got.keys() == uninterrupted.keys()
    source = [k for k in got if k.split("/")[0] in ("source-EMO", "source-ESO", "EMO", "ESO")]
    assert len(source) >= 4
    for key in source:
        np.testing.assert_array_equal(got[key], uninterrupted[key], err_msg=key)
    assert any(not np.array_equal(got[k], uninterrupted[k]) for k in got if k.startswith("target-"))
    pipeline = Pipeline(config, run_dir, LocalEvaluator(arena))
    rules = {g.stage: pipeline.nsga2_config(g).ties for g in pipeline.groups}
    assert rules == {"source": "random", "target": "parents"}
    # null (the preset's) is nsga2.ties; a rule that does not exist is named in the error
    assert load_experiment("paper").target.ties is None
    with pytest.raises(ConfigError, match=r"target\.ties"):
        load_experiment("paper", assignments=["target.ties=index"])
