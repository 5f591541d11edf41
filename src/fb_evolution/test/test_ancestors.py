"""Family ancestors (docs/DESIGN.md): EMO by union of fronts, rank, crowding; ESO by F2."""

import numpy as np
import pytest

from fb_evolution.ancestors import N_ANCESTORS, emo_ancestors, eso_ancestors, union_fronts


def genomes(n, start):
    """n distinct genomes of length 3, identifiable by their first gene."""
    return np.column_stack([np.arange(start, start + n, dtype=float), np.zeros((n, 2))])


# Two EMO runs (objectives minimised, i.e. -F1, -F2 in the pipeline):
#   run A: a0 (1, 4)  a1 (2, 2)  a2 (3, 3)  a3 (4, 1)    front A = {a0, a1, a3} (a1 dominates a2)
#   run B: b0 (1.5, 3)  b1 (2.5, 2.5)  b2 (5, 5)          front B = {b0, b1} (b0 dominates b2)
# Union of the fronts {a0, a1, a3, b0, b1}: a1 dominates b1, so rank 0 = {a0, a1, a3, b0},
# rank 1 = {b1}. Crowding in rank 0:
#   f1: a0 1, b0 1.5, a1 2, a3 4 (span 3): b0 (2 - 1)/3 = 1/3, a1 (4 - 1.5)/3 = 5/6
#   f2: a3 1, a1 2, b0 3, a0 4 (span 3): a1 (3 - 1)/3 = 2/3, b0 (4 - 2)/3 = 2/3
#   a0, a3 inf; a1 = 3/2; b0 = 1.
# Stacked indices: a0..a3 = 0..3, b0..b2 = 4..6.
XA, FA = genomes(4, 0), np.array([[1, 4], [2, 2], [3, 3], [4, 1]], dtype=float)
XB, FB = genomes(3, 10), np.array([[1.5, 3], [2.5, 2.5], [5, 5]])


def ids(X):
    return X[:, 0].astype(int).tolist()


def test_emo_hand_example():
    X, F = emo_ancestors([XA, XB], [FA, FB], k=3)
    assert ids(X) == [0, 3, 1]  # a0 (inf), a3 (inf), a1 (3/2)
    np.testing.assert_array_equal(F, FA[[0, 3, 1]])
    X, _ = emo_ancestors([XA, XB], [FA, FB], k=5)
    assert ids(X) == [0, 3, 1, 10, 11]  # ... b0 (1), then rank 1: b1
    # k = 6 > 5 front members: fill from the others {a2 (3, 3), b2 (5, 5)}: a2 dominates b2.
    X, F = emo_ancestors([XA, XB], [FA, FB], k=6)
    assert ids(X) == [0, 3, 1, 10, 11, 2]
    np.testing.assert_array_equal(F[-1], [3, 3])
    X, _ = emo_ancestors([XA, XB], [FA, FB], k=7)
    assert ids(X) == [0, 3, 1, 10, 11, 2, 12]
    with pytest.raises(ValueError):
        emo_ancestors([XA, XB], [FA, FB], k=8)


def test_emo_duplicates():
    # Run C: c0 is a copy of a1 (same genome, same objectives), c1 (6, 6) is dominated.
    XC = np.vstack([XA[1], genomes(1, 20)])
    FC = np.array([[2.0, 2.0], [6.0, 6.0]])
    # unique: the copy c0 is not a front member a second time; the front {a0, a1, a3} gives
    # a0, a3 (inf), a1; then the distinct others a2 (3,3) before c1 (6,6); the copy comes last.
    X, _ = emo_ancestors([XA, XC], [FA, FC], k=4)
    assert ids(X) == [0, 3, 1, 2]
    X, _ = emo_ancestors([XA, XC], [FA, FC], k=6)
    assert ids(X) == [0, 3, 1, 2, 20, 1]
    # Keeping copies: the union of the fronts is {a0, a1, a3, c0} with a1 = c0 = (2, 2):
    #   f1: a0 1, a1 2, c0 2, a3 4 (span 3): a1 (2-1)/3 = 1/3, c0 (4-2)/3 = 2/3
    #   f2: a3 1, a1 2, c0 2, a0 4 (span 3): a1 (2-1)/3 = 1/3, c0 (4-2)/3 = 2/3
    #   a1 = 2/3 < c0 = 4/3 -> a0, a3, c0 (stacked 4), a1 (stacked 1)
    X, F = emo_ancestors([XA, XC], [FA, FC], k=4, unique=False)
    assert ids(X) == [0, 3, 1, 1]
    np.testing.assert_array_equal(F, [[1, 4], [4, 1], [2, 2], [2, 2]])


