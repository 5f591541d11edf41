"""Table 2 figures, rank tests and hypervolume on hand-made examples (values worked by hand)."""

import numpy as np
import pytest

from fb_evolution.stats import (
    SPREAD_ROWS,
    TABLE2_ROWS,
    format_table2_markdown,
    hypervolume_2d,
    mann_whitney_u,
    rank_test_rows,
    read_table2_csv,
    run_figures,
    summarise_task,
    table2_rows,
    wilcoxon_signed_rank,
    write_table2_csv,
)

# Three runs of a population of 4 (target fitness = normalised time, 1 = never finished):
#   run 1: 0.2 0.5 1 1   -> P = 2/4 = 50 %, M = (0.5 + 1)/2 = 0.75, B = 0.2
#   run 2: 1 1 0.4 1     -> P = 25 %,        M = 1,                B = 0.4
#   run 3: 0.1 0.3 0.3 1 -> P = 75 %,        M = 0.3,              B = 0.1
# Pooled (12): 0.1 0.2 0.3 0.3 0.4 0.5 1 1 1 1 1 1
#   P = 6/12 = 50 %, M = (0.5 + 1)/2 = 0.75 (6th and 7th), B = 0.1
# Per-run P = 50, 25, 75: min 25, median 50, max 75; quartiles (linear) 37.5, 62.5 -> IQR 25;
# 3 runs with a solver.
RUNS = [[0.2, 0.5, 1.0, 1.0], [1.0, 1.0, 0.4, 1.0], [0.1, 0.3, 0.3, 1.0]]
FAILED = [[1.0, 1.0], [1.0, 1.0]]


def test_run_figures_by_hand():
    assert run_figures(RUNS[0]) == run_figures([1.0, 0.5, 0.2, 1.0])
    f = run_figures(RUNS[0])
    assert (f.P, f.M, f.B) == (50.0, 0.75, 0.2)
    f = run_figures(RUNS[1])
    assert (f.P, f.M, f.B) == (25.0, 1.0, 0.4)
    f = run_figures([1.0, 7.0])  # anything >= 1 is a failure and counts 1
    assert (f.P, f.M, f.B) == (0.0, 1.0, 1.0)
    with pytest.raises(ValueError):
        run_figures([])
    with pytest.raises(ValueError):
        run_figures([0.5, np.nan])


def test_task_summary_by_hand():
    s = summarise_task(RUNS)
    assert (s.n_runs, s.P, s.M, s.B) == (3, 50.0, 0.75, 0.1)
    assert (s.P_min, s.P_median, s.P_max) == (25.0, 50.0, 75.0)
    assert (s.P_q25, s.P_q75, s.P_IQR) == (37.5, 62.5, 25.0)
    assert s.runs_solving == 3 and s.solved
    assert [r.P for r in s.runs] == [50.0, 25.0, 75.0]
    failed = summarise_task(FAILED)
    assert (failed.P, failed.M, failed.B, failed.runs_solving) == (0.0, 1.0, 1.0, 0)
    assert not failed.solved


def test_table2_rows_csv_and_markdown(tmp_path):
    data = {
        "EMO": {"T1": RUNS, "T2": FAILED},
        "ESO": {"T1": FAILED, "T2": RUNS},
        "random": {"T1": FAILED},
    }
    rows = table2_rows(data)
    names = list(TABLE2_ROWS + SPREAD_ROWS)
    assert [(r["ancestry"], r["row"]) for r in rows] == [
        (a, n) for a in ("EMO", "ESO", "random") for n in names
    ]
    emo = {r["row"]: r for r in rows if r["ancestry"] == "EMO"}
    assert (emo["P"]["T1"], emo["M"]["T1"], emo["B"]["T1"]) == (50.0, 0.75, 0.1)
    assert (emo["P"]["T2"], emo["M"]["T2"], emo["B"]["T2"]) == (0.0, 1.0, None)  # B empty
    assert emo["P_IQR"]["T1"] == 25.0 and emo["runs_solving"]["T1"] == 3
    rand = {r["row"]: r for r in rows if r["ancestry"] == "random"}
    assert rand["P"]["T2"] is None  # not run
    assert len(table2_rows(data, spread=False)) == 9

    path = tmp_path / "table2.csv"
    write_table2_csv(rows, path)
    lines = path.read_text().splitlines()
    assert lines[0] == "ancestry,row,T1,T2"
    assert lines[1] == "EMO,P,50.0,0.0" and lines[3] == "EMO,B,0.1,"
    assert read_table2_csv(path) == rows

    md = format_table2_markdown(table2_rows(data, tasks=["T1", "T2"], spread=False))
    assert md.splitlines()[0] == "| ancestry | row | T1 | T2 |"
    assert "| EMO | P | 50.0 | 0.0 |" in md and "| EMO | B | 0.10 | – |" in md
    assert "| random | M | 1.00 | – |" in md


