"""The 16-3-2 network: a hand computation, batched == single bit for bit, shapes."""

import math

import numpy as np
import pytest

from fb_common import detmath
from fb_controller.genome import GENOME_LENGTH, GenomeError, random_genomes
from fb_controller.network import BatchedNetwork, Network, forward


def small_genome():
    """Only a few non-zero genes, so the forward pass is easy by hand."""
    genome = np.zeros(GENOME_LENGTH)
    genome[3 * 0 + 0] = 0.5  # input 0 (IR ahead) -> hidden 0
    genome[3 * 8 + 1] = -1.0  # input 8 (light ahead) -> hidden 1
    genome[3 * 9 + 1] = 0.25  # input 9 -> hidden 1
    genome[48 + 2 * 0 + 0] = 1.0  # hidden 0 -> left
    genome[48 + 2 * 1 + 0] = 0.5  # hidden 1 -> left
    genome[48 + 2 * 1 + 1] = -0.75  # hidden 1 -> right
    genome[54] = 2.0  # slope
    return genome


def test_forward_pass_matches_a_hand_computation():
    inputs = np.zeros(16)
    inputs[0], inputs[8], inputs[9] = 0.4, 0.6, 0.2
    hidden0 = 0.5 * 0.4  # 0.2
    hidden1 = -1.0 * 0.6 + 0.25 * 0.2  # -0.55
    left_sum = 1.0 * hidden0 + 0.5 * hidden1  # -0.075
    right_sum = -0.75 * hidden1  # 0.4125
    sigmoid = lambda z: 1.0 / (1.0 + math.exp(-z))  # noqa: E731
    expected = [sigmoid(2.0 * left_sum) - 0.5, sigmoid(2.0 * right_sum) - 0.5]
    out = Network(small_genome())(inputs)
    assert out.shape == (2,)
    assert out == pytest.approx(expected, abs=1e-15)


def test_zero_input_gives_zero_output_and_outputs_stay_in_range():
    genomes = random_genomes(50, np.random.default_rng(3))
    assert np.all(BatchedNetwork(genomes)(np.zeros((50, 16))) == 0.0)
    genomes[:, :54] = 1.0
    genomes[:, 54] = 5.0
    out = BatchedNetwork(genomes)(np.ones((50, 16)))
    assert np.all(np.abs(out) <= 0.5)


def test_batched_equals_single_bit_for_bit():
    rng = np.random.default_rng(4)
    genomes = random_genomes(300, rng)
    inputs = rng.uniform(0.0, 1.0, size=(300, 16))
    batched = BatchedNetwork(genomes)(inputs)
    single = np.array([Network(g)(x) for g, x in zip(genomes, inputs, strict=True)])
    assert np.array_equal(batched, single)
    assert np.array_equal(forward(genomes, inputs), batched)
    # a sub-batch gives the same numbers as the whole batch
    assert np.array_equal(BatchedNetwork(genomes[10:17])(inputs[10:17]), batched[10:17])


def test_outputs_use_detmaths_tanh_element_by_element():
    """The network squashes with detmath's scalar tanh, element by element."""
    rng = np.random.default_rng(5)
    genomes = random_genomes(40, rng)
    inputs = rng.uniform(0.0, 1.0, size=(40, 16))
    out = BatchedNetwork(genomes)(inputs)
    for genome, x, row in zip(genomes, inputs, out, strict=True):
        hidden = [sum(x[i] * genome[3 * i + j] for i in range(16)) for j in range(3)]
        for k in range(2):
            z = sum(hidden[j] * genome[48 + 2 * j + k] for j in range(3))
            # another order of the sums and libm's tanh: the same function within rounding
            assert row[k] == pytest.approx(0.5 * math.tanh(0.5 * genome[54] * z), abs=1e-14)
    z = 0.5 * (genomes[:, 54:55] * rng.normal(size=(40, 2)))
    assert np.array_equal(detmath.tanh_array(z), [[detmath.tanh(v) for v in row] for row in z])


def test_shape_errors():
    genomes = random_genomes(3, np.random.default_rng(6))
    with pytest.raises(ValueError, match=r"\(3, 16\)"):
        BatchedNetwork(genomes)(np.zeros((2, 16)))
    with pytest.raises(ValueError, match=r"\(16,\)"):
        Network(genomes[0])(np.zeros(15))
    with pytest.raises(GenomeError, match="single genome"):
        Network(genomes)
    with pytest.raises(GenomeError):
        Network(np.zeros(54))
