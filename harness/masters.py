"""One scenario, three FMI masters: fmpy, libcosim (libcosimpy) and Ecos (ecospy).

A scenario is a fixed communication step, a number of steps, parameter/input start values and
the Real outputs to record. Each runner returns rows [time, outputs...] after every step, so
the masters can be compared sample by sample. libcosim counts time in integer nanoseconds, so
scenarios use a step that is a whole number of nanoseconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Scenario:
    """step_ns: communication step, ns. steps: number of steps. start_values: by FMU name (SI).
    outputs: Real outputs to record."""

    step_ns: int
    steps: int
    outputs: tuple[str, ...]
    start_values: dict[str, float] = field(default_factory=dict)

    @property
    def step(self) -> float:
        return self.step_ns * 1e-9


def run_fmpy(fmu: str | Path, scenario: Scenario, unzip_dir: str | Path | None = None) -> np.ndarray:
    from .fmu_runner import ExtractedFmu

    extracted = ExtractedFmu(fmu, unzip_dir)
    inst = extracted.instance("gear")
    inst.initialize(dict(scenario.start_values))
    refs = inst.real_references(list(scenario.outputs))
    rows = np.empty((scenario.steps, len(scenario.outputs) + 1))
    for i in range(scenario.steps):
        status = inst.step(scenario.step)
        if status != 0:
            raise RuntimeError(f"fmpy: doStep status {status}: {inst.messages[-3:]}")
        inst.time = (i + 1) * scenario.step
        rows[i, 0], rows[i, 1:] = inst.time, inst.slave.getReal(refs)
    inst.free()
    return rows


def _references(fmu: str | Path) -> dict[str, Any]:
    from fmpy import read_model_description

    return {v.name: v for v in read_model_description(str(fmu)).modelVariables}


def run_libcosim(fmu: str | Path, scenario: Scenario) -> np.ndarray:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    variables = _references(fmu)
    execution = CosimExecution.from_step_size(scenario.step_ns)
    slave = CosimLocalSlave(fmu_path=str(Path(fmu).resolve()), instance_name="gear")
    index = execution.add_local_slave(slave)
    for name, value in scenario.start_values.items():
        execution.real_initial_value(index, variables[name].valueReference, float(value))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    refs = [variables[n].valueReference for n in scenario.outputs]
    rows = np.empty((scenario.steps, len(scenario.outputs) + 1))
    for i in range(scenario.steps):
        if not execution.step(1):
            raise RuntimeError(f"libcosim: step {i} failed")
        rows[i, 0] = (i + 1) * scenario.step
        rows[i, 1:] = observer.last_real_values(index, refs)
    execution.stop()
    return rows


def run_ecos(fmu: str | Path, scenario: Scenario) -> np.ndarray:
    from ecospy.EcosSimulation import EcosSimulation
    from ecospy.EcosSimulationStructure import EcosSimulationStructure

    structure = EcosSimulationStructure()
    structure.add_model("gear", str(Path(fmu).resolve()))
    structure.add_parameter_set("start", {f"gear::{k}": float(v) for k, v in scenario.start_values.items()})
    rows = np.empty((scenario.steps, len(scenario.outputs) + 1))
    with EcosSimulation(structure=structure, step_size=scenario.step) as sim:
        sim.init(parameter_set="start")
        for i in range(scenario.steps):
            sim.step()
            rows[i, 0] = (i + 1) * scenario.step
            rows[i, 1:] = [sim.get_real(f"gear::{n}") for n in scenario.outputs]
        sim.terminate()
    return rows


RUNNERS = {"fmpy": run_fmpy, "libcosim": run_libcosim, "ecos": run_ecos}

_CHILD = """
import json, sys, numpy as np
from harness.masters import RUNNERS, Scenario
spec = json.loads(sys.argv[1])
rows = RUNNERS[spec["master"]](spec["fmu"], Scenario(spec["step_ns"], spec["steps"], tuple(spec["outputs"]),
                                                     spec["start_values"]))
np.save(spec["target"], rows)
"""


def run_isolated(master: str, fmu: str | Path, scenario: Scenario, workdir: str | Path) -> np.ndarray:
    """Run one master in a child process. Each master loads its own copy of the pythonfmu
    binary; mixing them in one process, with loads and unloads, can crash it."""
    import json
    import subprocess
    import sys

    target = Path(workdir) / f"{master}.npy"
    spec = {"master": master, "fmu": str(Path(fmu).resolve()), "step_ns": scenario.step_ns,
            "steps": scenario.steps, "outputs": list(scenario.outputs),
            "start_values": dict(scenario.start_values), "target": str(target)}  # fmt: skip
    subprocess.run([sys.executable, "-c", _CHILD, json.dumps(spec)], check=True, capture_output=True,
                   text=True)  # fmt: skip
    return np.load(target)
