"""NSGA-II variation operators: bounded SBX crossover and polynomial mutation, vectorised.

Both follow Deb's reference C code of NSGA-II (revision 1.1.6), which pymoo's ``SBX`` and ``PM``
also follow: the bounded SBX of Deb & Agrawal (1995) / Deb & Beyer, with the spread factor
computed separately against the lower and the upper bound, and Deb's bounded polynomial mutation
(the "highly disruptive" version with ``delta1``/``delta2``). Every function takes the whole
population as arrays and returns new arrays; the children are always inside ``[xl, xu]``.

Each operator has two layers: ``*_from_draws`` applies the formula to random numbers given as
arguments (so tests can check the formula on hand-built draws), and the plain function draws
those numbers from an explicit ``numpy.random.Generator`` in a documented order, a fixed amount
per call whatever the masks turn out to be (so a run's random stream depends only on its shapes).
The powers are fb_common.detmath's (IEEE arithmetic only), not numpy's CPU-dispatched ``power``:
a seed gives the same children on every CPU.

Defaults (ours to choose, docs/DESIGN.md): ``ETA_C = 15`` and ``ETA_M = 20``, the distribution
indices of Deb's NSGA-II examples and of pymoo's NSGA2; per pair crossover rate 1 and per gene
mutation rate ``1 / n_var`` as in the paper's Table 1; per variable crossover probability 0.5 and
child exchange probability 0.5 as in Deb's code and pymoo.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fb_common import detmath

__all__ = [
    "ETA_C",
    "ETA_M",
    "P_SWAP",
    "P_VAR",
    "polynomial_mutation",
    "polynomial_mutation_from_draws",
    "sbx",
    "sbx_from_draws",
]

ETA_C = 15.0
"""Default SBX distribution index (Deb's NSGA-II examples, pymoo's NSGA2 default)."""
ETA_M = 20.0
"""Default polynomial-mutation distribution index (Deb's NSGA-II examples, pymoo's default)."""
P_VAR = 0.5
"""Default probability that a variable of a crossing pair takes part in SBX (Deb's code)."""
P_SWAP = 0.5
"""Default probability that the two children exchange a crossed variable (Deb's code)."""

_EPS = 1.0e-14  # parents closer than this in a variable are copied, as in Deb's code


def _bounds(
    xl: ArrayLike, xu: ArrayLike, n_var: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    lo = np.broadcast_to(np.asarray(xl, dtype=np.float64), (n_var,))
    hi = np.broadcast_to(np.asarray(xu, dtype=np.float64), (n_var,))
    if np.any(lo > hi):
        raise ValueError("every lower bound must be <= its upper bound")
    return lo, hi


def _population(X: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = np.asarray(X, dtype=np.float64)
    if arr.ndim != 2:
        raise ValueError(f"{name} must have shape (n, n_var), got {arr.shape}")
    return arr


def _check_inside(
    X: NDArray[np.float64], lo: NDArray[np.float64], hi: NDArray[np.float64], name: str
) -> None:
    if not np.all(np.isfinite(X)):
        raise ValueError(f"{name} must be finite")
    if np.any(X < lo) or np.any(X > hi):
        raise ValueError(f"{name} must lie within the bounds [xl, xu]")


def _sbx_betaq(
    beta: NDArray[np.float64], u: NDArray[np.float64], eta: float
) -> NDArray[np.float64]:
    """Deb's bounded spread factor for one side, from beta = 1 + 2 * (room to bound) / delta."""
    alpha = 2.0 - detmath.power(beta, -(eta + 1.0))
    inner = u <= 1.0 / alpha
    # Both branches are evaluated; np.where picks per element, the other value is discarded.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        low = detmath.power(u * alpha, 1.0 / (eta + 1.0))
        high = detmath.power(1.0 / (2.0 - u * alpha), 1.0 / (eta + 1.0))
    betaq: NDArray[np.float64] = np.where(inner, low, high)
    return betaq


def sbx_from_draws(
    parents_a: ArrayLike,
    parents_b: ArrayLike,
    xl: ArrayLike,
    xu: ArrayLike,
    eta: float,
    cross: ArrayLike,
    u: ArrayLike,
    swap: ArrayLike,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Bounded SBX on given draws. All arrays (n_pairs, n_var); xl, xu: (n_var,).

    For each variable with ``cross`` True (and parents further apart than 1e-14, and xl < xu),
    with y1 = min(a, b), y2 = max(a, b), delta = y2 - y1 and the uniform ``u``:
        beta  = 1 + 2 (y1 - xl) / delta      (lower side; upper side: 1 + 2 (xu - y2) / delta)
        alpha = 2 - beta^-(eta + 1)
        betaq = (u alpha)^(1 / (eta + 1))            if u <= 1 / alpha
              = (1 / (2 - u alpha))^(1 / (eta + 1))  otherwise
        c_low = (y1 + y2 - betaq_lower delta) / 2,   c_high = (y1 + y2 + betaq_upper delta) / 2
    Child a gets the child on parent a's side (c_low if a <= b), child b the other; where ``swap``
    is True the two children exchange that variable. Children are clipped to [xl, xu] against
    rounding. Variables not crossed are copied from the parents.
    -> (children_a (n_pairs, n_var), children_b (n_pairs, n_var))
    """
    pa = _population(parents_a, "parents_a")
    pb = _population(parents_b, "parents_b")
    if pa.shape != pb.shape:
        raise ValueError(f"parents_a {pa.shape} and parents_b {pb.shape} differ in shape")
    lo, hi = _bounds(xl, xu, pa.shape[1])
    _check_inside(pa, lo, hi, "parents_a")
    _check_inside(pb, lo, hi, "parents_b")
    cross_mask = np.broadcast_to(np.asarray(cross, dtype=bool), pa.shape)
    u_arr = np.broadcast_to(np.asarray(u, dtype=np.float64), pa.shape)
    swap_mask = np.broadcast_to(np.asarray(swap, dtype=bool), pa.shape)
    lo_full, hi_full = np.broadcast_to(lo, pa.shape), np.broadcast_to(hi, pa.shape)

    # Computed only where a variable crosses (the rest is copied): the same operations on
    # those elements as over the whole array, a fraction of the work (batch.py's stacks).
    y1_full, y2_full = np.minimum(pa, pb), np.maximum(pa, pb)
    at = np.flatnonzero(cross_mask & ((y2_full - y1_full) > _EPS) & (lo_full < hi_full))
    y1, y2 = y1_full.ravel().take(at), y2_full.ravel().take(at)
    low, high = lo_full.ravel().take(at), hi_full.ravel().take(at)
    delta = y2 - y1
    beta_low = 1.0 + 2.0 * (y1 - low) / delta
    beta_high = 1.0 + 2.0 * (high - y2) / delta
    spread = u_arr.ravel().take(at)
    c_low = 0.5 * ((y1 + y2) - _sbx_betaq(beta_low, spread, eta) * delta)
    c_high = 0.5 * ((y1 + y2) + _sbx_betaq(beta_high, spread, eta) * delta)

    a_is_low = pa.ravel().take(at) <= pb.ravel().take(at)
    child_a = np.where(a_is_low, c_low, c_high)
    child_b = np.where(a_is_low, c_high, c_low)
    exchange = swap_mask.ravel().take(at)
    child_a, child_b = np.where(exchange, child_b, child_a), np.where(exchange, child_a, child_b)
    out_a, out_b = np.array(pa), np.array(pb)
    out_a.ravel()[at] = child_a
    out_b.ravel()[at] = child_b
    return np.clip(out_a, lo, hi), np.clip(out_b, lo, hi)


def sbx(
    parents_a: ArrayLike,
    parents_b: ArrayLike,
    xl: ArrayLike,
    xu: ArrayLike,
    eta: float,
    rng: np.random.Generator,
    p_crossover: float = 1.0,
    p_var: float = P_VAR,
    p_swap: float = P_SWAP,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Bounded SBX of pairs (parents_a[i], parents_b[i]). Parents (n_pairs, n_var) -> 2 children.

    A pair crosses with probability ``p_crossover`` (1 in the paper), each of its variables with
    probability ``p_var``; see :func:`sbx_from_draws` for the formula. Draws from ``rng``, in this
    order: pair uniforms (n_pairs,), variable uniforms (n_pairs, n_var), the SBX uniforms
    ``u`` (n_pairs, n_var), exchange uniforms (n_pairs, n_var).
    -> (children_a (n_pairs, n_var), children_b (n_pairs, n_var)), inside [xl, xu].
    """
    pa = _population(parents_a, "parents_a")
    n_pairs, n_var = int(pa.shape[0]), int(pa.shape[1])  # ints, not numpy's Any: a shape
    pair = rng.random(n_pairs) < p_crossover
    var = rng.random((n_pairs, n_var)) < p_var
    u = rng.random((n_pairs, n_var))
    swap = rng.random((n_pairs, n_var)) < p_swap
    return sbx_from_draws(pa, parents_b, xl, xu, eta, pair[:, None] & var, u, swap)


def polynomial_mutation_from_draws(
    X: ArrayLike,
    xl: ArrayLike,
    xu: ArrayLike,
    eta: float,
    mutate: ArrayLike,
    u: ArrayLike,
) -> NDArray[np.float64]:
    """Deb's bounded polynomial mutation on given draws. X, mutate, u: (n, n_var) -> (n, n_var).

    For each gene x with ``mutate`` True (and xl < xu), with d1 = (x - xl) / (xu - xl),
    d2 = (xu - x) / (xu - xl) and the uniform ``u``:
        deltaq = (2u + (1 - 2u) (1 - d1)^(eta + 1))^(1 / (eta + 1)) - 1                if u <= 0.5
               = 1 - (2(1 - u) + 2(u - 0.5) (1 - d2)^(eta + 1))^(1 / (eta + 1))        otherwise
        x' = x + deltaq (xu - xl), clipped to [xl, xu] against rounding.
    """
    arr = _population(X, "X")
    lo, hi = _bounds(xl, xu, arr.shape[1])
    _check_inside(arr, lo, hi, "X")
    mask = np.broadcast_to(np.asarray(mutate, dtype=bool), arr.shape) & (lo < hi)
    u_arr = np.broadcast_to(np.asarray(u, dtype=np.float64), arr.shape)
    lo_full, hi_full = np.broadcast_to(lo, arr.shape), np.broadcast_to(hi, arr.shape)

    # Computed only for the genes that mutate (about 1 in 55): the same operations on them.
    at = np.flatnonzero(mask)
    x, uu = arr.ravel().take(at), u_arr.ravel().take(at)
    low, high = lo_full.ravel().take(at), hi_full.ravel().take(at)
    span = high - low
    d1 = (x - low) / span
    d2 = (high - x) / span
    power = 1.0 / (eta + 1.0)
    low_val = 2.0 * uu + (1.0 - 2.0 * uu) * detmath.power(1.0 - d1, eta + 1.0)
    high_val = 2.0 * (1.0 - uu) + 2.0 * (uu - 0.5) * detmath.power(1.0 - d2, eta + 1.0)
    with np.errstate(invalid="ignore"):
        deltaq = np.where(
            uu <= 0.5, detmath.power(low_val, power) - 1.0, 1.0 - detmath.power(high_val, power)
        )
    out = np.array(arr)
    out.ravel()[at] = np.clip(x + deltaq * span, low, high)
    return out


def polynomial_mutation(
    X: ArrayLike,
    xl: ArrayLike,
    xu: ArrayLike,
    eta: float,
    rng: np.random.Generator,
    p_gene: float | None = None,
) -> NDArray[np.float64]:
    """Bounded polynomial mutation of a population. X: (n, n_var) -> (n, n_var) inside [xl, xu].

    Each gene mutates with probability ``p_gene`` (None: 1 / n_var, the paper's 1/55); see
    :func:`polynomial_mutation_from_draws` for the formula. Draws from ``rng``, in this order:
    gene uniforms (n, n_var), then the mutation uniforms ``u`` (n, n_var).
    """
    arr = _population(X, "X")
    n, n_var = arr.shape
    rate = 1.0 / n_var if p_gene is None else p_gene
    mutate = rng.random((n, n_var)) < rate
    u = rng.random((n, n_var))
    return polynomial_mutation_from_draws(arr, xl, xu, eta, mutate, u)
