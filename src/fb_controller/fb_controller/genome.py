"""The genome codec: 55 real genes <-> the weights and slope of the paper's 16-3-2 network.

Gene order (direct encoding, Table 1 "55 real-val."):
  genes[0:48]  input->hidden weights, input-major: gene 3*i + j connects input i to hidden j
  genes[48:54] hidden->output weights, hidden-major: gene 48 + 2*j + k connects hidden j to output k
  genes[54]    the output sigmoid's slope, shared by both outputs
Gene bounds (ours, the paper gives none; they are also the bounds SBX and polynomial mutation use):
  weights in [-1, 1], slope in [0, 5].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

INPUT_COUNT = 16
"""8 IR activations (sensor k = 0..7), then 8 light activations."""
HIDDEN_COUNT = 3
OUTPUT_COUNT = 2
"""(left, right) wheel commands."""

INPUT_HIDDEN_GENES = INPUT_COUNT * HIDDEN_COUNT  # 48
HIDDEN_OUTPUT_GENES = HIDDEN_COUNT * OUTPUT_COUNT  # 6
GENOME_LENGTH = INPUT_HIDDEN_GENES + HIDDEN_OUTPUT_GENES + 1  # 55
SLOPE_GENE = GENOME_LENGTH - 1

WEIGHT_BOUND = 1.0
SLOPE_MIN = 0.0
SLOPE_MAX = 5.0

GENE_LOWER = np.concatenate([np.full(SLOPE_GENE, -WEIGHT_BOUND), [SLOPE_MIN]])
"""Lower gene bounds, shape (55,): -1 for the 54 weights, 0 for the slope."""
GENE_UPPER = np.concatenate([np.full(SLOPE_GENE, WEIGHT_BOUND), [SLOPE_MAX]])
"""Upper gene bounds, shape (55,): 1 for the 54 weights, 5 for the slope."""
GENE_LOWER.flags.writeable = False
GENE_UPPER.flags.writeable = False

MAX_GENE_MAGNITUDE = 1e6
"""Genes beyond +-1e6 are refused: with 16 inputs in [0, 1] the network's sums then stay finite
(larger weights can overflow to inf - inf = NaN wheel speeds). Far outside the gene bounds."""


class GenomeError(ValueError):
    """A genome array is malformed: not 2-D, empty, wrong length, or a gene is not finite."""


@dataclass(frozen=True)
class NetworkWeights:
    """Decoded weights of N networks.

    w_in_hidden (N, 16, 3): [n, i, j] weight from input i to hidden j.
    w_hidden_out (N, 3, 2): [n, j, k] weight from hidden j to output k.
    slope (N,): output sigmoid slope.
    """

    w_in_hidden: np.ndarray
    w_hidden_out: np.ndarray
    slope: np.ndarray

    def __len__(self) -> int:
        return int(self.slope.shape[0])


def validate_genomes(genomes: object, expected_length: int = GENOME_LENGTH) -> np.ndarray:
    """Genomes as a float64 array (N, expected_length); a single genome (L,) becomes (1, L).

    Raises GenomeError naming what is wrong (and which genome and gene, for a non-finite gene).
    Gene bounds are not enforced: a genome outside them is still a valid network.
    """
    try:
        array = np.array(genomes, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise GenomeError(f"genomes must be an array of real numbers ({error})") from error
    if array.ndim == 1:
        array = array[np.newaxis, :]
    if array.ndim != 2:
        raise GenomeError(
            f"genomes must be a 2-D array (N, {expected_length}), got shape {array.shape}"
        )
    if array.shape[0] == 0:
        raise GenomeError("no genomes given (empty batch)")
    if array.shape[1] != expected_length:
        raise GenomeError(f"each genome must have {expected_length} genes, got {array.shape[1]}")
    bad = ~np.isfinite(array)
    if bad.any():
        genome, gene = (int(k) for k in np.argwhere(bad)[0])
        raise GenomeError(
            f"genome {genome} gene {gene} is not finite ({array[genome, gene]}); "
            f"{int(bad.sum())} non-finite gene(s) in total"
        )
    huge = np.abs(array) > MAX_GENE_MAGNITUDE
    if huge.any():
        genome, gene = (int(k) for k in np.argwhere(huge)[0])
        raise GenomeError(
            f"genome {genome} gene {gene} is {array[genome, gene]:g}, beyond the "
            f"+-{MAX_GENE_MAGNITUDE:g} a network can compute with"
        )
    return array


def decode(genomes: object) -> NetworkWeights:
    """Genomes (N, 55) or (55,) -> NetworkWeights for N networks (copies; validated)."""
    array = validate_genomes(genomes)
    n = array.shape[0]
    return NetworkWeights(
        w_in_hidden=array[:, :INPUT_HIDDEN_GENES].reshape(n, INPUT_COUNT, HIDDEN_COUNT).copy(),
        w_hidden_out=array[:, INPUT_HIDDEN_GENES:SLOPE_GENE]
        .reshape(n, HIDDEN_COUNT, OUTPUT_COUNT)
        .copy(),
        slope=array[:, SLOPE_GENE].copy(),
    )


def encode(weights: NetworkWeights) -> np.ndarray:
    """NetworkWeights for N networks -> genomes (N, 55); the inverse of decode."""
    w_in = np.asarray(weights.w_in_hidden, dtype=np.float64)
    w_out = np.asarray(weights.w_hidden_out, dtype=np.float64)
    slope = np.asarray(weights.slope, dtype=np.float64).reshape(-1)
    n = slope.shape[0]
    if w_in.shape != (n, INPUT_COUNT, HIDDEN_COUNT) or w_out.shape != (
        n,
        HIDDEN_COUNT,
        OUTPUT_COUNT,
    ):
        raise GenomeError(
            f"weights must have shapes (N, {INPUT_COUNT}, {HIDDEN_COUNT}), "
            f"(N, {HIDDEN_COUNT}, {OUTPUT_COUNT}), (N,); got {w_in.shape}, {w_out.shape}, "
            f"{slope.shape}"
        )
    return np.concatenate([w_in.reshape(n, -1), w_out.reshape(n, -1), slope[:, np.newaxis]], axis=1)


def random_genomes(n: int, rng: np.random.Generator) -> np.ndarray:
    """n genomes uniform within [GENE_LOWER, GENE_UPPER], shape (n, 55)."""
    if n < 1:
        raise GenomeError(f"the number of genomes must be at least 1, got {n}")
    return rng.uniform(GENE_LOWER, GENE_UPPER, size=(n, GENOME_LENGTH))
