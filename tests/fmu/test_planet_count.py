"""FMUs built for N planet pairs (``build_fmu.py --planets N``), through fmpy, against the
in-process time integration of the same design."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gearset import Simulator, StepPolicy, assemble
from gearset.presets import RavigneauxDesign
from gearset_fmu import build as build_fmu
from harness.fmi.fmu_runner import ExtractedFmu, mesh_names
from harness.sweeps.options import SweepOptions, missing_meshes

B_D = 50e-6
#: the rattling scenario of the FMU tests: backlash, stiffness fluctuation and TE
RATTLING = {"backlash": 2 * B_D, "te_amplitude": 2 * B_D, "stiffness_ratio": 0.25, "te_mean": 0.4 * B_D}
#: the reference tooth counts do not assemble with 4 planets (z_r - z_s1 = 57); z_s1 = 19 does
BUILD_SETTINGS = {3: (), 4: ("z_s1=19",)}
#: torque ripple on both flanges (design field: FMU name, value in N m or rad)
RIPPLE = {
    "input_ripple_amplitude_1": ("load.input_ripple_amplitude[1]", 20.0),
    "input_ripple_phase_1": ("load.input_ripple_phase[1]", 0.7),
    "output_ripple_amplitude_2": ("load.output_ripple_amplitude[2]", -15.0),
}


def _in_process(design: RavigneauxDesign, w: float, periods: int) -> tuple[np.ndarray, list[str], float]:
    """Mesh deflections (samples x 4N) at every internal step, the mesh names and the step."""
    system = assemble(design.network())
    sim = Simulator(system)
    policy = StepPolicy()  # the FMU's solver.* defaults
    period = 2 * math.pi / w
    h_nat = 2 * math.pi / (policy.steps_per_natural_period * sim.highest_natural_frequency)
    steps = max(policy.steps_per_mesh_period, math.ceil(period / h_nat - 1e-12))
    traj = sim.run(periods * period, w, dt=period / steps)
    return traj.deflection, list(system.mesh_names), period / steps


@pytest.mark.parametrize("planets", [3, 4])
def test_fmu_for_n_planets_matches_the_in_process_model(planets, tmp_path):
    fmu = build_fmu.build(tmp_path / f"gearset{planets}.fmu", planets, BUILD_SETTINGS[planets])
    extracted = ExtractedFmu(fmu, tmp_path / "unzip")
    names = list(extracted.variables)
    declared = sorted({n.split(".")[0] for n in names if n.endswith(".delta")})
    assert (
        len(declared) == 4 * planets and f"ab[{planets}]" in declared and f"ab[{planets + 1}]" not in declared
    )

    ripple = {field: value for field, (_, value) in RIPPLE.items()}
    design = dataclasses.replace(RavigneauxDesign(), n_planets=planets, **RATTLING, **ripple)
    if planets == 4:
        design = dataclasses.replace(design, z_s1=19)
    inst = extracted.instance()
    start = {f"mesh.{k}": v for k, v in RATTLING.items()} | dict(RIPPLE.values())
    inst.initialize(start)
    assert inst.get(["geometry.n_planets"])[0] == planets
    w = inst.get(["mesh_frequency"])[0]
    expected, meshes, step = _in_process(design, w, periods=4)
    assert set(meshes) == set(declared)
    # a sweep takes its meshes from the FMU's own variables: the last planet's are there, one more is not
    assert set(mesh_names(fmu)) == set(meshes)
    last, beyond = (SweepOptions(meshes=(f"s2b[{n}]",)) for n in (planets, planets + 1))
    assert missing_meshes(last, mesh_names(fmu)) == []
    assert f"s2b[{planets + 1}]" in missing_meshes(beyond, mesh_names(fmu))[0]
    outputs = [f"{m}.delta" for m in meshes]
    rows = inst.run((expected.shape[0] - 1) * step, step, outputs)
    inst.free()
    got = rows[:, 1:]
    assert got.shape == expected.shape
    scale = np.abs(expected).max()
    assert np.max(np.abs(got - expected)) <= 1e-10 * scale
    # not trivial: the meshes rattle through the backlash, and the ripple reached the FMU
    assert np.ptp(got[:, meshes.index("s2b[1]")]) > 2 * B_D
    without_ripple, _, _ = _in_process(
        dataclasses.replace(design, **dict.fromkeys(ripple, 0.0)), w, periods=4
    )
    assert np.max(np.abs(got - without_ripple)) > 1e-3 * scale


def test_build_refuses_a_planet_count_the_gear_data_cannot_assemble(tmp_path):
    with pytest.raises(build_fmu.BuildError) as info:
        build_fmu.build(tmp_path / "bad.fmu", 4)
    assert "z_r - z_s1 = 57 is not divisible by N" in str(info.value)
    with pytest.raises(build_fmu.BuildError) as info:
        build_fmu.build(tmp_path / "bad.fmu", 0, ("z_nonsense=3",))
    assert "--planets 0: must be an integer >= 1" in info.value.problems
    assert any("'z_nonsense': no such parameter" in p for p in info.value.problems)
    assert not (tmp_path / "bad.fmu").exists()


def test_build_script_reports_a_bad_setting_in_one_error_line(tmp_path):
    """The command line gets one ``error:`` line and exit status 2, not a traceback."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "build_fmu.py"
    run = subprocess.run(
        [sys.executable, str(script), "--out", str(tmp_path / "x.fmu"), "--planets", "0"],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: cannot build the FMU: --planets 0"), run.stderr
