"""fingerprints: the one hashing rule of a run's numbers (summary.json, verify) is stable, sees
every bit, the shapes and the order of the arrays, and not how the values sit in memory."""

from __future__ import annotations

import hashlib
import struct
from pathlib import Path

import numpy as np
import pytest

from fb_evolution.fingerprints import RULE, file_fingerprint, fingerprint, run_fingerprints

X = np.arange(6.0).reshape(2, 3) / 7.0  # (2, 3)


def by_hand(*arrays: np.ndarray) -> str:
    """The rule as the docstring states it, the bytes packed one by one with struct."""
    digest = hashlib.sha256()
    for a in arrays:
        digest.update(b"fb-array")
        digest.update(struct.pack(f"<{1 + a.ndim}Q", a.ndim, *a.shape))
        digest.update(b"".join(struct.pack("<d", float(v)) for v in a.ravel(order="C")))
    return digest.hexdigest()


def test_the_rule_is_the_documented_one_and_stable() -> None:
    assert fingerprint(X) == by_hand(X)
    assert fingerprint(X, X[:1]) == by_hand(X, X[:1])
    # fixed: a change of the rule would make every fingerprint recorded so far incomparable
    assert (
        fingerprint(np.arange(6.0).reshape(2, 3))
        == "5ac8780ba746b2ed3d69f6e57200cb399d45d5c5b6ec8f15a4b115d593247cce"
    )
    assert "little-endian float64" in RULE and "shape" in RULE


def test_one_bit_of_one_value_changes_it() -> None:
    flipped = X.copy()
    flipped.view(np.uint64)[1, 2] ^= np.uint64(1)  # the last bit of the mantissa
    assert flipped[1, 2] != X[1, 2] and np.isclose(flipped[1, 2], X[1, 2])
    assert fingerprint(flipped) != fingerprint(X)
    assert fingerprint(np.array([0.0])) != fingerprint(np.array([-0.0]))


def test_the_shape_and_the_order_of_the_arrays_count() -> None:
    assert len({fingerprint(X), fingerprint(X.reshape(3, 2)), fingerprint(X.ravel())}) == 3
    assert fingerprint(X[:1], X[1:]) != fingerprint(X[1:], X[:1])
    # where one array ends and the next begins counts too
    assert fingerprint(X[:, :1], X[:, 1:]) != fingerprint(X[:, :2], X[:, 2:])
    assert fingerprint(X) != fingerprint(X, np.zeros((0, 3)))


def test_not_how_the_values_sit_in_memory() -> None:
    same = fingerprint(X)
    assert fingerprint(X.astype(">f8")) == same  # big-endian
    assert fingerprint(np.asfortranarray(X)) == same
    wide = np.zeros((2, 6))
    wide[:, ::2] = X
    assert fingerprint(wide[:, ::2]) == same  # a strided view
    assert fingerprint(X.astype(np.float32)) == fingerprint(X.astype(np.float32).astype(float))
    assert fingerprint(np.arange(3)) == fingerprint(np.arange(3.0))  # integers as float64
    with pytest.raises(TypeError, match="real numbers"):
        fingerprint(np.array(["a"]))


def test_a_run_directorys_fingerprints(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    (tmp_path / "populations").mkdir()
    (tmp_path / "ancestors").mkdir()
    pop_X, pop_F = rng.random((2, 4, 55)), rng.random((2, 4, 1))
    np.savez(tmp_path / "populations" / "target-T1-EMO.npz", X=pop_X, F=pop_F, history_best=pop_F)
    emo = rng.random((3, 55))
    np.savez(tmp_path / "ancestors" / "EMO.npz", X=emo, F=rng.random((3, 2)))
    np.savez(tmp_path / "ancestors" / "auto-T1.npz", X=emo[:2], F=np.zeros((2, 0)))
    (tmp_path / "ancestors" / "auto-T1.json").write_text("{}")
    found = run_fingerprints(tmp_path)
    assert found == {
        "rule": RULE,
        "ancestors": {"EMO": fingerprint(emo), "auto-T1": fingerprint(emo[:2])},
        "populations": {"target-T1-EMO": fingerprint(pop_X, pop_F)},
    }
    # a population's fingerprint covers X and F, not the history
    assert file_fingerprint(tmp_path / "populations" / "target-T1-EMO.npz", "population") == (
        fingerprint(pop_X, pop_F)
    )
    with pytest.raises(ValueError, match="unknown kind"):
        file_fingerprint(tmp_path / "ancestors" / "EMO.npz", "genomes")
