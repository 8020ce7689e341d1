"""The drivetrain as a co-simulation system: the three FMUs with their start values, the
signal connections, the recorded outputs, the SSP archive, and a run in any master."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from harness.drivetrain.setup import DrivetrainSetup, gear_design, kinematics, start_torque
from harness.fmi.masters import run as run_master
from harness.fmi.ssp import read_ssp
from harness.fmi.ssp import write_ssp as write_system_ssp
from harness.fmi.system import Component, CoSimSystem

#: the FMU file (without .fmu) of each component
SOURCES = {"engine": "DrivetrainEngine", "gear": "RavigneauxGearset", "vehicle": "DrivetrainVehicle"}
MASTERS = ("libcosim", "ecos", "fmpy")
Records = dict[str, np.ndarray]


def parameters(setup: DrivetrainSetup) -> dict[str, dict[str, Any]]:
    """Start values per component (FMU variable name -> value; str for String parameters)."""
    kin = kinematics(setup)
    g = setup.gear
    top_speed = max(setup.speed_start, setup.speed_end)
    torque0 = start_torque(setup)
    return {
        "engine": {
            "inertia": setup.engine_inertia,
            "speed.start": setup.speed_start,
            "speed.end": setup.speed_end,
            "ramp.start_time": setup.ramp_start,
            "ramp.duration": setup.ramp_duration,
            "governor.kp": setup.governor_kp,
            "governor.ki": setup.governor_ki,
            "torque.start": torque0,
            "torque.max": setup.torque_max,
            "ripple.order": setup.ripple_order,
            "ripple.amplitude": setup.ripple_amplitude,
        },
        "gear": {
            # rolling mode adds the mesh_frequency input to z (w_s1 - w_c) (its start value is
            # 0.6 w_d), so it must be 0 here for the mesh frequency to follow the motion
            "mesh_frequency": 0.0,
            "excitation.mode": "rolling",
            "load.fixed": "r",
            "load.input_member": "s1",
            "load.output_member": "s2",
            "load.input_torque": torque0,
            "input_flange.mode": "motion",
            "input_flange.shaft_stiffness": setup.input_shaft_stiffness,
            "input_flange.shaft_damping": setup.input_shaft_damping,
            "output_flange.mode": "motion",
            "output_flange.shaft_stiffness": setup.output_shaft_stiffness,
            "output_flange.shaft_damping": setup.output_shaft_damping,
            "solver.max_mesh_frequency": round(setup.mesh_headroom * kin.mesh_order * top_speed, 3),
            "initial.input_speed": setup.speed_start,
            "mesh.backlash": g.backlash,
            "mesh.te_amplitude": g.te_amplitude,
            "mesh.te_mean": g.te_mean,
            "mesh.stiffness_ratio": g.stiffness_ratio,
            "mesh.damping_ratio": g.damping_ratio,
        },
        "vehicle": {
            "shaft_inertia": setup.vehicle_shaft_inertia,
            "final_drive.ratio": setup.vehicle_ratio,
            "wheel.inertia": setup.vehicle_wheel_inertia,
            "wheel.radius": setup.vehicle_wheel_radius,
            "mass": setup.vehicle_mass,
            "road.rolling_coefficient": setup.vehicle_rolling_coefficient,
            "road.air_density": setup.air_density,
            "road.drag_area": setup.vehicle_drag_area,
            "speed.start": setup.speed_start * kin.ratio,
        },
    }


#: (start component, output) -> (end component, input): the signal flow of ``setup``'s docstring
CONNECTIONS = (
    (("engine", "phi"), ("gear", "input_flange.phi")),
    (("engine", "w"), ("gear", "input_flange.w")),
    (("gear", "input_flange.shaft_torque"), ("engine", "shaft_torque")),
    (("vehicle", "phi"), ("gear", "output_flange.phi")),
    (("vehicle", "w"), ("gear", "output_flange.w")),
    (("gear", "output_flange.shaft_torque"), ("vehicle", "shaft_torque")),
)


def gear_meshes(setup: DrivetrainSetup) -> tuple[str, ...]:
    """The gear FMU's mesh names for the setup's gear design."""
    from gearset import assemble

    return assemble(gear_design(setup).network()).mesh_names


def recorded(setup: DrivetrainSetup) -> dict[str, tuple[str, ...]]:
    """Outputs recorded per component (also declared as SSD connectors, so SSP tools show them)."""
    meshes = gear_meshes(setup)
    return {
        "engine": (
            "phi",
            "w",
            "torque",
            "torque_mean",
            "speed_reference",
            "work",
            "shaft_work",
            "kinetic_energy",
        ),
        "gear": (
            "s1.w",
            "s2.w",
            "c.w",
            "mesh_rate",
            "mesh_phase",
            "input_flange.shaft_torque",
            "output_flange.shaft_torque",
            *(f"{m}.force" for m in meshes),
            *(f"{m}.delta" for m in meshes),
        ),
        "vehicle": ("phi", "w", "vehicle_speed", "road_torque", "road_work", "shaft_work", "kinetic_energy"),
    }


def recorded_names(setup: DrivetrainSetup) -> list[str]:
    return [f"{c}.{v}" for c, names in recorded(setup).items() for v in names]


def system(setup: DrivetrainSetup, fmus: dict[str, Path]) -> CoSimSystem:
    """The coupled system; ``fmus``: source name (``SOURCES``' values) -> FMU file."""
    params, outputs = parameters(setup), recorded(setup)
    components = tuple(
        Component(name, Path(fmus[source]).resolve(), params[name], outputs[name])
        for name, source in SOURCES.items()
    )
    return CoSimSystem(components, CONNECTIONS)


def write_ssp(path: str | Path, setup: DrivetrainSetup, fmus: dict[str, Path]) -> Path:
    """The SSP archive of the drivetrain (SystemStructure.ssd and resources/<FMU>.fmu)."""
    return write_system_ssp(path, system(setup, fmus), "Drivetrain", stop_time=setup.stop_time)


def run(master: str, ssp: str | Path, setup: DrivetrainSetup, extract_to: str | Path) -> Records:
    """The SSP's run in ``master`` for ``setup.steps`` steps: every recorded output after each
    step, by ``component.variable`` name, plus ``time`` (s)."""
    names = recorded_names(setup)
    rows = run_master(master, read_ssp(ssp, extract_to), setup.step_ns, setup.steps, names)
    return {"time": rows[:, 0], **{name: rows[:, i + 1] for i, name in enumerate(names)}}
