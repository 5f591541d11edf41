"""provenance: the commit and the uncommitted tracked files, from a real git checkout."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from fb_evolution.provenance import code_state, git_commit, record_resume, uncommitted_files


def git(repo: Path, *args: str) -> str:
    return subprocess.run(
        ["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t", *args],
        check=True,
        capture_output=True,
        text=True,
    ).stdout


@pytest.fixture
def repo(tmp_path: Path) -> Path:
    git(tmp_path, "init", "-q")
    (tmp_path / "src").mkdir()
    for name in ("src/rules.py", "src/old name.py", "README.md"):
        (tmp_path / name).write_text("x = 1\n")
    git(tmp_path, "add", ".")
    git(tmp_path, "commit", "-q", "-m", "first")
    return tmp_path


def test_a_clean_checkout_has_no_uncommitted_files_and_its_commit(repo: Path) -> None:
    assert uncommitted_files(repo) == []
    assert git_commit(repo) == git(repo, "rev-parse", "HEAD").strip()
    assert code_state(repo) == {"commit": git_commit(repo), "uncommitted": []}


def test_edited_staged_deleted_and_renamed_tracked_files_are_listed_untracked_ones_not(
    repo: Path,
) -> None:
    (repo / "src/rules.py").write_text("x = 2\n")  # edited, not staged
    (repo / "README.md").unlink()  # deleted
    git(repo, "mv", "src/old name.py", "src/new name.py")  # renamed (staged)
    (repo / "runs").mkdir()
    (repo / "runs/out.json").write_text("{}")  # untracked: an output, not code
    assert uncommitted_files(repo) == ["README.md", "src/new name.py", "src/rules.py"]


def test_outside_a_checkout_the_state_is_unknown(tmp_path: Path) -> None:
    assert uncommitted_files(tmp_path) is None
    assert git_commit(tmp_path) == "unknown"


def test_each_resume_is_appended_to_the_runs_provenance_in_order(tmp_path: Path) -> None:
    path = tmp_path / "provenance.json"
    path.write_text(json.dumps({"commit": "abc", "started": "t0"}))
    record_resume(path, {"command": ["evolve", "--resume", "R"], "commit": "def", "started": "t1"})
    record_resume(path, {"command": ["evolve", "--resume", "R"], "commit": "ghi", "started": "t2"})
    data = json.loads(path.read_text())
    assert data["commit"] == "abc" and data["started"] == "t0"  # the first session's, kept
    assert [(s["commit"], s["started"]) for s in data["resumed"]] == [("def", "t1"), ("ghi", "t2")]
    # a run made before provenance was recorded gets no file of half a record
    missing = tmp_path / "old-run" / "provenance.json"
    record_resume(missing, {"commit": "x"})
    assert not missing.exists()


def test_a_session_record_names_its_command_fields_code_and_start() -> None:
    from fb_evolution.provenance import session

    record = session(["evolve", "--preset", "smoke"], preset="smoke")
    assert list(record) == ["command", "preset", "commit", "uncommitted", "started"]
    assert record["command"] == ["evolve", "--preset", "smoke"] and record["preset"] == "smoke"
    assert {k: record[k] for k in ("commit", "uncommitted")} == code_state()
    assert record["started"].endswith("+00:00")  # UTC
