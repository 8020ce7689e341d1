"""The drivetrain example as data: engine -> shaft -> gear set -> shaft -> vehicle.

One frozen setup describes the system and its run; the kinematics of the chosen power flow and
the linearised driveline's natural frequencies follow from it (``system`` turns it into FMU
components and connections, ``energy`` checks a run's power balance).

Power flow: ring r fixed, small sun s1 in, large sun s2 out (the paper's configuration, for
which the reference set's inertias were calibrated, so its resonances are the known ones).
w_s2 = -0.842 w_s1 and the s1-a mesh frequency is z_s1 (w_s1 - w_c) = 23.7 w_s1.

Coupling and signs (Modelica flange convention, no algebraic loop): the engine and the vehicle
have inertia, so they take torque in and give motion (phi, w) out; the gear FMU's flanges are
motion-driven through compliant shafts and give the shaft torque out.
    engine.phi, engine.w -> gear.input_flange.phi, .w
    gear.input_flange.shaft_torque -> engine.shaft_torque     (the engine feels -shaft_torque)
    vehicle.phi, vehicle.w -> gear.output_flange.phi, .w
    gear.output_flange.shaft_torque -> vehicle.shaft_torque   (the vehicle feels -shaft_torque)
``shaft_torque`` is the torque acting on the gear member from its shaft, so the engine driving
gives input_flange.shaft_torque > 0 and the loaded output gives output_flange.shaft_torque with
the sign opposite to w_s2.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

GRAVITY = 9.80665  # m/s^2, as in DrivetrainVehicle.py


@dataclass(frozen=True)
class GearStudy:
    """Mesh study values of the gear FMU (tunable parameters) for a realistic drivetrain.

    backlash: total backlash per mesh, m. te_amplitude: first-harmonic static TE, m.
    te_mean: mean static TE, m. stiffness_ratio: C_k = k_a / k_m, -. damping_ratio: xi, -.
    The paper's 100 um TE with 100 um backlash rattles at almost all speeds; these do not.
    """

    backlash: float = 5e-5
    te_amplitude: float = 5e-6
    te_mean: float = 0.0
    stiffness_ratio: float = 0.25
    damping_ratio: float = 0.05


@dataclass(frozen=True)
class DrivetrainSetup:
    """The coupled system and its run (SI units).

    step_ns: communication step, ns (libcosim counts whole nanoseconds). stop_time: s.
    speed_start / speed_end: engine speed reference at the start / end of the ramp, rad/s.
    ramp_start / ramp_duration: s. engine_inertia: kg m^2. ripple_order: engine orders, -.
    ripple_amplitude: ripple / mean torque, -. governor_kp: N m s/rad. governor_ki: N m/rad.
    torque_max: N m. input_shaft_stiffness / output_shaft_stiffness: N m/rad.
    input_shaft_damping / output_shaft_damping: N m s/rad. vehicle_*: see DrivetrainVehicle.py
    (shaft inertia kg m^2, final-drive ratio -, wheel inertia kg m^2, wheel radius m, mass kg,
    rolling coefficient -, drag area m^2). gear: mesh study values. mesh_headroom: the gear
    FMU's internal step is sized for this factor times the highest expected mesh frequency.
    """

    step_ns: int = 50_000
    stop_time: float = 4.1
    speed_start: float = 0.0
    speed_end: float = 950.0
    ramp_start: float = 0.0
    ramp_duration: float = 4.0
    engine_inertia: float = 0.05
    ripple_order: float = 2.0
    ripple_amplitude: float = 0.25
    governor_kp: float = 20.0
    governor_ki: float = 200.0
    torque_max: float = 600.0
    input_shaft_stiffness: float = 1.0e4
    input_shaft_damping: float = 2.0
    output_shaft_stiffness: float = 5.0e4
    output_shaft_damping: float = 10.0
    vehicle_shaft_inertia: float = 0.02
    vehicle_ratio: float = -8.0
    vehicle_wheel_inertia: float = 4.0
    vehicle_wheel_radius: float = 0.3
    vehicle_mass: float = 1500.0
    vehicle_rolling_coefficient: float = 0.01
    vehicle_drag_area: float = 0.7
    air_density: float = 1.2
    gear: GearStudy = GearStudy()
    mesh_headroom: float = 1.2

    @property
    def step(self) -> float:
        return self.step_ns * 1e-9

    @property
    def steps(self) -> int:
        return int(round(self.stop_time / self.step))


#: the run-up the example and its analysis use: from rest to 950 rad/s (9070 rpm) in 4 s. It starts
#: at rest because the gear FMU starts at rest whenever a flange is motion-driven (it applies
#: initial.input_speed only when the set keeps a rigid-body mode, i.e. with torque flanges).
RUN_UP = DrivetrainSetup()
#: the first 0.25 s of the run-up (0 -> 59 rad/s) with no backlash, for the power balance and the
#: agreement between masters
SHORT = dataclasses.replace(RUN_UP, stop_time=0.25, gear=GearStudy(backlash=0.0))


# --- kinematics of the chosen power flow ---------------------------------------------------------
def gear_design(setup: DrivetrainSetup):
    """The gear FMU's reference design with the study values of ``setup``."""
    from gearset_fmu.interface import REFERENCE

    return dataclasses.replace(REFERENCE, **dataclasses.asdict(setup.gear))  # GearStudy: design fields


