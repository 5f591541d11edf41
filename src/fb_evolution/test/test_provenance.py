"""provenance: the commit and the uncommitted tracked files, from a real git checkout; the
machine's numerics."""

from __future__ import annotations

import importlib
import json
import platform
import subprocess
import sys
from pathlib import Path

import pytest

from fb_evolution.provenance import (
    NUMERICS_VARIABLES,
    code_state,
    cpu_info,
    git_commit,
    libc_version,
    numerics,
    record_resume,
    session,
    uncommitted_files,
)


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
    record = session(["evolve", "--preset", "smoke"], preset="smoke")
    assert list(record) == ["command", "preset", "commit", "uncommitted", "numerics", "started"]
    assert record["command"] == ["evolve", "--preset", "smoke"] and record["preset"] == "smoke"
    assert {k: record[k] for k in ("commit", "uncommitted")} == code_state()
    assert record["started"].endswith("+00:00")  # UTC
    assert record["numerics"] == numerics()  # the machine's, as every resumed session's


def test_the_numerics_name_the_cpu_libc_numpy_numba_and_their_cpu_features(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import llvmlite
    import numba
    import numpy

    for name in NUMERICS_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("OPENBLAS_CORETYPE", "Haswell")
    monkeypatch.setenv("GLIBC_TUNABLES", "glibc.cpu.hwcaps=-AVX2")
    found = numerics()
    assert found["environment"] == {
        "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2",
        "OPENBLAS_CORETYPE": "Haswell",
    }
    assert set(found["cpu"]) == {"model", "flags", "machine"}
    assert found["cpu"]["machine"] == platform.machine()
    assert found["libc"] == libc_version()
    assert (found["numpy"], found["numba"], found["llvmlite"]) == (
        numpy.__version__,
        numba.__version__,
        llvmlite.__version__,
    )
    umath = importlib.import_module("numpy._core._multiarray_umath")
    cpu = found["numpy_cpu"]
    assert cpu["baseline"] == list(umath.__cpu_baseline__)
    assert cpu["dispatch"] == list(umath.__cpu_dispatch__)
    assert set(cpu["baseline"]) <= set(cpu["features_on"])  # the baseline is always in use
    assert set(cpu["dispatch_in_use"]) <= set(cpu["dispatch"]) & set(cpu["features_on"])
    target = found["numba_target"]
    assert target["cpu_name"] == llvmlite.binding.get_host_cpu_name()
    assert target["cpu_features"].startswith(("+", "-"))  # LLVM's "+sse2,-avx512f,..."
    if sys.platform == "linux":
        assert found["libc"].startswith("glibc ")
        assert found["cpu"]["flags"]  # /proc/cpuinfo's flags (x86) or Features (ARM)
    json.dumps(found)  # a provenance.json value
    # NUMBA_CPU_NAME (read by numba into its config) names the target numba compiles for
    monkeypatch.setattr(numba.config, "CPU_NAME", "generic")
    assert numerics()["numba_target"]["cpu_name"] == "generic"


def test_cpu_info_from_x86_and_arm_cpuinfo_and_without_it(tmp_path: Path) -> None:
    x86 = tmp_path / "x86"
    x86.write_text(
        "processor\t: 0\nmodel name\t: AMD EPYC 7B13\nflags\t\t: fpu sse2 avx2 fma\n\n"
        "processor\t: 1\nmodel name\t: other\nflags\t\t: fpu\n"
    )
    assert cpu_info(x86) == {
        "model": "AMD EPYC 7B13",
        "flags": "fpu sse2 avx2 fma",
        "machine": platform.machine(),
    }
    arm = tmp_path / "arm"
    arm.write_text("processor\t: 0\nFeatures\t: fp asimd crc32\nCPU part\t: 0xd0c\n")
    assert cpu_info(arm)["model"] == "0xd0c" and cpu_info(arm)["flags"] == "fp asimd crc32"
    missing = cpu_info(tmp_path / "none")
    assert missing == {"model": platform.processor(), "flags": "", "machine": platform.machine()}
