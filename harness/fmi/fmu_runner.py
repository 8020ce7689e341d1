"""Driving the gear-set FMU by hand through fmpy's FMU2Slave: by variable name, with the FMU's
log messages captured, and FMI status codes returned rather than raised for doStep."""

from __future__ import annotations

import ctypes
import gc
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

FMI_OK, FMI_WARNING, FMI_DISCARD, FMI_ERROR, FMI_FATAL = range(5)
_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


@dataclass(frozen=True)
class LogMessage:
    status: int
    category: str
    message: str


class ExtractedFmu:
    """An FMU unpacked once (so compiled kernels cached next to its sources are reused)."""

    def __init__(self, fmu: str | Path, unzip_dir: str | Path | None = None) -> None:
        self.fmu = Path(fmu)
        self.description = read_model_description(str(self.fmu))
        if unzip_dir is None:
            self.unzip_dir = Path(extract(str(self.fmu)))
            self.root = self.unzip_dir
            self._owned = True
        else:
            # a stable folder keeps numba's compiled-kernel cache between processes. One
            # sub-folder per GUID (derived from the model hash): another build of the same
            # sources reuses it, a different one never overwrites a folder another process uses
            self.root = Path(unzip_dir).resolve()
            self.unzip_dir = self.root / self.description.guid
            library = (
                self.unzip_dir
                / "binaries"
                / "linux64"
                / f"{self.description.coSimulation.modelIdentifier}.so"
            )
            if not ((self.unzip_dir / "modelDescription.xml").exists() and library.exists()):
                shutil.rmtree(self.unzip_dir, ignore_errors=True)  # incomplete: start over
                self.unzip_dir.parent.mkdir(parents=True, exist_ok=True)
                staging = Path(tempfile.mkdtemp(prefix=".extract-", dir=self.unzip_dir.parent))
                extract(str(self.fmu), str(staging))
                try:
                    staging.rename(self.unzip_dir)
                except OSError:  # another process got there first: use its copy
                    shutil.rmtree(staging, ignore_errors=True)
            self._owned = False
        self.variables = {v.name: v for v in self.description.modelVariables}

    def cleanup(self) -> None:
        if self._owned:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)

    def instance(self, name: str = "gearset", logging: bool = True) -> FmuInstance:
        return FmuInstance(self, name, logging)


