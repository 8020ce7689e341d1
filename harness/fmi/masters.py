"""One master interface over fmpy, libcosim (libcosimpy) and Ecos (ecospy).

Modelled on libcosim's algorithm interface: a master is set up with a system and a fixed
communication step, initialised, then stepped; after every step the outputs are read by
``component.variable`` name. All three couple the components the same way (Jacobi: every
component steps, then the connections pass outputs to inputs), so they can be compared sample
by sample. libcosim counts time in integer nanoseconds, so steps are whole nanoseconds.

Where the outputs are sampled. In FMI 2.0 co-simulation an output with direct feedthrough
(declared in ModelStructure as depending on an input) is a function of the state and the
current inputs: after fmi2SetReal of such an input, fmi2GetReal must return the output
computed with the new value (the gear set's shaft torques follow its flange angle and speed
inputs at once). Both points of a master's cycle are therefore legal reads, and they differ by
one step's input change: right after doStep, the output at the end of the step with the inputs
the step was taken with; after the connections have passed new inputs on, the output with the
next step's inputs. libcosim's observers can only give the first (libcosim reads a component's
outputs once, after its doStep, and passes the new inputs at the next doStep). Every session
here samples at that point: after every component's doStep, before any value is passed on. The
fmpy and Ecos sessions therefore pass the values at the start of the next step (the inputs each
doStep is taken with are the same), and the Ecos session couples the components itself: Ecos
passes them on inside its step, after which an output read gives the second point.

Each master is imported only when used. Run each in its own process when comparing them
(``run_isolated``): each loads its own copy of the pythonfmu binary, and mixing them in one
process, with loads and unloads, can crash it.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from harness.fmi.ssp import PARAMETER_SET
from harness.fmi.system import CoSimSystem, split_name


class StepRefused(RuntimeError):
    """A component refused a doStep (the FMU's status and last log messages are the message)."""


class Session(Protocol):
    """A set-up and initialised run of a system, stepped by one master.

    Names are ``component.variable`` (a bare name in a one-component system). ``time`` is the
    communication time (s). A fixed-step master refuses any ``h`` but its own step."""

    time: float

    def step(self, h: float | None = None) -> None:
        """One communication step of ``h`` s (None: the session's fixed step); a refused
        doStep raises ``StepRefused``."""
        ...

    def set(self, values: dict[str, float]) -> None:
        """Set Real inputs or tunable parameters between steps."""
        ...

    def reader(self, names: Sequence[str]) -> Callable[[], Sequence[float]]:
        """A prepared read of Real (or Integer) outputs, called after each step."""
        ...

    def read(self, names: Sequence[str]) -> np.ndarray: ...

    def read_string(self, name: str) -> str: ...

    def close(self) -> None: ...


class CheckpointSession(Session, Protocol):
    """A session that can save, restore and reset its FMU (FMI 2.0 ``getFMUstate`` and
    ``reset``): what a stepped sweep needs to resume or to hand a chain to another worker."""

    def save(self) -> bytes: ...

    def restore(self, blob: bytes, time: float) -> None: ...

    def restart(self, start_values: dict[str, Any]) -> None:
        """Reset and initialise again with ``start_values`` (the response from rest)."""
        ...


def _fixed_step(h: float | None, step_size: float, master: str) -> None:
    if h is not None and abs(h - step_size) > 1e-12 * step_size:
        raise ValueError(f"{master} steps at a fixed {step_size} s; got a step of {h} s")


class FmpySession:
    """fmpy's FMU2Slave per component, coupled here (fmpy's own SSP runner cannot set String
    parameters and starts every connector at 0.0). ``unzip_dirs``: component name -> a stable
    folder to unpack its FMU into (numba's kernel cache lives there; default a temporary one).
    The only master with checkpoints and variable steps: ``step(h)`` advances by ``h``."""

    def __init__(
        self,
        system: CoSimSystem,
        step_ns: int = 0,
        unzip_dirs: dict[str, str] | None = None,
        logging: bool = True,
    ) -> None:
        from harness.fmi.fmu_runner import ExtractedFmu

        self.system, self.step_size, self.steps = system, step_ns * 1e-9, 0
        dirs = unzip_dirs or {}
        self.extracted = {c.name: ExtractedFmu(c.fmu, dirs.get(c.name)) for c in system.components}
        self.instances = {}
        for c in system.components:
            inst = self.extracted[c.name].instance(c.name, logging)
            inst.initialize(dict(c.start_values))
            self.instances[c.name] = inst
        self._transfer()  # inputs start from the initialised outputs, as in libcosim and Ecos
        self._pending = False  # outputs of the last step not yet passed on (see the module doc)

    @property
    def time(self) -> float:
        return next(iter(self.instances.values())).time

    def _transfer(self) -> None:
        values = [self.instances[a].get([x])[0] for (a, x), _ in self.system.connections]
        for (_, (b, y)), value in zip(self.system.connections, values):
            self.instances[b].set({y: value})

    def step(self, h: float | None = None) -> None:
        if self._pending:
            self._transfer()
        for name, inst in self.instances.items():
            status = inst.step(self.step_size if h is None else h)
            if status != 0:
                messages = "; ".join(m.message for m in inst.messages[-3:])
                raise StepRefused(f"fmpy: {name} doStep status {status} at t = {inst.time}: {messages}")
            if h is None:
                inst.time = (self.steps + 1) * self.step_size  # no accumulated rounding
        self.steps += 1
        self._pending = bool(self.system.connections)

    def _split(self, names: Sequence[str]) -> list[tuple[str, str]]:
        return [split_name(n, self.system) for n in names]

    def set(self, values: dict[str, float]) -> None:
        for (c, v), value in zip(self._split(list(values)), values.values()):
            self.instances[c].set({v: value})

    def reader(self, names: Sequence[str]) -> Callable[[], Sequence[float]]:
        parts = self._split(names)
        if len({c for c, _ in parts}) != 1:
            return lambda: self.read(names)
        inst = self.instances[parts[0][0]]
        variables = [inst.fmu.variables[v] for _, v in parts]
        refs = [v.valueReference for v in variables]
        if all(v.type == "Integer" for v in variables):
            return lambda: inst.slave.getInteger(refs)
        read = inst.real_reader([v for _, v in parts])
        return lambda: read().tolist()

    def read(self, names: Sequence[str]) -> np.ndarray:
        return np.array([self.instances[c].get([v])[0] for c, v in self._split(names)])

    def read_string(self, name: str) -> str:
        c, v = split_name(name, self.system)
        return str(self.instances[c].get([v])[0])

    def _only(self):
        if len(self.instances) != 1:
            raise ValueError("checkpoints are for a one-component system")
        return next(iter(self.instances.values()))

    def save(self) -> bytes:
        inst = self._only()
        state = inst.get_state()
        blob = inst.serialize(state)
        inst.slave.freeFMUstate(state)
        return blob

    def restore(self, blob: bytes, time: float) -> None:
        inst = self._only()
        state = inst.deserialize(blob)
        inst.set_state(state)
        inst.slave.freeFMUstate(state)
        inst.time = time

    def restart(self, start_values: dict[str, Any]) -> None:
        inst = self._only()
        inst.reset()
        inst.initialize(start_values)

    def close(self) -> None:
        for inst in self.instances.values():
            inst.free()
        for extracted in self.extracted.values():
            extracted.cleanup()


class LibcosimSession:
    def __init__(self, system: CoSimSystem, step_ns: int) -> None:
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimManipulator import CosimManipulator
        from libcosimpy.CosimObserver import CosimObserver
        from libcosimpy.CosimSlave import CosimLocalSlave

        log_output_level(CosimLogLevel.WARNING)
        self.system, self.steps = system, 0
        if system.ssp is not None:
            ex = CosimExecution.from_ssp_file(str(system.ssp), step_size=step_ns)
        else:
            ex = CosimExecution.from_step_size(step_ns)
            for c in system.components:
                ex.add_local_slave(CosimLocalSlave(fmu_path=str(c.fmu), instance_name=c.name))
        self.index = {c.name: ex.slave_index_from_instance_name(c.name) for c in system.components}
        self.refs = {
            name: {v.name.decode(): v.reference for v in ex.slave_variables(i)}
            for name, i in self.index.items()
        }
        if system.ssp is None:
            setters = {
                float: ex.real_initial_value,
                int: ex.integer_initial_value,
                bool: ex.boolean_initial_value,
                str: ex.string_initial_value,
            }
            for c in system.components:
                for key, value in c.start_values.items():
                    setters[type(value)](self.index[c.name], self.refs[c.name][key], value)
            for (a, x), (b, y) in system.connections:
                ex.connect_real_variables(self.index[a], self.refs[a][x], self.index[b], self.refs[b][y])
        self.observer = CosimObserver.create_last_value()
        ex.add_observer(self.observer)
        self.manipulator = CosimManipulator.create_override()
        ex.add_manipulator(self.manipulator)
        self.execution, self.step_size = ex, step_ns * 1e-9

    @property
    def time(self) -> float:
        return self.steps * self.step_size

    def step(self, h: float | None = None) -> None:
        _fixed_step(h, self.step_size, "libcosim")
        if not self.execution.step(1):
            raise StepRefused(f"libcosim: step {self.steps} failed")
        self.steps += 1

    def _refs(self, names: Sequence[str]) -> tuple[int, list[int]]:
        parts = [split_name(n, self.system) for n in names]
        if len({c for c, _ in parts}) != 1:
            raise ValueError(f"libcosim reads one component at a time, not {list(names)}")
        return self.index[parts[0][0]], [self.refs[c][v] for c, v in parts]

    def set(self, values: dict[str, float]) -> None:
        for name, value in values.items():
            index, refs = self._refs([name])
            self.manipulator.slave_real_values(index, refs, [float(value)])

    def reader(self, names: Sequence[str]) -> Callable[[], Sequence[float]]:
        index, refs = self._refs(names)
        if all(n.endswith(".count") for n in names):  # the Integer cycle counter
            return lambda: self.observer.last_integer_values(index, refs)
        return lambda: self.observer.last_real_values(index, refs)

    def read(self, names: Sequence[str]) -> np.ndarray:
        out = []
        for c, v in (split_name(n, self.system) for n in names):
            out.append(self.observer.last_real_values(self.index[c], [self.refs[c][v]])[0])
        return np.array(out)

    def read_string(self, name: str) -> str:
        index, refs = self._refs([name])
        value = self.observer.last_string_values(index, refs)[0]
        return value.decode() if isinstance(value, bytes) else str(value)

    def close(self) -> None:
        self.execution.stop()


class EcosSession:
    def __init__(self, system: CoSimSystem, step_ns: int) -> None:
        from ecospy.EcosSimulation import EcosSimulation
        from ecospy.EcosSimulationStructure import EcosSimulationStructure

        self.system = system
        # Ecos steps the components; the connections are passed here (see the module doc), so
        # an SSP's system is set up from its components (read_ssp), not from the archive
        structure = EcosSimulationStructure()
        values = {}
        for c in system.components:
            structure.add_model(c.name, str(c.fmu))
            values |= {f"{c.name}::{k}": v for k, v in c.start_values.items()}
        structure.add_parameter_set(PARAMETER_SET, values)
        self.sim = EcosSimulation(structure=structure, step_size=step_ns * 1e-9)
        self.sim.init(parameter_set=PARAMETER_SET)
        self.step_size = step_ns * 1e-9
        self._links = [(f"{a}::{x}", f"{b}::{y}") for (a, x), (b, y) in system.connections]
        self._transfer()  # inputs start from the initialised outputs
        self._pending = False

    @property
    def time(self) -> float:
        return self.sim.get_time()

    def _transfer(self) -> None:
        values = [self.sim.get_real(source) for source, _ in self._links]
        for (_, target), value in zip(self._links, values):
            self.sim.set_real(target, value)

    def step(self, h: float | None = None) -> None:
        _fixed_step(h, self.step_size, "Ecos")
        if self._pending:
            self._transfer()
        self.sim.step()
        self._pending = bool(self._links)

    def _name(self, name: str) -> str:
        return "::".join(split_name(name, self.system))

    def set(self, values: dict[str, float]) -> None:
        for name, value in values.items():
            self.sim.set_real(self._name(name), float(value))

    def reader(self, names: Sequence[str]) -> Callable[[], Sequence[float]]:
        full = [self._name(n) for n in names]
        if all(n.endswith(".count") for n in names):  # the Integer cycle counter
            return lambda: [self.sim.get_integer(n) for n in full]
        return lambda: [self.sim.get_real(n) for n in full]

    def read(self, names: Sequence[str]) -> np.ndarray:
        return np.array([self.sim.get_real(self._name(n)) for n in names])

    def read_string(self, name: str) -> str:
        return self.sim.get_string(self._name(name))

    def close(self) -> None:
        self.sim.terminate()
        self.sim.free()


MASTERS = {"fmpy": FmpySession, "libcosim": LibcosimSession, "ecos": EcosSession}


def run(master: str, system: CoSimSystem, step_ns: int, steps: int, outputs: Sequence[str]) -> np.ndarray:
    """Rows [time, outputs...] after each of ``steps`` communication steps of ``step_ns`` ns."""
    session = MASTERS[master](system, step_ns)
    try:
        rows = np.empty((steps, len(outputs) + 1))
        for i in range(steps):
            session.step()
            rows[i, 0], rows[i, 1:] = (i + 1) * step_ns * 1e-9, session.read(outputs)
    finally:
        session.close()
    return rows


_CHILD = """
import json, sys, numpy as np
from pathlib import Path
from harness.fmi.masters import run
from harness.fmi.ssp import read_ssp
from harness.fmi.system import CoSimSystem
spec = json.loads(sys.argv[1])
if spec["ssp"]:
    system = read_ssp(spec["ssp"], spec["extract"])
else:
    system = CoSimSystem.single(spec["fmu"], spec["start_values"])
np.save(spec["target"], run(spec["master"], system, spec["step_ns"], spec["steps"], spec["outputs"]))
"""


def run_isolated(
    master: str,
    fmu_or_ssp: str | Path,
    step_ns: int,
    steps: int,
    outputs: Sequence[str],
    start_values: dict | None = None,
    workdir: str | Path | None = None,
) -> np.ndarray:
    """``run`` in a child process, on one FMU (with ``start_values``) or an SSP archive."""
    import json
    import subprocess
    import sys

    source = Path(fmu_or_ssp).resolve()
    own = workdir is None
    work = Path(tempfile.mkdtemp(prefix="ravigneaux_master_") if own else workdir)
    try:
        target = work / f"{master}.npy"
        spec = {
            "master": master,
            "ssp": str(source) if source.suffix == ".ssp" else "",
            "fmu": str(source),
            "extract": str(work / f"{master}-ssp"),
            "start_values": dict(start_values or {}),
            "step_ns": step_ns,
            "steps": steps,
            "outputs": list(outputs),
            "target": str(target),
        }
        done = subprocess.run(
            [sys.executable, "-c", _CHILD, json.dumps(spec)], capture_output=True, text=True
        )
        if done.returncode != 0:
            raise RuntimeError(f"{master} failed (exit {done.returncode}): {done.stderr.strip()[-2000:]}")
        return np.load(target)
    finally:
        if own:
            shutil.rmtree(work, ignore_errors=True)
