"""verify in-process on a tiny run: a run re-run from its own files reproduces bit for bit and
its directory is only read; a changed value is found with its group, run and generation; a
changed ancestor set too; bad input exits 2 with one line; a stop exits cleanly. A published
folder made from the run (its small files, no populations/) is verified by fingerprint: it
reproduces with and without --source, a changed ancestor set or recorded fingerprint is named,
a group without a fingerprint exits 2; a study's experiment folder reads the study summary."""

from __future__ import annotations

import hashlib
import json
import shutil
import signal
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from tiny_runs import TINY

from fb_evolution import verify
from fb_evolution.experiment import load_experiment
from fb_evolution.fingerprints import run_fingerprints
from fb_evolution.pipeline import LocalEvaluator, Pipeline, load_config_arena, write_config
from fb_evolution.verify import compare_populations, main
from fb_sim.arena import default_arena_path

TARGETS = [f"target-{t}-{a}" for t in ("T1", "T5") for a in ("EMO", "ESO", "random")]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished tiny run in-process (the fast engine, as the nodes' numbers), with a
    summary.json holding its fingerprints as report writes them."""
    config = load_experiment("smoke", assignments=TINY, seed=5)
    root = tmp_path_factory.mktemp("verify") / "run"
    root.mkdir()
    write_config(config, root, {"command": ["test"]})
    Pipeline(config, root, LocalEvaluator(load_config_arena(config))).run()
    (root / "summary.json").write_text(json.dumps({"fingerprints": run_fingerprints(root)}))
    return root


def digests(root: Path) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def copy_of(run_dir: Path, tmp_path: Path) -> Path:
    copy = tmp_path / "copy"
    shutil.copytree(run_dir, copy)
    return copy


def rewrite(path: Path, **changed: np.ndarray) -> None:
    with np.load(path) as data:
        arrays = {k: np.array(data[k]) for k in data.files}
    np.savez(path, **{**arrays, **changed})


def flip_bit(array: np.ndarray, index: tuple[int, ...]) -> np.ndarray:
    flipped = array.copy()
    flipped.view(np.uint64)[index] ^= np.uint64(1)
    return flipped


def test_comparing_two_populations_names_each_run_and_its_first_generation(
    tmp_path: Path,
) -> None:
    rng = np.random.default_rng(3)
    arrays = {
        "X": rng.random((3, 4, 55)),
        "F": rng.random((3, 4, 1)),
        "history_best": rng.random((5, 3, 1)),
        "history_mean": rng.random((5, 3, 1)),
        "history_solved": rng.random((5, 3)),
    }
    np.savez(tmp_path / "a.npz", **arrays)
    np.savez(tmp_path / "b.npz", **arrays)
    assert compare_populations(tmp_path / "a.npz", tmp_path / "b.npz") == (True, "")
    changed = {
        **arrays,
        "history_best": flip_bit(arrays["history_best"], (3, 2, 0)),  # run 2, generation 4
        "history_solved": flip_bit(arrays["history_solved"], (1, 2)),  # run 2, generation 2
        "F": flip_bit(arrays["F"], (2, 0, 0)),
        "X": flip_bit(arrays["X"], (0, 3, 54)),  # run 0: only its final genomes
    }
    np.savez(tmp_path / "b.npz", **changed)
    same, what = compare_populations(tmp_path / "a.npz", tmp_path / "b.npz")
    assert not same
    assert what == (
        "run 0: final X differs, its history does not; run 2 from generation 2, final F differs"
    )
    np.savez(tmp_path / "b.npz", **{**arrays, "X": arrays["X"][:2]})
    assert compare_populations(tmp_path / "a.npz", tmp_path / "b.npz") == (
        False,
        "X is float64(3, 4, 55) saved, float64(2, 4, 55) re-run",
    )


def test_a_run_reproduces_bit_for_bit_and_its_directory_is_only_read(
    run_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    before = digests(run_dir)
    handler = signal.getsignal(signal.SIGINT)
    assert main([str(run_dir)]) == 0
    out, err = capsys.readouterr()
    lines = out.splitlines()
    assert lines[:2] == [line for line in lines if line.startswith("ancestors/")], (
        "the ancestor sets are checked first"
    )
    for name in ("ancestors/EMO.npz", "ancestors/ESO.npz", *TARGETS):
        assert any(line.startswith(f"{name}: reproduced bit for bit (") for line in lines), out
    assert "from the saved source populations" in lines[0]
    assert not any(line.startswith("source-") for line in lines)  # the source stage: --source only
    assert lines[-1] == "verify: nothing differs (8 checked)"
    for group in TARGETS:  # progress per group on stderr
        assert f"verify: {group}: generation 3/3" in err
    assert digests(run_dir) == before
    assert signal.getsignal(signal.SIGINT) is handler  # the caller's handler given back


def test_the_named_groups_and_the_source_stage(
    run_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([str(run_dir), "target-T5-ESO", "--quiet", "target-T1-EMO"]) == 0
    out, err = capsys.readouterr()
    groups = [line.split(":")[0] for line in out.splitlines() if line.startswith("target-")]
    assert groups == ["target-T1-EMO", "target-T5-ESO"] and err == ""
    assert main(["--source", "--quiet", str(run_dir), "target-T1-ESO"]) == 0
    out = capsys.readouterr().out
    for name in ("source-ESO", "source-EMO", "target-T1-ESO"):
        assert f"{name}: reproduced bit for bit" in out
    assert "ancestors/EMO.npz: reproduced bit for bit (from the re-run source stage" in out


def test_a_changed_value_is_found_with_its_group_run_and_generation(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    copy = copy_of(run_dir, tmp_path)
    path = copy / "populations" / "target-T5-random.npz"
    with np.load(path) as data:
        mean = np.array(data["history_mean"])
    rewrite(path, history_mean=flip_bit(mean, (1, 1, 0)))
    assert main([str(copy), "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "target-T5-random: differs (run 1 from generation 2)" in out
    assert out.splitlines()[-1] == "verify: 1 of 8 differ: target-T5-random"
    # a genome of the final population: the file no longer has summary.json's fingerprint
    with np.load(path) as data:
        X = np.array(data["X"])
    rewrite(path, history_mean=mean, X=flip_bit(X, (0, 5, 7)))
    assert main([str(copy), "--quiet", "target-T5-random"]) == 1
    out = capsys.readouterr().out
    assert "target-T5-random: differs (run 0: final X differs, its history does not); " in out
    assert "is not summary.json's" in out


def test_a_changed_ancestor_set_is_found_and_its_groups_differ(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    copy = copy_of(run_dir, tmp_path)
    path = copy / "ancestors" / "ESO.npz"
    with np.load(path) as data:
        X = np.array(data["X"])
    rewrite(path, X=flip_bit(X, (2, 10)))
    assert main([str(copy), "--quiet", "target-T1-ESO", "target-T1-EMO"]) == 1
    out = capsys.readouterr().out
    assert "ancestors/ESO.npz: differs (from the saved source populations; sha256" in out
    assert "ancestors/EMO.npz: reproduced bit for bit" in out
    assert "target-T1-EMO: reproduced bit for bit" in out
    # seeded from the changed set (the saved one), its runs differ
    assert "target-T1-ESO: differs (run 0" in out


def test_bad_input_exits_2_with_one_line(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    unfinished = copy_of(run_dir, tmp_path)
    (unfinished / "populations" / "target-T5-EMO.npz").unlink()
    cases = [
        ([str(tmp_path)], f"{tmp_path} has no config.yaml: not a run directory"),
        ([str(run_dir), "target-T9-EMO"], "'target-T9-EMO' is not a group of"),
        ([str(unfinished), "target-T5-EMO"], "group target-T5-EMO of"),
        ([str(run_dir), "source-EMO"], "source-EMO is a source group: re-running the source"),
    ]
    for argv, message in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("verify: error: ") and message in err, err
        assert err.count("\n") == 1, err
    with pytest.raises(SystemExit) as exited:  # argparse's errors, one line too
        main([str(run_dir), "--bogus"])
    assert exited.value.code == 2
    assert capsys.readouterr().err == (
        "verify: error: unrecognized arguments: --bogus (see `verify --help`)\n"
    )
    # an unfinished group is left out by default; the others are verified
    assert main([str(unfinished), "--quiet"]) == 0
    assert "target-T5-EMO" not in capsys.readouterr().out


def test_a_stop_exits_cleanly_and_removes_its_scratch_directory(
    run_dir: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    made: list[Path] = []
    real_mkdtemp = verify.tempfile.mkdtemp

    def mkdtemp(**kw: str) -> str:
        made.append(Path(real_mkdtemp(**kw)))
        return str(made[-1])

    def interrupted(self: verify.Verification, report: object) -> None:
        signal.raise_signal(signal.SIGINT)  # Ctrl-C, seen by verify's own handler

    monkeypatch.setattr(verify.tempfile, "mkdtemp", mkdtemp)
    monkeypatch.setattr(verify.Verification, "progress", interrupted)
    assert main([str(run_dir)]) == 128 + signal.SIGINT
    err = capsys.readouterr().err
    assert f"verify: SIGINT received; stopped (2 checked, {run_dir} untouched)" in err
    assert made and not made[0].exists()


PUBLISHED = (
    "config.yaml",
    "provenance.json",
    "summary.json",
    "ancestors/EMO.npz",
    "ancestors/ESO.npz",
)
"""What a published run folder holds (docs/results/replicated/...), with results/*.json."""


def publish(run_dir: Path, into: Path) -> Path:
    """A published-style folder of the run: only the files PUBLISHED and results/*.json."""
    for name in [*PUBLISHED, *(str(p.relative_to(run_dir)) for p in run_dir.glob("results/*"))]:
        (into / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(run_dir / name, into / name)
    return into


@pytest.fixture(scope="module")
def published(run_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return publish(run_dir, tmp_path_factory.mktemp("published") / "rep-seed5")


def edit_summary(folder: Path, edit: Callable[[dict[str, Any]], object]) -> None:
    """Apply `edit` to the folder's summary.json's fingerprints."""
    path = folder / "summary.json"
    summary = json.loads(path.read_text())
    edit(summary["fingerprints"])
    path.write_text(json.dumps(summary))


def test_a_published_folder_reproduces_by_fingerprint_and_is_only_read(
    published: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert not (published / "populations").exists() and (published / "results").is_dir()
    before = digests(published)
    assert main([str(published), "--quiet"]) == 0
    lines = capsys.readouterr().out.splitlines()
    for name in ("EMO", "ESO"):
        assert f"ancestors/{name}.npz: as summary.json records (not re-derived: no source " in (
            "\n".join(lines)
        )
    for group in TARGETS:
        assert any(
            line.startswith(f"{group}: reproduced bit for bit (sha256 ")
            and line.endswith("…, as summary.json records)")
            for line in lines
        ), lines
    assert lines[-1] == "verify: nothing differs (8 checked)"
    assert digests(published) == before


def test_a_published_folder_with_source_re_derives_its_ancestor_sets(
    published: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["--source", "--quiet", str(published), "target-T5-ESO"]) == 0
    out = capsys.readouterr().out
    for group in ("source-ESO", "source-EMO", "target-T5-ESO"):
        assert f"{group}: reproduced bit for bit (sha256 " in out, out
    for name in ("EMO", "ESO"):
        assert f"ancestors/{name}.npz: reproduced bit for bit (from the re-run source stage" in out
    assert out.splitlines()[-1] == "verify: nothing differs (5 checked)"


def test_a_tampered_ancestor_set_of_a_published_folder_is_named(
    published: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = copy_of(published, tmp_path)
    path = folder / "ancestors" / "ESO.npz"
    with np.load(path) as data:
        X = np.array(data["X"])
    rewrite(path, X=flip_bit(X, (1, 3)))
    assert main([str(folder), "--quiet", "target-T1-ESO", "target-T1-EMO"]) == 1
    out = capsys.readouterr().out
    assert "ancestors/ESO.npz: differs (not re-derived" in out
    assert "is not summary.json's" in out
    assert "ancestors/EMO.npz: as summary.json records" in out
    assert "target-T1-EMO: reproduced bit for bit" in out
    assert "target-T1-ESO: differs (re-run sha256 " in out  # seeded from the tampered set
    assert out.splitlines()[-1] == "verify: 2 of 4 differ: ancestors/ESO.npz, target-T1-ESO"
    # with --source the set is re-derived: it differs from the saved one, the groups reproduce
    assert main([str(folder), "--quiet", "--source", "target-T1-ESO"]) == 1
    out = capsys.readouterr().out
    assert "ancestors/ESO.npz: differs (from the re-run source stage; sha256 " in out
    assert ", saved " in out and "target-T1-ESO: reproduced bit for bit" in out
    assert out.splitlines()[-1] == "verify: 1 of 5 differ: ancestors/ESO.npz"


def test_a_changed_fingerprint_in_a_published_summary_is_named(
    published: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = copy_of(published, tmp_path)
    edit_summary(folder, lambda f: f["populations"].update({"target-T5-EMO": "0" * 64}))
    results = folder / "results" / "target-T5-EMO.json"
    saved = json.loads(results.read_text())
    saved["best_per_run"][1] += 0.5
    results.write_text(json.dumps(saved))
    assert main([str(folder), "--quiet", "target-T5-EMO", "target-T1-random"]) == 1
    out = capsys.readouterr().out
    assert "target-T5-EMO: differs (re-run sha256 " in out
    assert "summary.json records 000000000000…); run 1 differs in best_per_run" in out
    assert "target-T1-random: reproduced bit for bit" in out
    assert out.splitlines()[-1] == "verify: 1 of 4 differ: target-T5-EMO"
    edit_summary(folder, lambda f: f["ancestors"].update({"EMO": "f" * 64}))
    assert main([str(folder), "--quiet", "target-T1-random"]) == 1
    out = capsys.readouterr().out
    assert "ancestors/EMO.npz: differs (not re-derived" in out
    assert out.splitlines()[-1] == "verify: 1 of 3 differ: ancestors/EMO.npz"


def test_a_published_group_without_a_fingerprint_exits_2_naming_it(
    published: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = copy_of(published, tmp_path)
    edit_summary(folder, lambda f: f["populations"].pop("target-T1-EMO"))
    for argv in ([str(folder), "target-T1-EMO"], [str(folder)]):  # named, or by default
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("verify: error: ") and err.count("\n") == 1, err
        assert "records no fingerprint for target-T1-EMO: nothing to compare" in err, err
    assert main([str(folder), "--quiet", "target-T1-ESO"]) == 0  # the others still verify
    capsys.readouterr()
    edit_summary(folder, lambda f: f["populations"].pop("source-EMO"))
    assert main([str(folder), "--source", "target-T1-ESO"]) == 2
    err = capsys.readouterr().err
    assert "records no fingerprint for source-EMO: nothing to compare" in err
    (folder / "summary.json").unlink()
    assert main([str(folder), "target-T1-ESO"]) == 2
    assert "records no fingerprint for target-T1-ESO" in capsys.readouterr().err


def test_a_published_study_experiment_reads_the_study_summary(
    run_dir: Path, published: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = tmp_path / "s1-seed5"
    experiment = publish(run_dir, study / "experiment")
    (experiment / "summary.json").unlink()  # a study's experiment writes no summary
    (study / "study.yaml").write_text("seed: 5\n")
    recorded = {"experiment": run_fingerprints(run_dir)}
    (study / "summary.json").write_text(json.dumps({"fingerprints": recorded}))
    assert main([str(experiment), "--quiet", "target-T5-random"]) == 0
    assert "target-T5-random: reproduced bit for bit" in capsys.readouterr().out
    assert main([str(study)]) == 2
    err = capsys.readouterr().err
    assert f"{study} is a study: verify its experiment directories, {experiment}" in err
    # the study's summary published beside the experiment's files: its entry is found too
    shutil.copy2(study / "summary.json", experiment / "summary.json")
    recorded["experiment"]["populations"]["target-T5-random"] = "1" * 64
    (study / "summary.json").write_text(json.dumps({"fingerprints": recorded}))
    assert main([str(experiment), "--quiet", "target-T5-random"]) == 0
    capsys.readouterr()
    shutil.copy2(study / "summary.json", experiment / "summary.json")
    assert main([str(experiment), "--quiet", "target-T5-random"]) == 1
    assert "target-T5-random: differs (re-run sha256" in capsys.readouterr().out


def test_a_published_study_experiment_finds_its_family_by_its_recorded_sha256(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A study's experiment names the study's family.yaml by its absolute path on the machine
    that ran it; published, the family is the file study.yaml names (or family.yaml beside)."""
    study = tmp_path / "s1-seed5"
    experiment = publish(run_dir, study / "experiment")
    (experiment / "summary.json").unlink()
    recorded = {"experiment": run_fingerprints(run_dir)}
    (study / "summary.json").write_text(json.dumps({"fingerprints": recorded}))
    config = experiment / "config.yaml"
    text = config.read_text()
    assert "arena_file: null" in text
    config.write_text(text.replace("arena_file: null", "arena_file: /elsewhere/family.yaml"))
    family = tmp_path / "frozen" / "study-seed1.yaml"
    family.parent.mkdir()
    family.write_text(default_arena_path().read_text() + "\n")  # not the run's arena
    (study / "study.yaml").write_text(yaml.safe_dump({"seed": 5, "family": {"file": str(family)}}))
    assert main([str(experiment), "target-T1-random"]) == 2  # no file with the recorded sha256
    err = capsys.readouterr().err
    assert err.startswith("verify: error: ") and "/elsewhere/family.yaml" in err, err
    shutil.copy2(default_arena_path(), family)  # the run's arena, byte for byte
    assert main([str(experiment), "target-T1-random"]) == 0
    out, err = capsys.readouterr()
    assert "target-T1-random: reproduced bit for bit" in out
    assert f"the run's arena file /elsewhere/family.yaml is not here; using {family}" in err
    family.unlink()
    shutil.copy2(default_arena_path(), study / "family.yaml")  # the study's own copy
    assert main([str(experiment), "--quiet", "target-T1-random"]) == 0
    capsys.readouterr()
