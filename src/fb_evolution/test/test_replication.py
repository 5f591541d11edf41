"""fb_evolution.replication: success rates per seed, tests over seeds, Holm, verdicts."""

import json

import numpy as np
import pytest

from fb_evolution.inference import fisher_exact, holm, paired_exact
from fb_evolution.replication import (
    CONTRADICTED,
    NOT_SHOWN,
    SUPPORTED,
    GroupRuns,
    SeedTable,
    compare_all,
    comparisons_markdown,
    count_comparisons,
    read_target_groups,
    verdict,
)


def result(task, start, solved, best=None, evaluated=None):
    data = {
        "group": f"target-{task}-{start}",
        "stage": "target",
        "task": task,
        "ancestry": start,
        "solved_fraction_per_run": solved,
        "best_per_run": best if best is not None else [0.5 if s > 0 else 1.0 for s in solved],
    }
    if evaluated is not None:
        data["evaluated_solved_fraction_per_run"] = evaluated
    return data


def test_a_groups_success_rate_counts_runs_with_a_solver_at_the_end():
    g = GroupRuns.of(7, result("T4", "ESO", [0.0, 1.0, 0.25, 0.0], evaluated=[0, 0.6, 0.1, 0]))
    assert (g.seed, g.task, g.start, g.runs, g.solving_runs) == (7, "T4", "ESO", 4, 2)
    assert g.success_rate == 0.5
    np.testing.assert_array_equal(g.evaluated, [0, 0.6, 0.1, 0])
    # a results file from before the evaluated share was recorded: unknown, not 0
    old = GroupRuns.of(7, result("T4", "ESO", [0.0, 1.0]))
    assert np.isnan(old.evaluated).all()
    with pytest.raises(ValueError, match="not a target group"):
        GroupRuns.of(7, {**result("T4", "ESO", [0.0]), "stage": "source"})
    with pytest.raises(ValueError, match="unequal"):
        GroupRuns.of(7, result("T4", "ESO", [0.0, 1.0], best=[1.0]))


def test_read_target_groups_reads_every_finished_target_group(tmp_path):
    (tmp_path / "results").mkdir()
    for task, start in (("T1", "EMO"), ("T2", "random")):
        path = tmp_path / "results" / f"target-{task}-{start}.json"
        path.write_text(json.dumps(result(task, start, [0.0, 1.0])))
    (tmp_path / "results" / "source-EMO.json").write_text("{}")
    groups = read_target_groups(tmp_path, 3)
    assert [(g.task, g.start, g.seed) for g in groups] == [("T1", "EMO", 3), ("T2", "random", 3)]
    with pytest.raises(FileNotFoundError, match="no finished target group"):
        read_target_groups(tmp_path / "nothing", 3)


def groups_of(rates):
    """rates[seed][start][task] = (solving runs, runs) -> GroupRuns."""
    out = []
    for seed, by_start in rates.items():
        for start, by_task in by_start.items():
            for task, (k, n) in by_task.items():
                out.append(GroupRuns.of(seed, result(task, start, [1.0] * k + [0.0] * (n - k))))
    return out


def test_a_seed_table_holds_each_seeds_rates_and_refuses_gaps_and_doubles():
    groups = groups_of(
        {
            1: {"EMO": {"T1": (2, 10), "T2": (0, 10)}, "ESO": {"T1": (5, 10), "T2": (10, 10)}},
            2: {"EMO": {"T1": (1, 10), "T2": (3, 10)}, "ESO": {"T1": (0, 10), "T2": (4, 10)}},
        }
    )
    table = SeedTable.of(groups, starts=["EMO", "ESO"])
    assert table.seeds == (1, 2) and table.tasks == ("T1", "T2")
    np.testing.assert_array_equal(table.of_start("ESO"), [[0.5, 1.0], [0.0, 0.4]])
    np.testing.assert_array_equal(table.mean_over_tasks("EMO"), [0.1, 0.2])
    with pytest.raises(ValueError, match="seed 2: no finished group of ESO on T2"):
        SeedTable.of(groups[:-1], starts=["EMO", "ESO"])
    with pytest.raises(ValueError, match="appears twice"):
        SeedTable.of([*groups, groups[0]], starts=["EMO", "ESO"])
    # Fisher per seed over the tasks' runs: seed 1, EMO 2/20 against ESO 15/20
    counts = count_comparisons(table, [("EMO", "ESO")])
    assert [(c.test.k_a, c.test.n_a, c.test.k_b, c.test.n_b) for c in counts] == [
        (2, 20, 15, 20),
        (4, 20, 4, 20),
    ]
    assert counts[0].test.p_value == fisher_exact(2, 20, 15, 20).p_value
    np.testing.assert_allclose([c.p_holm for c in counts], holm([c.test.p_value for c in counts]))


def test_comparisons_are_holm_corrected_over_their_table_and_read_as_claims():
    rng = np.random.default_rng(0)
    seeds = 10
    better = rng.uniform(0.5, 1.0, seeds)
    worse = better - rng.uniform(0.1, 0.4, seeds)  # lower on every seed
    noise = better + rng.normal(0.0, 0.2, seeds)
    rows = [
        ("a", "EMO", "ESO", better, worse),  # a claim that holds
        ("b", "EMO", "random", worse, better),  # the claim's opposite holds
        ("c", "ESO", "random", better, noise),  # no difference to see
    ]
    table = compare_all(rows, np.random.default_rng(1))
    raw = [paired_exact(x, y).p_value for _, _, _, x, y in rows]
    assert [c.test.p_value for c in table] == raw
    np.testing.assert_allclose([c.p_holm for c in table], holm(raw))
    assert raw[0] == pytest.approx(2 / 2**10)  # every seed one way: the exact minimum
    assert [c.verdict for c in table] == [SUPPORTED, CONTRADICTED, NOT_SHOWN]
    assert (table[0].wins, table[0].losses) == (10, 0)
    assert table[0].difference.low > 0 > table[1].difference.high
    assert table[0].difference.low <= table[0].difference.estimate <= table[0].difference.high
    text = comparisons_markdown(table, "seed")
    assert "| a | EMO vs ESO |" in text and "supported" in text and "not shown" in text


def test_verdicts_need_the_corrected_p_and_read_no_difference_as_none():
    assert verdict(0.01, 0.2) == SUPPORTED
    assert verdict(0.01, -0.2) == CONTRADICTED
    assert verdict(0.06, 0.5) == NOT_SHOWN
    assert verdict(0.01, 0.0) == NOT_SHOWN