def test_eso_hand_example():
    # Minimised objective (-F2): run A [-3, -1, -2], run B [-5, -3, -0.5]; B1 is a copy of A0.
    XA3 = genomes(3, 0)
    XB3 = np.vstack([genomes(1, 10), XA3[0], genomes(1, 12)])
    FA3, FB3 = np.array([-3.0, -1.0, -2.0]), np.array([[-5.0], [-3.0], [-0.5]])
    X, F = eso_ancestors([XA3, XB3], [FA3, FB3], k=3)
    assert ids(X) == [10, 0, 2] and F.ravel().tolist() == [-5.0, -3.0, -2.0]
    X, F = eso_ancestors([XA3, XB3], [FA3, FB3], k=3, unique=False)
    assert ids(X) == [10, 0, 0] and F.ravel().tolist() == [-5.0, -3.0, -3.0]
    X, _ = eso_ancestors([XA3, XB3], [FA3, FB3], k=6)
    assert ids(X) == [10, 0, 2, 1, 12, 0]  # the copy only fills up
    with pytest.raises(ValueError):
        eso_ancestors([XA, XB], [FA, FB], k=3)  # two objectives


def test_paper_sized_sets():
    rng = np.random.default_rng(0)
    X_runs = [rng.uniform(-1, 1, (56, 55)) for _ in range(10)]
    F_runs = [rng.random((56, 2)) for _ in range(10)]
    X, F = emo_ancestors(X_runs, F_runs)
    assert X.shape == (N_ANCESTORS, 55) and F.shape == (N_ANCESTORS, 2)
    assert np.unique(X, axis=0).shape[0] == N_ANCESTORS
    X, F = eso_ancestors(X_runs, [f[:, 1] for f in F_runs])
    assert X.shape == (N_ANCESTORS, 55) and F.shape == (N_ANCESTORS, 1)
    pooled = np.concatenate([f[:, 1] for f in F_runs])
    np.testing.assert_array_equal(F[:, 0], np.sort(pooled)[:N_ANCESTORS])
    with pytest.raises(ValueError):
        emo_ancestors(X_runs, F_runs[:-1])


def test_emo_nondominated_rule_is_the_union_fronts_non_dominated_set():
    # the paper's rule (k=None): rank 0 of the union of the fronts, {a0, a1, a3, b0}, by
    # crowding (a0, a3 inf; a1 3/2; b0 1); b1 (in B's front, dominated by a1) is left out
    X, F = emo_ancestors([XA, XB], [FA, FB], k=None)
    assert ids(X) == [0, 3, 1, 10]
    assert np.array_equal(F, [*FA[[0, 3, 1]].tolist(), FB[0].tolist()])
    sizes = union_fronts([XA, XB], [FA, FB])
    assert (sizes.union, sizes.nondominated) == (5, 4)
    # a fixed k pads with the dominated b1, then the rest: the variant the paper does not make
    assert ids(emo_ancestors([XA, XB], [FA, FB], k=5)[0]) == [0, 3, 1, 10, 11]


def test_emo_nondominated_rule_counts_each_genome_once():
    X, _F = emo_ancestors([XA, XA], [FA, FA], k=None)
    assert ids(X) == [0, 3, 1] and union_fronts([XA, XA], [FA, FA]).union == 3
    assert ids(emo_ancestors([XA, XA], [FA, FA], k=None, unique=False)[0]) == [0, 3, 0, 3, 1, 1]
