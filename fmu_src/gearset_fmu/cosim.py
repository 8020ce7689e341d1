"""Co-simulation stepping of a Ravigneaux set: inputs, a fixed internal grid, outputs, state.

This is what the FMU slave drives; it holds no FMI code. The internal step grid is anchored in
time and does not depend on the communication step: a communication point between grid points
is reached by a partial step that is not committed, so the committed trajectory is the same for
any communication step size (bit for bit at grid points, with constant inputs).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from gearset import problems
from gearset.arena import dims_of, float_starts, float_views
from gearset.assembly import GearSystem, assemble
from gearset.cosim_setup import (
    CARRY,
    MODEL,
    SETUP_OK,
    SETUP_TEXTS,
    STATIC_STATE,
    compiled_arena_lengths,
    compiled_cosim_call,
)
from gearset.cycles import (
    ACC_ROWS,
    CG_COUNT,
    CG_END_TIME,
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
)
from gearset.errors import ParameterError, SimulationError
from gearset.jit import bound_call
from gearset.kernel import entry_point
from gearset.layout import STATUS_OK
from gearset.network import GearNetwork
from gearset.presets.ravigneaux import CENTRAL, RavigneauxDesign, member_names, mesh_names
from gearset.scales import scales
from gearset.setup_vector import pack as setup_vector_pack
from gearset.simulate import Simulator, StepPolicy
from gearset.statics import STATIC_FAILURE
from gearset.stepper import (
    BAD_MESH_FREQ,
    BAD_STEP,
    BUF_MESH,
    C_BAD_STEP,
    C_GRID_FREQ,
    C_H,
    C_INPUT_TIME,
    C_INPUTS,
    C_MESH_READY,
    C_OMEGA,
    C_T_ANCHOR,
    C_T_GRID,
    C_TIME,
    C_ZERO,
    STATUS_BAD_INPUT,
    STATUS_TIME,
    grid_step,
    views,
)
from gearset.stepper import CYCLE_COUNT_OFF as STEPPER_CYCLE_COUNT_OFF

FLANGE_MODES = ("torque", "motion")
CYCLE_STATISTICS_MODES = ("on", "off")
#: cycle.count when the statistics are off
CYCLE_COUNT_OFF = int(STEPPER_CYCLE_COUNT_OFF)
#: FMI input variable -> CoSimModel attribute
INPUT_ATTRIBUTES = {
    "mesh_frequency": "mesh_frequency", "input_flange.tau": "input_torque",
    "input_flange.phi": "input_angle", "input_flange.w": "input_speed",
    "output_flange.tau": "output_torque", "output_flange.phi": "output_angle",
    "output_flange.w": "output_speed",
}  # fmt: skip
#: the co-simulation inputs (attributes of CoSimModel, SI) and their meaning, in the order of
#: gearset.stepper.C_INPUTS
INPUTS = {
    "mesh_frequency": "prescribed mesh frequency, rad/s",
    "input_torque": "torque on the input flange, N m",
    "output_torque": "torque on the output flange, N m",
    "input_angle": "input flange base angle, rad",
    "input_speed": "input flange base speed, rad/s",
    "output_angle": "output flange base angle, rad",
    "output_speed": "output flange base speed, rad/s",
}
#: FMI input variable -> its index in gearset.stepper.C_INPUTS (the order of INPUTS)
INPUT_INDEX = {name: list(INPUTS).index(attr) for name, attr in INPUT_ATTRIBUTES.items()}
#: the clock and grid state of CoSimModel (attribute -> control scalar, meaning)
CLOCK = {
    "time": (C_TIME, "communication time, s"),
    "t_grid": (C_T_GRID, "last committed grid point, s"),
    "t_anchor": (C_T_ANCHOR, "the grid's anchor, s"),
    "h": (C_H, "internal grid step, s (0: not laid yet)"),
    "grid_frequency": (C_GRID_FREQ, "mesh frequency the grid was laid for, rad/s"),
    "input_time": (C_INPUT_TIME, "when the inputs were last set, s"),
}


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
    cycle_statistics: "on": the per-mesh-cycle statistics are kept (gearset.cycles); "off": they
        are not computed (their outputs read NaN, the cycle count -1) and a step costs less.
    """

    input_flange: Flange = Flange()
    output_flange: Flange = Flange()
    policy: StepPolicy = StepPolicy()
    max_mesh_frequency: float = 0.0
    initial_input_speed: float = 0.0
    cycle_statistics: str = "on"

    def problems(self) -> list[str]:
        """Every problem of the options, in words (gearset.problems: the checks the native FMU
        runs too)."""
        values = option_values(self)
        return problems.render(problems.records(setup_vector_pack(values, complete=False), "options"), values)


