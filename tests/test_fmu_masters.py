"""The same scenario through fmpy, libcosim and Ecos gives the same outputs."""

from __future__ import annotations

import numpy as np

from harness.masters import Scenario, run_ecos, run_fmpy, run_libcosim

from .fmu_fixtures import RATTLING, built_fmu, extracted, relative_difference  # noqa: F401

SCENARIO = Scenario(
    step_ns=10_000,  # 1e-5 s, about 1/33 of a mesh period; libcosim needs whole nanoseconds
    steps=300,
    outputs=("s2b[1].delta", "s1a[2].force", "ab[3].delta_bar", "s1.w", "c.a", "mesh_phase"),
    start_values={**RATTLING, "mesh_frequency": 19000.0},
)


def test_fmpy_libcosim_and_ecos_agree(built_fmu, extracted):  # noqa: F811
    reference = run_fmpy(built_fmu, SCENARIO, extracted.root)
    assert np.ptp(reference[:, 1]) > 1e-4  # the scenario rattles through the 100 um backlash
    for name, run in (("libcosim", run_libcosim), ("ecos", run_ecos)):
        rows = run(built_fmu, SCENARIO)
        assert np.array_equal(rows[:, 0], reference[:, 0]), name
        difference = relative_difference(rows[:, 1:], reference[:, 1:])
        print(f"{name} vs fmpy: max relative difference {difference:.2e}")
        assert difference < 1e-9, name
