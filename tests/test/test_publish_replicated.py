"""scripts/publish_replicated.py on two tiny runs of two seeds: the tables' numbers are the
tests of fb_evolution.inference on the runs' own results files, the published folders hold
what verify needs, and runs of two commits are refused."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from fb_evolution.experiment import load_experiment
from fb_evolution.inference import holm, paired_exact
from fb_evolution.pipeline import LocalEvaluator, Pipeline, write_config
from fb_sim.arena import load_arena

ROOT = Path(__file__).resolve().parents[2]
TINY6 = [
    "source.runs=2",
    "source.population=8",
    "source.generations=3",
    "source.ancestors=6",
    "target.runs=2",
    "target.population=8",
    "target.generations=3",
    "target.tasks=[T1, T2, T3, T4, T5, T6]",
    "target.ancestries=[EMO, ESO, random]",
    "record.best_paths=false",
]


def script():
    spec = importlib.util.spec_from_file_location(
        "publish_replicated", ROOT / "scripts" / "publish_replicated.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    arena, out = load_arena(), []
    for seed in (1, 2):
        run_dir = tmp_path_factory.mktemp(f"rep-seed{seed}")
        config = load_experiment("smoke", assignments=TINY6, seed=seed)
        write_config(config, run_dir, {"commit": "c0ffee", "uncommitted": []})
        Pipeline(config, run_dir, LocalEvaluator(arena)).run()
        (run_dir / "summary.json").write_text("{}")
        out.append(run_dir)
    return out


def success(run_dir, start, task):
    result = json.loads((run_dir / "results" / f"target-{task}-{start}.json").read_text())
    return float(np.mean(np.asarray(result["solved_fraction_per_run"]) > 0))


def test_the_reproductions_tables_are_the_tests_of_the_runs_results(tmp_path, runs):
    publish = script()
    assert publish.main(["reproduction", str(tmp_path), *map(str, runs)]) == 0
    folder = tmp_path / "reproduction"
    record = json.loads((folder / "tests.json").read_text())
    assert record["commit"] == "c0ffee" and record["seeds"] == [1, 2]
    tasks = ["T1", "T2", "T3", "T4", "T5", "T6"]
    over = {(r["a"], r["b"]): r for r in record["R2_over_tasks"]}
    for a, b in (("EMO", "ESO"), ("EMO", "random"), ("ESO", "random")):
        xa = [np.mean([success(d, a, t) for t in tasks]) for d in runs]
        xb = [np.mean([success(d, b, t) for t in tasks]) for d in runs]
        assert over[(a, b)]["p"] == paired_exact(xa, xb).p_value
        assert over[(a, b)]["mean_a"] == pytest.approx(np.mean(xa))
    np.testing.assert_allclose(
        [r["p_holm"] for r in record["R1_per_task"]], holm([r["p"] for r in record["R1_per_task"]])
    )
    assert len(record["R1_per_task"]) == 18 and len(record["R3_per_seed"]) == 6
    table2 = (folder / "table2.md").read_text()
    assert "| EMO | P evaluated | ours |" in table2 and "| ESO | P | paper | 15 |" in table2
    rows = (folder / "success.csv").read_text().splitlines()
    assert rows[0] == "seed,start,task,runs,runs_with_a_solver,success_rate"
    assert len(rows) == 1 + 2 * 3 * 6
    # what verify needs of each run, and nothing as large as the populations
    published = folder / "runs" / runs[0].name
    assert sorted(p.name for p in published.iterdir()) == [
        "ancestors",
        "config.yaml",
        "provenance.json",
        "results",
        "summary.json",
    ]
    assert sorted(p.name for p in (published / "ancestors").iterdir()) == ["EMO.npz", "ESO.npz"]
    # the same runs give the same bytes (the generator of the tests is fixed)
    again = tmp_path / "again"
    assert publish.main(["reproduction", str(again), *map(str, runs)]) == 0
    assert (again / "reproduction" / "tests.md").read_bytes() == (folder / "tests.md").read_bytes()


def test_runs_of_two_commits_or_with_uncommitted_files_are_refused(tmp_path, runs, capsys):
    publish = script()
    provenance = runs[1] / "provenance.json"
    saved = provenance.read_text()
    try:
        provenance.write_text(json.dumps({**json.loads(saved), "commit": "beef"}))
        assert publish.main(["reproduction", str(tmp_path), *map(str, runs)]) == 1
        assert "several commits" in capsys.readouterr().err
        provenance.write_text(json.dumps({**json.loads(saved), "uncommitted": ["x.py"]}))
        assert publish.main(["reproduction", str(tmp_path), *map(str, runs)]) == 1
        assert "uncommitted files ['x.py']" in capsys.readouterr().err
    finally:
        provenance.write_text(saved)
    assert not (tmp_path / "reproduction").exists()


def as_study(run_dir, root):
    """A study directory around an experiment run (what the publisher reads of a study)."""
    import shutil

    shutil.copytree(run_dir, root / "experiment")
    (root / "study.yaml").write_text("seed: 0\n")
    return root


def test_the_studys_parts_and_the_tie_rule_alone(tmp_path, runs, capsys):
    publish = script()
    arena, s1, s2, s3 = load_arena(), [], [], []
    variants = {
        "s2": ["target.ties=parents"],
        "s3": ["source.ancestors=3", "target.ancestries=[EMO, ESO]"],
    }
    for seed, run_dir in zip((1, 2), runs, strict=True):
        s1.append(as_study(run_dir, tmp_path / f"s1-seed{seed}"))
        for part, into in (("s2", s2), ("s3", s3)):
            variant = tmp_path / f"{part}-run-{seed}"
            config = load_experiment("smoke", assignments=[*TINY6, *variants[part]], seed=seed)
            write_config(config, variant, {"commit": "c0ffee", "uncommitted": []})
            Pipeline(config, variant, LocalEvaluator(arena)).run()
            into.append(as_study(variant, tmp_path / f"{part}-seed{seed}"))
    out = tmp_path / "out"
    args = ["study", str(out), "--s1", *map(str, s1), "--s2", *map(str, s2)]
    assert publish.main([*args, "--s3", *map(str, s3)]) == 0
    record = json.loads((out / "study" / "tests.json").read_text())
    assert sorted(record["parts"]) == ["s1", "s2"]
    assert len(record["parts"]["s1"]["within_seeds"]) == 2 * 3
    assert [r["a"] for r in record["ties"]] == ["parents"] * 4
    assert [r["label"] for r in record["ties"]][-1] == "EMO − ESO"
    # the set size alone: S3's 3 ancestors are S1's best 3, read against S1 per start
    assert [(r["label"], r["a"]) for r in record["size"]] == [
        ("EMO", "33 ancestors"),
        ("ESO", "33 ancestors"),
        ("EMO − ESO", "33 ancestors"),
    ]
    # the ancestor sets of S1 and S2 are one seed's, and are checked to be
    assert record["parts"]["s1"]["ancestor_sets"] == record["parts"]["s2"]["ancestor_sets"]
    emo = s2[0] / "experiment" / "ancestors" / "EMO.npz"
    with np.load(emo) as data:
        arrays = {k: np.array(data[k]) for k in data.files}
    arrays["X"][0, 0] += 1e-9
    np.savez(emo, **arrays)
    assert (
        publish.main(["study", str(tmp_path / "bad"), "--s1", *map(str, s1), "--s2", *map(str, s2)])
        == 1
    )
    # a study without its first part is refused
    assert publish.main(["study", str(tmp_path / "bad"), "--s2", *map(str, s2)]) == 1