def option_values(config: CoSimConfig) -> dict[str, Any]:
    """The co-simulation options by set-up vector entry (gearset.setup_vector)."""
    values = {}
    for name in ("input_flange", "output_flange"):
        flange = getattr(config, name)
        values.update({f"{name}.{f.name}": getattr(flange, f.name) for f in dataclasses.fields(flange)})
    values.update(
        {f"policy.{f.name}": getattr(config.policy, f.name) for f in dataclasses.fields(config.policy)}
    )
    for name in ("max_mesh_frequency", "initial_input_speed", "cycle_statistics"):
        values[name] = getattr(config, name)
    return values


def setup_vector(design: RavigneauxDesign, config: CoSimConfig) -> np.ndarray:
    """The set-up vector (gearset.setup_vector) of a design and a configuration."""
    values = {f.name: getattr(design, f.name) for f in dataclasses.fields(design)}
    return setup_vector_pack({**values, **option_values(config)})


def cosim_network(
    design: RavigneauxDesign, config: CoSimConfig, network: GearNetwork | None = None
) -> GearNetwork:
    """The design's network (``network``, if built already) with motion-driven flanges turned
    into shafts to a driven base."""
    network = network or design.network()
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


def _control(index: int, doc: str, feeds_outputs: bool = False) -> property:
    """A float attribute kept in the bound control scalars (see gearset.stepper); setting an
    input (``feeds_outputs``) refreshes the outputs that follow it directly (shaft torques)."""

    def get(self) -> float:
        return float(self._ctrl[index])

    def put(self, value: float) -> None:
        self._ctrl[index] = value
        if feeds_outputs:
            self._feedthrough(self._reals, self._ints)

    return property(get, put, doc=doc)


def _with_controls(cls):
    """The CLOCK entries and the INPUTS as properties over the control scalars."""
    for name, (index, doc) in CLOCK.items():
        setattr(cls, name, _control(index, doc))
    for (name, doc), index in zip(INPUTS.items(), C_INPUTS):
        setattr(cls, name, _control(index, f"input: {doc}", feeds_outputs=True))
    return cls


