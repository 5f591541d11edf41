"""fb_common.detmath: close to libm, C99's special values, and IEEE arithmetic only.

The last property is checked three ways: the compiled functions give the bits of the same
source run by CPython (whose float operations are single IEEE operations, never fused); no
fused multiply-add appears in their machine code; and the engine's hash does not move under
other CPU dispatch (tests/test/test_cpu_independence.py).
"""

from __future__ import annotations

import inspect
import math
import re
from fractions import Fraction
from types import ModuleType

import numpy as np
import pytest
from numba import njit

from fb_common import detmath

N = 200_000


def ulps(ours: np.ndarray, theirs: np.ndarray) -> np.ndarray:
    """|ours - theirs| in ulps of theirs; 0 where they are the same float (or both nan)."""
    same = (ours == theirs) | (np.isnan(ours) & np.isnan(theirs))
    spacing = np.abs(np.spacing(np.abs(theirs)))
    out = np.abs(ours - theirs) / spacing
    out[same] = 0.0
    return out


def _compare(ours, libm, x: np.ndarray) -> float:
    mine = np.array([ours(float(v)) for v in x])
    ref = np.array([libm(float(v)) for v in x])
    return float(ulps(mine, ref).max())


@pytest.fixture(scope="module")
def rng():
    return np.random.default_rng(2026)


