"""What the gear-set FMU's slave needs before and around its model: the loader of the bundled
packages, the workarounds that keep a pythonfmu 0.7.0 FMU from harming its host, and the FMI
entry points, which never raise. Bundled in the FMU (gearset_fmu/slave/) and loaded by the slave
from its instance's resources folder under a name unique to the model hash.

- Loader: the bundled gearset and gearset_fmu are imported under unique module names
  (``_MODULE``, ``_ADAPTER``), from a per-model-hash copy where numba keeps the compiled kernel,
  so packages the host already imported can never stand in for them.
- No call from the master may raise: pythonfmu 0.7.0 turns an exception into fmi2Fatal and then
  releases its Python references twice when the master frees the instance, which corrupts the
  host's heap. ``_guarded`` logs the reason as an error and returns a fallback instead, and a
  master's wrong value reference is logged and skipped.
- The interpreter handle pythonfmu releases twice at unload, the exit order in hosts without
  Python, per-call thread states, and Ctrl-C inside an FMI call: see each function.
"""

from __future__ import annotations

import _ctypes
import _thread
import ctypes
import functools
import importlib.util
import inspect
import os
import pkgutil
import shutil
import signal
import sys
import tempfile
import threading
from pathlib import Path

import numpy as np
from pythonfmu import Boolean, Integer, Real, String
from pythonfmu.enums import Fmi2Status

_MODULE = "ravigneaux_fmu_gearset"
_ADAPTER = "ravigneaux_fmu_adapter"
_PACKAGES = ("gearset", "gearset_fmu")
#: top-level names of this FMU's modules (the slave's is added when it is prepared)
_FMU_MODULES = {_MODULE, _ADAPTER, __name__}
#: at most this many distinct reference lists get a prepared read plan
_READ_PLANS = 64
#: a plan of at most this many values reads them one by one (cheaper than a gather for a few)
_FEW_VALUES = 4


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


def import_package(package: Path, name: str):
    """The package in folder ``package`` imported as ``name`` (a module of that name from another
    folder is dropped first, with its submodules)."""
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
        return import_package(package, _ADAPTER)
    finally:
        for key in _own_modules("gearset"):
            del sys.modules[key]
        sys.modules.update(hosts)


def _load_bundled_model(here: Path):
    """(physics, adapter): the bundled gearset as ``ravigneaux_fmu_gearset`` and gearset_fmu as
    ``ravigneaux_fmu_adapter`` from the FMU's resources folder ``here`` (this FMU's own copies,
    never the host's), from their per-hash cache copy when that copy hashes to the bundled model."""
    stamp = here / "model_hash.txt"
    digest = stamp.read_text().strip() if stamp.exists() else ""
    if digest:
        folder = _stable_copy(here, digest)
        physics = import_package(folder / "gearset", _MODULE)
        adapter = _import_adapter(folder / "gearset_fmu", physics)
        if adapter.fmu_hash() == digest:
            return physics, adapter
    physics = import_package(here / "gearset", _MODULE)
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
#: the host embeds the interpreter (it has no command line of its own)
_HOST_WITHOUT_PYTHON = not sys.orig_argv


def keep_host_thread_state() -> None:
    """In a host without Python, pythonfmu enters Python through PyGILState_Ensure on a thread
    that has no Python thread state, so every FMI call creates one and PyGILState_Release
    deletes it again: about 13 us a call here, twice the cost of a doStep. One more
    PyGILState_Ensure per host thread, never released, keeps that thread's state for the life of
    the process (pythonfmu's release then only hands the GIL back); Py_Finalize clears it with
    the interpreter. A Python host's threads have their own thread states already."""
    if not _HOST_WITHOUT_PYTHON:
        return
    thread = threading.get_ident()
    if thread in _HOST_THREADS:
        return
    _HOST_THREADS.add(thread)
    ctypes.pythonapi.PyGILState_Ensure()


def _inside_this_fmu(frame) -> bool:
    while frame is not None:
        if frame.f_globals.get("__name__", "").split(".")[0] in _FMU_MODULES:
            return True
        frame = frame.f_back
    return False


#: a Ctrl-C that arrived inside an FMI call, to be passed on to the host when the call returns
#: (a list, not an Event: every entry point checks it, and a list's truth costs no call)
_PENDING_CTRL_C: list[bool] = []


