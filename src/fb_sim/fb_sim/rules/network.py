"""The paper's network for one rover, compiled: 16 inputs -> 3 linear hidden nodes -> 2 outputs.

hidden_j = sum_i x_i w_ij (in input order), output_k = sigmoid(slope * sum_j hidden_j v_jk) - 0.5
computed as tanh(z / 2) / 2 with fb_common.detmath's tanh; the gene layout is
fb_controller.genome's. These are fb_controller.network's sums in its order of operations, so the
outputs equal its outputs bit for bit (that module explains why the order and the tanh matter).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fb_common import detmath
from fb_controller.genome import HIDDEN_COUNT, INPUT_HIDDEN_GENES, OUTPUT_COUNT, SLOPE_GENE

if (HIDDEN_COUNT, OUTPUT_COUNT) != (3, 2):  # pragma: no cover - the sums below are written out
    raise ImportError("fb_sim.rules.network computes a network of 3 hidden nodes and 2 outputs")


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def network_outputs(  # pragma: no cover - compiled
    genes: np.ndarray, inputs: np.ndarray
) -> tuple[float, float]:
    """The (left, right) outputs in (-0.5, 0.5) of the network of genes (55,) for inputs (16,)."""
    # the hidden nodes' sums side by side (independent chains the CPU overlaps), each in
    # input order
    n_in = inputs.shape[0]
    v = inputs[0]
    h0 = v * genes[0]
    h1 = v * genes[1]
    h2 = v * genes[2]
    for i in range(1, n_in):
        v = inputs[i]
        h0 = h0 + v * genes[HIDDEN_COUNT * i]
        h1 = h1 + v * genes[HIDDEN_COUNT * i + 1]
        h2 = h2 + v * genes[HIDDEN_COUNT * i + 2]
    out = INPUT_HIDDEN_GENES
    left = h0 * genes[out]
    left = left + h1 * genes[out + OUTPUT_COUNT]
    left = left + h2 * genes[out + 2 * OUTPUT_COUNT]
    right = h0 * genes[out + 1]
    right = right + h1 * genes[out + OUTPUT_COUNT + 1]
    right = right + h2 * genes[out + 2 * OUTPUT_COUNT + 1]
    slope = genes[SLOPE_GENE]
    z_left = 0.5 * (slope * left)
    z_right = 0.5 * (slope * right)
    return (
        0.5 * detmath.tanh(z_left),
        0.5 * detmath.tanh(z_right),
    )


__all__ = ["network_outputs"]
