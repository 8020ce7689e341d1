"""Step refinement shows the integrator's order; the numba and interpreted paths agree."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearset import Simulator, assemble, scales
from gearset.kernel import BACKENDS

from ..support import reference


def _smooth_case():
    # parametric stiffness and TE, no backlash: a smooth right-hand side, so RK4 shows order 4
    design = reference(backlash=0.0, stiffness_ratio=0.25, te_mean=0.4, te_amplitude=0.5)
    system = assemble(design.network())
    w = scales(system.network).frequency_from_dimensionless(0.8)
    return system, w


def test_halving_the_step_shows_fourth_order():
    system, w = _smooth_case()
    sim = Simulator(system)
    y0 = sim.static_state()
    period = 2 * math.pi / w
    ends = []
    for steps in (80, 160, 320, 640):
        y, _ = sim.advance(y0, 0.0, steps * 5, period / steps, w)
        ends.append(y[: 2 * system.n_dof])
    errors = [np.abs(a - b).max() for a, b in zip(ends[:-1], ends[1:])]
    orders = [math.log2(e1 / e2) for e1, e2 in zip(errors[:-1], errors[1:])]
    assert all(3.7 < p < 4.3 for p in orders), orders


@pytest.mark.skipif("numba" not in BACKENDS, reason="numba not installed")
def test_numba_and_python_paths_agree():
    design = reference(backlash=2.0, stiffness_ratio=0.25, te_mean=0.4, te_amplitude=2.0)
    system = assemble(design.network())
    w = scales(system.network).frequency_from_dimensionless(0.6)
    fast, slow = Simulator(system, "numba"), Simulator(system, "python")
    y0 = fast.static_state()
    duration = 3 * 2 * math.pi / w
    a = fast.run(duration, w, y0=y0)
    b = slow.run(duration, w, y0=y0)
    assert np.array_equal(a.times, b.times)
    scale = np.abs(a.states).max(axis=0) + 1e-30
    assert np.max(np.abs(a.states - b.states) / scale) < 1e-12
    assert np.max(np.abs(a.force - b.force)) / np.abs(a.force).max() < 1e-12
    # the backlash was actually crossed, so both paths exercised every branch
    assert set(np.unique(a.contact_state)) >= {-1, 0, 1}
