"""The genome codec: layout, round trip, bounds, errors."""

import numpy as np
import pytest

from fb_controller.genome import (
    GENE_LOWER,
    GENE_UPPER,
    GENOME_LENGTH,
    GenomeError,
    NetworkWeights,
    decode,
    encode,
    random_genomes,
    validate_genomes,
)


def test_layout_is_input_major_then_hidden_major_then_slope():
    genome = np.arange(GENOME_LENGTH, dtype=float)
    weights = decode(genome)
    assert weights.w_in_hidden.shape == (1, 16, 3)
    assert weights.w_hidden_out.shape == (1, 3, 2)
    assert weights.slope.shape == (1,)
    for i in range(16):
        for j in range(3):
            assert weights.w_in_hidden[0, i, j] == 3 * i + j
    for j in range(3):
        for k in range(2):
            assert weights.w_hidden_out[0, j, k] == 48 + 2 * j + k
    assert weights.slope[0] == 54


def test_round_trip_both_ways():
    genomes = random_genomes(7, np.random.default_rng(0))
    assert np.array_equal(encode(decode(genomes)), genomes)
    weights = decode(genomes)
    again = decode(encode(weights))
    assert np.array_equal(again.w_in_hidden, weights.w_in_hidden)
    assert np.array_equal(again.w_hidden_out, weights.w_hidden_out)
    assert np.array_equal(again.slope, weights.slope)


def test_bounds_and_random_genomes():
    assert GENE_LOWER.shape == GENE_UPPER.shape == (GENOME_LENGTH,)
    assert np.all(GENE_LOWER[:54] == -1) and np.all(GENE_UPPER[:54] == 1)
    assert GENE_LOWER[54] == 0 and GENE_UPPER[54] == 5
    genomes = random_genomes(1000, np.random.default_rng(1))
    assert genomes.shape == (1000, GENOME_LENGTH)
    assert np.all(genomes >= GENE_LOWER) and np.all(genomes <= GENE_UPPER)
    assert np.array_equal(genomes, random_genomes(1000, np.random.default_rng(1)))
    with pytest.raises(ValueError):
        GENE_LOWER[0] = 3.0


def test_single_genome_is_a_batch_of_one():
    genome = random_genomes(1, np.random.default_rng(2))[0]
    array = validate_genomes(genome)
    assert array.shape == (1, GENOME_LENGTH) and array.dtype == np.float64
    assert validate_genomes([list(genome)]).shape == (1, GENOME_LENGTH)


@pytest.mark.parametrize(
    ("genomes", "words"),
    [
        (np.zeros((2, 54)), ["55 genes", "got 54"]),
        (np.zeros(56), ["55 genes", "got 56"]),
        (np.zeros((0, 55)), ["empty"]),
        (np.zeros((2, 3, 55)), ["2-D", "(2, 3, 55)"]),
        (np.array([["a"] * 55]), ["real numbers"]),
    ],
)
def test_malformed_genomes_are_refused(genomes, words):
    with pytest.raises(GenomeError) as error:
        validate_genomes(genomes)
    for word in words:
        assert word in str(error.value)


def test_non_finite_gene_names_genome_and_gene():
    genomes = np.zeros((3, GENOME_LENGTH))
    genomes[2, 17] = np.nan
    genomes[2, 40] = np.inf
    with pytest.raises(GenomeError, match=r"genome 2 gene 17 is not finite.*2 non-finite"):
        validate_genomes(genomes)
    with pytest.raises(GenomeError):
        decode(genomes)


def test_huge_gene_is_refused():
    genomes = np.zeros((2, GENOME_LENGTH))
    genomes[1, 3] = 1e7
    with pytest.raises(GenomeError, match="genome 1 gene 3"):
        validate_genomes(genomes)


def test_encode_checks_shapes():
    weights = NetworkWeights(np.zeros((2, 16, 3)), np.zeros((2, 3, 2)), np.zeros(3))
    with pytest.raises(GenomeError, match="shapes"):
        encode(weights)


def test_random_genomes_needs_a_positive_count():
    with pytest.raises(GenomeError):
        random_genomes(0, np.random.default_rng(0))
