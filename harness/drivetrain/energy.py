"""The drivetrain run's energy balance: engine work against road work, stored energy and the
dampers' dissipation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.drivetrain.setup import DrivetrainSetup, gear_design, kinematics
from harness.drivetrain.system import Records, gear_meshes


@dataclass(frozen=True)
class EnergyBalance:
    """Energies over a run, J. engine_work: the engine torque's work (the input).
    road_work: work against the road load. kinetic: change of kinetic energy (engine, vehicle,
    gear set as a rigid body). shaft_potential: change of the shafts' elastic energy.
    shaft_dissipation: the shaft dampers, c (w_end - w_member)^2 integrated. mesh_dissipation:
    the mesh dampers, c_k (d delta_k / dt)^2 integrated (rates by differencing the sampled
    deflections). residual: engine_work minus all of the above; what is left is the coupling
    (sample-and-hold) error, the gear's vibration energy and the sampling error of the two
    dissipation integrals. relative_residual: residual / engine_work."""

    engine_work: float
    road_work: float
    kinetic: float
    shaft_potential: float
    shaft_dissipation: float
    mesh_dissipation: float
    residual: float
    relative_residual: float


def energy_balance(records: Records, setup: DrivetrainSetup) -> EnergyBalance:
    from gearset import assemble

    r, t = records, records["time"]
    kin = kinematics(setup)
    k_in, k_out = setup.input_shaft_stiffness, setup.output_shaft_stiffness
    c_in, c_out = setup.input_shaft_damping, setup.output_shaft_damping
    # the run starts at rest with relaxed shafts (the gear FMU's start state), so every
    # stored energy starts at zero and the first recorded sample is after one step
    kinetic = (
        r["engine.kinetic_energy"]
        + r["vehicle.kinetic_energy"]
        + 0.5 * kin.gear_inertia * r["gear.s1.w"] ** 2
    )
    potential = r["gear.input_flange.shaft_torque"] ** 2 / (2 * k_in) + r[
        "gear.output_flange.shaft_torque"
    ] ** 2 / (2 * k_out)
    t0 = np.concatenate([[0.0], t])

    def integral(values: np.ndarray) -> float:
        return float(np.trapezoid(np.concatenate([[0.0], values]), t0))

    shaft = integral(
        c_in * (r["engine.w"] - r["gear.s1.w"]) ** 2 + c_out * (r["vehicle.w"] - r["gear.s2.w"]) ** 2
    )
    system = assemble(gear_design(setup).network())
    damping = dict(zip(system.mesh_names, system.damping))
    mesh = sum(damping[m] * integral(np.gradient(r[f"gear.{m}.delta"], t) ** 2) for m in gear_meshes(setup))
    work = float(r["engine.work"][-1])
    road = float(r["vehicle.road_work"][-1])
    residual = work - road - kinetic[-1] - potential[-1] - shaft - mesh
    return EnergyBalance(
        work,
        road,
        float(kinetic[-1]),
        float(potential[-1]),
        shaft,
        float(mesh),
        float(residual),  # noqa: E501
        float(residual / work),
    )