@_with_controls
class CoSimModel:
    """One co-simulated gear set. Inputs are plain attributes (``INPUTS``, SI units), as are
    the clock and grid state (``CLOCK``).

    Call order: construct (the design and configuration are validated, every problem listed);
    set the inputs; ``initialize(start_time)`` once (static equilibrium, the internal grid);
    then ``step(t, h)`` from the current communication time ``t`` only, as often as needed,
    with inputs changed between steps at will. ``outputs()`` (or the per-name ``readers()``,
    which stay valid across steps) read the state at the current communication time;
    ``real_slots()`` says where each Real output sits in ``arena`` for vectorised reads.
    ``get_state`` / ``set_state`` save and restore everything after ``initialize``; a model
    built from the same design and configuration accepts the saved state.

    Everything the compiled step reads or writes is bound once in two arrays (gearset.stepper),
    so a step passes two arrays and two floats and allocates nothing."""

    def __init__(
        self, design: RavigneauxDesign, config: CoSimConfig = CoSimConfig(), backend: str | None = None
    ) -> None:
        problems = list(design.problems()) + config.problems()
        if problems:
            raise ParameterError(problems, "FMU parameters")
        self.design = design
        self.config = config
        self.backend = backend
        fixed = design.fixed
        self.coordinates = tuple(m for m in member_names(design.n_planets) if m != fixed)
        self.mesh_names = mesh_names(design.n_planets)
        self._dostep = entry_point("cosim_dostep", backend)
        self._outputs_at = entry_point("cosim_outputs", backend)
        self._feedthrough = entry_point("cosim_feedthrough", backend)
        self._start = entry_point("cosim_start", backend)
        self._set_input = entry_point("cosim_set_input", backend)
        self._input_problems = entry_point("cosim_input_problems", backend)
        # the arenas, built by the compiled set-up the native FMU runs (gearset.cosim_setup)
        self.setup_vector = setup_vector(design, config)
        n_reals, n_ints = compiled_arena_lengths(self.setup_vector)
        self._reals, self._ints = np.zeros(n_reals), np.zeros(n_ints, dtype=np.int64)
        status, self.output_torque_static = self._setup(MODEL)
        if status != SETUP_OK:
            raise ParameterError([SETUP_TEXTS[status]], "FMU parameters")
        self._run = bound_call(self._dostep, (self._reals, self._ints), (0.0, 0.0))
        self.arena = self._reals  # read-only for callers: outputs at real_slots()
        bound = views(self._reals, self._ints)
        self._ctrl, self._y = bound.ctrl, bound.y
        m = len(self.mesh_names)
        self._buf = bound.buf
        # where each piece sits: gearset.arena's table (every segment's start in the arena)
        self._at = float_starts(*dims_of(self._ints))
        segments = float_views(self._reals, self._ints)
        blocks = {name: getattr(segments, f"buf_{name}") for name in BUF_MESH}
        self._y_out, self.deriv = segments.buf_y_out, segments.buf_deriv
        self.delta, self.delta_rate = blocks["delta"], blocks["delta_rate"]
        self.stiffness, self.force = blocks["stiffness"], blocks["force"]
        self._blocks = blocks
        self._in = self._coordinate(design.input_member)
        self._out = self._coordinate(design.output_member)
        # mesh-cycle statistics (gearset.cycles): running sums, last cycle, global entries
        self._cycles = bound.cyc
        self._acc = bound.acc
        self.cycle_acc = bound.acc.reshape((ACC_ROWS, m))
        self.cycle_out = bound.out.reshape((m, OUT_COLUMNS))
        self.cycle_glob = bound.glob

    # --- the same model as Python objects (for analysis beside the co-simulation) ---------------
    @cached_property
    def network(self) -> GearNetwork:
        """The design's network with the motion-driven flanges as shafts (cosim_network)."""
        return cosim_network(self.design, self.config)

    @cached_property
    def system(self) -> GearSystem:
        return assemble(self.network, require_equilibrium=False)

    @cached_property
    def scales(self):
        return scales(self.network)

    @cached_property
    def sim(self) -> Simulator:
        return Simulator(self.system, self.backend)

    @property
    def y(self) -> np.ndarray:
        """The committed grid state [q, q', phi] (a view: copy it to keep it)."""
        return self._y

    @y.setter
    def y(self, value) -> None:
        self._y[:] = value
        self._ctrl[C_MESH_READY] = 0.0  # the kept mesh state is another state's

    def _coordinate(self, member: str) -> int | None:
        return self.coordinates.index(member) if member in self.coordinates else None

    # --- lifecycle -----------------------------------------------------------------------------
    def place_static_state(self) -> None:
        """The set-up of initialisation: the static equilibrium under the mean load, turning
        at the initial rigid-body speed, as the committed state."""
        status, residual = self._setup(STATIC_STATE)
        if status != SETUP_OK:
            raise SimulationError(STATIC_FAILURE.format(residual=residual))

    def initialize(self, start_time: float) -> None:
        """Static equilibrium under the mean load, turning at the initial rigid-body speed; the
        clock, outputs and a new mesh cycle from there (gearset.stepper.cosim_start)."""
        self.place_static_state()
        self._start(self._reals, self._ints, float(start_time))

    def set_input(self, name: str, value: float) -> None:
        """Set the input of FMI variable ``name`` (interface.INPUT_ATTRIBUTES); a base angle of a
        motion-driven flange is extrapolated from this moment on."""
        self._set_input(self._reals, self._ints, INPUT_INDEX[name], float(value))

    def apply_start_inputs(self, values: dict[str, Any], explicit: set[str]) -> dict[str, float]:
        """Set the inputs at initialisation from ``values`` (FMI name -> value, SI): a torque
        input the master never set (not in ``explicit``) follows the design's static load
        case. Returns the inputs as set, by FMI name."""
        applied = {name: float(values[name]) for name in INPUT_ATTRIBUTES}
        if "input_flange.tau" not in explicit:
            applied["input_flange.tau"] = float(self.design.input_torque)
        if "output_flange.tau" not in explicit:
            applied["output_flange.tau"] = float(self.output_torque_static)
        for name, value in applied.items():
            self.set_input(name, value)
        return applied

    # --- stepping ------------------------------------------------------------------------------
    def _grid_step(self) -> float:
        """The internal step the next step lays its grid with (at the current inputs)."""
        return grid_step(self._ctrl)

    def _omega(self) -> float:
        """The prescribed mesh frequency; in rolling mode the phase follows the motion alone."""
        return 0.0 if self.design.excitation == "rolling" else float(self.mesh_frequency)

    def check_inputs(self, step_size: float = 1.0) -> list[str]:
        """Every problem the compiled step finds in the inputs as set and a communication step
        of ``step_size`` s (gearset.stepper.input_problems), one line each."""
        bad = self._input_problems(self._reals, self._ints, step_size)
        names = {k: name for name, k in INPUT_INDEX.items()}
        values = self.input_values()
        out = [
            f"input {names[k]} = {values[k]!r} is not finite" for k in range(len(values)) if bad & (1 << k)
        ]
        if bad & BAD_MESH_FREQ:
            out.append(f"input mesh_frequency = {self.mesh_frequency!r}: must be >= 0")
        if bad & BAD_STEP:
            out.append(f"communication step {step_size!r} s: must be > 0")
        return out

    def input_values(self) -> list[float]:
        """The inputs, in the order of ``INPUTS``."""
        return [getattr(self, name) for name in INPUTS]

    def step(self, current_time: float, step_size: float) -> None:
        """Advance from ``current_time`` (the model's time, to TIME_TOLERANCE) by ``step_size``
        seconds. Raises SimulationError (state unchanged) on another time, bad inputs or a
        non-finite state."""
        status = self._run(current_time, step_size)
        if status != STATUS_OK:
            self.refused(status, current_time, step_size)

    def stepper(self) -> Callable[[float, float], int]:
        """The compiled step on this model's arenas as one call (current_time, step_size) ->
        status: what ``step`` does, without its check; STATUS_OK, or another status for
        ``refused`` (the model is then unchanged)."""
        return self._run

    def refused(self, status: int, current_time: float, step_size: float) -> None:
        """Raise the SimulationError of a step from ``current_time`` by ``step_size`` that the
        compiled step answered with ``status`` (not STATUS_OK)."""
        if status == STATUS_TIME:
            now = self.time
            side = "behind" if current_time < now else "ahead of"
            raise SimulationError(
                f"currentCommunicationPoint = {current_time!r} s is {side} the FMU's time {now!r} s; "
                "continue from the last communication point, or restore a saved state first",
                current_time,
                "time",
            )
        if status == STATUS_BAD_INPUT:
            raise SimulationError("; ".join(self.check_inputs(step_size)), current_time, "inputs")
        when = self.t_grid + self._ctrl[C_BAD_STEP] * self.h
        raise SimulationError(
            f"the state became non-finite near t = {when:.9g} s; the instance keeps its state "
            f"at t = {self.t_grid:.9g} s",
            when,
            "state",
        )

    def _evaluate_outputs(self, state: np.ndarray) -> None:
        """Fill the output buffers at ``state`` (no step)."""
        self._outputs_at(self._reals, self._ints, np.array(state, dtype=np.float64), self._omega())

    # --- outputs -------------------------------------------------------------------------------
    def real_slots(self) -> dict[str, int]:
        """Index in ``arena`` of every Real output, keyed like the FMU variables: a read of
        output X at the current communication time is ``arena[real_slots()[X]]``."""
        n, at = len(self.coordinates), self._at
        y_out, deriv = at.buf_y_out, at.buf_deriv  # the state [q, q', phi] and its derivative
        out = {"mesh_phase": y_out + 2 * n, "mesh_rate": deriv + 2 * n}
        for member in CENTRAL:
            i = self._coordinate(member)
            slots = (C_ZERO,) * 3 if i is None else (y_out + i, y_out + n + i, deriv + n + i)
            for q, slot in zip(("phi", "w", "a"), slots):
                out[f"{member}.{q}"] = slot
        for k, name in enumerate(self.mesh_names):
            for q in ("delta", "delta_bar", "force", "te"):
                out[f"{name}.{q}"] = getattr(at, f"buf_{q}") + k
        for k, name in enumerate(self.mesh_names):
            for stat, col in CYCLE_COLUMNS.items():
                out[f"{name}.cycle.{stat}"] = at.cyc_out + k * OUT_COLUMNS + col
        out["cycle.end_time"] = at.cyc_glob + CG_END_TIME
        out["input_flange.shaft_torque"] = at.buf_shaft_torque
        out["output_flange.shaft_torque"] = at.buf_shaft_torque + 1
        return out

    def integer_slots(self) -> dict[str, int]:
        """Index in ``arena`` of every Integer output (kept as a float there), keyed like the FMU
        variables: a read of output X is ``int(arena[integer_slots()[X]])``."""
        at = self._at
        out = {f"{name}.contact": at.buf_contact + k for k, name in enumerate(self.mesh_names)}
        out["cycle.count"] = at.cyc_glob + CG_COUNT
        return out

    def readers(self) -> dict[str, Any]:
        """Zero-argument callables returning each output at the current communication time,
        keyed like the FMU variables; they read the buffers the last step filled."""
        arena = self._reals
        out: dict[str, Any] = {name: (lambda i=i: float(arena[i])) for name, i in self.real_slots().items()}
        out.update({name: (lambda i=i: int(arena[i])) for name, i in self.integer_slots().items()})
        return out

    def outputs(self) -> dict[str, Any]:
        """All outputs at the current communication time."""
        return {name: read() for name, read in self.readers().items()}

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

    def carry_state_from(self, previous: CoSimModel) -> None:
        """Continue from where ``previous`` (a model of the same structure, before a tunable
        parameter changed) is, with this model's data (gearset.cosim_setup.cosim_carry_state,
        which the native FMU runs too)."""
        compiled_cosim_call(
            self.setup_vector, self._reals, self._ints, previous._reals, previous._ints, CARRY
        )

    def _setup(self, what: int) -> tuple[int, float]:
        r, i = self._reals, self._ints
        return compiled_cosim_call(self.setup_vector, r, i, r, i, what)

    @staticmethod
    def kernel_state_of(state: dict[str, Any]) -> list[float]:
        """The kernel state [q, q', phi] at the communication time in a ``get_state`` dict."""
        return list(state["y_out"])

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a ``get_state`` result. Raises ValueError (nothing changed) if it does not fit
        this model: the compiled kernel does not check array sizes."""
        size = 2 * len(self.coordinates) + 1
        for key in ("y", "y_out"):
            values = np.asarray(state[key], dtype=np.float64)
            if values.shape != (size,) or not np.all(np.isfinite(values)):
                raise ValueError(f"saved state {key} must be {size} finite numbers")
        if len(state["inputs"]) != len(INPUTS):
            raise ValueError(f"saved state inputs must be {len(INPUTS)} numbers")
        shapes = {
            "cycle_acc": self.cycle_acc.shape,
            "cycle_glob": self.cycle_glob.shape,
            "cycle_out": self.cycle_out.shape,
        }
        for key, shape in shapes.items():
            if np.shape(state.get(key)) != shape:
                raise ValueError(f"saved state {key} must be {shape[0]} x {shape[1]} numbers")
        self.y = np.array(state["y"], dtype=np.float64)
        for key in ("time", "t_grid", "t_anchor", "h", "grid_frequency", "input_time"):
            setattr(self, key, float(state[key]))
        self._ctrl[C_OMEGA] = 0.0 if self.design.excitation == "rolling" else self.grid_frequency
        for name, value in zip(INPUTS, state["inputs"]):
            setattr(self, name, float(value))
        self._evaluate_outputs(np.array(state["y_out"], dtype=np.float64))
        for key in shapes:
            getattr(self, key)[...] = np.asarray(state[key], dtype=np.float64)


def saved_kernel_state(saved: bytes) -> list[float]:
    """The kernel state [q, q', phi] in a serialized FMU state of the gear-set FMU (JSON, the
    slave's state with the co-simulation model's ``get_state`` under "model"); [] if the
    instance had no model yet."""
    import json

    model = json.loads(saved.decode("utf-8")).get("model")
    return CoSimModel.kernel_state_of(model) if model else []
