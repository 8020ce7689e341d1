"""sin and cos of the mesh phase from additions and multiplications only, so that every platform
and CPU gives the same bits.

The compiled kernel would otherwise call the C library's sin and cos, and those differ: glibc
and Windows' runtime (mingw-w64 evaluates them with the x87 instructions) disagree in the last
bit for about one argument in ten, and a rattling trajectory amplifies one such bit to a few
per cent of its range within a hundred mesh periods. IEEE 754 fixes the result of +, -, * and
of rint, and numba does not contract a * b + c into a fused multiply-add, so this source gives
one answer everywhere: in process, in the native FMU's .so and in its .dll.

Method (Sun's fdlibm, 1993): the argument is reduced to r = x - n pi/2 with |r| <~ pi/4, exactly
enough for any mesh phase a run reaches (pi/2 in four double chunks, 212 bits; the products
n * chunk exact by Dekker's splitting, summed in double-double), then fdlibm's minimax
polynomials of sin and cos on [-pi/4, pi/4] take r as a double-double. The error is under one
unit in the last place (checked against a 60-digit reference in the tests), like glibc's.
"""

from __future__ import annotations

import math

from .jit import register_jitable

#: pi/2 as the sum of four doubles (each the rounded rest of the ones before)
PIO2_1 = 1.5707963267948966
PIO2_2 = 6.123233995736766e-17
PIO2_3 = -1.4973849048591698e-33
PIO2_4 = 5.562271104316826e-50
#: 2/pi rounded: any n near x 2/pi reduces exactly; |r| may pass pi/4 by a rounding, which the
#: polynomials take with the same accuracy
INV_PIO2 = 0.6366197723675814
#: Dekker's splitting constant, 2^27 + 1
_SPLIT = 134217729.0
#: the largest argument reduced exactly: n must stay an exact integer with a 27-bit upper half
LARGEST = 2.0**52

# fdlibm's __kernel_sin and __kernel_cos coefficients
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


@register_jitable
def _two_product(a: float, b: float) -> tuple:
    """(p, e) with p = fl(a b) and p + e = a b exactly (Dekker; no fused multiply-add)."""
    p = a * b
    t = _SPLIT * a
    ah = t - (t - a)
    al = a - ah
    t = _SPLIT * b
    bh = t - (t - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@register_jitable
def _two_sum(a: float, b: float) -> tuple:
    """(s, e) with s = fl(a + b) and s + e = a + b exactly (Knuth)."""
    s = a + b
    v = s - a
    return s, (a - (s - v)) + (b - v)


@register_jitable
def _kernel_sin(x: float, y: float) -> float:
    """sin(x + y) for |x + y| <~ pi/4, |y| <= ulp(x) / 2."""
    z = x * x
    v = z * x
    r = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
    return x - ((z * (0.5 * y - v * r) - y) - v * _S1)


@register_jitable
def _kernel_cos(x: float, y: float) -> float:
    """cos(x + y) for |x + y| <~ pi/4, |y| <= ulp(x) / 2."""
    z = x * x
    w = z * z
    r = z * (_C1 + z * (_C2 + z * _C3)) + w * w * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * r - x * y))


@register_jitable
def sin_cos(x: float) -> tuple:
    """(sin x, cos x), the same bits on every machine; NaN for a non-finite x or one beyond
    LARGEST (a mesh phase that large means the run has left any meaningful range)."""
    if not abs(x) <= LARGEST:
        return math.nan, math.nan
    n = math.floor(x * INV_PIO2 + 0.5)
    p, pe = _two_product(n, PIO2_1)
    r = x - p  # exact: x and p agree within a factor of two (or n = 0)
    s, e = _two_sum(r, -pe)
    p, pe = _two_product(n, PIO2_2)
    s, e2 = _two_sum(s, -p)
    e += e2 - pe
    p, pe = _two_product(n, PIO2_3)
    s, e2 = _two_sum(s, -p)
    e += (e2 - pe) - n * PIO2_4
    hi = s + e
    lo = e - (hi - s)
    sine, cosine = _kernel_sin(hi, lo), _kernel_cos(hi, lo)
    quadrant = n - 4.0 * math.floor(0.25 * n)
    if quadrant == 0.0:
        return sine, cosine
    if quadrant == 1.0:
        return cosine, -sine
    if quadrant == 2.0:
        return -sine, -cosine
    return -cosine, sine
