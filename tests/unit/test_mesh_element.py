"""The mesh element: its compiled scalar form and its vectorised twin agree bit for bit, and its
force and derivatives are those of the tests' own statement of both damping models (the
viscous k f(delta) + c delta' and Modelica's ElastoBacklash), the derivatives by central
differences."""

from __future__ import annotations

import numpy as np
import pytest

from gearset.element import mesh_element, mesh_element_array
from gearset.kernel import HAVE_NUMBA

from ..support import elastobacklash


def _cases(n: int = 4000) -> tuple[np.ndarray, ...]:
    """Deflections inside, at and beyond the gap on both flanks; rates of either sign and of the
    size that makes the contact model's limits switch; some meshes without backlash."""
    rng = np.random.default_rng(7)
    hb = np.abs(rng.normal(1.0, 0.3, n))
    hb[: n // 10] = 0.0
    delta = rng.uniform(-3.0, 3.0, n)
    delta[n // 10 : n // 5] = np.sign(delta[n // 10 : n // 5]) * hb[n // 10 : n // 5]  # on the boundary
    k = rng.uniform(0.5, 2.0, n)
    c = rng.uniform(0.1, 1.0, n)
    rate = rng.normal(0.0, 3.0, n)
    return delta, rate, k, c, hb


def _reference(delta, rate, k, c, hb, contact: float) -> np.ndarray:
    viscous = k * (delta - np.clip(delta, -hb, hb)) + c * rate
    return np.where((contact != 0.0) & (hb > 0), elastobacklash(delta, rate, k, c, hb), viscous)


@pytest.mark.parametrize("contact", [0.0, 1.0])
def test_the_vectorised_element_is_the_scalar_one_bit_for_bit(contact):
    delta, rate, k, c, hb = _cases()
    scalar = mesh_element
    if HAVE_NUMBA:
        import numba

        scalar = numba.njit(lambda *a: mesh_element(*a))
    expected = np.array([scalar(*args, contact) for args in zip(delta, rate, k, c, hb)])
    got = np.column_stack(mesh_element_array(delta, rate, k, c, hb, contact))
    assert np.array_equal(got, expected)


@pytest.mark.parametrize("contact", [0.0, 1.0])
def test_force_and_derivatives_match_the_reference_law(contact):
    delta, rate, k, c, hb = _cases()
    force, d_delta, d_rate = mesh_element_array(delta, rate, k, c, hb, contact)
    assert np.array_equal(force, _reference(delta, rate, k, c, hb, contact))
    eps = 1e-7
    checked = 0
    for value, index in ((d_delta, 0), (d_rate, 1)):
        args = [delta, rate]
        up, down = list(args), list(args)
        up[index], down[index] = args[index] + eps, args[index] - eps
        f_up, f_0, f_down = (_reference(*a, k, c, hb, contact) for a in (up, args, down))
        right, left = (f_up - f_0) / eps, (f_0 - f_down) / eps
        smooth = np.abs(right - left) < 1e-5  # not at a switch of the law
        assert smooth.mean() > 0.7
        np.testing.assert_allclose(value[smooth], 0.5 * (right + left)[smooth], rtol=1e-6, atol=1e-6)
        checked += smooth.sum()
    # the contact model's branches are all visited: gap, pulling, limited, plain
    if contact:
        limited = (d_delta == 2.0 * k) & (d_rate == 0.0)
        assert limited.sum() > 100 and ((force == 0.0) & (np.abs(delta) > hb)).sum() > 100
    assert checked > 4000