def _ctrl_c_outside_this_fmu(signum, frame):
    """SIGINT handler: a KeyboardInterrupt raised inside an FMI call would make pythonfmu return
    fmi2Fatal, so inside one it is deferred until the call has returned to the host."""
    if _inside_this_fmu(frame):
        _PENDING_CTRL_C.append(True)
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
    that lands in here is handed back to the host, to be raised once this call has returned.
    A method of two arguments (doStep's) gets a wrapper of two: packing ``*args`` would cost
    as much as the rest of the guard."""

    def decorate(method):
        def failed(self, exc, args):
            if isinstance(exc, KeyboardInterrupt):
                _PENDING_CTRL_C.append(True)  # passed on to the host below, once this call returns
            elif isinstance(exc, Exception):  # an exception here would be fmi2Fatal
                self.log(f"{method.__name__} failed: {type(exc).__name__}: {exc}", Fmi2Status.error)
            else:
                raise exc
            return fallback(self, *args)

        def wrapper(self, *args):
            try:
                return method(self, *args)
            except BaseException as exc:  # noqa: BLE001 - see failed
                return failed(self, exc, args)
            finally:
                if _PENDING_CTRL_C:
                    _hand_back_ctrl_c()

        def wrapper2(self, a, b):
            try:
                return method(self, a, b)
            except BaseException as exc:  # noqa: BLE001 - see failed
                return failed(self, exc, (a, b))
            finally:
                if _PENDING_CTRL_C:
                    _hand_back_ctrl_c()

        two = method.__code__.co_argcount == 3 and not method.__code__.co_flags & inspect.CO_VARARGS
        return functools.wraps(method)(wrapper2 if two else wrapper)

    return decorate


def _hand_back_ctrl_c() -> None:
    """A Ctrl-C deferred during an FMI call is signalled again a moment later, when the host is
    most likely running its own code (if not, it is deferred again, and again signalled later)."""
    _PENDING_CTRL_C.clear()
    threading.Timer(0.02, _thread.interrupt_main).start()


def prepare(slave, folder: Path):
    """The workarounds, in the order they need, around loading this FMU's model from its
    resources folder ``folder``: (physics, adapter)."""
    _FMU_MODULES.add(type(slave).__module__.split(".")[0])
    identifier = type(slave).__name__
    _make_unload_harmless(slave.resources, identifier)
    _keep_ctrl_c_out()
    physics, adapter = _load_bundled_model(folder)
    _finalize_at_exit(slave.resources, identifier)  # after the model's imports
    keep_host_thread_state()
    return physics, adapter


def _nothing(self, *args):
    return None


def _no_step(self, *args):
    return False


def _unusable_state(self, *args):
    return {"unusable": "the state could not be saved (see the logged error)"}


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


class EntryPoints:
    """The FMI calls of ``slave`` (a pythonfmu slave whose variables are declared), answered by
    ``fmu`` (the adapter's GearsetInstance): none of them raises."""

    #: the calls pythonfmu makes by name on the slave instance
    NAMES = (
        "get_real",
        "get_integer",
        "get_boolean",
        "get_string",
        "set_real",
        "set_integer",
        "set_boolean",
        "set_string",
        "setup_experiment",
        "exit_initialization_mode",
        "terminate",
        "do_step",
        "_get_fmu_state",
        "_set_fmu_state",
    )

    def __init__(self, slave, fmu) -> None:
        self.vars, self.log, self._fmu = slave.vars, slave.log, fmu
        self._step = fmu.step
        self._real_names = {vr: var.name for vr, var in slave.vars.items() if isinstance(var, Real)}

    def bound(self) -> dict:
        """Name -> callable of every entry point, for the slave instance's own attributes."""
        return {name: getattr(self, name) for name in self.NAMES}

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
        plan = self._fmu.read_plans.get(tuple(vrs))
        if plan is not None:
            return plan()
        values = self._get_real(vrs)
        self._plan_reads(vrs)
        return values

    def _plan_reads(self, vrs) -> None:
        fmu = self._fmu
        slots = [fmu.slots.get(self._real_names.get(vr)) for vr in vrs]
        arena = fmu.arena
        if arena is None or None in slots or len(fmu.read_plans) >= _READ_PLANS:
            return
        if len(slots) == 1:  # the common read (a master's output, one reference a call)
            item, slot = arena.item, slots[0]
            fmu.read_plans[tuple(vrs)] = lambda: [item(slot)]
        elif len(slots) <= _FEW_VALUES:
            item, few = arena.item, tuple(slots)
            fmu.read_plans[tuple(vrs)] = lambda: list(map(item, few))
        else:
            gather = np.array(slots, dtype=np.intp)
            fmu.read_plans[tuple(vrs)] = lambda: arena.take(gather).tolist()

    get_integer = _getter("fmi2GetInteger", Integer, 0, int)
    get_boolean = _getter("fmi2GetBoolean", Boolean, False, bool)
    get_string = _getter("fmi2GetString", String, "", str)
    set_real = _setter("fmi2SetReal", Real)
    set_integer = _setter("fmi2SetInteger", Integer)
    set_boolean = _setter("fmi2SetBoolean", Boolean)
    set_string = _setter("fmi2SetString", String)

    # --- lifecycle and saved states --------------------------------------------------------------
    @_guarded(_nothing)
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._fmu.start_time = float(start_time)

    # Bad parameters are logged as errors here (pythonfmu offers no fmi2Error), and every doStep
    # then returns fmi2Discard.
    @_guarded(_nothing)
    def exit_initialization_mode(self):
        self._fmu.exit_initialization()

    @_guarded(_nothing)
    def terminate(self):
        self._fmu.terminate()  # the model goes while the host still has this FMU's library loaded

    @_guarded(_no_step)
    def do_step(self, current_time, step_size):
        if _HOST_WITHOUT_PYTHON:  # it may step from another thread than it instantiated on
            keep_host_thread_state()
        return self._step(current_time, step_size)

    @_guarded(_unusable_state)
    def _get_fmu_state(self):
        return self._fmu.saved_state()

    @_guarded(_nothing)
    def _set_fmu_state(self, state):
        self._fmu.restore(state)
