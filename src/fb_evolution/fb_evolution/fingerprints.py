"""Fingerprints of a run's numbers: one sha256 per ancestor set and per final population, over a
canonical byte form of the arrays, so two runs (or a run and its re-run by `verify`) can be
compared by their summaries alone (pure library).

The rule is `fingerprint`, the only place it is written down; `run_fingerprints` applies it to
a run directory's files and is what `summary.json` (`report`, `evolve`), the study's summary
and `verify` record and compare.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

RULE = (
    "sha256 over each array in turn: b'fb-array', its number of dimensions and its shape as "
    "little-endian uint64, then its values as C-contiguous little-endian float64 bytes"
)
"""The rule in words, recorded beside the fingerprints (summary.json's `fingerprints.rule`)."""

ANCESTOR_FILES = ("EMO", "ESO", "EMO-CMA")
"""The run's own ancestor sets (ancestors/<name>.npz); `auto-<task>.npz` are found by name."""


def fingerprint(*arrays: npt.ArrayLike) -> str:
    """The sha256 (hex) of `arrays` in their canonical byte form: for each array in the order
    given, the tag b"fb-array", its number of dimensions and each extent of its shape as
    little-endian uint64, then its values cast to float64 (exactly, for float64 and float32
    input) as C-contiguous little-endian bytes.

    So the hash depends on every bit of every value, on the shapes (a (2, 3) and a (3, 2) array
    of the same bytes differ) and on the order of the arrays (X then F is not F then X), and not
    on how the values sit in memory: byte order (big- or little-endian input), Fortran or C
    layout, views and strides all give the same hash for the same values. -0.0 and 0.0 differ,
    and NaNs are hashed by their bits."""
    digest = hashlib.sha256()
    for item in arrays:
        array = np.asarray(item)
        if not (np.issubdtype(array.dtype, np.floating) or np.issubdtype(array.dtype, np.integer)):
            raise TypeError(f"fingerprint: expected real numbers, got dtype {array.dtype}")
        canonical = np.ascontiguousarray(array, dtype="<f8")
        digest.update(b"fb-array")
        digest.update(np.array([canonical.ndim, *canonical.shape], dtype="<u8").tobytes())
        digest.update(canonical.tobytes(order="C"))
    return digest.hexdigest()


def file_fingerprint(path: Path, kind: str) -> str:
    """The fingerprint of an npz file of the run: kind "population" (populations/<group>.npz):
    `fingerprint(X, F)` of its genomes X (runs, population, 55) and objectives F (runs,
    population, m; the paper's sign); kind "ancestors" (ancestors/<name>.npz): `fingerprint(X)`
    of its genomes X (n, 55)."""
    with np.load(path) as data:
        if kind == "population":
            return fingerprint(data["X"], data["F"])
        if kind == "ancestors":
            return fingerprint(data["X"])
    raise ValueError(f"fingerprint: unknown kind {kind!r} (population or ancestors)")


def ancestor_files(run_dir: Path) -> dict[str, Path]:
    """name -> file of every ancestor set in the run directory: EMO, ESO, EMO-CMA (those
    present), then auto-<task> by name."""
    folder = Path(run_dir) / "ancestors"
    found = {n: folder / f"{n}.npz" for n in ANCESTOR_FILES if (folder / f"{n}.npz").is_file()}
    found |= {p.stem: p for p in sorted(folder.glob("auto-*.npz"))}
    return found


def run_fingerprints(run_dir: Path) -> dict[str, Any]:
    """{"rule": RULE, "ancestors": {name: sha256}, "populations": {group: sha256}} of a run
    directory's ancestor sets (`ancestor_files`) and finished groups (populations/*.npz, by
    name); what summary.json records under `fingerprints`."""
    root = Path(run_dir)
    return {
        "rule": RULE,
        "ancestors": {
            name: file_fingerprint(path, "ancestors") for name, path in ancestor_files(root).items()
        },
        "populations": {
            path.stem: file_fingerprint(path, "population")
            for path in sorted((root / "populations").glob("*.npz"))
        },
    }


__all__ = [
    "ANCESTOR_FILES",
    "RULE",
    "ancestor_files",
    "file_fingerprint",
    "fingerprint",
    "run_fingerprints",
]
