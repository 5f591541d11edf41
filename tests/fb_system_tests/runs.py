"""Reading run directories in system tests: final populations, and comparing two runs."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def populations(run_dir: Path) -> dict[str, np.ndarray]:
    """Every array of every final population of a run: "<group>/<array>" -> array."""
    arrays = {}
    for path in sorted((Path(run_dir) / "populations").glob("*.npz")):
        with np.load(path) as data:
            arrays.update({f"{path.stem}/{k}": np.array(data[k]) for k in data.files})
    return arrays


def assert_same_populations(expected: dict[str, np.ndarray], got: dict[str, np.ndarray]) -> None:
    """Both runs hold the same groups with bit-identical final populations and histories."""
    assert expected.keys() == got.keys() and expected
    for key in expected:
        np.testing.assert_array_equal(expected[key], got[key], err_msg=key)
