"""A design's FMU start values: only what differs from the FMU's defaults, by FMU name; a
changed load also on the flange torque input; a design the FMU does not model refused."""

from __future__ import annotations

import dataclasses

import pytest

from gearset.errors import ParameterError
from gearset.presets import SpurPairDesign
from gearset_fmu.interface import REFERENCE, fmu_start_values


def test_the_fmus_own_design_needs_no_start_values():
    assert fmu_start_values(REFERENCE) == {}


def test_a_changed_field_is_set_by_its_fmu_name():
    assert fmu_start_values(dataclasses.replace(REFERENCE, backlash=2e-4)) == {"mesh.backlash": 2e-4}


def test_a_changed_load_also_drives_the_input_flange():
    values = fmu_start_values(dataclasses.replace(REFERENCE, input_torque=200.0, output_torque=None))
    assert values["input_flange.tau"] == pytest.approx(200.0)


def test_a_design_the_fmu_does_not_model_is_refused_by_its_type():
    with pytest.raises(ParameterError, match="SpurPairDesign"):
        fmu_start_values(SpurPairDesign())
