"""The gear FMU in rolling mode at constant speed reproduces the prescribed-mode response at the
same mesh frequency."""

from __future__ import annotations

import numpy as np

from harness import drivetrain as dt

STUDY = {
    "mesh.backlash": 5e-5,
    "mesh.te_amplitude": 5e-6,
    "mesh.stiffness_ratio": 0.25,
    "mesh.damping_ratio": 0.05,
}


def test_rolling_at_constant_speed_matches_prescribed(extracted):
    """Torque flanges with the static torques: the set turns at its initial 600 rad/s. Rolling
    mode's mesh frequency is then z (w_s1 - w_c); prescribed mode gets that value. After 400 mesh
    periods the s1-a1 dynamic deflection agrees to 3 % rms of its fluctuation: what differs is
    that the rolling phase also follows the elastic relative rotation (~1e-3 rad of phase)
    and the small speed ripple the meshes cause."""
    speed = 600.0
    w_mesh = dt.kinematics().mesh_order * speed
    period = 2 * np.pi / w_mesh
    rows = {}
    for mode, extra in (("rolling", {"mesh_frequency": 0.0}), ("prescribed", {"mesh_frequency": w_mesh})):
        inst = extracted.instance()
        inst.initialize({**STUDY, **extra, "excitation.mode": mode, "initial.input_speed": speed})
        rows[mode] = inst.run(500 * period, period / 16, ["s1a[1].delta", "mesh_rate", "s1.w"])
        inst.free()
    rolling, prescribed = rows["rolling"][-1600:], rows["prescribed"][-1600:]
    assert np.abs(rolling[:, 2] / w_mesh - 1).max() < 1e-3
    a, b = rolling[:, 1], prescribed[:, 1]
    fluctuation = np.sqrt(np.mean((b - b.mean()) ** 2))
    assert fluctuation > 1e-7
    assert np.sqrt(np.mean((a - b) ** 2)) < 0.03 * fluctuation
