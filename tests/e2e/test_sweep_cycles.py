"""A stepped sweep through the FMU's per-mesh-cycle outputs (one doStep per mesh period) gives the
labels and amplitudes of the same sweep through communication samples, on the paper's base study
(b = 2, C_k = 0.25, e_a = 2): a jump from a period-1 resonance onto aperiodic motion, and
period-2 points next to aperiodic ones.

With 4 internal steps per highest natural period the internal grid is 64 steps per mesh period
here, so 64 samples per period are exactly the grid points the cycle statistics are taken over:
the extremes are then the same numbers, and what remains to differ is when each detector
accepts the motion as repeating."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gearset.presets import preset, with_dimensionless
from harness.sweeps.steady import SteadyOptions
from harness.sweeps.sweep import STATUS_CODES, SweepOptions, column_names, fmu_model, run_direction

STUDY = {"backlash": 2.0, "stiffness_ratio": 0.25, "te_mean": 0.4, "te_amplitude": 2.0}
CASES = {"up": (0.25, 0.45, 0.1), "down": (1.40, 1.60, 0.05)}
PERIODIC = STATUS_CODES["periodic"]


def _sweep(model, source: str, direction: str) -> dict[str, np.ndarray]:
    lo, hi, step = CASES[direction]
    steady = SteadyOptions(samples_per_period=64, tolerance=1e-4, max_periods=300)
    options = SweepOptions(
        omega_min=lo, omega_max=hi, step=step, meshes=("s2b[1]",), source=source, steady=steady
    )
    rows = np.array(run_direction(model, options, direction)["rows"])
    return {name: rows[:, i] for i, name in enumerate(column_names(options))}


@pytest.fixture(scope="module")
def sweeps(built_fmu):
    design = with_dimensionless(preset("ravigneaux_reference"), **STUDY)
    model = fmu_model(design, built_fmu)
    model = dataclasses.replace(
        model, start_values=model.start_values | {"solver.steps_per_natural_period": 4}
    )
    return {(d, s): _sweep(model, s, d) for d in CASES for s in ("cycles", "samples")}


def test_the_case_has_a_jump_period_2_and_aperiodic_points(sweeps):
    up, down = sweeps["up", "samples"], sweeps["down", "samples"]
    status = np.concatenate([up["status"], down["status"]])
    order = np.concatenate([up["order"], down["order"]])
    assert np.any(status == STATUS_CODES["aperiodic"])
    assert np.any((status == PERIODIC) & (order == 2))
    amplitude = up["s2b[1].amplitude"]
    assert np.max(amplitude[:-1] / amplitude[1:]) > 3  # the resonance falls off its branch


@pytest.mark.parametrize("direction", list(CASES))
def test_cycle_outputs_give_the_sampled_labels_and_amplitudes(sweeps, direction):
    cycles, samples = sweeps[direction, "cycles"], sweeps[direction, "samples"]
    np.testing.assert_array_equal(cycles["status"], samples["status"])
    np.testing.assert_array_equal(cycles["order"], samples["order"])
    steady = samples["status"] == PERIODIC
    for stat in ("amplitude", "mean", "h1"):
        a, b = cycles[f"s2b[1].{stat}"][steady], samples[f"s2b[1].{stat}"][steady]
        assert np.max(np.abs(a - b) / np.abs(b)) < 1e-3, stat
