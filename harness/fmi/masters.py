"""One master interface over fmpy, libcosim (libcosimpy) and Ecos (ecospy).

Modelled on libcosim's algorithm interface: a master is set up with a system and a fixed
communication step, initialised, then stepped; after every step the outputs are read by
``component.variable`` name. All three couple the components the same way (Jacobi: every
component steps, then the connections pass outputs to inputs), so they can be compared sample
by sample. libcosim counts time in integer nanoseconds, so steps are whole nanoseconds.

Each master is imported only when used. Run each in its own process when comparing them
(``run_isolated``): each loads its own copy of the pythonfmu binary, and mixing them in one
process, with loads and unloads, can crash it.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

import numpy as np

from harness.fmi.ssp import PARAMETER_SET
from harness.fmi.system import CoSimSystem, split_name


class Session(Protocol):
    """A set-up and initialised run: step() advances one communication step."""

    def step(self) -> None: ...

    def read(self, names: Sequence[str]) -> np.ndarray: ...

    def close(self) -> None: ...


class FmpySession:
    """fmpy's FMU2Slave per component, coupled here (fmpy's own SSP runner cannot set String
    parameters and starts every connector at 0.0)."""

    def __init__(self, system: CoSimSystem, step_ns: int) -> None:
        from harness.fmi.fmu_runner import ExtractedFmu

        self.system, self.step_size, self.steps = system, step_ns * 1e-9, 0
        self.extracted = {c.name: ExtractedFmu(c.fmu) for c in system.components}
        self.instances = {}
        for c in system.components:
            inst = self.extracted[c.name].instance(c.name)
            inst.initialize(dict(c.start_values))
            self.instances[c.name] = inst
        self._transfer()  # inputs start from the initialised outputs, as in libcosim and Ecos

    def _transfer(self) -> None:
        values = [self.instances[a].get([x])[0] for (a, x), _ in self.system.connections]
        for (_, (b, y)), value in zip(self.system.connections, values):
            self.instances[b].set({y: value})

    def step(self) -> None:
        for name, inst in self.instances.items():
            status = inst.step(self.step_size)
            if status != 0:
                raise RuntimeError(f"fmpy: {name} doStep status {status}: {inst.messages[-3:]}")
            inst.time = (self.steps + 1) * self.step_size  # no accumulated rounding
        self.steps += 1
        self._transfer()

    def read(self, names: Sequence[str]) -> np.ndarray:
        return np.array(
            [self.instances[c].get([v])[0] for c, v in (split_name(n, self.system) for n in names)]
        )

    def close(self) -> None:
        for inst in self.instances.values():
            inst.free()
        for extracted in self.extracted.values():
            extracted.cleanup()


class LibcosimSession:
    def __init__(self, system: CoSimSystem, step_ns: int) -> None:
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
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
        self.execution = ex

    def step(self) -> None:
        if not self.execution.step(1):
            raise RuntimeError(f"libcosim: step {self.steps} failed")
        self.steps += 1

    def read(self, names: Sequence[str]) -> np.ndarray:
        out = []
        for c, v in (split_name(n, self.system) for n in names):
            out.append(self.observer.last_real_values(self.index[c], [self.refs[c][v]])[0])
        return np.array(out)

    def close(self) -> None:
        self.execution.stop()


class EcosSession:
    def __init__(self, system: CoSimSystem, step_ns: int) -> None:
        from ecospy.EcosSimulation import EcosSimulation
        from ecospy.EcosSimulationStructure import EcosSimulationStructure

        self.system = system
        if system.ssp is not None:
            self.sim = EcosSimulation(ssp_path=str(system.ssp), step_size=step_ns * 1e-9)
            parameter_set = PARAMETER_SET
        else:
            structure = EcosSimulationStructure()
            values = {}
            for c in system.components:
                structure.add_model(c.name, str(c.fmu))
                values |= {f"{c.name}::{k}": v for k, v in c.start_values.items()}
            for (a, x), (b, y) in system.connections:
                structure.make_real_connection(f"{a}::{x}", f"{b}::{y}")
            parameter_set = "start"
            structure.add_parameter_set(parameter_set, values)
            self.sim = EcosSimulation(structure=structure, step_size=step_ns * 1e-9)
        self.sim.init(parameter_set=parameter_set)

    def step(self) -> None:
        self.sim.step()

    def read(self, names: Sequence[str]) -> np.ndarray:
        return np.array(
            [self.sim.get_real(f"{c}::{v}") for c, v in (split_name(n, self.system) for n in names)]
        )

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
