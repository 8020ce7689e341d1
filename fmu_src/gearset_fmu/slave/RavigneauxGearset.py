"""FMI 2.0 co-simulation slave of the Ravigneaux gear set (pythonfmu).

It declares variables and steps: the variable list, the parameter mapping, the input policy and
the stepping come from the bundled adapter ``gearset_fmu``, the physics from the bundled
``gearset``; the package loader and the pythonfmu workarounds from the bundled bootstrap module
(``gearset_fmu/slave/bootstrap.py``). Every entry point is guarded: a failure is logged as an
error through the FMI logger and the master gets an answer, never an exception.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Initial, Fmi2Status

_KINDS = {"Real": Real, "Integer": Integer, "String": String}
_BOOTSTRAP = "ravigneaux_fmu_bootstrap"


def _load_bootstrap():
    """The bootstrap module bundled beside this script (in the FMU: gearset_fmu/slave/ under the
    resources folder), under its own module name; an import of the same file is reused."""
    here = Path(__file__).resolve().parent
    candidates = (here / "gearset_fmu" / "slave" / "bootstrap.py", here / "bootstrap.py")
    path = next(p for p in candidates if p.is_file())
    loaded = sys.modules.get(_BOOTSTRAP)
    if loaded is not None and Path(loaded.__file__).resolve() == path:
        return loaded
    spec = importlib.util.spec_from_file_location(_BOOTSTRAP, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[_BOOTSTRAP] = module
    spec.loader.exec_module(module)
    return module


_boot = _load_bootstrap()
_boot.FMU_MODULES.add(__name__)
_guarded = _boot.guarded


def _nothing(self, *args):
    return None


def _no_step(self, *args):
    return False


def _unusable_state(self, *args):
    return {"unusable": "the state could not be saved (see the logged error)"}


#: what restoring a saved state replaces (and puts back if the state does not fit)
_RESTORED = (
    "_values",
    "_explicit",
    "_model",
    "_readers",
    "_arena",
    "_read_plans",
    "_real_slots",
    "_dirty",
    "_initialised",
    "_problems",
)
#: at most this many distinct reference lists get a vectorised read plan
_READ_PLANS = 64


def _named(function, name):
    function.__name__ = function.__qualname__ = name  # the name the logged errors give
    return function


def _getter(call, kind, default, convert):
    """An fmi2Get* entry point: one value per reference, ``default`` for one that fails."""

    def get(self, vrs):
        return self._get(call, vrs, kind, default, convert)

    return _guarded(lambda self, vrs: [default] * len(vrs))(_named(get, f"get_{kind.__name__.lower()}"))


def _setter(call, kind):
    """An fmi2Set* entry point: a reference that cannot be set is logged and skipped."""

    def put(self, vrs, values):
        self._put(call, vrs, values, kind)

    return _guarded(_nothing)(_named(put, f"set_{kind.__name__.lower()}"))


class RavigneauxGearset(Fmi2Slave):
    author = "ravigneaux-fmu"
    description = "Nonlinear torsional Ravigneaux compound planetary gear set (backlash, mesh stiffness, TE)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _boot.make_unload_harmless(self.resources, type(self).__name__)
        _boot.keep_ctrl_c_out()
        physics, adapter = _boot.load_bundled_model(self.resources)
        _boot.finalize_at_exit(self.resources, type(self).__name__)  # after the model's imports
        _boot.keep_host_thread_state()
        self._adapter = adapter
        self._iface = adapter.interface
        self._values = {}
        self._model = None
        self._readers = {}
        self._arena = None  # the model's output arena, and per list of references the slots
        self._read_plans = {}  # a vectorised fmi2GetReal reads (see get_real)
        self._real_slots = {}
        self._problems = []
        self._explicit = set()  # inputs and parameters the master has set
        self._dirty = False
        self._initialised = False
        self._fixed = {v.name for v in self._iface.parameters() if v.variability == "fixed"}
        self._hash = adapter.fmu_hash()
        # the slave's source next to the packages (at build time), else this instance's copy: the
        # first-imported module's own file may belong to an extraction deleted since
        folders = (Path(physics.__file__).parent.parent, Path(self.resources or ""), Path(__file__).parent)
        sources = [f / "RavigneauxGearset.py" for f in folders]
        source = next((p for p in sources if p.is_file()), None)
        self.guid = adapter.fmu_uuid(source.read_bytes() if source else b"")  # same sources, same GUID
        period = 2 * 3.141592653589793 / self._iface.variable("mesh_frequency").start
        self.default_experiment = DefaultExperiment(0.0, round(100 * period, 9), round(period / 32, 12))
        for var in self._iface.all_variables():
            self._declare(var)
        if not physics.kernel.HAVE_NUMBA:
            self.log(physics.kernel.INTERPRETED_WARNING, Fmi2Status.warning)

    def _declare(self, var):
        causality = getattr(Fmi2Causality, var.causality)
        variability = getattr(Fmi2Variability, var.variability)
        kwargs = {"causality": causality, "variability": variability, "description": var.description}
        name = var.name
        if var.causality in ("parameter", "input"):
            self._values[name] = var.start
            kwargs["start"] = var.start
            kwargs["getter"] = lambda n=name: self._values[n]
            kwargs["setter"] = lambda v, n=name: self._set(n, v)
        elif var.causality == "calculatedParameter":
            kwargs["initial"] = Fmi2Initial.calculated
            kwargs["getter"] = lambda: self._calculated_output_torque()
        elif name == "model_hash":
            kwargs["getter"] = lambda: self._hash
        elif name == "status_message":
            kwargs["getter"] = lambda: "; ".join(self._problems)
        else:
            kwargs["initial"] = Fmi2Initial.calculated
            default = 0 if var.kind == "Integer" else 0.0
            kwargs["getter"] = lambda n=name, d=default: self._output(n, d)
        self.register_variable(_KINDS[var.kind](name, **kwargs))

    def _set(self, name, value):
        if self._initialised and name in self._fixed:
            self.log(
                f"set {name} = {value!r} rejected: a fixed parameter cannot change after initialisation "
                f"(it stays {self._values[name]!r}; reset the instance to change it)",
                Fmi2Status.error,
            )
            return
        self._values[name] = value
        self._explicit.add(name)
        if self._model is None:
            return
        if not self._initialised:  # outputs read in Initialization Mode: computed afresh
            self._model = None
            self._bind_outputs()
            return
        if name in self._iface.INPUT_ATTRIBUTES:
            self._model.set_input(name, value)
        else:
            self._dirty = True  # a tunable parameter: rebuild the model before the next step

    def _calculated_output_torque(self):
        if self._model is not None:
            return self._model.output_torque_static
        return self._iface.variable("load.output_torque").start

    # --- values by reference: a master's mistake is logged and skipped ------------------------
    def _variables(self, call, vrs, kind):
        """The variables behind ``vrs``; None (and a logged error) for an unknown reference or a
        variable of another type."""
        out = []
        for vr in vrs:
            var = self.vars.get(vr)
            if var is None:
                self.log(
                    f"{call}: value reference {vr} is unknown (this FMU has 0..{len(self.vars) - 1})",
                    Fmi2Status.error,
                )
            elif not isinstance(var, kind):
                self.log(
                    f"{call}: value reference {vr} ({var.name}) is of type {type(var).__name__}, "
                    f"not {kind.__name__}; ignored",
                    Fmi2Status.error,
                )
                var = None
            out.append(var)
        return out

    def _get(self, call, vrs, kind, default, convert):
        values = []
        for var in self._variables(call, vrs, kind):
            try:
                values.append(default if var is None else convert(var.getter()))
            except Exception as exc:  # noqa: BLE001 - one bad read must not be fmi2Fatal
                self.log(f"{call}: {var.name} could not be read: {exc}", Fmi2Status.error)
                values.append(default)
        return values  # always one value per reference: the wrapper reads exactly that many

    def _put(self, call, vrs, values, kind):
        for var, value in zip(self._variables(call, vrs, kind), values):
            if var is None:
                continue
            if var.setter is None:
                self.log(
                    f"{call}: {var.name} (causality {var.causality.name}) cannot be set; ignored",
                    Fmi2Status.error,
                )
                continue
            var.setter(value)

    _get_real = _getter("fmi2GetReal", Real, 0.0, float)

    def get_real(self, vrs):
        """fmi2GetReal: a list of references read before is one vectorised read of the model's
        output arena; anything else (parameters, a first read, a mistake) the general path."""
        plan = self._read_plans.get(tuple(vrs))
        if plan is not None:
            return self._arena.take(plan).tolist()
        values = self._get_real(vrs)
        self._plan_reads(vrs)
        return values

    def _plan_reads(self, vrs) -> None:
        slots = [self._real_slots.get(vr) for vr in vrs]
        if self._arena is not None and None not in slots and len(self._read_plans) < _READ_PLANS:
            self._read_plans[tuple(vrs)] = np.array(slots, dtype=np.intp)

    def _bind_outputs(self) -> None:
        """Output getters and vectorised reads for the current model (none without one)."""
        self._read_plans = {}
        if self._model is None:
            self._readers, self._arena, self._real_slots = {}, None, {}
            return
        self._readers = self._model.readers()
        self._arena = self._model.arena
        slots = self._model.real_slots()
        self._real_slots = {
            vr: slots[var.name]
            for vr, var in self.vars.items()
            if isinstance(var, Real) and var.name in slots
        }

    get_integer = _getter("fmi2GetInteger", Integer, 0, int)
    get_boolean = _getter("fmi2GetBoolean", Boolean, False, bool)
    get_string = _getter("fmi2GetString", String, "", str)
    set_real = _setter("fmi2SetReal", Real)
    set_integer = _setter("fmi2SetInteger", Integer)
    set_boolean = _setter("fmi2SetBoolean", Boolean)
    set_string = _setter("fmi2SetString", String)

    # --- lifecycle -----------------------------------------------------------------------------
    @_guarded(_nothing)
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._start_time = float(start_time)

    # Bad parameters are logged as errors here (pythonfmu offers no fmi2Error), and every doStep
    # then returns fmi2Discard.
    @_guarded(_nothing)
    def exit_initialization_mode(self):
        self._initialised = True
        self._model = self._new_model()
        if self._model is None:
            return
        try:
            self._push_inputs()
            self._model.initialize(getattr(self, "_start_time", 0.0))
            self._bind_outputs()
        except Exception as exc:  # noqa: BLE001 - reported like a parameter problem
            self._fail([f"initialisation failed: {exc}"])

    def _output(self, name, default):
        if not self._readers and not self._initialised:
            self._initial_outputs()
        return self._readers[name]() if self._readers else default

    def _initial_outputs(self):
        """Outputs read in Initialization Mode (FMI 2.0 allows it, and a master may pass them on
        before the first step): from a model initialised with the values set so far. Problems
        are reported at exitInitializationMode, as always."""
        try:
            design, config = self._iface.build_model_inputs(self._values)
            self._model = self._adapter.cosim.CoSimModel(design, config)
            self._push_inputs()
            self._model.initialize(getattr(self, "_start_time", 0.0))
        except Exception:  # noqa: BLE001 - outputs stay at their defaults until then
            self._model = None
        self._bind_outputs()

    def _fail(self, problems):
        self._problems = list(problems)
        self._model = None
        self._bind_outputs()
        for problem in self._problems:
            self.log(problem, Fmi2Status.error)

    def _new_model(self):
        try:
            design, config = self._iface.build_model_inputs(self._values)
            model = self._adapter.cosim.CoSimModel(design, config)
        except Exception as exc:  # noqa: BLE001 - parameter problems, reported one by one
            self._fail(getattr(exc, "problems", [f"{type(exc).__name__}: {exc}"]))
            return None
        self._problems = []
        return model

    def _push_inputs(self):
        self._values.update(self._model.apply_start_inputs(self._values, self._explicit))

    @_guarded(_nothing)
    def terminate(self):
        # the getters are closures over self: break the cycles so the instance is freed while
        # the host still has this FMU's library loaded
        self._model = None
        self._bind_outputs()

    @_guarded(_no_step)
    def do_step(self, current_time, step_size):
        _boot.keep_host_thread_state()  # the master may step from another thread than it instantiated on
        if self._model is None:
            reason = "; ".join(self._problems) or "not initialised"
            self.log(f"doStep refused: invalid parameters: {reason}", Fmi2Status.discard)
            return False
        if self._dirty:
            previous = self._model
            rebuilt = self._new_model()
            if rebuilt is None:  # keep the last valid model; the problems are logged
                self._model = previous
                self._bind_outputs()
                return False
            rebuilt.set_state(previous.get_state())
            self._model, self._dirty = rebuilt, False
            self._bind_outputs()
        try:
            self._model.step(current_time, step_size)
        except Exception as exc:  # noqa: BLE001 - SimulationError, or anything unexpected
            self.log(
                f"step from t = {current_time!r} s by {step_size!r} s discarded: {exc}", Fmi2Status.discard
            )
            return False
        return True

    # --- saved state: parameters, inputs and the complete integrator state ----------------------
    @_guarded(_unusable_state)
    def _get_fmu_state(self):
        model = None if self._model is None else self._model.get_state()
        return {
            "model_hash": self._hash,
            "values": dict(self._values),
            "model": model,
            "dirty": self._dirty,
            "explicit": sorted(self._explicit),
            "initialised": self._initialised,
        }

    @staticmethod
    def _fmu_state_to_bytes(state):
        try:
            return json.dumps(state, allow_nan=True).encode("utf-8")
        except Exception as exc:  # noqa: BLE001 - becomes a state that set_fmu_state rejects
            return json.dumps({"unusable": f"could not be serialised: {exc}"}).encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(state):
        try:
            data = json.loads(bytes(state).decode("utf-8"))
        except Exception as exc:  # noqa: BLE001 - truncated or corrupt bytes
            return {"unusable": f"truncated or corrupt ({type(exc).__name__}: {exc})"}
        return data if isinstance(data, dict) else {"unusable": "not a saved state of this FMU"}

    @_guarded(_nothing)
    def _set_fmu_state(self, state):
        problem = _state_problem(state, set(self._values), self._hash)
        if problem:
            self.log(
                f"fmi2SetFMUstate: saved state rejected, {problem}; the instance keeps its state",
                Fmi2Status.error,
            )
            return
        kept = {name: getattr(self, name) for name in _RESTORED}
        try:
            self._restore(state)
        except Exception as exc:  # noqa: BLE001 - a state that does not fit this model
            for name, value in kept.items():
                setattr(self, name, value)
            self.log(
                f"fmi2SetFMUstate: saved state rejected ({type(exc).__name__}: {exc}); the "
                "instance keeps its state",
                Fmi2Status.error,
            )

    def _restore(self, state):
        self._values = dict(state["values"])
        self._explicit = set(state["explicit"])
        self._initialised = bool(state["initialised"])
        if state["model"] is None:
            self._model = None
            self._bind_outputs()
            return
        model = self._new_model()
        if model is None:
            raise ValueError("its parameters are invalid: " + "; ".join(self._problems))
        model.set_state(state["model"])
        self._model, self._dirty = model, bool(state["dirty"])
        self._bind_outputs()


#: what every saved state holds
_STATE_KEYS = ("model_hash", "values", "model", "dirty", "explicit", "initialised")


def _state_problem(state, names: set, model_hash: str) -> str:
    """Why ``state`` cannot be a saved state of this FMU ('' if it can be)."""
    if not isinstance(state, dict):
        return "not a saved state of this FMU"
    if "unusable" in state:
        return str(state["unusable"])
    missing = [k for k in _STATE_KEYS if k not in state]
    if missing:
        return f"not a saved state of this FMU (no {', '.join(missing)})"
    if state["model_hash"] != model_hash:
        return (
            f"it was saved by another model (model hash {str(state['model_hash'])[:16]}..., this FMU's "
            f"is {model_hash[:16]}...): restore it in the FMU that saved it"
        )
    if not isinstance(state["values"], dict) or set(state["values"]) != names:
        return "its variable values do not belong to this FMU"
    return ""