@dataclass(frozen=True)
class Kinematics:
    """Rigid-body speeds per unit input (s1) speed, -, and what follows from them.

    speeds: member -> speed / w_s1. ratio: w_s2 / w_s1. mesh_order: mesh frequency / w_s1
    (= z_s1 (1 - w_c / w_s1)). z_s1: teeth of the reference gear. gear_inertia: the gear set's
    kinetic inertia reflected to s1, kg m^2 (planets included).
    """

    speeds: dict[str, float]
    ratio: float
    mesh_order: float
    z_s1: int
    gear_inertia: float


def kinematics(setup: DrivetrainSetup = RUN_UP) -> Kinematics:
    from gearset import assemble, kinematic_speeds

    design = gear_design(setup)
    system = assemble(design.network())
    speeds = kinematic_speeds(system, "s1")
    v = np.array([speeds.get(c, 0.0) for c in system.coordinates])
    order = design.z_s1 * (speeds["s1"] - speeds["c"])
    return Kinematics(speeds, speeds["s2"], abs(order), design.z_s1, float(v @ system.mass @ v))


def vehicle_inertia(setup: DrivetrainSetup) -> float:
    """Vehicle inertia reflected to its shaft (kg m^2), as DrivetrainVehicle computes it."""
    r, i = setup.vehicle_wheel_radius, setup.vehicle_ratio
    return setup.vehicle_shaft_inertia + (setup.vehicle_wheel_inertia + setup.vehicle_mass * r**2) / i**2


def start_torque(setup: DrivetrainSetup) -> float:
    """Engine torque that holds the start speed and its ramp rate (N m), so the run starts near
    equilibrium: all inertia reflected to the engine times the ramp rate plus the road load."""
    kin = kinematics(setup)
    rate = 0.0 if setup.ramp_duration <= 0 else (setup.speed_end - setup.speed_start) / setup.ramp_duration
    inertia = setup.engine_inertia + kin.gear_inertia + vehicle_inertia(setup) * kin.ratio**2
    v = setup.vehicle_wheel_radius * setup.speed_start * kin.ratio / setup.vehicle_ratio
    force = setup.vehicle_rolling_coefficient * setup.vehicle_mass * GRAVITY + 0.5 * setup.air_density * (
        setup.vehicle_drag_area * v * v
    )
    road = abs(force * setup.vehicle_wheel_radius / setup.vehicle_ratio * kin.ratio)
    return inertia * rate + road


def resonance_crossing_speeds(
    natural_frequencies: np.ndarray, orders: list[float]
) -> dict[float, list[float]]:
    """Input speeds (rad/s) where order k of the input speed meets each natural frequency."""
    return {k: [float(w / k) for w in natural_frequencies] for k in orders if k > 0}


def mesh_frequency_check(records: dict[str, np.ndarray], z: int) -> dict[str, float]:
    """Mesh frequency the gear reports vs z |w_s1 - w_c|: max and rms relative difference."""
    reported = np.abs(records["gear.mesh_rate"])
    expected = z * np.abs(records["gear.s1.w"] - records["gear.c.w"])
    rel = np.abs(reported - expected) / np.maximum(expected, 1e-12)
    return {
        "max_relative_difference": float(rel.max()),
        "rms_relative_difference": float(math.sqrt(np.mean(rel**2))),
    }


def natural_frequencies(setup: DrivetrainSetup) -> np.ndarray:
    """Undamped natural frequencies (rad/s, ascending, rigid-body mode dropped) of the linearised
    driveline: the gear set at mean mesh stiffness, the two shafts, the engine inertia on s1's
    shaft and the vehicle inertia on s2's."""
    import scipy.linalg

    from gearset import assemble

    system = assemble(gear_design(setup).network())
    n = system.n_dof
    mass = np.zeros((n + 2, n + 2))
    stiffness = np.zeros((n + 2, n + 2))
    mass[:n, :n], stiffness[:n, :n] = system.mass, system.mean_stiffness_matrix()
    mass[n, n], mass[n + 1, n + 1] = setup.engine_inertia, vehicle_inertia(setup)
    for end, member, k in (
        (n, "s1", setup.input_shaft_stiffness),
        (n + 1, "s2", setup.output_shaft_stiffness),
    ):
        i = system.index(member)
        stiffness[np.ix_([end, i], [end, i])] += k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    eig = scipy.linalg.eigh(stiffness, mass, eigvals_only=True)
    w = np.sqrt(np.clip(eig, 0.0, None))
    return w[w > 1e-6 * w.max()]
