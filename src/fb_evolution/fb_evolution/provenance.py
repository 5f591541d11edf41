"""Where a run came from: the commit of the code that made it, the tracked files that
differed from that commit when it ran, and the machine's numerics (CPU, C library, numpy's and
numba's versions and the CPU features their code uses), which decide the last bits of a
floating-point result (pure library)."""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import platform
import subprocess
from collections.abc import Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from fb_common.config import ConfigError
from fb_common.files import atomic_write_text


def _git(here: Path, *args: str) -> str | None:
    """git's stdout at `here`, or None outside a git checkout (or without git)."""
    try:
        done = subprocess.run(
            ["git", "-C", str(here), *args], capture_output=True, text=True, timeout=5
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout if done.returncode == 0 else None


def _here(where: Path | None) -> Path:
    return Path(where) if where is not None else Path(__file__).resolve().parent


def git_commit(where: Path | None = None) -> str:
    """The commit checked out at `where` (default: this package's source, which a colcon
    symlink install resolves into the checkout), or "unknown" outside a git checkout."""
    out = _git(_here(where), "rev-parse", "HEAD")
    return (out or "").strip() or "unknown"


def uncommitted_files(where: Path | None = None) -> list[str] | None:
    """The tracked files of the checkout at `where` (default: as git_commit's) that differ
    from its commit, staged or not, as paths from the checkout's root, sorted; [] for a clean
    tree, None outside a git checkout. Untracked files are not listed: a run's code is
    tracked, its outputs (runs/) are not."""
    out = _git(_here(where), "status", "--porcelain", "--untracked-files=no", "-z")
    if out is None:
        return None
    # -z: entries "XY path\0", a rename's "XY new\0old\0"
    entries = out.split("\0")
    paths: list[str] = []
    skip = False
    for entry in entries:
        if skip:
            skip = False
            continue
        if len(entry) > 3:
            paths.append(entry[3:])
            skip = entry[0] in "RC"
    return sorted(paths)


def code_state(where: Path | None = None) -> dict[str, Any]:
    """{"commit": git_commit(where), "uncommitted": uncommitted_files(where)}: what a run's
    provenance (and each session of a resumed study) records of the code that ran."""
    return {"commit": git_commit(where), "uncommitted": uncommitted_files(where)}


NUMERICS_VARIABLES = (
    "GLIBC_TUNABLES",
    "NUMBA_CPU_NAME",
    "NUMBA_CPU_FEATURES",
    "NPY_DISABLE_CPU_FEATURES",
    "OPENBLAS_CORETYPE",
)
"""Environment variables that change which machine code numpy, numba or glibc run."""


def cpu_info(cpuinfo: Path = Path("/proc/cpuinfo")) -> dict[str, str]:
    """{"model": ..., "flags": ..., "machine": ...}: the first CPU's model name and flags (a
    space-separated string) from /proc/cpuinfo on Linux (x86's "model name" and "flags", ARM's
    "Processor"/"CPU part" and "Features"); elsewhere, or when the file cannot be read,
    platform.processor() and no flags. "machine" is platform.machine()."""
    fields: dict[str, str] = {}
    try:
        text = cpuinfo.read_text(errors="replace")
    except OSError:
        text = ""
    for line in text.splitlines():
        key, _, value = line.partition(":")
        key = key.strip()
        if key and key not in fields:
            fields[key] = value.strip()
    model = next(
        (fields[k] for k in ("model name", "Processor", "cpu model", "CPU part") if k in fields),
        platform.processor(),
    )
    flags = next((fields[k] for k in ("flags", "Features") if k in fields), "")
    return {"model": model, "flags": flags, "machine": platform.machine()}


def libc_version() -> str:
    """The C library and its version, e.g. "glibc 2.36" (os.confstr, else platform.libc_ver),
    or "" when neither knows."""
    try:
        found = os.confstr("CS_GNU_LIBC_VERSION")
    except (AttributeError, ValueError, OSError):
        found = None
    if found:
        return found
    name, version = platform.libc_ver()
    return f"{name} {version}".strip()


def _numpy_cpu() -> dict[str, Any]:
    """numpy's SIMD dispatch: the features compiled in as the baseline, those its dispatched
    kernels can use, and which of them this machine has and numpy uses (those on in
    `__cpu_features__`: NPY_DISABLE_CPU_FEATURES turns some off)."""
    try:
        umath = importlib.import_module("numpy._core._multiarray_umath")
    except ImportError:  # numpy < 2
        umath = importlib.import_module("numpy.core._multiarray_umath")
    features: dict[str, bool] = dict(getattr(umath, "__cpu_features__", {}))
    baseline = list(getattr(umath, "__cpu_baseline__", []))
    dispatch = list(getattr(umath, "__cpu_dispatch__", []))
    return {
        "baseline": baseline,
        "dispatch": dispatch,
        "dispatch_in_use": [f for f in dispatch if features.get(f)],
        "features_on": sorted(f for f, on in features.items() if on),
    }


def _numba_target() -> dict[str, Any]:
    """numba's and llvmlite's versions and the CPU name and features numba compiles for
    (numba.config.CPU_NAME / CPU_FEATURES when set, i.e. NUMBA_CPU_NAME, else the host's as
    LLVM sees it, as numba's own codegen takes them); None values without numba."""
    try:
        import llvmlite
        import llvmlite.binding as llvm
        import numba

        config = importlib.import_module("numba.core.config")
        codegen = importlib.import_module("numba.core.codegen")
    except ImportError:
        return {"numba": None, "llvmlite": None, "cpu_name": None, "cpu_features": None}
    name = config.CPU_NAME or llvm.get_host_cpu_name()
    features = config.CPU_FEATURES or codegen.get_host_cpu_features()
    return {
        "numba": numba.__version__,
        "llvmlite": llvmlite.__version__,
        "cpu_name": str(name),
        "cpu_features": str(features),
    }


def numerics() -> dict[str, Any]:
    """The machine's numerics, what can change the last bits of a run's numbers without any
    change of its code: the CPU (`cpu_info`), the C library (`libc_version`), numpy's version
    and CPU features (`numpy_cpu`), numba's and llvmlite's versions and numba's target CPU
    name and features, and those of NUMERICS_VARIABLES that are set."""
    import numpy

    numba = _numba_target()
    return {
        "cpu": cpu_info(),
        "libc": libc_version(),
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "numpy_cpu": _numpy_cpu(),
        "numba": numba.pop("numba"),
        "llvmlite": numba.pop("llvmlite"),
        "numba_target": numba,
        "environment": {k: os.environ[k] for k in NUMERICS_VARIABLES if k in os.environ},
    }


def session(command: list[str], **fields: Any) -> dict[str, Any]:
    """What a run's provenance records of one session: its command line, `fields` (e.g. the
    preset), its code (code_state()), its machine's numerics (numerics()) and its start time
    (UTC, ISO 8601)."""
    return {
        "command": command,
        **fields,
        **code_state(),
        "numerics": numerics(),
        "started": datetime.now(UTC).isoformat(),
    }


def record_resume(provenance_file: Path, resumed: dict[str, Any]) -> None:
    """Append a resumed session (`session(...)`) to the run's provenance.json, under
    "resumed", in order: a run continued on other code says so. The file is rewritten
    atomically; a run without one (made before provenance) gets none."""
    path = Path(provenance_file)
    if not path.exists():
        return
    data = json.loads(path.read_text())
    data["resumed"] = [*data.get("resumed", []), resumed]
    atomic_write_text(path, json.dumps(data, indent=1))


def config_record(config_file: Path, values: Mapping[str, Any]) -> dict[str, Any]:
    """What provenance.json records of the config a run (or study) was made with: the sha256
    of the config file's bytes and its values (`values`: the config's `to_dict()`), so that a
    resume can tell whether the file was changed since and which fields
    (`check_config_unchanged`)."""
    return {
        "config_sha256": hashlib.sha256(Path(config_file).read_bytes()).hexdigest(),
        "config": _plain(values),
    }


def _plain(values: Mapping[str, Any]) -> dict[str, Any]:
    """The values as JSON has them (tuples as lists), so a record compares with a reading."""
    plain: dict[str, Any] = json.loads(json.dumps(values, default=str))
    return plain


def _flat(values: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mappings as dotted field names: {"target": {"runs": 2}} -> {"target.runs": 2}."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, Mapping) and value:
            out.update(_flat(value, name))
        else:
            out[name] = value
    return out


_ABSENT = object()


def _shown(value: Any) -> str:
    return "absent" if value is _ABSENT else json.dumps(value)


def config_changes(recorded: Mapping[str, Any], values: Mapping[str, Any]) -> list[str]:
    """Each field whose value differs between `recorded` and `values`, as "seed: recorded 7,
    now 8" (dotted field names, in the recorded order, then new fields)."""
    old, new = _flat(_plain(recorded)), _flat(_plain(values))
    changes = []
    for name in [*old, *(k for k in new if k not in old)]:
        before, now = old.get(name, _ABSENT), new.get(name, _ABSENT)
        if before != now:
            changes.append(f"{name}: recorded {_shown(before)}, now {_shown(now)}")
    return changes


def check_config_unchanged(
    config_file: Path, values: Mapping[str, Any], provenance_file: Path
) -> None:
    """The one rule for a config that a later session reads back (a resume, a report, a
    study's analysis): its values (`values`, the file as parsed now) must be those
    provenance.json recorded when the directory was made (`config_record`). ConfigError naming
    every field that differs, with both values, otherwise. The same bytes pass at once; other
    bytes with the same values (a comment, another layout) pass too. A directory made before
    the record existed (no `config` in its provenance.json, or no provenance.json) is not
    checked."""
    path = Path(provenance_file)
    if not path.is_file():
        return
    try:
        record = json.loads(path.read_text())
    except ValueError as error:
        raise ConfigError(str(path), "", f"not valid JSON ({error})") from error
    if not isinstance(record, dict) or "config" not in record:
        return
    if record.get("config_sha256") == hashlib.sha256(Path(config_file).read_bytes()).hexdigest():
        return
    changes = config_changes(record["config"], values)
    if not changes:
        return
    names = [change.split(":", 1)[0] for change in changes]
    raise ConfigError(
        str(config_file),
        names[0],
        f"changed since the directory was made ({'; '.join(changes)}; {path.name} records the "
        f"config it was made with): a resume continues with the recorded config, so put the "
        f"recorded values back, or start a new run with the new ones",
        where=f"field{'s' if len(names) > 1 else ''} {', '.join(names)}",
    )


__all__ = [
    "NUMERICS_VARIABLES",
    "check_config_unchanged",
    "code_state",
    "config_changes",
    "config_record",
    "cpu_info",
    "git_commit",
    "libc_version",
    "numerics",
    "record_resume",
    "session",
    "uncommitted_files",
]
