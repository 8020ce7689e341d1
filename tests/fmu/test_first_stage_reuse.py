"""A step on the grid starts from the first RK4 stage the last step's outputs computed (its mesh
state and, while no input changes, its derivative): the outputs are bit for bit those of a
model that recomputes every stage. Fails if a kept stage outlives an input change (the
torques are set at every step here) or is not the stage a step would compute."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearset_fmu.cosim import CoSimModel
from gearset_fmu.interface import build_model_inputs

from ..support import RATTLING

STEPS = 120


def _model(start: dict) -> CoSimModel:
    model = CoSimModel(*build_model_inputs({**RATTLING, **start}))
    model.mesh_frequency = 2 * math.pi * 600.0
    model.initialize(0.0)
    return model


def _run(model: CoSimModel, torques: bool, recompute: bool) -> np.ndarray:
    """Every Real output after each of STEPS grid-aligned steps (two internal steps each)."""
    slots = np.array(list(model.real_slots().values()))
    h = 2 * math.pi / model.mesh_frequency / 32
    rows = []
    for i in range(STEPS):
        if torques:
            model.input_torque = 100.0 * (1.0 + 0.3 * math.sin(0.05 * i))
        if recompute:
            model.y = model.y  # a state set from outside: no kept stage
        model.step(i * h, h)
        rows.append(model.arena[slots].copy())
    return np.array(rows)


@pytest.mark.parametrize("torques", [False, True], ids=["constant_inputs", "torque_every_step"])
@pytest.mark.parametrize("statistics", ["on", "off"])
def test_kept_first_stage_gives_the_outputs_of_a_full_step(torques, statistics):
    start = {"cycle.statistics": statistics}
    kept = _run(_model(start), torques, recompute=False)
    fresh = _run(_model(start), torques, recompute=True)
    assert np.ptp(kept[:, 0]) > 0.0  # the state moves
    np.testing.assert_array_equal(kept.view(np.int64), fresh.view(np.int64))
