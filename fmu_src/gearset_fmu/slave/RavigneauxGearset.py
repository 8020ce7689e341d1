"""FMI 2.0 co-simulation slave of the Ravigneaux gear set (pythonfmu).

It declares the variables and steps. The variable list and parameter mapping come from the
bundled adapter ``gearset_fmu`` (interface), what the master's calls do to the values and the
model from its GearsetInstance (instance), the physics from the bundled ``gearset``; the package
loader, the pythonfmu workarounds and the entry points that never raise from the bundled
``gearset_fmu/slave/bootstrap.py``.

pythonfmu 0.7.0 executes this script's module level again at every fmi2Instantiate, in the
globals of its first import, whose folder may be another, by now deleted, extraction of the FMU;
an exception there makes pythonfmu release a NULL reference and crash the host. So the module
level only defines, and everything is loaded in ``__init__`` from the instance's resources.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Initial, Fmi2Status

_KINDS = {"Real": Real, "Integer": Integer, "String": String}


def _bootstrap(resources):
    """(bootstrap module, the folder it is bundled in): from this instance's resources folder (at
    build time the builder's folder), under a module name unique to the model hash, so an FMU of
    another model in the same process keeps its own."""
    folder = Path(resources or Path(__file__).parent).resolve()
    stamp = folder / "model_hash.txt"
    name = "ravigneaux_fmu_bootstrap_" + (stamp.read_text().strip()[:16] if stamp.is_file() else "source")
    module = sys.modules.get(name)
    if module is None:
        spec = importlib.util.spec_from_file_location(name, folder / "gearset_fmu" / "slave" / "bootstrap.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del sys.modules[name]
            raise
    return module, folder


class RavigneauxGearset(Fmi2Slave):
    author = "ravigneaux-fmu"
    description = "Nonlinear torsional Ravigneaux compound planetary gear set (backlash, mesh stiffness, TE)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        boot, folder = _bootstrap(self.resources)
        physics, adapter = boot.prepare(self, folder)
        iface = adapter.interface
        self._fmu = adapter.instance.GearsetInstance(
            adapter.fmu_hash(), lambda message, severity: self.log(message, getattr(Fmi2Status, severity))
        )
        source = folder / "RavigneauxGearset.py"  # same sources, same GUID
        self.guid = adapter.fmu_uuid(source.read_bytes() if source.is_file() else b"")
        period = 2 * 3.141592653589793 / iface.variable("mesh_frequency").start
        self.default_experiment = DefaultExperiment(0.0, round(100 * period, 9), round(period / 32, 12))
        for var in iface.all_variables():
            self._declare(var)
        if not physics.kernel.HAVE_NUMBA:
            self.log(physics.kernel.INTERPRETED_WARNING, Fmi2Status.warning)
        # pythonfmu makes each FMI call by name on the instance: these entry points answer them
        self._entry_points = boot.EntryPoints(self, self._fmu)
        vars(self).update(self._entry_points.bound())

    def _declare(self, var):
        fmu = self._fmu
        causality = getattr(Fmi2Causality, var.causality)
        variability = getattr(Fmi2Variability, var.variability)
        kwargs = {"causality": causality, "variability": variability, "description": var.description}
        name = var.name
        if var.causality in ("parameter", "input"):
            kwargs["start"] = var.start
            kwargs["getter"] = lambda n=name: fmu.values[n]
            kwargs["setter"] = lambda v, n=name: fmu.set(n, v)
        elif var.causality == "calculatedParameter":
            kwargs["initial"] = Fmi2Initial.calculated
            kwargs["getter"] = fmu.calculated_output_torque
        elif name == "model_hash":
            kwargs["getter"] = lambda: fmu.model_hash
        elif name == "status_message":
            kwargs["getter"] = lambda: "; ".join(fmu.problems)
        else:
            kwargs["initial"] = Fmi2Initial.calculated
            default = 0 if var.kind == "Integer" else 0.0
            kwargs["getter"] = lambda n=name, d=default: fmu.output(n, d)
        self.register_variable(_KINDS[var.kind](name, **kwargs))

    def do_step(self, current_time, step_size):
        """The step (answered by the instance's guarded entry point, see ``__init__``)."""
        return self._entry_points.do_step(current_time, step_size)

    # pythonfmu calls these two on the class: a saved state's bytes are JSON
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
