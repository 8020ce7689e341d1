"""Co-simulation stepping of a Ravigneaux set: inputs, a fixed internal grid, outputs, state.

This is what the FMU slave drives; it holds no FMI code. The internal step grid is anchored in
time and does not depend on the communication step: a communication point between grid points
is reached by a partial step that is not committed, so the committed trajectory is the same for
any communication step size (bit for bit at grid points, with constant inputs).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from gearset.assembly import GearSystem, assemble
from gearset.cycles import (
    CG_COUNT,
    CG_END_TIME,
    CG_INDEX,
    CG_SIZE,
    CYC_COLUMNS,
    CYCLE_HARMONICS,
    OUT_A,
    OUT_AMP,
    OUT_B,
    OUT_COLUMNS,
    OUT_MAX,
    OUT_MEAN,
    OUT_MIN,
    OUT_POINCARE,
    OUT_RMS,
    OUT_SEPARATED,
    cosim_buffers,
    cycle_array,
    cycle_index,
    cycle_reset,
)
from gearset.element import contact_state
from gearset.errors import ParameterError, SimulationError
from gearset.harmonics import series_values
from gearset.kernel import entry_point
from gearset.layout import STATUS_OK, torque_column
from gearset.network import GearNetwork
from gearset.presets.ravigneaux import CENTRAL, RavigneauxDesign
from gearset.scales import scales
from gearset.simulate import Simulator, StepPolicy

FLANGE_MODES = ("torque", "motion")
#: the co-simulation inputs (attributes of CoSimModel), SI: rad/s, N m, N m, rad, rad/s, rad, rad/s
INPUTS = (
    "mesh_frequency",
    "input_torque",
    "output_torque",
    "input_angle",
    "input_speed",
    "output_angle",
    "output_speed",
)
#: A grid point closer to a communication point than GRID_SNAP of a step, or TIME_SNAP of the
#: time (a few rounding units), counts as on it: after a long run t / h reaches 1e7, so even a
#: master that computes t = t0 + k h exactly misses the grid by more than 1e-9 of a step, and a
#: grid point left uncommitted would end a mesh cycle one step late.
GRID_SNAP = 1e-9
TIME_SNAP = 2e-15


@dataclass(frozen=True)
class Flange:
    """An external flange. mode: "torque" (torque input) or "motion" (angle and speed inputs
    through a shaft of ``shaft_stiffness`` N m/rad and ``shaft_damping`` N m s/rad)."""

    mode: str = "torque"
    shaft_stiffness: float = 1.0e5
    shaft_damping: float = 10.0


@dataclass(frozen=True)
class CoSimConfig:
    """Everything fixed at initialisation besides the design.

    input_flange / output_flange: how the input and output members are driven.
    policy: internal step bounds (steps per mesh period and per highest natural period).
    max_mesh_frequency: rolling mode only: the mesh frequency (rad/s) the fixed internal step is
        sized for, since the actual one follows the motion.
    initial_input_speed: rigid-body speed at t = 0, as the input member's speed, rad/s.
    """

    input_flange: Flange = Flange()
    output_flange: Flange = Flange()
    policy: StepPolicy = StepPolicy()
    max_mesh_frequency: float = 0.0
    initial_input_speed: float = 0.0

    def problems(self) -> list[str]:
        out = []
        for name, flange in (("input_flange", self.input_flange), ("output_flange", self.output_flange)):
            if flange.mode not in FLANGE_MODES:
                out.append(f"{name}.mode = {flange.mode!r}: must be 'torque' or 'motion'")
            for field in ("shaft_stiffness", "shaft_damping"):
                value = getattr(flange, field)
                if not (math.isfinite(value) and value >= 0):
                    out.append(f"{name}.{field} = {value!r}: must be a finite number >= 0")
            if flange.mode == "motion" and not flange.shaft_stiffness > 0:
                out.append(f"{name}.shaft_stiffness = {flange.shaft_stiffness!r}: must be > 0 in motion mode")
        for name in ("steps_per_mesh_period", "steps_per_natural_period"):
            value = getattr(self.policy, name)
            if not (isinstance(value, int) and value >= 4):
                out.append(f"solver.{name} = {value!r}: must be an integer >= 4")
        if not (math.isfinite(self.max_mesh_frequency) and self.max_mesh_frequency >= 0):
            out.append(f"solver.max_mesh_frequency = {self.max_mesh_frequency!r}: must be >= 0")
        if not math.isfinite(self.initial_input_speed):
            out.append(f"initial.input_speed = {self.initial_input_speed!r}: must be finite")
        return out


def cosim_network(design: RavigneauxDesign, config: CoSimConfig) -> GearNetwork:
    """The design's network with motion-driven flanges turned into shafts to a driven base."""
    network = design.network()
    driven = {
        member: flange
        for member, flange in (
            (design.input_member, config.input_flange),
            (design.output_member, config.output_flange),
        )
        if flange.mode == "motion"
    }
    if not driven:
        return network
    members = tuple(
        dataclasses.replace(
            m, support_stiffness=driven[m.name].shaft_stiffness, support_damping=driven[m.name].shaft_damping
        )
        if m.name in driven
        else m
        for m in network.members
    )
    torques = tuple(t for t in network.torques if t.member not in driven)
    return dataclasses.replace(network, members=members, torques=torques)


