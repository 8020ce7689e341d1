"""FMI 2.0 co-simulation slave of the Ravigneaux gear set (pythonfmu).

It only declares variables and steps: the variable list, the parameter mapping and all physics
come from the bundled ``gearset`` package, which is loaded from this FMU's resources under a
unique module name, so a ``gearset`` the host already imported can never stand in for it.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Initial, Fmi2Status

_KINDS = {"Real": Real, "Integer": Integer, "String": String}


def _load_bundled_model(resources=None):
    """Import resources/gearset as ``ravigneaux_fmu_gearset`` (its own copy, never the host's).

    ``resources`` is this instance's resources folder: pythonfmu keeps the first import of this
    slave module, whose own folder may be another (by now deleted) extraction of the FMU."""
    name = "ravigneaux_fmu_gearset"
    here = Path(resources) if resources and Path(resources, "gearset").is_dir() else Path(__file__).parent
    package = here.resolve() / "gearset"
    loaded = sys.modules.get(name)
    if loaded is not None and Path(loaded.__file__).resolve().parent == package:
        return loaded
    for key in [k for k in sys.modules if k == name or k.startswith(name + ".")]:
        del sys.modules[key]  # another extraction of this FMU: never mix its submodules in
    spec = importlib.util.spec_from_file_location(
        name, package / "__init__.py", submodule_search_locations=[str(package)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


class RavigneauxGearset(Fmi2Slave):
    author = "ravigneaux-fmu"
    description = "Nonlinear torsional Ravigneaux compound planetary gear set (backlash, mesh stiffness, TE)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        gs = _load_bundled_model(self.resources)
        self._gs = gs
        self._iface = gs.fmu_interface
        self._values = {}
        self._model = None
        self._readers = {}
        self._problems = []
        self._explicit = set()  # inputs and parameters the master has set
        self._dirty = False
        self._hash = gs.report.model_hash()
        slave_source = Path(gs.__file__).parent.parent / "RavigneauxGearset.py"
        extra = slave_source.read_bytes() if slave_source.exists() else Path(__file__).read_bytes()
        self.guid = gs.report.model_uuid(extra)  # same sources, same GUID
        period = 2 * 3.141592653589793 / self._iface.inputs()[0].start
        self.default_experiment = DefaultExperiment(0.0, round(100 * period, 9), round(period / 32, 12))
        for var in self._iface.all_variables():
            self._declare(var)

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
            kwargs["getter"] = lambda n=name, d=default: self._readers[n]() if self._readers else d
        self.register_variable(_KINDS[var.kind](name, **kwargs))

    def _set(self, name, value):
        self._values[name] = value
        self._explicit.add(name)
        if self._model is None:
            return
        if name in self._iface.INPUT_ATTRIBUTES:
            setattr(self._model, self._iface.INPUT_ATTRIBUTES[name], float(value))
            self._model.input_time = self._model.time
        else:
            self._dirty = True  # a tunable parameter: rebuild the model before the next step

    def _calculated_output_torque(self):
        if self._model is not None:
            return self._model.output_torque_static
        return self._iface.parameters()[-1].start

    # --- lifecycle -----------------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._start_time = float(start_time)

    # pythonfmu 0.7.0 turns any exception into fmi2Fatal, and a master that then calls
    # fmi2FreeInstance (as masters do) corrupts the host process. So no callback raises: bad
    # parameters are logged as errors here, and every doStep then returns fmi2Discard.
    def exit_initialization_mode(self):
        self._model = self._new_model()
        if self._model is None:
            return
        try:
            self._push_inputs()
            self._model.initialize(getattr(self, "_start_time", 0.0))
            self._readers = self._model.readers()
        except Exception as exc:  # noqa: BLE001 - never let an exception reach pythonfmu
            self._fail([f"initialisation failed: {exc}"])

    def _fail(self, problems):
        self._problems = list(problems)
        self._model, self._readers = None, {}
        for problem in self._problems:
            self.log(problem, Fmi2Status.error)

    def _new_model(self):
        try:
            design, config = self._iface.build_model_inputs(self._values)
            model = self._gs.cosim.CoSimModel(design, config)
        except Exception as exc:  # noqa: BLE001 - parameter problems, reported one by one
            self._fail(getattr(exc, "problems", [f"{type(exc).__name__}: {exc}"]))
            return None
        self._problems = []
        return model

    def _push_inputs(self):
        # torque inputs the master never set follow the parameters' static load case
        if "input_flange.tau" not in self._explicit:
            self._values["input_flange.tau"] = self._model.design.input_torque
        if "output_flange.tau" not in self._explicit:
            self._values["output_flange.tau"] = self._model.output_torque_static
        for name, attribute in self._iface.INPUT_ATTRIBUTES.items():
            setattr(self._model, attribute, float(self._values[name]))

    def terminate(self):
        # the getters are closures over self: break the cycles so the instance is freed while
        # the host still has this FMU's library loaded (a later garbage collection after the
        # library is unloaded could otherwise crash the host)
        self._readers, self._model = {}, None

    def do_step(self, current_time, step_size):
        if self._model is None:
            reason = "; ".join(self._problems) or "not initialised"
            self.log(f"doStep refused: invalid parameters: {reason}", Fmi2Status.discard)
            return False
        if self._dirty:
            previous = self._model
            rebuilt = self._new_model()
            if rebuilt is None:  # keep the last valid model; the problems are logged
                self._model, self._readers = previous, previous.readers()
                return False
            rebuilt.set_state(previous.get_state())
            self._model, self._dirty = rebuilt, False
            self._readers = self._model.readers()
        try:
            self._model.step(current_time, step_size)
        except Exception as exc:  # noqa: BLE001 - SimulationError, or anything unexpected
            self.log(
                f"step from t = {current_time!r} s by {step_size!r} s discarded: {exc}", Fmi2Status.discard
            )
            return False
        return True

    # --- saved state: parameters, inputs and the complete integrator state ----------------------
    def _get_fmu_state(self):
        model = None if self._model is None else self._model.get_state()
        return {"values": dict(self._values), "model": model, "dirty": self._dirty,
                "explicit": sorted(self._explicit)}  # fmt: skip

    def _set_fmu_state(self, state):
        self._values = dict(state["values"])
        self._explicit = set(state.get("explicit", ()))
        if state["model"] is None:
            self._model, self._readers = None, {}
            return
        self._model = self._new_model()
        if self._model is None:
            return
        self._model.set_state(state["model"])
        self._dirty = state["dirty"]
        self._readers = self._model.readers()
