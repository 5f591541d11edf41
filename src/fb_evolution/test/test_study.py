"""The study's statistics and relatedness measures on hand-made examples (values worked by hand),
and its configuration's errors."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fb_common.config import ConfigError
from fb_controller.rover import load_rover
from fb_evolution.relatedness import (
    covered_share,
    light_to_source_distances,
    path_overlaps,
    route_points,
    source_geometry,
    source_route_points,
    structural_measures,
)
from fb_evolution.stats import spearman
from fb_evolution.study import (
    StudyDirectory,
    TrailOutcome,
    best_start,
    correlation_rows,
    experiment_config,
    experiment_configs,
    load_study,
    ordered_starts,
    paired_tests,
    prepare_family,
    start_label,
    start_summary,
    study_pairs,
    trail_outcome,
)
from fb_sim.arena import default_arena_path, load_arena
from fb_sim.routes import FreeSpace, trail_route


def outcome(trail, start, success, p, best, first=10.0):
    return TrailOutcome(trail, start, 10, 500, success, p, best, first, ())


def test_trail_outcome_from_a_results_file_counts_unsolved_runs_as_censored():
    # 4 runs: P 0, 0.5, 1, 0 -> success 2/4, mean P 37.5 %; first solvers 3 and 7, two never:
    # censored at 501 -> median of (3, 7, 501, 501) = (7 + 501) / 2 = 254.
    result = {
        "task": "G01",
        "ancestry": "EMO",
        "runs": 4,
        "generations": 500,
        "solved_fraction_per_run": [0.0, 0.5, 1.0, 0.0],
        "best_per_run": [1.0, 0.4, 0.3, 1.0],
        "first_solver_generation_per_run": [None, 7, 3, None],
    }
    o = trail_outcome(result)
    assert (o.trail, o.start, o.runs) == ("G01", "EMO", 4)
    assert o.success_rate == 0.5 and o.mean_P == 37.5 and o.best_time == 0.3
    assert o.first_solver_generation == 254.0 and o.final_P == 37.5


def test_paired_wilcoxon_across_trails_by_hand():
    # success rates on 5 trails; EMO - ESO = 1, 0, 0, 0.8, 0.7: three non-zero differences,
    # ranks 3, 2, 1, all positive: W+ = 6, W- = 0 -> W = min = 0, effect (6 - 0) / 6 = +1,
    # exact two-sided p = 2 / 2^3 = 0.25.
    emo = [1.0, 1.0, 0.5, 1.0, 0.8]
    eso = [0.0, 1.0, 0.5, 0.2, 0.1]
    outcomes = {
        "EMO": {f"G{i}": outcome(f"G{i}", "EMO", s, 100 * s, 0.5) for i, s in enumerate(emo)},
        "ESO": {f"G{i}": outcome(f"G{i}", "ESO", s, 100 * s, 0.5) for i, s in enumerate(eso)},
    }
    rows = paired_tests(outcomes, pairs=[("EMO", "ESO")], metrics=["success_rate"])
    assert len(rows) == 1
    row = rows[0]
    assert row["W"] == 0.0 and row["effect_size"] == 1.0
    assert row["p_value"] == pytest.approx(0.25)
    assert (row["a_better"], row["b_better"]) == (3, 0)
    assert row["mean_a"] == pytest.approx(0.86) and row["mean_b"] == pytest.approx(0.36)
    # best_time: lower is better, so the wins count the other way
    outcomes["ESO"]["G0"] = outcome("G0", "ESO", 0.0, 0.0, 0.3)
    row = paired_tests(outcomes, pairs=[("EMO", "ESO")], metrics=["best_time"])[0]
    assert (row["a_better"], row["b_better"]) == (0, 1)


def test_start_summary_and_best_start():
    per_trail = {
        "A": outcome("A", "EMO", 1.0, 90.0, 0.4),
        "B": outcome("B", "EMO", 0.0, 0.0, 1.0),
        "C": outcome("C", "EMO", 0.5, 30.0, 0.6),
    }
    s = start_summary(per_trail)
    assert s["trails"] == 3 and s["trails_solved_in_some_run"] == 2
    assert s["trails_solved_in_every_run"] == 1
    assert s["success_rate"] == pytest.approx(0.5) and s["mean_P"] == pytest.approx(40.0)
    assert s["median_best_time"] == 0.6
    outcomes = {
        "EMO": per_trail,
        "ESO": {
            "A": outcome("A", "ESO", 1.0, 95.0, 0.5),  # same runs, more P: ESO
            "B": outcome("B", "ESO", 0.0, 0.0, 1.0),  # identical: a tie
            "C": outcome("C", "ESO", 0.3, 50.0, 0.2),
        },
    }  # fewer runs solving: EMO
    assert best_start(outcomes, "A", ["EMO", "ESO"]) == "ESO"
    assert best_start(outcomes, "B", ["EMO", "ESO"]) is None
    assert best_start(outcomes, "C", ["EMO", "ESO"]) == "EMO"


def test_spearman_by_hand():
    # ranks of y: 1 3 2 4; d = 0 -1 1 0, sum d^2 = 2: rho = 1 - 6 * 2 / (4 * 15) = 0.8
    c = spearman([1, 2, 3, 4], [10, 30, 20, 40])
    assert c.rho == pytest.approx(0.8) and c.n == 4 and 0 < c.p_value < 1
    assert spearman([1, 2, 3], [3, 2, 1]).rho == pytest.approx(-1.0)
    constant = spearman([1, 2, 3], [5, 5, 5])
    assert constant.rho is None and constant.p_value is None
    with pytest.raises(ValueError, match="at least 3"):
        spearman([1, 2], [1, 2])
    with pytest.raises(ValueError, match="equal lengths"):
        spearman([1, 2, 3], [1, 2, 3, 4])


def test_correlation_rows_pair_each_start_with_its_own_set_and_source():
    trails = ["A", "B", "C", "D"]
    measures = {
        t: {
            "structural": {
                "source": {"route_length_m": 1.0 + i},
                "sparse": {"route_length_m": 4.0 - i},
            },
            "behavioural": {
                "EMO": {"at_least_3": 0.1 * i},
                "ESO": {"at_least_3": 0.0},
                "EMO@sparse": {"at_least_3": 0.3 - 0.1 * i},
            },
        }
        for i, t in enumerate(trails)
    }
    rising = {t: outcome(t, "EMO", 1.0, 10.0 * i, 0.5, first=50 - i) for i, t in enumerate(trails)}
    outcomes = {
        "EMO": rising,
        "ESO": {t: outcome(t, "ESO", 0.0, 0.0, 1.0) for t in trails},
        "EMO@sparse": rising,
    }
    sources = {"EMO": "source", "ESO": "source", "EMO@sparse": "sparse"}
    rows = correlation_rows(measures, outcomes, sources)
    by = {(r["start"], r["measure"], r["outcome"]): r for r in rows}
    assert by[("EMO", "at_least_3", "final_P")]["rho"] == pytest.approx(1.0)
    assert by[("EMO", "at_least_3", "first_solver_generation")]["rho"] == pytest.approx(-1.0)
    assert by[("EMO", "route_length_m", "final_P")]["rho"] == pytest.approx(1.0)
    assert by[("EMO", "route_length_m", "final_P")]["trails"] == 4
    # the other source's start: its own set and its own source's structure
    assert by[("EMO@sparse", "at_least_3", "final_P")]["rho"] == pytest.approx(-1.0)
    assert by[("EMO@sparse", "route_length_m", "final_P")]["rho"] == pytest.approx(-1.0)
    assert by[("ESO", "at_least_3", "final_P")]["rho"] is None  # constant: undefined


def test_start_labels_and_pairs():
    assert start_label("EMO", "source", "source") == "EMO"
    assert start_label("ESO", "sparse", "source") == "ESO@sparse"
    assert start_label("random", "sparse", "source") == "random"
    starts = ordered_starts(["ESO@sparse", "random", "EMO@sparse", "ESO", "EMO"])
    assert starts == ["EMO", "ESO", "random", "EMO@sparse", "ESO@sparse"]
    assert study_pairs(starts) == [
        ("EMO", "ESO"),
        ("EMO", "random"),
        ("ESO", "random"),
        ("EMO@sparse", "ESO@sparse"),
        ("EMO", "EMO@sparse"),
        ("ESO", "ESO@sparse"),
    ]
    assert study_pairs(["EMO", "random"]) == [("EMO", "random")]


def test_study_config_and_its_errors(tmp_path):
    study = load_study("study")
    assert study.family.trails == 30 and study.preset == "paper"
    quick = load_study("study-quick", assignments=["family.trails=2"], seed=4)
    assert quick.family.trails == 2 and quick.seed == 4
    config = experiment_config(quick, tmp_path / "family.yaml", ["G1", "G2"])
    assert config.target.tasks == ("G1", "G2") and config.seed == 4
    assert config.arena_file == str((tmp_path / "family.yaml").resolve())
    assert config.target.runs == 5 and config.record_best_paths is False
    with pytest.raises(ConfigError, match=r"family\.trails.*must be"):
        load_study("study", assignments=["family.trails=0"])
    with pytest.raises(ConfigError, match=r"experiment\.overrides\.target\.tasks"):
        load_study("study", assignments=["experiment.overrides.target.tasks=[T1]"])
    with pytest.raises(ConfigError, match=r"family\.source.*arena, generated"):
        load_study("study", assignments=["family.source=somewhere"])
    bad = tmp_path / "bad.yaml"
    bad.write_text("relatedness: {radius: -1}\n")
    with pytest.raises(ConfigError, match=rf"{bad}.*relatedness\.radius"):
        load_study("study", bad)


# --------------------------------------------------------------------------- relatedness


def test_covered_share_and_path_overlaps_by_hand():
    route = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [0.3, 0.0]])
    cover = np.array([[0.0, 0.05], [0.1, 0.2]])
    # distances to the nearest cover point: 0.05, 0.112, 0.206, 0.304 -> within 0.075: 1 of 4
    assert covered_share(route, cover, 0.075) == 0.25
    assert covered_share(route, cover, 0.12) == 0.5
    assert covered_share(route, np.zeros((0, 2)), 1.0) == 0.0
    paths = np.zeros((2, 3, 3))
    paths[0, :, 0] = [0.0, 0.1, 0.2]  # drives along the first three route points
    paths[1, :, 1] = 1.0  # far away
    assert np.array_equal(path_overlaps(route, paths, 0.01), [0.75, 0.0])


@pytest.fixture(scope="module")
def shipped():
    """fb-family-1 (the cells and the route below are its own), shipped beside the default."""
    arena = load_arena(default_arena_path().with_name("fb-family-1.yaml"))
    return arena, FreeSpace(arena, load_rover().radius)


def test_structural_measures_on_the_shipped_family(shipped):
    arena, space = shipped
    source = arena.task("source").lights
    geometry = source_geometry(space, source)
    # a trail light that is a source light is at distance ~0 (the nearest grid node)
    d = light_to_source_distances(space, source[:2], geometry.field)
    assert np.all(d < space.step)
    # T1's last light (c0 r4) is a source light, its first (c5 r1) is 15 cm from the nearest
    # source light (c5 r2) along the side corridor.
    d = light_to_source_distances(space, arena.task("T1").lights, geometry.field)
    assert d[3] < space.step and 0.14 < d[0] < 0.17
    routes = source_route_points(space, source)
    assert routes.shape[1] == 2 and len(routes) > 100
    assert np.array_equal(geometry.routes, routes)
    route = trail_route(space, arena, "T1")
    m = structural_measures(space, arena.task("T1").lights, route, geometry)
    assert 0.0 < m["route_overlap"] <= 1.0
    assert m["route_length_m"] == pytest.approx(1.65, abs=0.01)  # docs/results/acceptance.txt
    assert math.isclose(m["light_to_source_m"], float(d.mean()))
    points = route_points(space, arena, "T1")
    assert np.allclose(points[0], arena.start[:2])


# --------------------------------------------------------------------------- the family


def test_prepare_family_generates_with_extra_sources_and_one_experiment_per_source(tmp_path):
    study = load_study(
        "study-quick",
        assignments=["family.trails=2", "family.settings={genomes: 300, max_route_share: 0.4}"],
    )
    files = StudyDirectory(tmp_path)
    path = prepare_family(study, files)
    family = load_arena(path)
    assert family.target_task_names == ("G01", "G02")
    assert family.source_task_names == ("source", "source-sparse")
    assert len(family.task("source-sparse").lights) == 5
    assert np.array_equal(family.task("source").lights, load_arena().task("source").lights)
    assert family.generator["seed"] == 1
    before = path.read_bytes()
    assert prepare_family(study, files) == path and path.read_bytes() == before  # kept
    configs = experiment_configs(study, path, family)
    assert list(configs) == ["experiment", "experiment-source-sparse"]
    assert configs["experiment"].target.ancestries == ("EMO", "ESO", "random")
    sparse = configs["experiment-source-sparse"]
    assert sparse.source.task == "source-sparse" and sparse.target.ancestries == ("EMO", "ESO")
    assert sparse.target.tasks == ("G01", "G02") and sparse.seed == study.seed


def test_prepare_family_takes_a_given_file_and_refuses_one_without_trails(tmp_path):
    given = tmp_path / "given.yaml"
    given.write_text(Path(load_arena().source_file).read_text())
    study = load_study("study", assignments=[f"family.file={given}"])
    files = StudyDirectory(tmp_path / "study")
    path = prepare_family(study, files)
    original, copied = load_arena(given), load_arena(path)
    # the study's extra source task is added; the given tasks are kept as they are
    assert copied.source_task_names == ("source", "source-sparse")
    assert len(copied.task("source-sparse").lights) == 5
    for name in original.task_names:
        assert np.array_equal(copied.task(name).lights, original.task(name).lights)
    assert np.array_equal(copied.walls, original.walls)
    assert "added the source task(s) source-sparse" in path.read_text()
    assert experiment_configs(study, path, copied)["experiment"].target.tasks == (
        "T1",
        "T2",
        "T3",
        "T4",
        "T5",
        "T6",
    )
    # a file that already has every extra source is copied byte for byte
    again = StudyDirectory(tmp_path / "again")
    study = load_study("study", assignments=[f"family.file={path}"])
    assert prepare_family(study, again).read_bytes() == path.read_bytes()
    bare = tmp_path / "bare.yaml"
    text = given.read_text()
    bare.write_text(text[: text.index("  T1:")])
    study = load_study("study", assignments=[f"family.file={bare}"])
    with pytest.raises(ConfigError, match="needs a source task and target trails"):
        prepare_family(study, StudyDirectory(tmp_path / "bare"))


def test_extra_source_names_must_not_clash(tmp_path):
    study = load_study(
        "study-quick",
        assignments=[
            "family.trails=1",
            "family.settings={genomes: 300, max_route_share: 0.4}",
            "extra_sources=[{name: T1, seed: 2}]",
        ],
    )
    with pytest.raises(ConfigError, match=r"extra_sources.*clashes"):
        prepare_family(study, StudyDirectory(tmp_path))
    with pytest.raises(ConfigError, match=r"extra_sources.*twice"):
        load_study("study", assignments=["extra_sources=[{name: a, seed: 1}, {name: a, seed: 2}]"])


def test_session_timing_adds_one_entry_per_session(tmp_path):
    from fb_evolution.provenance import git_commit, uncommitted_files
    from fb_evolution.study import SessionTiming

    path = tmp_path / "timing.json"
    for outcome in ("stopped", "done"):
        timing = SessionTiming("local")
        timing.lap("set-up")
        timing.lap("experiments")
        timing.lap("")  # not counted
        timing.outcome = outcome
        timing.append_to(path)
    sessions = json.loads(path.read_text())
    assert [s["outcome"] for s in sessions] == ["stopped", "done"]
    assert all(list(s["seconds"]) == ["set-up", "experiments"] for s in sessions)
    assert all(s["evaluation"] == "local" and s["total_seconds"] >= 0 for s in sessions)
    # each session records the code it ran: this checkout's commit and its edited files
    code = {"commit": git_commit(), "uncommitted": uncommitted_files()}
    assert all({k: s[k] for k in code} == code for s in sessions)


def test_a_rule_that_would_spend_the_whole_budget_is_refused_before_anything_runs():
    from fb_evolution.study import check_rule_budgets

    check_rule_budgets(load_study("study"))  # 5 sets: racing costs 72 of 500 generations
    check_rule_budgets(load_study("study-quick"))  # 4 sets: 64 of 100
    short = load_study("study-quick", assignments=["experiment.overrides.target.generations=64"])
    with pytest.raises(ConfigError, match=r"racing rule over 4 ancestor sets costs up to 64"):
        check_rule_budgets(short)
    check_rule_budgets(
        load_study(
            "study-quick",
            assignments=[
                "experiment.overrides.target.generations=64",
                "auto_rules=[probe, portfolio]",
            ],
        )
    )