def test_mann_whitney_by_hand():
    # a = 1 4 6, b = 2 3 5 7: pairs a_i > b_j: 1 -> 0, 4 -> 2 (2, 3), 6 -> 3 (2, 3, 5): U = 5.
    # Rank-biserial 2 * 5 / 12 - 1 = -1/6. Exact null distribution of U for sizes (3, 4), the
    # counts of U = 0..12: 1 1 2 3 4 4 5 4 4 3 2 1 1 (35 in all); P(U <= 5) = 15/35, and the
    # two-sided p = 2 * 15/35 = 6/7.
    t = mann_whitney_u([1, 4, 6], [2, 3, 5, 7])
    assert (t.statistic, t.n_a, t.n_b) == (5.0, 3, 4)
    assert t.effect_size == pytest.approx(-1 / 6)
    assert t.p_value == pytest.approx(6 / 7)
    # Ties count 1/2: a = 1 2 2, b = 2 3: U = 0 + 0.5 + 0.5 = 1, effect 2 * 1/6 - 1 = -2/3.
    t = mann_whitney_u([1, 2, 2], [2, 3])
    assert t.statistic == 1.0 and t.effect_size == pytest.approx(-2 / 3)
    # Complete separation: U = 9, effect +1; identical groups: p = 1.
    assert mann_whitney_u([7, 8, 9], [1, 2, 3]).effect_size == 1.0
    assert mann_whitney_u([1, 1, 1], [1, 1]).p_value == 1.0


def test_wilcoxon_by_hand():
    # d = a - b = 2 0 4 -1 3; the zero is dropped; |d| = 2 4 1 3 -> ranks 2 4 1 3.
    # W+ = 2 + 4 + 3 = 9, W- = 1: statistic min = 1, effect (9 - 1) / 10 = 0.8.
    # Exact, n = 4: of the 16 sign patterns W- <= 1 in 2 (W- = 0, W- = 1): p = 2 * 2/16 = 0.25.
    t = wilcoxon_signed_rank([5, 3, 8, 6, 4], [3, 3, 4, 7, 1])
    assert t.statistic == 1.0 and t.effect_size == pytest.approx(0.8)
    assert t.p_value == pytest.approx(0.25)
    t = wilcoxon_signed_rank([1, 2, 3], [1, 2, 3])
    assert (t.statistic, t.p_value, t.effect_size) == (0.0, 1.0, 0.0)
    with pytest.raises(ValueError):
        wilcoxon_signed_rank([1, 2], [1, 2, 3])


def test_rank_test_rows():
    data = {"EMO": {"T1": RUNS}, "ESO": {"T1": FAILED}}
    rows = rank_test_rows(data, pairs=[("EMO", "ESO"), ("EMO", "random")])
    assert [(r["task"], r["a"], r["b"], r["metric"]) for r in rows] == [
        ("T1", "EMO", "ESO", "P"),
        ("T1", "EMO", "ESO", "B"),
    ]
    p_row, b_row = rows
    # P per run: EMO 50 25 75 vs ESO 0 0: every EMO run larger -> U = 6, effect +1.
    assert (p_row["U"], p_row["effect_size"], p_row["median_a"]) == (6.0, 1.0, 50.0)
    # B per run: EMO 0.2 0.4 0.1 vs ESO 1 1 (no solver: 1): all smaller -> U = 0, effect -1.
    assert (b_row["U"], b_row["effect_size"], b_row["median_b"]) == (0.0, -1.0, 1.0)


def test_hypervolume_by_hand():
    # ref (4, 4): (1, 3) and (2, 1) non-dominated, (3, 3) dominated, (5, 0) beyond ref1.
    # Union of [1,4]x[3,4] (area 3) and [2,4]x[1,4] (area 6), overlap [2,4]x[3,4] (2): 7.
    F = np.array([[3.0, 3.0], [2.0, 1.0], [5.0, 0.0], [1.0, 3.0], [2.0, 1.0]])
    assert hypervolume_2d(F, [4.0, 4.0]) == 7.0
    assert hypervolume_2d(np.array([[4.0, 1.0]]), [4.0, 4.0]) == 0.0  # on the boundary
    assert hypervolume_2d(np.zeros((0, 2)), [1.0, 1.0]) == 0.0
    assert hypervolume_2d(np.array([[0.0, 0.0]]), [1.1, 1.1]) == pytest.approx(1.21)
