"""What the gear-set FMU's slave needs before and around the model: the package loader and the
workarounds that keep a pythonfmu 0.7.0 FMU from harming its host. Bundled with the FMU and
loaded by the slave from its own resources (never from the host's packages).

- Loader: the bundled gearset and gearset_fmu are imported under unique module names
  (``MODULE``, ``ADAPTER``), from a per-model-hash copy where numba keeps the compiled kernel,
  so packages the host already imported can never stand in for them.
- No call from the master may raise: pythonfmu 0.7.0 turns an exception into fmi2Fatal and then
  releases its Python references twice when the master frees the instance, which corrupts the
  host's heap. ``guarded`` logs the reason as an error and returns a fallback instead.
- The interpreter handle pythonfmu releases twice at unload, the exit order in hosts without
  Python, per-call thread states, and Ctrl-C inside an FMI call: see each function.
"""

from __future__ import annotations

import _ctypes
import _thread
import ctypes
import functools
import importlib.util
import os
import pkgutil
import shutil
import signal
import sys
import tempfile
import threading
from pathlib import Path

from pythonfmu.enums import Fmi2Status

MODULE = "ravigneaux_fmu_gearset"
ADAPTER = "ravigneaux_fmu_adapter"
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
        return _import_package(package, ADAPTER)
    finally:
        for key in _own_modules("gearset"):
            del sys.modules[key]
        sys.modules.update(hosts)


def load_bundled_model(resources=None):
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
        physics = _import_package(folder / "gearset", MODULE)
        adapter = _import_adapter(folder / "gearset_fmu", physics)
        if adapter.fmu_hash() == digest:
            return physics, adapter
    physics = _import_package(here / "gearset", MODULE)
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


def make_unload_harmless(resources, model_identifier: str) -> None:
    """pythonfmu 0.7.0 keeps a handle on the interpreter in a static shared_ptr and releases it
    twice when its library is unloaded (at dlclose, or at exit): the static destructor frees it,
    then the library's unload handler assigns nullptr to the destroyed pointer, which decrements
    a count inside the freed block. That block is a glibc free-list node by then; once it sits
    in the unsorted bin the decrement breaks the list, and the host aborts, "corrupted
    double-linked list". In a host that runs its own Python the handle owns nothing (pythonfmu
    only finalises an interpreter it started), so it is released here, once, through the
    library's own finalizePythonInterpreter, and the unload finds nothing to release. (In a
    host without Python the handle owns the interpreter: see finalize_at_exit.)"""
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


def finalize_at_exit(resources, model_identifier: str) -> None:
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


def keep_host_thread_state() -> None:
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


#: top-level module names of this FMU's code (the slave adds its own)
FMU_MODULES = {__name__, MODULE, ADAPTER}


def _inside_this_fmu(frame) -> bool:
    while frame is not None:
        if frame.f_globals.get("__name__", "").split(".")[0] in FMU_MODULES:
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


def keep_ctrl_c_out() -> None:
    """Install that handler in a Python host whose SIGINT handler is Python's default; a host
    with its own handler, or one that embeds the interpreter, keeps its signal policy."""
    if not sys.orig_argv or signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        return
    try:
        signal.signal(signal.SIGINT, _ctrl_c_outside_this_fmu)
    except ValueError:
        pass  # not the interpreter's main thread: signals are not this thread's to handle


def guarded(fallback):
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
