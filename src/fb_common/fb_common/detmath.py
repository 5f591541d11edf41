"""Elementary functions whose results depend on IEEE-754 basic arithmetic only.

Why: libm's sin, cos, tanh, atan2 and pow are correct to within an ulp or so, but not correctly
rounded, and glibc picks among several builds of them by CPU (its FMA/AVX2 variants), as numpy
does for its vectorised ufuncs (AVX-512/SVML paths). The same seed then gives other numbers on
another CPU. Every transcendental on the path from a seed to a result (the engine's rules and
tables, the controller's network, the variation operators) comes from here instead.

    sin(x), cos(x), sincos(x) -> (sin, cos), tanh(x), atan2(y, x), pow_(x, y)   scalars
    sin_array, cos_array, tanh_array (a) -> same shape; power(a, y) -> same shape  arrays

How: each function is a range reduction and a polynomial written out in + - * / (and sqrt,
floor, frexp, ldexp, fmod, copysign, which IEEE-754 defines exactly), compiled by numba without
fastmath, so LLVM may not contract a*b+c into an FMA (fb_common's tests check the machine code)
and the Python function (`.py_func`) gives the same bits as the compiled one. The constants
(pi/2, ln 2 and the arctangents of the table's points, split into a head and a tail) are derived
at import time from exact rational arithmetic (`fractions`, `decimal`), the polynomials' terms
are Taylor coefficients (1/n!, 1/(2k+1), 2/(2k+1)) carried far enough that the truncation is
below 1e-19 of the result on each reduced interval.

Accuracy, against the C library's functions (math.*) on this machine: measured by
`benchmarks/detmath_accuracy.py` (10^6 random arguments per function and range, plus edge
cases); its last run is in docs/results/benchmarks/detmath-accuracy.txt. The suite's
test_detmath asserts the bounds below on 2*10^5 arguments each:
    sin, cos, sincos  |x| <= 1e5: at most 1 ulp (libm is within 1 ulp of the truth as well),
    tanh              at most 2 ulp,
    atan2             at most 2 ulp,
    pow_              at most 4 ulp for |y log x| <= 700 (the operators' use: 1/(eta+1) and
                      eta+1 on [0, 2]).
Domains: sin and cos reduce |x| <= 2^19 pi/2 by a three-part pi/2 (Cody-Waite); beyond, x is
first taken modulo the double nearest 2 pi (exact fmod): still deterministic, no longer close to
the true sine (the engine's headings stay below a few hundred radians). Special values follow C99
(nan in nan out, tanh(+-inf) = +-1, atan2's signed zeros and infinities, pow's zero, one and
infinity cases as C99).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from decimal import Decimal, localcontext
from fractions import Fraction

import numpy as np
import numpy.typing as npt
from numba import njit

# ---- constants, from exact arithmetic ----------------------------------------------------------


def _decimal_pi() -> Decimal:
    """pi to 60 digits (Machin: 16 atan(1/5) - 4 atan(1/239), in exact decimals)."""
    with localcontext() as ctx:
        ctx.prec = 70

        def atan_inv(n: int) -> Decimal:
            x = Decimal(1) / n
            total, term, k, x2 = Decimal(0), x, 0, x * x
            while term != 0:
                total += term / (2 * k + 1) if k % 2 == 0 else -term / (2 * k + 1)
                term *= x2
                k += 1
            return total

        return 16 * atan_inv(5) - 4 * atan_inv(239)


def _decimal_atan(x: Decimal) -> Decimal:
    """atan(x) for 0 <= x <= 1 to 60 digits (halved: atan x = 2 atan(x / (1 + sqrt(1 + x^2))))."""
    with localcontext() as ctx:
        ctx.prec = 70
        halvings = 0
        while x > Decimal("0.2"):
            x = x / (1 + (1 + x * x).sqrt())
            halvings += 1
        total, term, k, x2 = Decimal(0), x, 0, x * x
        while abs(term) > Decimal(10) ** -68:
            total += term / (2 * k + 1) if k % 2 == 0 else -term / (2 * k + 1)
            term *= x2
            k += 1
        return Decimal(total * (2**halvings))


def _head(value: Fraction | Decimal, bits: int) -> float:
    """value rounded to a float of at most `bits` significant bits (so that n * head is exact
    for |n| < 2^(53 - bits))."""
    exact = Fraction(value)
    exponent = math.frexp(float(exact))[1]
    scale = Fraction(2) ** (bits - exponent)
    return float(Fraction(round(exact * scale)) / scale)


def _split(value: Fraction | Decimal, bits: int, parts: int) -> tuple[float, ...]:
    """value as `parts` floats, each but the last of `bits` bits (their sum: value within
    about 2^-(bits * parts) of it)."""
    rest = Fraction(value)
    out = []
    for _ in range(parts - 1):
        head = _head(rest, bits)
        out.append(head)
        rest -= Fraction(head)
    out.append(float(rest))
    return tuple(out)


_PI = _decimal_pi()
with localcontext() as _ctx:
    _ctx.prec = 70
    _LN2 = Decimal(2).ln()
PIO2_1, PIO2_2, PIO2_3 = _split(Fraction(_PI) / 2, 33, 3)  # pi/2 for the reduction of sin and cos
PI_HI, PI_LO = _split(_PI, 53, 2)
PIO2_HI, PIO2_LO = _split(Fraction(_PI) / 2, 53, 2)
TWO_PI = float(Fraction(_PI) * 2)
TWO_OVER_PI = float(Fraction(2) / Fraction(_PI))
LN2_HI, LN2_LO = _split(_LN2, 42, 2)  # k * LN2_HI exact for |k| < 2^11
INV_LN2 = float(1 / Fraction(_LN2))
ROUND = (
    6755399441055744.0  # 1.5 * 2^52: (t + ROUND) - ROUND is t rounded to an integer (|t| < 2^51)
)
SPLIT = 134217729.0  # 2^27 + 1, Veltkamp's splitter
REDUCE_LIMIT = 823549.0  # 2^19 pi/2: the three-part reduction is accurate below it

ATAN_STEPS = 8  # arctangent table: atan(j / 8), j = 0..8, as head + tail
_ATAN = [_split(_decimal_atan(Decimal(j) / ATAN_STEPS), 53, 2) for j in range(ATAN_STEPS + 1)]
ATAN_HI = np.array([a[0] for a in _ATAN])
ATAN_LO = np.array([a[1] for a in _ATAN])

# Taylor coefficients, correctly rounded from exact rationals
S3, S5, S7, S9, S11, S13, S15, S17 = (
    float(Fraction((-1) ** k, math.factorial(2 * k + 1))) for k in range(1, 9)
)
C4, C6, C8, C10, C12, C14, C16, C18 = (
    float(Fraction((-1) ** k, math.factorial(2 * k))) for k in range(2, 10)
)
E2, E3, E4, E5, E6, E7, E8, E9, E10, E11, E12, E13, E14 = (
    float(Fraction(1, math.factorial(n))) for n in range(2, 15)
)
A3, A5, A7, A9, A11, A13, A15 = (float(Fraction((-1) ** k, 2 * k + 1)) for k in range(1, 8))
L3, L5, L7, L9, L11, L13, L15, L17, L19, L21, L23, L25 = (
    float(Fraction(2, 2 * k + 1)) for k in range(1, 13)
)

POW2_MIN = -80
POW2 = np.array([float(Fraction(2) ** k) for k in range(POW2_MIN, -POW2_MIN + 1)])
"""POW2[k - POW2_MIN] = 2^k for |k| <= 80 (exact)."""

# ---- sin and cos -------------------------------------------------------------------------------


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _sin_kernel(r: float) -> float:  # pragma: no cover - compiled
    """sin(r) for |r| <= pi/4 + tiny (sin(-0) = -0)."""
    if r == 0.0:
        return r
    z = r * r
    z2 = z * z
    z4 = z2 * z2
    # Estrin's scheme: independent pairs, a shorter chain than Horner's for the CPU to wait on
    p = (S3 + z * S5) + z2 * (S7 + z * S9) + z4 * ((S11 + z * S13) + z2 * (S15 + z * S17))
    return r + r * (z * p)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _cos_kernel(r: float) -> float:  # pragma: no cover - compiled
    """cos(r) for |r| <= pi/4 + tiny: 1 - r^2/2 kept exact in two parts, then the rest."""
    z = r * r
    z2 = z * z
    z4 = z2 * z2
    p = (C4 + z * C6) + z2 * (C8 + z * C10) + z4 * ((C12 + z * C14) + z2 * (C16 + z * C18))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * z) * p)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _reduce(x: float) -> tuple[int, float]:  # pragma: no cover - compiled
    """(n mod 4, r) with x = n pi/2 + r, |r| <= pi/4 (a hair more from rounding)."""
    if not abs(x) <= REDUCE_LIMIT:  # huge (or nan): an exact remainder first
        x = np.fmod(x, TWO_PI)
    fn = (x * TWO_OVER_PI + ROUND) - ROUND
    r = (x - fn * PIO2_1) - fn * PIO2_2  # fn * PIO2_1 and fn * PIO2_2 are exact
    r = r - fn * PIO2_3
    n = int(fn) if fn == fn else 0
    return n & 3, r


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def sincos(x: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """(sin x, cos x) from one reduction."""
    q, r = _reduce(x)
    s = _sin_kernel(r)
    c = _cos_kernel(r)
    if q == 0:
        return s, c
    if q == 1:
        return c, -s
    if q == 2:
        return -s, -c
    return -c, s


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def sin(x: float) -> float:  # pragma: no cover - compiled
    """sin x."""
    if abs(x) <= 0.78539816339744828:  # pi/4 rounded down: no reduction (and sin(-0) = -0)
        return _sin_kernel(x)
    q, r = _reduce(x)
    if q == 0:
        return _sin_kernel(r)
    if q == 1:
        return _cos_kernel(r)
    if q == 2:
        return -_sin_kernel(r)
    return -_cos_kernel(r)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def cos(x: float) -> float:  # pragma: no cover - compiled
    """cos x."""
    if abs(x) <= 0.78539816339744828:
        return _cos_kernel(x)
    q, r = _reduce(x)
    if q == 0:
        return _cos_kernel(r)
    if q == 1:
        return -_sin_kernel(r)
    if q == 2:
        return -_cos_kernel(r)
    return _sin_kernel(r)


# ---- exp, expm1, tanh --------------------------------------------------------------------------


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _expm1_kernel(r: float) -> float:  # pragma: no cover - compiled
    """e^r - 1 for |r| <= ln2/2 + tiny: r + r^2 (1/2! + r/3! + ... + r^12/14!) (Estrin)."""
    r2 = r * r
    r4 = r2 * r2
    r8 = r4 * r4
    p = (
        ((E2 + r * E3) + r2 * (E4 + r * E5))
        + r4 * ((E6 + r * E7) + r2 * (E8 + r * E9))
        + r8 * (((E10 + r * E11) + r2 * (E12 + r * E13)) + r4 * E14)
    )
    return r + r2 * p


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _reduce_ln2(y: float) -> tuple[int, float]:  # pragma: no cover - compiled
    """(k, r) with y = k ln2 + r, |r| <= ln2/2 (a hair more), for |y| < 2^40."""
    fk = (y * INV_LN2 + ROUND) - ROUND
    r = (y - fk * LN2_HI) - fk * LN2_LO  # fk * LN2_HI exact, and so is the first subtraction
    return int(fk), r


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _expm1(y: float) -> float:  # pragma: no cover - compiled
    """e^y - 1 for -60 <= y <= 60."""
    k, r = _reduce_ln2(y)
    em = _expm1_kernel(r)
    if k == 0:
        return em
    u = POW2[k - POW2_MIN]  # 2^k exactly
    return float(u * em + (u - 1.0))  # u * em exact, and u - 1 for |k| <= 53: one rounding


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def tanh(x: float) -> float:  # pragma: no cover - compiled
    """tanh x (+-0 kept, +-1 beyond |x| = 22, where tanh rounds to +-1)."""
    a = abs(x)
    if a < 3.7252902984619141e-09:  # 2^-28: tanh x = x - x^3/3 rounds to x
        return x
    if a >= 22.0:
        return math.copysign(1.0, x)
    if a >= 1.0:
        t = _expm1(2.0 * a)
        v = 1.0 - 2.0 / (t + 2.0)
    else:
        t = _expm1(-2.0 * a)
        v = -t / (t + 2.0)
    return math.copysign(v, x)


# ---- atan2 -------------------------------------------------------------------------------------


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _atan_01(t: float) -> float:  # pragma: no cover - compiled
    """atan t for 0 <= t <= 1: atan(j/8) + atan(u), u = (t - j/8) / (1 + t j/8), |u| <= 1/16."""
    j = int(t * ATAN_STEPS + 0.5)
    c = j / ATAN_STEPS
    u = (t - c) / (1.0 + t * c)  # t - c is exact (Sterbenz)
    z = u * u
    p = A13 + z * A15
    p = A11 + z * p
    p = A9 + z * p
    p = A7 + z * p
    p = A5 + z * p
    p = A3 + z * p
    return float(ATAN_HI[j] + (ATAN_LO[j] + (u + u * (z * p))))


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def atan2(y: float, x: float) -> float:  # pragma: no cover - compiled
    """The angle of (x, y) in [-pi, pi], C99's atan2 (signed zeros and infinities included)."""
    if x != x or y != y:
        return x + y
    ax = abs(x)
    ay = abs(y)
    if ay == 0.0:
        if math.copysign(1.0, x) > 0.0:
            return y
        return math.copysign(PI_HI, y)
    if ax == 0.0:
        return math.copysign(PIO2_HI, y)
    if ax == np.inf or ay == np.inf:
        if ax == np.inf and ay == np.inf:
            a = 0.78539816339744831 if x > 0.0 else 2.3561944901923448  # pi/4, 3pi/4 rounded
        elif ax == np.inf:
            a = 0.0 if x > 0.0 else PI_HI
        else:
            a = PIO2_HI
        return math.copysign(a, y)
    if ay <= ax:
        a = _atan_01(ay / ax)
    else:
        a = PIO2_HI - (_atan_01(ax / ay) - PIO2_LO)
    if x < 0.0:
        a = PI_HI - (a - PI_LO)
    return math.copysign(a, y)