#: published cycle statistic -> column of kernel's cycle output (harmonics h = 1..CYCLE_HARMONICS)
CYCLE_COLUMNS = {
    "min": OUT_MIN,
    "max": OUT_MAX,
    "mean": OUT_MEAN,
    "rms": OUT_RMS,
    "poincare": OUT_POINCARE,
    "separated": OUT_SEPARATED,
    **{f"a[{h + 1}]": OUT_A + h for h in range(CYCLE_HARMONICS)},
    **{f"b[{h + 1}]": OUT_B + h for h in range(CYCLE_HARMONICS)},
    **{f"h[{h + 1}]": OUT_AMP + h for h in range(CYCLE_HARMONICS)},
}


class CoSimModel:
    """One co-simulated gear set. Inputs are plain attributes (``INPUTS``, SI units).

    Call order: construct (the design and configuration are validated, every problem listed);
    set the inputs; ``initialize(start_time)`` once (static equilibrium, the internal grid);
    then ``step(t, h)`` from the current communication time ``t`` only, as often as needed,
    with inputs changed between steps at will. ``outputs()`` (or the per-name ``readers()``,
    which stay valid across steps) read the state at the current communication time.
    ``get_state`` / ``set_state`` save and restore everything after ``initialize``; a model
    built from the same design and configuration accepts the saved state."""

    def __init__(
        self, design: RavigneauxDesign, config: CoSimConfig = CoSimConfig(), backend: str | None = None
    ) -> None:
        problems = list(design.problems()) + config.problems()
        if problems:
            raise ParameterError(problems, "FMU parameters")
        self.design = design
        self.config = config
        self.network = cosim_network(design, config)
        self.system: GearSystem = assemble(self.network, require_equilibrium=False)
        self.scales = scales(self.network)
        self.sim = Simulator(self.system, backend)
        self._advance = entry_point("cosim_advance", backend)
        self._kernel_args = self.sim.args  # bound once: the compiled call's constant arguments
        self._te_phase, self._te_values = math.nan, np.zeros(0)  # see _transmission_error
        self._contacts = None  # see _contact: None once the kernel has written new outputs
        self._prescribed_omega = 0.0  # _omega() of the grid's mesh frequency, set with the grid
        n = self.system.n_dof
        m = self.system.n_mesh
        # output buffers (views of one array), written by the kernel call at each communication point
        layout = cosim_buffers(2 * n + 1, m)
        self._buffers = np.zeros(layout["force"].stop)
        self._y_out, self.deriv = self._buffers[layout["y_out"]], self._buffers[layout["deriv"]]
        self.delta, self.delta_rate = self._buffers[layout["delta"]], self._buffers[layout["delta_rate"]]
        self.stiffness, self.force = self._buffers[layout["stiffness"]], self._buffers[layout["force"]]
        self._base = np.zeros((2, n))  # base angle at the step's start and speed (motion flanges)
        self._qb, self._vb = self._base[0], self._base[1]
        self._torques = torque_column(self.sim.data)  # the kernel's view: inputs are written here
        self._in = self._coordinate(design.input_member)
        self._out = self._coordinate(design.output_member)
        # the flanges that feed the kernel, decided once (the per-doStep work only copies values)
        self._in_torque = self._in is not None and config.input_flange.mode == "torque"
        self._in_motion = self._in is not None and not self._in_torque
        self._out_torque = self._out is not None and config.output_flange.mode == "torque"
        self._out_motion = self._out is not None and not self._out_torque
        torques = {t.member: t.mean for t in design.network().torques}
        self.output_torque_static = torques[design.output_member]
        # inputs (SI)
        self.mesh_frequency = 0.0
        self.input_torque = design.input_torque
        self.output_torque = self.output_torque_static
        self.input_angle = self.input_speed = self.output_angle = self.output_speed = 0.0
        # state: committed grid point (t_grid, y), the grid (anchor, step) and the current time
        self.y = np.zeros(2 * n + 1)
        self.time = self.t_grid = self.t_anchor = 0.0
        self.h = 0.0
        self.grid_frequency = math.nan
        self.input_time = 0.0
        # mesh-cycle statistics (kernel.cycle_advance): running sums, last cycle, global entries
        self._cycles = cycle_array(m)
        self.cycle_acc = self._cycles[:m, :CYC_COLUMNS]
        self.cycle_out = self._cycles[m : 2 * m, :OUT_COLUMNS]
        self.cycle_glob = self._cycles[2 * m, :CG_SIZE]
        self.cycle_out[:] = math.nan

    def _coordinate(self, member: str) -> int | None:
        return self.system.coordinates.index(member) if member in self.system.coordinates else None

    # --- lifecycle -----------------------------------------------------------------------------
    def initialize(self, start_time: float) -> None:
        """Static equilibrium under the mean load, turning at the initial rigid-body speed."""
        n = self.system.n_dof
        self.y = self.sim.static_state()
        speed = self.config.initial_input_speed
        # the kinematic (gear-mesh) mode, whether or not shafts tie the flanges to a base
        kinematic = scipy.linalg.null_space(self.system.mesh_matrix)
        if speed and kinematic.shape[1] == 1 and self._in is not None and abs(kinematic[self._in, 0]) > 1e-12:
            self.y[n : 2 * n] = kinematic[:, 0] * (speed / kinematic[self._in, 0])
        self.time = self.t_grid = self.t_anchor = float(start_time)
        self.input_time = self.time
        self.grid_frequency = math.nan
        self._evaluate_outputs(self.y)
        self._restart_cycles()

    def _restart_cycles(self) -> None:
        """A new (first) cycle from the committed grid point; no cycle published yet."""
        n = self.system.n_dof
        phi = float(self.y[2 * n])
        self.cycle_glob[:] = 0.0
        self.cycle_glob[CG_INDEX] = cycle_index(phi)
        self.cycle_glob[CG_END_TIME] = math.nan
        self.cycle_out[:] = math.nan
        delta = np.zeros(self.system.n_mesh)
        y_out = self._y_out.copy()
        self._evaluate_outputs(self.y)  # the deflections at the grid point
        delta[:] = self.delta
        cycle_reset(phi, self.t_grid, delta, self.cycle_acc, self.cycle_glob)
        self._evaluate_outputs(y_out)

    # --- stepping ------------------------------------------------------------------------------
    def _grid_step(self) -> float:
        """Internal step: the mesh period (prescribed mode: divided exactly) and the highest
        natural period bound it."""
        policy = self.config.policy
        h_nat = self.sim.natural_step_bound(policy)
        if self.network.excitation == "rolling":
            w = self.config.max_mesh_frequency
            return min(h_nat, 2 * math.pi / (policy.steps_per_mesh_period * w)) if w > 0 else h_nat
        if self.mesh_frequency <= 0:
            return h_nat
        period = 2 * math.pi / self.mesh_frequency
        return period / max(policy.steps_per_mesh_period, math.ceil(period / h_nat - 1e-12))

    def _omega(self) -> float:
        """The prescribed mesh frequency; in rolling mode the phase follows the motion alone."""
        return 0.0 if self.network.excitation == "rolling" else float(self.mesh_frequency)

    def _inputs_to_kernel(self, t_start: float) -> None:
        """Torque inputs into the kernel's torque vector; base angle (at ``t_start``) and speed
        of motion-driven flanges. Only flange entries change: the rest of the torque vector is
        the design's and nothing else writes it. Runs once per doStep, so spelled out."""
        if self._in_torque:
            self._torques[self._in] = self.input_torque
        elif self._in_motion:  # base angle extrapolated from when the inputs were set
            self._qb[self._in] = self.input_angle + self.input_speed * (t_start - self.input_time)
            self._vb[self._in] = self.input_speed
        if self._out_torque:
            self._torques[self._out] = self.output_torque
        elif self._out_motion:
            self._qb[self._out] = self.output_angle + self.output_speed * (t_start - self.input_time)
            self._vb[self._out] = self.output_speed

    def check_inputs(self) -> list[str]:
        values = {
            "mesh_frequency": self.mesh_frequency,
            "input_flange.tau": self.input_torque,
            "output_flange.tau": self.output_torque,
            "input_flange.phi": self.input_angle,
            "input_flange.w": self.input_speed,
            "output_flange.phi": self.output_angle,
            "output_flange.w": self.output_speed,
        }
        bad = [f"input {k} = {v!r} is not finite" for k, v in values.items() if not math.isfinite(v)]
        if self.network.excitation == "prescribed" and math.isfinite(self.mesh_frequency):
            if self.mesh_frequency < 0:
                bad.append(f"input mesh_frequency = {self.mesh_frequency!r}: must be >= 0")
        return bad

    def input_values(self) -> list[float]:
        """The inputs, in the order of ``INPUTS``."""
        return [getattr(self, name) for name in INPUTS]

    def step(self, current_time: float, step_size: float) -> None:
        """Advance from ``current_time`` by ``step_size`` seconds. Raises SimulationError (state
        unchanged) on bad inputs or a non-finite state."""
        # spelled out, not input_values(): this runs once per doStep
        values = (self.mesh_frequency, self.input_torque, self.output_torque, self.input_angle)
        values += (self.input_speed, self.output_angle, self.output_speed, step_size)
        if not (all(map(math.isfinite, values)) and step_size > 0 and self.mesh_frequency >= 0):
            bad = self.check_inputs()  # the slow path only builds the messages
            if not (math.isfinite(step_size) and step_size > 0):
                bad.append(f"communication step {step_size!r} s: must be > 0")
            if bad:
                raise SimulationError("; ".join(bad), current_time, "inputs")
        if self.mesh_frequency != self.grid_frequency or self.h == 0.0:
            # a new mesh frequency re-anchors the grid at the last committed point; the mesh
            # phase is a state, so it stays continuous (stepped-sine sweeps)
            self.h = self._grid_step()
            self.t_anchor = self.t_grid
            self.grid_frequency = self.mesh_frequency
            self._prescribed_omega = self._omega()
        target = current_time + step_size
        h, t_anchor, t_now = self.h, self.t_anchor, self.t_grid
        k_now = round((t_now - t_anchor) / h)
        snap = max(GRID_SNAP, TIME_SNAP * abs(target) / h)  # in steps
        k_target = max(k_now, math.floor((target - t_anchor) / h + snap))
        t_grid = t_anchor + k_target * h
        remainder = target - t_grid
        remainder = remainder if remainder > snap * h else 0.0
        self._inputs_to_kernel(t_now)
        # all or nothing: the kernel writes y, the cycle arrays and the buffers only on success
        status, bad_step = self._advance(
            self.y,
            t_now,
            h,
            k_target - k_now,
            remainder,
            self._prescribed_omega,
            self._base,
            self._kernel_args,
            self._buffers,
            1,
            self._cycles,
        )
        if status != STATUS_OK:
            when = self.t_grid + bad_step * self.h
            raise SimulationError(
                f"the state became non-finite near t = {when:.9g} s; the instance keeps its state "
                f"at t = {self.t_grid:.9g} s",
                when,
                "state",
            )
        self.t_grid, self.time = t_grid, target
        self._contacts = None

    def _evaluate_outputs(self, state: np.ndarray) -> None:
        """Fill the output buffers at ``state`` (no step)."""
        self._contacts = None
        self._inputs_to_kernel(self.time)
        y = np.array(state, dtype=np.float64)
        self._advance(
            y,
            self.time,
            self.h or 1.0,
            0,
            0.0,
            self._omega(),
            self._base,
            self.sim.args,
            self._buffers,
            0,
            self._cycles,
        )

    # --- outputs -------------------------------------------------------------------------------
    def readers(self) -> dict[str, Any]:
        """Zero-argument callables returning each output at the current communication time,
        keyed like the FMU variables; they read the buffers the last step filled."""
        system, n = self.system, self.system.n_dof
        y, deriv, b_d = self._y_out, self.deriv, self.scales.length
        hb = system.half_backlash
        out: dict[str, Any] = {
            "mesh_phase": lambda: float(y[2 * n]),
            "mesh_rate": lambda: float(deriv[2 * n]),
        }
        for member in CENTRAL:
            i = self._coordinate(member)
            if i is None:
                for q in ("phi", "w", "a"):
                    out[f"{member}.{q}"] = lambda: 0.0
                continue
            out[f"{member}.phi"] = lambda i=i: float(y[i])
            out[f"{member}.w"] = lambda i=i: float(y[n + i])
            out[f"{member}.a"] = lambda i=i: float(deriv[n + i])
        for k, name in enumerate(system.mesh_names):
            out[f"{name}.delta"] = lambda k=k: float(self.delta[k])
            out[f"{name}.delta_bar"] = lambda k=k: float(self.delta[k] / b_d)
            out[f"{name}.force"] = lambda k=k: float(self.force[k])
            out[f"{name}.contact"] = lambda k=k: self._contact(k, hb)
            out[f"{name}.te"] = lambda k=k: float(self._transmission_error(y[2 * n])[k])
        cyc = self.cycle_out
        for k, name in enumerate(system.mesh_names):
            for stat, col in CYCLE_COLUMNS.items():
                out[f"{name}.cycle.{stat}"] = lambda k=k, col=col: float(cyc[k, col])
        out["cycle.count"] = lambda: int(self.cycle_glob[CG_COUNT])
        out["cycle.end_time"] = lambda: float(self.cycle_glob[CG_END_TIME])
        for prefix, flange, idx in (
            ("input_flange", self.config.input_flange, self._in),
            ("output_flange", self.config.output_flange, self._out),
        ):
            out[f"{prefix}.shaft_torque"] = lambda f=flange, i=idx, p=prefix: self._flange_torque(p, f, i)
        return out

    def outputs(self) -> dict[str, Any]:
        """All outputs at the current communication time."""
        return {name: read() for name, read in self.readers().items()}

    def _flange_torque(self, prefix: str, flange: Flange, idx: int | None) -> float:
        if idx is None:
            return 0.0
        n = self.system.n_dof
        if flange.mode == "torque":
            return float(self.input_torque if prefix == "input_flange" else self.output_torque)
        phi, w = (
            (self.input_angle, self.input_speed)
            if prefix == "input_flange"
            else (self.output_angle, self.output_speed)
        )
        base = phi + w * (self.time - self.input_time)
        y = self._y_out
        return float(flange.shaft_stiffness * (base - y[idx]) + flange.shaft_damping * (w - y[n + idx]))

    def _transmission_error(self, phi: float) -> np.ndarray:
        """The meshes' static TE at mesh phase ``phi``; the last phase's vector is kept, so that
        reading every mesh's ``te`` at one communication point evaluates the series once."""
        if phi != self._te_phase:
            s = self.system
            self._te_values = s.te_mean + series_values(s.te_cos, s.te_sin, phi)
            self._te_phase = phi
        return self._te_values

    def _contact(self, k: int, half_backlash: np.ndarray) -> int:
        """contact_state of mesh k: every mesh's at once, on the first read after the output
        buffers were written (reading all meshes evaluates it once)."""
        if self._contacts is None:
            self._contacts = contact_state(self.delta, half_backlash)
        return int(self._contacts[k])

    # --- saved state ---------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """Everything needed to continue bit for bit (JSON-able)."""
        return {
            "y": self.y.tolist(),
            "y_out": self._y_out.tolist(),
            "time": self.time,
            "t_grid": self.t_grid,
            "t_anchor": self.t_anchor,
            "h": self.h,
            "grid_frequency": self.grid_frequency,
            "input_time": self.input_time,
            "inputs": self.input_values(),
            "cycle_acc": self.cycle_acc.tolist(),
            "cycle_glob": self.cycle_glob.tolist(),
            "cycle_out": self.cycle_out.tolist(),
        }

    @staticmethod
    def kernel_state_of(state: dict[str, Any]) -> list[float]:
        """The kernel state [q, q', phi] at the communication time in a ``get_state`` dict."""
        return list(state["y_out"])

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a ``get_state`` result. Raises ValueError (nothing changed) if it does not fit
        this model: the compiled kernel does not check array sizes."""
        size = 2 * self.system.n_dof + 1
        for key in ("y", "y_out"):
            values = np.asarray(state[key], dtype=np.float64)
            if values.shape != (size,) or not np.all(np.isfinite(values)):
                raise ValueError(f"saved state {key} must be {size} finite numbers")
        if len(state["inputs"]) != len(INPUTS):
            raise ValueError(f"saved state inputs must be {len(INPUTS)} numbers")
        self.y = np.array(state["y"], dtype=np.float64)
        for key in ("time", "t_grid", "t_anchor", "h", "grid_frequency", "input_time"):
            setattr(self, key, float(state[key]))
        self._prescribed_omega = 0.0 if self.network.excitation == "rolling" else self.grid_frequency
        for name, value in zip(INPUTS, state["inputs"]):
            setattr(self, name, float(value))
        self._evaluate_outputs(np.array(state["y_out"], dtype=np.float64))
        shapes = {
            "cycle_acc": self.cycle_acc.shape,
            "cycle_glob": self.cycle_glob.shape,
            "cycle_out": self.cycle_out.shape,
        }
        if all(np.shape(state.get(key)) == shape for key, shape in shapes.items()):
            for key in shapes:
                getattr(self, key)[...] = np.asarray(state[key], dtype=np.float64)
        else:  # a state saved without cycle statistics: a new cycle starts here
            self._restart_cycles()


def saved_kernel_state(saved: bytes) -> list[float]:
    """The kernel state [q, q', phi] in a serialized FMU state of the gear-set FMU (JSON, the
    slave's state with the co-simulation model's ``get_state`` under "model"); [] if the
    instance had no model yet."""
    import json

    model = json.loads(saved.decode("utf-8")).get("model")
    return CoSimModel.kernel_state_of(model) if model else []
