"""The drivetrain example as data: engine -> shaft -> gear set -> shaft -> vehicle.

One frozen setup describes the system; ``write_ssp`` turns it into an SSP (SystemStructure.ssd
plus the three FMUs in resources/), and ``run_libcosim``, ``run_ecos`` and ``run_fmpy`` run
that SSP in libcosim, Ecos and fmpy's SSP runner (each master is imported only when used).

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
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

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
    from gearset.fmu_interface import REFERENCE

    g = setup.gear
    return dataclasses.replace(REFERENCE, backlash=g.backlash, te_amplitude=g.te_amplitude, te_mean=g.te_mean,
                               stiffness_ratio=g.stiffness_ratio, damping_ratio=g.damping_ratio)  # fmt: skip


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


# --- the SSP -------------------------------------------------------------------------------------
def parameters(setup: DrivetrainSetup) -> dict[str, dict[str, Any]]:
    """Start values per component (FMU variable name -> value; str for String parameters)."""
    kin = kinematics(setup)
    g = setup.gear
    top_speed = max(setup.speed_start, setup.speed_end)
    torque0 = start_torque(setup)
    return {
        "engine": {
            "inertia": setup.engine_inertia, "speed.start": setup.speed_start, "speed.end": setup.speed_end,
            "ramp.start_time": setup.ramp_start, "ramp.duration": setup.ramp_duration,
            "governor.kp": setup.governor_kp, "governor.ki": setup.governor_ki, "torque.start": torque0,
            "torque.max": setup.torque_max, "ripple.order": setup.ripple_order,
            "ripple.amplitude": setup.ripple_amplitude,
        },
        "gear": {
            # rolling mode adds the mesh_frequency input to z (w_s1 - w_c) (its start value is
            # 0.6 w_d), so it must be 0 here for the mesh frequency to follow the motion
            "mesh_frequency": 0.0, "excitation.mode": "rolling", "load.fixed": "r", "load.input_member": "s1",
            "load.output_member": "s2", "load.input_torque": torque0,
            "input_flange.mode": "motion", "input_flange.shaft_stiffness": setup.input_shaft_stiffness,
            "input_flange.shaft_damping": setup.input_shaft_damping,
            "output_flange.mode": "motion", "output_flange.shaft_stiffness": setup.output_shaft_stiffness,
            "output_flange.shaft_damping": setup.output_shaft_damping,
            "solver.max_mesh_frequency": round(setup.mesh_headroom * kin.mesh_order * top_speed, 3),
            "initial.input_speed": setup.speed_start,
            "mesh.backlash": g.backlash, "mesh.te_amplitude": g.te_amplitude, "mesh.te_mean": g.te_mean,
            "mesh.stiffness_ratio": g.stiffness_ratio, "mesh.damping_ratio": g.damping_ratio,
        },
        "vehicle": {
            "shaft_inertia": setup.vehicle_shaft_inertia, "final_drive.ratio": setup.vehicle_ratio,
            "wheel.inertia": setup.vehicle_wheel_inertia, "wheel.radius": setup.vehicle_wheel_radius,
            "mass": setup.vehicle_mass, "road.rolling_coefficient": setup.vehicle_rolling_coefficient,
            "road.air_density": setup.air_density, "road.drag_area": setup.vehicle_drag_area,
            "speed.start": setup.speed_start * kin.ratio,
        },
    }  # fmt: skip


#: (start component, output) -> (end component, input): the signal flow described above
CONNECTIONS = (
    (("engine", "phi"), ("gear", "input_flange.phi")),
    (("engine", "w"), ("gear", "input_flange.w")),
    (("gear", "input_flange.shaft_torque"), ("engine", "shaft_torque")),
    (("vehicle", "phi"), ("gear", "output_flange.phi")),
    (("vehicle", "w"), ("gear", "output_flange.w")),
    (("gear", "output_flange.shaft_torque"), ("vehicle", "shaft_torque")),
)
MESHES = tuple(f"{kind}[{n}]" for n in (1, 2, 3) for kind in ("s1a", "s2b", "rb", "ab"))
#: outputs recorded (declared as SSD connectors so that every master, fmpy's included, sees them)
RECORDED = {
    "engine": ("phi", "w", "torque", "torque_mean", "speed_reference", "work", "shaft_work", "kinetic_energy"),  # noqa: E501
    "gear": ("s1.w", "s2.w", "c.w", "mesh_rate", "mesh_phase", "input_flange.shaft_torque",
             "output_flange.shaft_torque", *(f"{m}.force" for m in MESHES), *(f"{m}.delta" for m in MESHES)),
    "vehicle": ("phi", "w", "vehicle_speed", "road_torque", "road_work", "shaft_work", "kinetic_energy"),
}  # fmt: skip
#: one name for the parameter sets of all components: Ecos applies a set by name at init
PARAMETER_SET = "drivetrain"
SOURCES = {"engine": "DrivetrainEngine", "gear": "RavigneauxGearset", "vehicle": "DrivetrainVehicle"}


def recorded_names() -> list[str]:
    return [f"{c}.{v}" for c, names in RECORDED.items() for v in names]


def _ssv(value: Any) -> str:
    if isinstance(value, str):
        return f"<ssv:String value={quoteattr(value)}/>"
    return f'<ssv:Real value="{float(value)!r}"/>'


def system_structure(setup: DrivetrainSetup) -> str:
    """SystemStructure.ssd (SSP 1.0) of the drivetrain."""
    params = parameters(setup)
    inputs = {comp: [var for (_, _), (c2, var) in CONNECTIONS if c2 == comp] for comp in SOURCES}
    blocks = []
    for comp, source in SOURCES.items():
        connectors = [f'<ssd:Connector name={quoteattr(v)} kind="input"><ssc:Real/></ssd:Connector>'
                      for v in inputs[comp]]  # fmt: skip
        connectors += [f'<ssd:Connector name={quoteattr(v)} kind="output"><ssc:Real/></ssd:Connector>'
                       for v in RECORDED[comp]]  # fmt: skip
        values = [
            f"<ssv:Parameter name={quoteattr(k)}>{_ssv(v)}</ssv:Parameter>" for k, v in params[comp].items()
        ]
        blocks.append(
            f'<ssd:Component name="{comp}" type="application/x-fmu-sharedlibrary" source="resources/{source}.fmu">\n'  # noqa: E501
            "<ssd:Connectors>\n" + "\n".join(connectors) + "\n</ssd:Connectors>\n"
            "<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>\n"
            f'<ssv:ParameterSet version="1.0" name="{PARAMETER_SET}"><ssv:Parameters>\n'
            + "\n".join(values)
            + "\n</ssv:Parameters></ssv:ParameterSet>\n</ssd:ParameterValues></ssd:ParameterBinding>"
            "</ssd:ParameterBindings>\n</ssd:Component>"
        )
    connections = [
        f'<ssd:Connection startElement="{a}" startConnector="{x}" endElement="{b}" endConnector="{y}"/>'
        for (a, x), (b, y) in CONNECTIONS
    ]
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
        'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
        'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="Drivetrain">\n'  # noqa: E501
        '<ssd:System name="Drivetrain">\n<ssd:Elements>\n' + "\n".join(blocks) + "\n</ssd:Elements>\n"
        "<ssd:Connections>\n" + "\n".join(connections) + "\n</ssd:Connections>\n</ssd:System>\n"
        f'<ssd:DefaultExperiment startTime="0.0" stopTime="{setup.stop_time!r}"/>\n'
        "</ssd:SystemStructureDescription>\n"
    )


def write_ssp(path: str | Path, setup: DrivetrainSetup, fmus: dict[str, Path]) -> Path:
    """The SSP archive: SystemStructure.ssd and resources/<FMU>.fmu. ``fmus``: source name -> file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", system_structure(setup))
        for source in SOURCES.values():
            z.write(fmus[source], f"resources/{source}.fmu")
    return path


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


