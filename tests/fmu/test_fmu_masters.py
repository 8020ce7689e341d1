"""The same scenario through fmpy, libcosim and Ecos gives the same outputs."""

from __future__ import annotations

import numpy as np

from harness.fmi.masters import run_isolated

from ..support import RATTLING, relative_difference

STEP_NS = 10_000  # 1e-5 s, about 1/33 of a mesh period; libcosim needs whole nanoseconds
STEPS = 300
OUTPUTS = ("s2b[1].delta", "s1a[2].force", "ab[3].delta_bar", "s1.w", "c.a", "mesh_phase")
START = {**RATTLING, "mesh_frequency": 19000.0}


def test_fmpy_libcosim_and_ecos_agree(built_fmu, tmp_path):
    # each master in its own process (they load separate copies of the pythonfmu binary)
    results = {
        m: run_isolated(m, built_fmu, STEP_NS, STEPS, OUTPUTS, START, tmp_path)
        for m in ("fmpy", "libcosim", "ecos")
    }
    reference = results["fmpy"]
    assert np.ptp(reference[:, 1]) > 1e-4  # the scenario rattles through the 100 um backlash
    for name in ("libcosim", "ecos"):
        rows = results[name]
        assert np.array_equal(rows[:, 0], reference[:, 0]), name
        difference = relative_difference(rows[:, 1:], reference[:, 1:])
        print(f"{name} vs fmpy: max relative difference {difference:.2e}")
        assert difference < 1e-9, name
