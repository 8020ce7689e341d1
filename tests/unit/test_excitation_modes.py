"""Rolling excitation follows the motion; the paper's eq. 7 conversions invert each other."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gearset import Simulator, assemble, scales
from gearset.presets import preset

from ..support import reference


def test_rolling_mesh_phase_is_z_times_relative_rotation():
    design = dataclasses.replace(reference(backlash=0.0, stiffness_ratio=0.25), excitation="rolling")
    system = assemble(design.network())
    sim = Simulator(system)
    s1, c = system.index("s1"), system.index("c")
    rigid = system.rigid_modes[:, 0]
    speed = rigid * (100.0 / rigid[s1])  # s1 at 100 rad/s, the rest kinematically
    y0 = sim.static_state(speed=speed)
    relative = speed[s1] - speed[c]
    mesh_frequency = design.z_s1 * relative  # rad/s of the mesh cycle
    period = 2 * math.pi / mesh_frequency
    traj = sim.run(40 * period, 0.0, y0=y0, dt=period / 128)
    rho = traj.rotation[:, s1] - traj.rotation[:, c]
    assert np.allclose(traj.mesh_phase - traj.mesh_phase[0], design.z_s1 * (rho - rho[0]), rtol=0, atol=1e-9)
    # the parametric stiffness then fluctuates at that mesh frequency
    k = traj.stiffness[-20 * 128 :, 0]
    spectrum = np.abs(np.fft.rfft(k - k.mean()))
    found = np.argmax(spectrum) / (20 * period) * 2 * math.pi
    assert found == pytest.approx(mesh_frequency, rel=0.01)
    assert traj.speed[-1, s1] == pytest.approx(100.0, rel=1e-3)  # balanced torques: no spin-up


def test_dimensionless_conversions_invert_and_match_eq7():
    network = preset("ravigneaux_reference").network()
    sc = scales(network)
    a, s1 = network.member("a1"), network.member("s1")
    w_d = math.sqrt(5.028e8 * (a.base_radius**2 / a.inertia + s1.base_radius**2 / s1.inertia))
    assert sc.frequency == pytest.approx(w_d, rel=1e-14) and sc.length == 50e-6
    assert sc.frequency_from_dimensionless(sc.frequency_to_dimensionless(1234.5)) == pytest.approx(1234.5)
    assert sc.length_to_dimensionless(100e-6) == pytest.approx(2.0)
    assert sc.length_from_dimensionless(0.4) == pytest.approx(20e-6)
    assert sc.frequency_to_dimensionless(0.389 * w_d) == pytest.approx(0.389)