# ---- pow ---------------------------------------------------------------------------------------


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _two_sum(a: float, b: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """(s, e): s = fl(a + b), s + e = a + b exactly (Knuth)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _two_prod(a: float, b: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """(p, e): p = fl(a b), p + e = a b exactly (Dekker, Veltkamp's split; |a|, |b| < 2^995)."""
    p = a * b
    ca = SPLIT * a
    ah = ca - (ca - a)
    al = a - ah
    cb = SPLIT * b
    bh = cb - (cb - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _log_dd(x: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """ln x as a head and a tail (relative error about 1e-18), for finite x > 0."""
    m, e = math.frexp(x)  # x = m 2^e, 0.5 <= m < 1
    if m < 0.70710678118654757:
        m = 2.0 * m
        e -= 1
    f = m - 1.0  # exact; ln m = 2 atanh(s), s = f / (2 + f), |s| <= 0.1716
    d = 2.0 + f
    d_lo = f - (d - 2.0)
    s = f / d
    p, p_e = _two_prod(s, d)
    s_lo = (((f - p) - p_e) - s * d_lo) / d
    z = s * s
    q = L23 + z * L25
    q = L21 + z * q
    q = L19 + z * q
    q = L17 + z * q
    q = L15 + z * q
    q = L13 + z * q
    q = L11 + z * q
    q = L9 + z * q
    q = L7 + z * q
    q = L5 + z * q
    q = L3 + z * q
    h, lo = _two_sum(2.0 * s, s * (z * q))
    lo += 2.0 * s_lo
    fe = float(e)
    hh, ll = _two_sum(fe * LN2_HI, h)
    ll += lo + fe * LN2_LO
    return _two_sum(hh, ll)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _exp_dd(zh: float, zl: float) -> float:  # pragma: no cover - compiled
    """e^(zh + zl), |zl| <= ulp(zh)."""
    if zh > 709.8:
        return np.inf
    if zh < -745.2:
        return 0.0
    k, r = _reduce_ln2(zh)
    r = r + zl
    return math.ldexp(1.0 + _expm1_kernel(r), k)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def pow_(x: float, y: float) -> float:  # pragma: no cover - compiled
    """x^y, with C99's values for zeros, ones, infinities and negative x (nan for x < 0 and y
    not whole; np.power agrees but for its pow(-0, 0.5) = -0)."""
    if y == 0.0 or x == 1.0:
        return 1.0
    if x != x or y != y:
        return x + y
    half = 0.5 * y  # exact; y is an odd integer iff y is whole and y / 2 is not
    odd = abs(y) < 9007199254740992.0 and np.floor(y) == y and np.floor(half) != half
    negative = math.copysign(1.0, x) < 0.0
    if y == np.inf or y == -np.inf:
        if abs(x) == 1.0:
            return 1.0
        return np.inf if (abs(x) > 1.0) == (y > 0.0) else 0.0
    if x == 0.0:
        if y > 0.0:
            return x if odd else 0.0
        return math.copysign(np.inf, x) if odd else np.inf
    big = np.inf if y > 0.0 else 0.0
    if x == np.inf or x == -np.inf:
        return -big if negative and odd else big
    sign = 1.0
    if negative:
        if np.floor(y) != y:
            return np.nan
        sign = -1.0 if odd else 1.0
        x = -x
    h, lo = _log_dd(x)
    zh, ze = _two_prod(y, h)
    zl = ze + y * lo
    zh, zl = _two_sum(zh, zl)
    return sign * _exp_dd(zh, zl)


# ---- arrays ------------------------------------------------------------------------------------


@njit(cache=True, nogil=True, error_model="numpy")
def _sin_flat(a: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - compiled
    for i in range(a.shape[0]):
        out[i] = sin(a[i])


@njit(cache=True, nogil=True, error_model="numpy")
def _cos_flat(a: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - compiled
    for i in range(a.shape[0]):
        out[i] = cos(a[i])


@njit(cache=True, nogil=True, error_model="numpy")
def _tanh_flat(a: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - compiled
    for i in range(a.shape[0]):
        out[i] = tanh(a[i])


@njit(cache=True, nogil=True, error_model="numpy")
def _power_flat(a: np.ndarray, y: float, out: np.ndarray) -> None:  # pragma: no cover - compiled
    for i in range(a.shape[0]):
        out[i] = pow_(a[i], y)


def _elementwise(
    kernel: Callable[..., None], values: object, *extra: float
) -> npt.NDArray[np.float64]:
    array = np.asarray(values, dtype=np.float64)
    flat = np.ascontiguousarray(array).ravel()
    out = np.empty_like(flat)
    kernel(flat, *extra, out)
    return out.reshape(array.shape)


def sin_array(values: object) -> npt.NDArray[np.float64]:
    """sin of every element (any shape, as float64); the same shape."""
    return _elementwise(_sin_flat, values)


def cos_array(values: object) -> npt.NDArray[np.float64]:
    """cos of every element (any shape, as float64); the same shape."""
    return _elementwise(_cos_flat, values)


def tanh_array(values: object) -> npt.NDArray[np.float64]:
    """tanh of every element (any shape, as float64); the same shape."""
    return _elementwise(_tanh_flat, values)


def power(values: object, exponent: float) -> npt.NDArray[np.float64]:
    """values ** exponent for every element (any shape, as float64; a float exponent); the same
    shape, pow_'s special values."""
    return _elementwise(_power_flat, values, float(exponent))


__all__ = [
    "atan2",
    "cos",
    "cos_array",
    "pow_",
    "power",
    "sin",
    "sin_array",
    "sincos",
    "tanh",
    "tanh_array",
]
