"""Zero backlash and constant stiffness: time integration reaches the analytic linear response."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearset import forced_response

from ..support import fundamental

SAMPLES = 64


@pytest.mark.parametrize("omega", [0.25, 0.385, 0.6, 1.0, 1.28, 1.7])
def test_steady_state_matches_analytic_response(linear_reference, omega):
    design, system, sim, sc = linear_reference
    w = sc.frequency_from_dimensionless(omega)
    period = 2 * math.pi / w
    settle = 400
    traj = sim.run(settle * period, w, dt=period / SAMPLES)
    last = traj.deflection[-10 * SAMPLES - 1 : -1]
    measured = fundamental(last, SAMPLES)
    # phase of the sampled window: the TE harmonic is cos(phi), phi = w t
    t_start = traj.times[-10 * SAMPLES - 1]
    analytic = forced_response(system, w).deflection * np.exp(1j * w * t_start)
    scale = np.abs(analytic).max()
    assert np.abs(measured - analytic).max() / scale < 1e-3
    # the window really is periodic: no transient left
    assert np.abs(last[:SAMPLES] - last[-SAMPLES:]).max() / scale < 1e-4