# --- the masters -----------------------------------------------------------------------------------
Records = dict[str, np.ndarray]


def _records(times: np.ndarray, rows: np.ndarray) -> Records:
    out = {"time": times}
    out.update({name: rows[:, i] for i, name in enumerate(recorded_names())})
    return out


def run_libcosim(ssp: str | Path, setup: DrivetrainSetup) -> Records:
    """libcosim (libcosimpy) from the SSP: fixed step of ``setup.step_ns`` ns."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(Path(ssp).resolve()), step_size=setup.step_ns)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    reads = []
    for comp, names in RECORDED.items():
        index = execution.slave_index_from_instance_name(comp)
        refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        reads.append((index, [refs[n] for n in names]))
    rows = np.empty((setup.steps, len(recorded_names())))
    for i in range(setup.steps):
        if not execution.step(1):
            raise RuntimeError(f"libcosim: step {i} failed")
        rows[i] = np.concatenate([observer.last_real_values(index, refs) for index, refs in reads])
    execution.stop()
    return _records(np.arange(1, setup.steps + 1) * setup.step, rows)


def run_ecos(ssp: str | Path, setup: DrivetrainSetup) -> Records:
    """Ecos (ecospy) from the SSP, in-process."""
    from ecospy.EcosSimulation import EcosSimulation

    names = [f"{c}::{v}" for c, vs in RECORDED.items() for v in vs]
    rows = np.empty((setup.steps, len(names)))
    with EcosSimulation(ssp_path=str(Path(ssp).resolve()), step_size=setup.step) as sim:
        sim.init(parameter_set=PARAMETER_SET)
        for i in range(setup.steps):
            sim.step()
            rows[i] = [sim.get_real(n) for n in names]
        sim.terminate()
    return _records(np.arange(1, setup.steps + 1) * setup.step, rows)


def run_fmpy(ssp: str | Path, setup: DrivetrainSetup) -> Records:
    """fmpy's SSP runner (``fmpy.ssp.simulation.simulate_ssp``), with two gaps of fmpy 0.3.32
    filled for the duration of the call: it cannot set String parameters (the gear FMU needs
    excitation.mode etc.), and it starts every connector at 0.0, so the first step would drive
    the gear's flanges at zero speed; here the connectors start from the outputs after
    initialisation, as libcosim and Ecos do. The parameters come from the SSD's bindings."""
    import fmpy.ssp.simulation as fs
    from fmpy.ssp.ssd import ParameterSet, find_components, get_connections, read_ssd

    ssd = read_ssd(str(ssp))
    values = ParameterSet(name="drivetrain")
    for component in find_components(ssd.system):
        for binding in component.parameterBindings:
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    values.parameters.append(dataclasses.replace(p) if dataclasses.is_dataclass(p) else p)
                    p.name = f"{component.name}.{p.name}"
    set_value, instantiate = fs.set_value, fs.instantiate_fmu

    def set_value_with_strings(component, name, value):
        variable = component.variables[name]
        if variable.type == "String":
            component.fmu.setString([variable.valueReference], [str(value)])
        else:
            set_value(component, name, value)

    def instantiate_and_propagate(component, *args, **kwargs):
        instantiate(component, *args, **kwargs)
        for connector in component.connectors:
            if connector.kind == "output":
                connector.value = fs.get_value(component, connector.name)
        for start, end in get_connections(component.parent):
            end.value = start.value

    fs.set_value, fs.instantiate_fmu = set_value_with_strings, instantiate_and_propagate
    try:
        # stop half a step early: fmpy's loop runs while time < stop_time with accumulated time
        result = fs.simulate_ssp(str(ssp), stop_time=(setup.steps - 0.5) * setup.step, step_size=setup.step,
                                 parameter_set=values)  # fmt: skip
    finally:
        fs.set_value, fs.instantiate_fmu = set_value, instantiate
    rows = np.column_stack([result[name] for name in recorded_names()])
    if rows.shape[0] != setup.steps:
        raise RuntimeError(f"fmpy: {rows.shape[0]} steps, expected {setup.steps}")
    # fmpy stamps each row with the step's start time; the values are those after the step
    return _records(np.arange(1, setup.steps + 1) * setup.step, rows)


MASTERS = {"libcosim": run_libcosim, "ecos": run_ecos, "fmpy": run_fmpy}


# --- power balance ---------------------------------------------------------------------------------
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
    mesh = sum(damping[m] * integral(np.gradient(r[f"gear.{m}.delta"], t) ** 2) for m in MESHES)
    work = float(r["engine.work"][-1])
    road = float(r["vehicle.road_work"][-1])
    residual = work - road - kinetic[-1] - potential[-1] - shaft - mesh
    return EnergyBalance(work, road, float(kinetic[-1]), float(potential[-1]), shaft, float(mesh), float(residual),  # noqa: E501
                         float(residual / work))  # fmt: skip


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
