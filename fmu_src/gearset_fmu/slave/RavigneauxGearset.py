"""FMI 2.0 co-simulation slave of the Ravigneaux gear set (pythonfmu).

It declares variables and steps: the variable list, the parameter mapping, the input policy and
the stepping come from the bundled adapter ``gearset_fmu``, the physics from the bundled
``gearset``. Both are loaded under unique module names, so packages the host already imported
can never stand in for them.

No call from the master may raise: pythonfmu 0.7.0 turns an exception into fmi2Fatal and then
releases its Python references twice when the master frees the instance, which corrupts the
host's heap. Every entry point therefore logs the reason as an error and carries on.
"""

from __future__ import annotations

import _ctypes
import _thread
import ctypes
import functools
import importlib.util
import json
import os
import pkgutil
import shutil
import signal
import sys
import tempfile
import threading
from pathlib import Path

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Initial, Fmi2Status

_KINDS = {"Real": Real, "Integer": Integer, "String": String}
_MODULE = "ravigneaux_fmu_gearset"
_ADAPTER = "ravigneaux_fmu_adapter"
_PACKAGES = ("gearset", "gearset_fmu")


def cache_root() -> Path:
    """Where per-model-hash copies of the package (and numba's compiled kernel) live."""
    if os.environ.get("RAVIGNEAUX_FMU_CACHE"):
        return Path(os.environ["RAVIGNEAUX_FMU_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "ravigneaux-fmu"


def _stable_copy(bundled: Path, digest: str) -> Path:
    """The bundled packages (in folder ``bundled``) copied once into a folder named by their hash:
    numba caches the compiled kernel next to the sources, so every fresh extraction of the same
    model reuses it. ``bundled`` itself if the cache cannot be written."""
    target = cache_root() / digest[:16]
    try:
        if not all((target / name / "__init__.py").exists() for name in _PACKAGES):
            target.parent.mkdir(parents=True, exist_ok=True)
            staging = Path(tempfile.mkdtemp(prefix=".copy-", dir=target.parent))
            for name in _PACKAGES:
                shutil.copytree(bundled / name, staging / name, ignore=shutil.ignore_patterns("__pycache__"))
            shutil.rmtree(target, ignore_errors=True)  # an incomplete copy of an older layout
            try:
                os.rename(staging, target)  # atomic; another process may have won the race
            except OSError:
                shutil.rmtree(staging, ignore_errors=True)
        return target
    except OSError:
        return bundled


def _own_modules(name: str) -> list[str]:
    return [k for k in sys.modules if k == name or k.startswith(name + ".")]


def _import_package(package: Path, name: str):
    loaded = sys.modules.get(name)
    if loaded is not None and Path(loaded.__file__).resolve().parent == package.resolve():
        return loaded
    for key in _own_modules(name):
        del sys.modules[key]  # another copy of this FMU: never mix its submodules in
    spec = importlib.util.spec_from_file_location(
        name, package / "__init__.py", submodule_search_locations=[str(package)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _import_adapter(package: Path, physics):
    """The adapter imports the physics as ``gearset``: while it loads, that name and every
    submodule point at this FMU's copy (imported in full first, so no second copy of a module is
    made), and the host's own ``gearset`` modules, if any, are put back afterwards."""
    for info in pkgutil.walk_packages(physics.__path__, physics.__name__ + "."):
        importlib.import_module(info.name)
    hosts = {k: sys.modules.pop(k) for k in _own_modules("gearset")}
    try:
        for key in _own_modules(physics.__name__):
            sys.modules["gearset" + key[len(physics.__name__) :]] = sys.modules[key]
        return _import_package(package, _ADAPTER)
    finally:
        for key in _own_modules("gearset"):
            del sys.modules[key]
        sys.modules.update(hosts)


def _load_bundled_model(resources=None):
    """(physics, adapter): the bundled gearset as ``ravigneaux_fmu_gearset`` and gearset_fmu as
    ``ravigneaux_fmu_adapter`` (this FMU's own copies, never the host's), from their per-hash
    cache copy when that copy hashes to the bundled model.

    ``resources`` is this instance's resources folder: pythonfmu keeps the first import of this
    slave module, whose own folder may be another (by now deleted) extraction of the FMU."""
    here = Path(resources) if resources and Path(resources, "gearset").is_dir() else Path(__file__).parent
    here = here.resolve()
    stamp = here / "model_hash.txt"
    digest = stamp.read_text().strip() if stamp.exists() else ""
    if digest:
        folder = _stable_copy(here, digest)
        physics = _import_package(folder / "gearset", _MODULE)
        adapter = _import_adapter(folder / "gearset_fmu", physics)
        if adapter.fmu_hash() == digest:
            return physics, adapter
    physics = _import_package(here / "gearset", _MODULE)
    return physics, _import_adapter(here / "gearset_fmu", physics)


def _loaded_library(resources, model_identifier: str):
    """This FMU's library, if the master loaded it from this instance's folder, else None."""
    if not sys.platform.startswith("linux") or not resources:
        return None
    library = Path(resources).parent / "binaries" / "linux64" / f"{model_identifier}.so"
    try:  # PyDLL keeps the GIL: a call must not race another thread's instantiation
        return ctypes.PyDLL(str(library), mode=os.RTLD_NOW | os.RTLD_NOLOAD)
    except OSError:
        return None  # not loaded from there (another master layout): leave it


def _make_unload_harmless(resources, model_identifier: str) -> None:
    """pythonfmu 0.7.0 keeps a handle on the interpreter in a static shared_ptr and releases it
    twice when its library is unloaded (at dlclose, or at exit): the static destructor frees it,
    then the library's unload handler assigns nullptr to the destroyed pointer, which decrements
    a count inside the freed block. That block is a glibc free-list node by then; once it sits
    in the unsorted bin the decrement breaks the list, and the host aborts, "corrupted
    double-linked list". In a host that runs its own Python the handle owns nothing (pythonfmu
    only finalises an interpreter it started), so it is released here, once, through the
    library's own finalizePythonInterpreter, and the unload finds nothing to release. (In a
    host without Python the handle owns the interpreter: see _finalize_at_exit.)"""
    if not sys.orig_argv:
        return
    lib = _loaded_library(resources, model_identifier)
    if lib is None:
        return
    try:
        lib.finalizePythonInterpreter.restype = None
        lib.finalizePythonInterpreter()
    finally:
        _ctypes.dlclose(lib._handle)  # the master alone decides when the library is unloaded


#: the FMU libraries an exit handler points into (hosts without Python)
_KEPT_LIBRARIES: list = []


def _finalize_at_exit(resources, model_identifier: str) -> None:
    """In a host without Python, pythonfmu's static handle owns the interpreter it started, and
    its static destructor finalises it at exit, after the exit handlers of every library loaded
    since, the C++ static destructors of extension modules among them: scipy's _uarray releases
    Python objects there that Py_Finalize then releases again, and the host dies with a
    segmentation fault (after that the double release above would abort it). So the library's
    finalizePythonInterpreter is registered as an exit handler once the model's extension
    modules are loaded. Exit handlers run last-registered first, so the interpreter is finalised
    (on pythonfmu's own interpreter thread) while every library is intact, as in a Python host,
    and the handle is empty when the static destructor and the unload handler run. Registering
    again (every instance) is harmless: later calls find the handle empty. The reference on the
    library is kept so the handler stays mapped; its GNU-unique symbols make it NODELETE anyway."""
    if sys.orig_argv:
        return
    lib = _loaded_library(resources, model_identifier)
    if lib is None:
        return
    libc = ctypes.CDLL(None)
    libc.__cxa_atexit.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    libc.__cxa_atexit.restype = ctypes.c_int
    libc.__cxa_atexit(ctypes.cast(lib.finalizePythonInterpreter, ctypes.c_void_p), None, None)
    _KEPT_LIBRARIES.append(lib)


#: host threads whose Python thread state is kept (hosts without Python)
_HOST_THREADS: set[int] = set()


def _keep_host_thread_state() -> None:
    """In a host without Python, pythonfmu enters Python through PyGILState_Ensure on a thread
    that has no Python thread state, so every FMI call creates one and PyGILState_Release
    deletes it again: about 13 us a call here, twice the cost of a doStep. One more
    PyGILState_Ensure per host thread, never released, keeps that thread's state for the life of
    the process (pythonfmu's release then only hands the GIL back); Py_Finalize clears it with
    the interpreter. A Python host's threads have their own thread states already."""
    if sys.orig_argv:
        return
    thread = threading.get_ident()
    if thread in _HOST_THREADS:
        return
    _HOST_THREADS.add(thread)
    ctypes.pythonapi.PyGILState_Ensure()


def _inside_this_fmu(frame) -> bool:
    while frame is not None:
        if frame.f_globals.get("__name__", "").split(".")[0] in (__name__, _MODULE, _ADAPTER):
            return True
        frame = frame.f_back
    return False


#: a Ctrl-C that arrived inside an FMI call, to be passed on to the host when the call returns
_PENDING_CTRL_C = threading.Event()


def _ctrl_c_outside_this_fmu(signum, frame):
    """SIGINT handler: a KeyboardInterrupt raised inside an FMI call would make pythonfmu return
    fmi2Fatal, so inside one it is deferred until the call has returned to the host."""
    if _inside_this_fmu(frame):
        _PENDING_CTRL_C.set()
        return
    raise KeyboardInterrupt


def _keep_ctrl_c_out() -> None:
    """Install that handler in a Python host whose SIGINT handler is Python's default; a host
    with its own handler, or one that embeds the interpreter, keeps its signal policy."""
    if not sys.orig_argv or signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        return
    try:
        signal.signal(signal.SIGINT, _ctrl_c_outside_this_fmu)
    except ValueError:
        pass  # not the interpreter's main thread: signals are not this thread's to handle


def _guarded(fallback):
    """Run an FMI entry point; any exception is logged as an error and ``fallback(self, *args)``
    is returned instead, so the master gets an answer and the instance stays usable. A Ctrl-C
    that lands in here is handed back to the host, to be raised once this call has returned."""

    def decorate(method):
        @functools.wraps(method)
        def wrapper(self, *args):
            try:
                return method(self, *args)
            except KeyboardInterrupt:
                _PENDING_CTRL_C.set()  # passed on to the host below, once this call returns
                return fallback(self, *args)
            except Exception as exc:  # noqa: BLE001 - an exception here would be fmi2Fatal
                self.log(f"{method.__name__} failed: {type(exc).__name__}: {exc}", Fmi2Status.error)
                return fallback(self, *args)
            finally:
                if _PENDING_CTRL_C.is_set():
                    _PENDING_CTRL_C.clear()
                    # signal it again a moment later, when the host is most likely running its
                    # own code (if not, it is deferred again, and again signalled later)
                    threading.Timer(0.02, _thread.interrupt_main).start()

        return wrapper

    return decorate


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
#: at most this many distinct reference lists get a prepared read plan
_READ_PLANS = 64
#: a plan of at most this many values reads them one by one (cheaper than a gather for a few)
_FEW_VALUES = 4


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
        _make_unload_harmless(self.resources, type(self).__name__)
        _keep_ctrl_c_out()
        physics, adapter = _load_bundled_model(self.resources)
        _finalize_at_exit(self.resources, type(self).__name__)  # after the model's imports
        _keep_host_thread_state()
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
        """fmi2GetReal: a list of references read before is a prepared read of the model's
        output arena; anything else (parameters, a first read, a mistake) the general path."""
        plan = self._read_plans.get(tuple(vrs))
        if plan is not None:
            return plan()
        values = self._get_real(vrs)
        self._plan_reads(vrs)
        return values

    def _plan_reads(self, vrs) -> None:
        slots = [self._real_slots.get(vr) for vr in vrs]
        arena = self._arena
        if arena is None or None in slots or len(self._read_plans) >= _READ_PLANS:
            return
        if len(slots) <= _FEW_VALUES:
            item, few = arena.item, tuple(slots)
            self._read_plans[tuple(vrs)] = lambda: list(map(item, few))
        else:
            gather = np.array(slots, dtype=np.intp)
            self._read_plans[tuple(vrs)] = lambda: arena.take(gather).tolist()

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
        _keep_host_thread_state()  # the master may step from another thread than it instantiated on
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
