"""The paper's neuro-controller: 16 inputs -> 3 linear hidden nodes -> 2 sigmoid outputs.

hidden_j = sum_i x_i w_ij (a plain weighted sum);
output_k = sigmoid(slope * sum_j hidden_j v_jk) - 0.5, in (-0.5, 0.5);
no biases, no recurrence. sigmoid(z) - 0.5 is computed as tanh(z / 2) / 2, the same function
without overflow for large |z|, with fb_common.detmath's tanh element by element. A rover's path
is chaotic enough to grow a last-bit difference into a different path within 200 steps, so the
tanh must be one function whose result depends on IEEE arithmetic only: libm's and numpy's
tanh are not (they differ from each other in the last bit for about a quarter of arguments,
and each follows the CPU's variant). With detmath's, the batched network, the scalar reference
(fb_sim.reference) and the numba-compiled rules agree bit for bit, on any CPU.

Sums are taken in a fixed order with elementwise array operations (no BLAS), so every genome's
numbers do not depend on the batch it is in: `Network` (one genome) and `BatchedNetwork` give
bit-identical outputs.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from fb_common.detmath import tanh_array
from fb_controller.genome import (
    HIDDEN_COUNT,
    INPUT_COUNT,
    GenomeError,
    NetworkWeights,
    decode,
    validate_genomes,
)


class BatchedNetwork:
    """N networks, decoded once from genomes (N, 55); call with inputs (N, 16) -> outputs (N, 2)."""

    def __init__(self, genomes: object) -> None:
        self.weights: NetworkWeights = decode(genomes)

    def __len__(self) -> int:
        return len(self.weights)

    def __call__(self, inputs: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Inputs (N, 16): 8 IR then 8 light activations -> outputs (N, 2): (left, right)."""
        x = np.asarray(inputs, dtype=np.float64)
        n = len(self)
        if x.shape != (n, INPUT_COUNT):
            raise ValueError(f"inputs must have shape ({n}, {INPUT_COUNT}), got {x.shape}")
        w_in = self.weights.w_in_hidden
        w_out = self.weights.w_hidden_out
        hidden = x[:, 0:1] * w_in[:, 0, :]
        for i in range(1, INPUT_COUNT):
            hidden = hidden + x[:, i : i + 1] * w_in[:, i, :]
        pre = hidden[:, 0:1] * w_out[:, 0, :]
        for j in range(1, HIDDEN_COUNT):
            pre = pre + hidden[:, j : j + 1] * w_out[:, j, :]
        return 0.5 * tanh_array(0.5 * (self.weights.slope[:, np.newaxis] * pre))


def forward(genomes: object, inputs: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """One forward pass of N networks: genomes (N, 55), inputs (N, 16) -> outputs (N, 2)."""
    return BatchedNetwork(genomes)(inputs)


class Network:
    """One network from a genome (55,); call with inputs (16,) -> outputs (2,) (left, right).

    Runs the batched code on a batch of one, so its numbers equal BatchedNetwork's bit for bit.
    """

    def __init__(self, genome: object) -> None:
        array = validate_genomes(genome)
        if array.shape[0] != 1:
            raise GenomeError(f"a single genome is needed, got {array.shape[0]} genomes")
        self._batch = BatchedNetwork(array)

    @property
    def weights(self) -> NetworkWeights:
        """The decoded weights, as a batch of one."""
        return self._batch.weights

    def __call__(self, inputs: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Inputs (16,) -> outputs (2,)."""
        x = np.asarray(inputs, dtype=np.float64)
        if x.shape != (INPUT_COUNT,):
            raise ValueError(f"inputs must have shape ({INPUT_COUNT},), got {x.shape}")
        outputs: npt.NDArray[np.float64] = self._batch(x[np.newaxis, :])[0]
        return outputs
