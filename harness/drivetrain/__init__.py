"""The drivetrain example: engine -> shaft -> Ravigneaux gear set (rolling mode) -> shaft ->
vehicle, as an SSP run in libcosim, Ecos or fmpy, with its energy balance and order analysis.

setup: the frozen setup, kinematics and natural frequencies. system: the FMU components,
connections, SSP and a run in any master. energy: the power balance. order_analysis: run-up
spectra and order tracks. fmus: builds the engine and vehicle FMUs. cli: the command.
"""

from harness.drivetrain.energy import EnergyBalance, energy_balance
from harness.drivetrain.setup import (
    RUN_UP,
    SHORT,
    DrivetrainSetup,
    GearStudy,
    Kinematics,
    gear_design,
    kinematics,
    mesh_frequency_check,
    natural_frequencies,
    resonance_crossing_speeds,
    start_torque,
    vehicle_inertia,
)
from harness.drivetrain.system import (
    MASTERS,
    SOURCES,
    Records,
    gear_meshes,
    parameters,
    recorded,
    recorded_names,
    run,
    system,
    write_ssp,
)

__all__ = [
    "MASTERS",
    "RUN_UP",
    "SHORT",
    "SOURCES",
    "DrivetrainSetup",
    "EnergyBalance",
    "GearStudy",
    "Kinematics",
    "Records",
    "energy_balance",
    "gear_design",
    "gear_meshes",
    "kinematics",
    "mesh_frequency_check",
    "natural_frequencies",
    "parameters",
    "recorded",
    "recorded_names",
    "resonance_crossing_speeds",
    "run",
    "start_torque",
    "system",
    "vehicle_inertia",
    "write_ssp",
]
