"""The kernel's sin and cos (gearset.trig): within one unit in the last place of a 60-digit
reference over every range a mesh phase reaches, identical compiled and interpreted, and built
from constants that are what they claim."""

from __future__ import annotations

import math
import random
from decimal import Decimal, localcontext
from fractions import Fraction

import numpy as np
import pytest

from gearset import trig

#: pi to 100 digits (an independent copy, not the module's chunks)
PI = Decimal(
    "3.141592653589793238462643383279502884197169399375105820974944592307816406286208998628034825342117068"
)


def reference(x: float) -> tuple[float, float]:
    """(sin x, cos x) correctly rounded, from 60-digit arithmetic: x reduced by a 100-digit pi,
    then the Taylor series."""
    with localcontext() as ctx:
        ctx.prec = 90
        r = Decimal(x) % (2 * PI)
        term, total_s, total_c = r, Decimal(0), Decimal(0)
        k = 1
        while abs(term) > Decimal(10) ** -70 * abs(r):  # relative: sin of a tiny x is x
            total_s += term
            term *= -r * r / ((k + 1) * (k + 2))
            k += 2
        term, k = Decimal(1), 0
        while abs(term) > Decimal(10) ** -70:
            total_c += term
            term *= -r * r / ((k + 1) * (k + 2))
            k += 2
        return float(total_s), float(total_c)


def ulps(value: float, exact: float) -> float:
    return abs(value - exact) / math.ulp(exact)


def _arguments(count_per_scale: int = 40) -> list[float]:
    rng = random.Random(7)
    out = [0.0, 1e-300, -2.5e-10, math.pi / 4, math.pi / 2, math.pi, 1e5 * math.pi / 2, 2.0**40 + 0.5]
    for scale in (1e-6, 0.7, 3.0, 50.0, 2e3, 1e5, 1e7, 1e9, 1e12, 2.0**51):
        out += [rng.uniform(-scale, scale) for _ in range(count_per_scale)]
    return out


def test_within_one_ulp_of_a_60_digit_reference():
    worst = 0.0
    for x in _arguments():
        s, c = trig.sin_cos(x)
        rs, rc = reference(x)
        worst = max(worst, ulps(s, rs), ulps(c, rc))
    assert worst <= 1.0, worst
    print(f"largest error {worst:.2f} ulp over {len(_arguments())} arguments")


def test_the_accuracy_check_can_fail(monkeypatch):
    """A reduction that drops the second chunk of pi/2 is off by far more than an ulp at a
    mesh phase of 1e9 rad: the reference sees it."""
    monkeypatch.setattr(trig, "PIO2_2", 0.0)
    x = 1.0e9 + 0.123
    s, _ = trig.sin_cos(x)
    assert ulps(s, reference(x)[0]) > 1e3


def test_pi_over_two_chunks_and_two_over_pi():
    half = Fraction(PI) / 2
    chunks = (trig.PIO2_1, trig.PIO2_2, trig.PIO2_3, trig.PIO2_4)
    assert abs(sum(map(Fraction, chunks)) - half) < Fraction(1, 2**212)
    for k, chunk in enumerate(chunks[1:], start=1):  # each is the rounded rest of the ones before
        assert chunk == float(half - sum(map(Fraction, chunks[:k])))
    assert trig.INV_PIO2 == float(1 / half)


def test_compiled_and_interpreted_give_the_same_bits():
    numba = pytest.importorskip("numba")
    compiled = numba.njit(trig.sin_cos)
    xs = np.random.default_rng(3).uniform(-1e8, 1e8, 20_000)
    for x in xs:
        assert compiled(x) == trig.sin_cos(float(x))


def test_non_finite_and_out_of_range_give_nan():
    for x in (math.nan, math.inf, -math.inf, 2.0**53):
        s, c = trig.sin_cos(x)
        assert math.isnan(s) and math.isnan(c)
    assert trig.sin_cos(trig.LARGEST)[0] == trig.sin_cos(trig.LARGEST)[0]  # finite at the limit
