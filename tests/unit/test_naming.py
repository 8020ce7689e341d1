"""One naming: the FMU's structured names and the design's field names mean the same parameter
in --set and in parameter files."""

from __future__ import annotations

import json

import pytest

from gearset.errors import ParameterError
from gearset.params_io import FORMAT, apply_overrides, load_design
from gearset.presets import RavigneauxDesign, SpurPairDesign
from gearset_fmu.interface import design_field_names

FMU_NAMES = design_field_names()


def test_fmu_names_and_field_names_set_the_same_design():
    base = RavigneauxDesign()
    by_field = apply_overrides(base, ["backlash=1e-4", "carrier_inertia=0.02", "mesh_phasing=sequential"])
    by_fmu = apply_overrides(
        base, ["mesh.backlash=1e-4", "inertia.carrier=0.02", "mesh.phasing=sequential"], FMU_NAMES
    )
    assert by_fmu == by_field
    assert (by_fmu.backlash, by_fmu.carrier_inertia, by_fmu.mesh_phasing) == (1e-4, 0.02, "sequential")


def test_parameter_file_accepts_fmu_names(tmp_path):
    path = tmp_path / "design.json"
    path.write_text(
        json.dumps(
            {
                "format": FORMAT,
                "design": "RavigneauxDesign",
                "units": "SI",
                "parameters": {"mesh.backlash": 2e-4, "z_s1": 18},
            }
        )
    )
    assert load_design(path, FMU_NAMES) == RavigneauxDesign(backlash=2e-4)


@pytest.mark.parametrize(
    "design, item, fragment",
    [
        (RavigneauxDesign(), "input_flange.mode=motion", "'input_flange.mode': not a design parameter"),
        (RavigneauxDesign(), "mesh.nonsense=1", "'mesh.nonsense': not a design parameter"),
        (SpurPairDesign(), "mesh.backlash=1e-4", "not a design parameter of SpurPairDesign"),
    ],
)
def test_names_that_set_no_design_field_are_refused(design, item, fragment):
    with pytest.raises(ParameterError) as info:
        apply_overrides(design, [item], FMU_NAMES)
    assert fragment in info.value.problems[0]
