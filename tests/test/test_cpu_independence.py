"""A seed gives the same numbers whichever code the CPU's dispatch picks.

Runs fb_system_tests.numerics_fingerprint (the engine on every kind of task, the stepped engine
with the controller's network, the operators, a short NSGA-II run) in subprocesses under
environments that make glibc, numba and numpy choose other CPU code, and asserts one hash.
The libm hash beside it shows that glibc's tunable took effect: the C library's own functions do
change under it, on a CPU with AVX2 and FMA.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

NO_FMA = "glibc.cpu.hwcaps=-AVX2,-FMA"  # the names glibc >= 2.33 reads
NO_FMA_OLD_NAMES = "glibc.cpu.hwcaps=-AVX2_Usable,-FMA_Usable"  # glibc 2.26-2.32's names


def _numpy_dispatch_in_use() -> list[str]:
    """numpy's dispatched CPU features that this CPU has (beyond numpy's baseline)."""
    umath = np._core._multiarray_umath
    baseline = set(umath.__cpu_baseline__)
    return [
        f for f in umath.__cpu_dispatch__ if umath.__cpu_features__.get(f) and f not in baseline
    ]


def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    for line in text.splitlines():
        if line.startswith(("flags", "Features")):
            return set(line.split(":", 1)[1].split())
    return set()


def _fingerprint(extra_env: dict[str, str]) -> dict[str, str]:
    env = {**os.environ, **extra_env}
    done = subprocess.run(
        [sys.executable, "-m", "fb_system_tests.numerics_fingerprint", "--genomes", "4000"],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    result: dict[str, str] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def test_the_same_numbers_under_every_cpu_dispatch():
    environments = {
        "default": {},
        "glibc without AVX2 and FMA": {"GLIBC_TUNABLES": NO_FMA},
        "glibc without AVX2 and FMA (old names)": {"GLIBC_TUNABLES": NO_FMA_OLD_NAMES},
        "numba's generic CPU": {"NUMBA_CPU_NAME": "generic"},
    }
    dispatch = _numpy_dispatch_in_use()
    if dispatch:
        environments["numpy without its dispatched features"] = {
            "NPY_DISABLE_CPU_FEATURES": " ".join(dispatch)
        }
    hashes = {name: _fingerprint(env) for name, env in environments.items()}
    results = {name: h["result"] for name, h in hashes.items()}
    assert len(set(results.values())) == 1, results

    flags = _cpu_flags()
    libc = os.confstr("CS_GNU_LIBC_VERSION") or ""
    version = tuple(int(p) for p in libc.split()[-1].split(".")[:2]) if "glibc" in libc else ()
    if {"avx2", "fma"} <= flags and version >= (2, 33):
        # glibc did switch to its other builds of sin, cos, exp, ...: the test saw a change
        # of libm and no change of fb's numbers
        assert hashes["glibc without AVX2 and FMA"]["libm"] != hashes["default"]["libm"]
    else:  # pragma: no cover - another machine
        pytest.skip(
            f"cannot show glibc's switch here ({libc}, avx2/fma: {sorted(flags & {'avx2', 'fma'})})"
        )