class FmuInstance:
    """One instance. ``messages`` collects everything the FMU logs."""

    def __init__(self, fmu: ExtractedFmu, name: str, logging: bool) -> None:
        self.fmu = fmu
        self.messages: list[LogMessage] = []
        md = fmu.description
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_libc.calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_libc.free)
        try:
            self.slave = FMU2Slave(
                guid=md.guid,
                unzipDirectory=str(fmu.unzip_dir),
                modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName=name,
            )
            self.slave.instantiate(callbacks=self._callbacks, loggingOn=logging)
        except Exception as exc:  # noqa: BLE001 - fmpy raises a bare Exception here
            # one line for the user (a task on a Dask worker re-raises it on the client); imported
            # here, so a host whose own ``gearset`` is another package can still run the FMU
            from gearset.errors import SimulationError

            logged = "; ".join(m.message for m in self.messages if m.message)
            raise SimulationError(
                f"the FMU unpacked in {fmu.unzip_dir} could not be instantiated ({exc})"
                + (f": {logged}" if logged else "")
            ) from None
        self.time = 0.0
        # the library's own fmi2DoStep and fmi2GetReal (fmpy set their argument types): a
        # stepping loop calls them with buffers bound once and reads the status itself
        self._do_step, self._get_real = self.slave.dll.fmi2DoStep, self.slave.dll.fmi2GetReal

    def _log(self, env, instance, status, category, message) -> None:
        text = (message or b"").decode(errors="replace")
        self.messages.append(LogMessage(int(status), (category or b"").decode(errors="replace"), text))

    # --- values by name ------------------------------------------------------------------------
    def set(self, values: dict[str, Any]) -> None:
        for name, value in values.items():
            var = self.fmu.variables[name]
            vr = [var.valueReference]
            if var.type == "Real":
                self.slave.setReal(vr, [float(value)])
            elif var.type == "Integer":
                self.slave.setInteger(vr, [int(value)])
            elif var.type == "String":
                self.slave.setString(vr, [str(value)])
            else:
                self.slave.setBoolean(vr, [bool(value)])

    def get(self, names: list[str]) -> list[Any]:
        out = []
        for name in names:
            var = self.fmu.variables[name]
            vr = [var.valueReference]
            if var.type == "Real":
                out.append(self.slave.getReal(vr)[0])
            elif var.type == "Integer":
                out.append(self.slave.getInteger(vr)[0])
            elif var.type == "String":
                value = self.slave.getString(vr)[0]
                out.append(value.decode() if isinstance(value, bytes) else value)
            else:
                out.append(self.slave.getBoolean(vr)[0])
        return out

    def real_references(self, names: list[str]) -> list[int]:
        return [self.fmu.variables[n].valueReference for n in names]

    # --- lifecycle -----------------------------------------------------------------------------
    def initialize(self, start_values: dict[str, Any] | None = None, start_time: float = 0.0) -> None:
        self.slave.setupExperiment(startTime=start_time)
        self.slave.enterInitializationMode()
        self.set(start_values or {})
        self.slave.exitInitializationMode()
        self.time = start_time

    def step(self, step_size: float) -> int:
        """One doStep from the current time; returns the FMI status (time advances on OK)."""
        status = self._do_step(self.slave.component, self.time, step_size, 1)
        if status > FMI_WARNING:
            return status
        self.time += step_size
        return FMI_OK

    def real_reader(self, names: list[str]):
        """A prepared read of Real variables: one fmi2GetReal into a buffer allocated once; the
        returned callable gives that buffer (a numpy view: copy it to keep the values)."""
        refs = self.real_references(names)
        vrs, values = (ctypes.c_uint * len(refs))(*refs), (ctypes.c_double * len(refs))()
        buffer = np.ctypeslib.as_array(values) if refs else np.empty(0)
        get_real, component, count = self._get_real, self.slave.component, len(refs)

        def read() -> np.ndarray:
            status = get_real(component, vrs, count, values)
            if status > FMI_WARNING:
                raise RuntimeError(f"fmi2GetReal status {status}: {self.messages[-3:]}")
            return buffer

        return read

    def run(self, stop_time: float, step_size: float, outputs: list[str]) -> np.ndarray:
        """Fixed communication steps to ``stop_time``; rows [time, outputs...] incl. the start.
        Outputs must be Real; a non-OK doStep raises RuntimeError with the FMU's messages.
        Each step is the library's fmi2DoStep and one fmi2GetReal straight into its row: the
        loop allocates nothing and copies nothing."""
        n = int(round((stop_time - self.time) / step_size))
        width = len(outputs) + 1
        rows = np.empty((n + 1, width))
        start = self.time
        rows[:, 0] = start + step_size * np.arange(n + 1)  # no accumulated rounding in the times
        refs = self.real_references(outputs)
        vrs, count = (ctypes.c_uint * len(refs))(*refs), len(refs)
        cells = ctypes.c_double.from_buffer(rows)  # the first cell; a row is an offset from it
        do_step, get_real, byref = self._do_step, self._get_real, ctypes.byref
        component = self.slave.component
        times = rows[:, 0].tolist()
        if get_real(component, vrs, count, byref(cells, 8)) > FMI_WARNING:
            raise RuntimeError(f"fmi2GetReal failed at t = {start}: {self.messages[-3:]}")
        for i in range(1, n + 1):
            status = do_step(component, times[i - 1], step_size, 1)
            if status > FMI_WARNING:
                raise RuntimeError(f"doStep status {status} at t = {self.time}: {self.messages[-3:]}")
            self.time = times[i]
            if get_real(component, vrs, count, byref(cells, 8 * (i * width + 1))) > FMI_WARNING:
                raise RuntimeError(f"fmi2GetReal failed at t = {self.time}: {self.messages[-3:]}")
        return rows

    def get_state(self):
        return self.slave.getFMUstate()

    def set_state(self, state) -> None:
        self.slave.setFMUstate(state)

    def serialize(self, state) -> bytes:
        return bytes(self.slave.serializeFMUstate(state))

    def deserialize(self, data: bytes):
        return self.slave.deSerializeFMUstate(data)

    def reset(self) -> None:
        self.slave.reset()
        self.time = 0.0

    def free(self) -> None:
        try:
            self.slave.terminate()
        except FMICallException:
            pass
        self.slave.fmi2FreeInstance(self.slave.component)
        gc.collect()  # collect what the instance left while its library is still loaded
        self.slave.freeLibrary()


def build_dir() -> Path:
    """The default folder of built FMUs and their unpacked copies (see gearset_fmu.build)."""
    from gearset_fmu.build import default_build_dir

    return default_build_dir()


def ensure_fmu(path: Path | None = None) -> Path:
    """Build the FMU (default: RavigneauxGearset.fmu in ``build_dir()``) if it is missing or
    older than any of its sources."""
    from gearset_fmu.build import FMU_NAME, build, source_files

    path = Path(path) if path is not None else build_dir() / FMU_NAME
    newest = max(p.stat().st_mtime for p in source_files())
    if not path.exists() or path.stat().st_mtime < newest:
        build(path)
    return path


def mesh_names(fmu: str | Path) -> tuple[str, ...]:
    """The FMU's meshes, from its own variables: every ``<mesh>.delta_bar`` output, in order."""
    suffix = ".delta_bar"
    names = [v.name for v in read_model_description(str(fmu)).modelVariables]
    return tuple(n[: -len(suffix)] for n in names if n.endswith(suffix) and "[" in n)