@pytest.mark.parametrize(
    ("span", "bound"), [(math.pi / 4, 1.0), (10.0, 1.0), (1e3, 1.0), (1e5, 2.0)]
)
def test_sin_and_cos_within_their_bound_of_libm(rng, span, bound):
    x = rng.uniform(-span, span, N // 4)
    assert _compare(detmath.sin, math.sin, x) <= bound
    assert _compare(detmath.cos, math.cos, x) <= bound


def test_tanh_atan2_and_pow_within_their_bounds_of_libm(rng):
    x = np.concatenate([rng.uniform(-1.0, 1.0, N // 2), rng.uniform(-25.0, 25.0, N // 2)])
    assert _compare(detmath.tanh, math.tanh, x) <= 3.0
    y, x = rng.normal(size=(2, N))
    mine = np.array([detmath.atan2(float(a), float(b)) for a, b in zip(y, x, strict=True)])
    ref = np.array([math.atan2(float(a), float(b)) for a, b in zip(y, x, strict=True)])
    assert ulps(mine, ref).max() <= 2.0
    base = rng.uniform(0.0, 2.0, N)
    for exponent in (16.0, 1.0 / 16.0, -16.0, 21.0, 1.0 / 21.0, -21.0):
        ref = np.array([math.pow(float(b), exponent) if b > 0 else 0.0 for b in base])
        keep = np.isfinite(ref) & (ref > 0)
        assert ulps(detmath.power(base, exponent)[keep], ref[keep]).max() <= 1.0


def test_sincos_is_sin_and_cos(rng):
    x = np.concatenate([rng.uniform(-1e4, 1e4, 20_000), rng.uniform(-1.0, 1.0, 20_000)])
    pairs = np.array([detmath.sincos(float(v)) for v in x])
    assert np.array_equal(pairs[:, 0], detmath.sin_array(x))
    assert np.array_equal(pairs[:, 1], detmath.cos_array(x))


SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, -2.5, math.inf, -math.inf, math.nan, 5e-324, 1e300]


def _same_float(a: float, b: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


def _c99(a: float, b: float) -> bool:
    """a is C99's b: the same float where b is special (zero, infinite, nan, +-pi, +-pi/2 of
    an infinite or zero argument), else within 2 ulp."""
    if math.isnan(b) or math.isinf(b) or b == 0.0:
        return _same_float(a, b)
    return math.copysign(1.0, a) == math.copysign(1.0, b) and abs(a - b) <= 2 * math.ulp(b)


def test_special_values_follow_c99():
    for v in SPECIAL:
        assert _c99(detmath.tanh(v), math.tanh(v)), v
        for w in SPECIAL:
            special = any(math.isnan(t) or math.isinf(t) or t == 0.0 for t in (v, w))
            check = _same_float if special else _c99
            assert check(detmath.atan2(v, w), math.atan2(v, w)), (v, w)
    assert _same_float(detmath.sin(-0.0), -0.0)
    assert math.isnan(detmath.sin(math.inf)) and math.isnan(detmath.cos(-math.inf))
    assert math.isnan(detmath.sin(math.nan))
    for x in SPECIAL:
        for y in [0.0, 2.0, 3.0, -3.0, 0.5, -0.5, math.inf, -math.inf, math.nan]:
            assert _c99(detmath.pow_(x, y), _c99_pow(x, y)), (x, y)


def _c99_pow(x: float, y: float) -> float:
    """C99's pow(x, y): math.pow, with the values C gives where Python raises instead."""
    try:
        return math.pow(x, y)
    except OverflowError:
        return math.copysign(math.inf, x) if x < 0 and math.fmod(y, 2.0) != 0.0 else math.inf
    except ValueError:  # a pole (zero to a negative power) or a domain error (x < 0, y not whole)
        if x != 0.0:
            return math.nan
        odd = y == math.floor(y) and math.fmod(y, 2.0) != 0.0
        return math.copysign(math.inf, x) if odd else math.inf


def test_large_arguments_stay_finite_and_deterministic():
    """Beyond 2^19 pi/2 the argument is reduced modulo the double nearest 2 pi: still a number
    in [-1, 1], the same one every time (and sin^2 + cos^2 = 1 within rounding)."""
    for x in (1e6, -3.3e9, 1e300):
        s, c = detmath.sincos(x)
        assert abs(s) <= 1.0 and abs(c) <= 1.0
        assert abs(s * s + c * c - 1.0) < 1e-15
        assert (s, c) == detmath.sincos(x)


def test_constants_are_what_the_reduction_needs():
    # pi/2 in three parts, the first two short enough that n * part is exact for |n| < 2^20
    for part in (detmath.PIO2_1, detmath.PIO2_2):
        mantissa = Fraction(part) / Fraction(2) ** (math.frexp(part)[1] - 53)
        assert mantissa.denominator == 1 and int(mantissa) % 2**20 == 0
    assert detmath.PIO2_1 + detmath.PIO2_2 == math.pi / 2
    assert detmath.PI_HI == math.pi and detmath.PIO2_HI == math.pi / 2
    assert detmath.LN2_HI + detmath.LN2_LO == math.log(2.0)
    mantissa = Fraction(detmath.LN2_HI) / Fraction(2) ** (math.frexp(detmath.LN2_HI)[1] - 53)
    assert int(mantissa) % 2**11 == 0
    assert detmath.ATAN_HI[8] == math.pi / 4
    for j in range(1, 8):  # a head within an ulp of libm's atan, a tail below half its ulp
        head, tail = detmath.ATAN_HI[j], detmath.ATAN_LO[j]
        assert abs(head - math.atan(j / 8)) <= math.ulp(head)
        assert abs(tail) <= math.ulp(head) / 2
    assert np.array_equal(detmath.POW2, np.ldexp(1.0, np.arange(-80, 81)))


def _python_twin() -> ModuleType:
    """detmath's source run by CPython, with numba's decorator replaced by the identity."""
    source = inspect.getsource(detmath)
    twin = ModuleType("detmath_python")
    twin.__dict__["__name__"] = "detmath_python"
    code = compile(
        source.replace("from numba import njit", "njit = lambda **_: (lambda f: f)"),
        "detmath_python",
        "exec",
    )
    exec(code, twin.__dict__)
    return twin


def test_compiled_functions_give_the_bits_of_plain_ieee_arithmetic(rng):
    twin = _python_twin()
    x = np.concatenate(
        [rng.uniform(-4.0, 4.0, 4000), rng.uniform(-300.0, 300.0, 4000), rng.normal(size=2000)]
    )
    for name in ("sin", "cos", "tanh"):
        compiled = getattr(detmath, name)
        python = getattr(twin, name)
        assert all(_same_float(compiled(float(v)), python(float(v))) for v in x), name
    assert all(detmath.sincos(float(v)) == twin.sincos(float(v)) for v in x)
    y = rng.normal(size=x.size)
    assert all(
        _same_float(detmath.atan2(float(a), float(b)), twin.atan2(float(a), float(b)))
        for a, b in zip(y, x, strict=True)
    )
    base = rng.uniform(0.0, 2.0, 4000)
    for e in (21.0, 1.0 / 21.0, -16.0):
        assert all(_same_float(detmath.pow_(float(b), e), twin.pow_(float(b), e)) for b in base)


FUSED = re.compile(r"\b(v?f(n)?m(add|sub)\w*|fmla|fmls|fmadd|fmsub|fnmadd|fnmsub)\b", re.I)


def test_no_fused_multiply_add_in_the_machine_code():
    """numba compiles without fastmath, so LLVM may not contract a*b+c into one rounding."""

    @njit(cache=False)
    def everything(x: float, y: float) -> float:  # pragma: no cover - compiled
        s, c = detmath.sincos(x)
        return (
            s
            + c
            + detmath.sin(y)
            + detmath.cos(y)
            + detmath.tanh(x)
            + detmath.atan2(y, x)
            + detmath.pow_(abs(x), y)
        )

    assert everything(0.3, 0.7) == everything.py_func(0.3, 0.7)
    asm = "\n".join(everything.inspect_asm().values())
    assert "mulsd" in asm or "fmul" in asm  # it is the function's code
    assert not FUSED.findall(asm)
