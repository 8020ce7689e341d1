"""Where one doStep's time goes, layer by layer, measured in one process on the bench case.

Each layer is timed alone over the same steps, from the outside in, and the breakdown is the
difference between neighbours:

- ``fmpy_wrapper``: fmpy's Python ``doStep`` around the ctypes call (argument checks, status);
- ``ctypes_and_pythonfmu``: the ctypes call into the FMU's C++ and pythonfmu's way back into
  Python (GIL, argument conversion, the method lookup);
- ``slave_python``: the slave's ``do_step`` (guard, time check) around the adapter's step;
- ``adapter_python``: ``CoSimModel.step`` around the compiled call;
- ``numba_dispatch``: the compiled call's dispatch and the unboxing of its two arrays (a
  call that returns at once: a communication point other than the instance's time);
- ``kernel``: the compiled step itself (input check, grid arithmetic, RK4 steps, cycle
  statistics, outputs).

Reads are timed the same way for one Real per call: fmpy's ``getReal``, ctypes'
``fmi2GetReal`` on a preallocated buffer, the slave's ``get_real`` (pythonfmu's Python side),
and the adapter's reader.
"""

from __future__ import annotations

import ctypes
import importlib.util
import math
import time
from pathlib import Path
from typing import Any

OUTPUT = "s2b[1].delta"


def _interleaved(fns: dict[str, Any], calls: int, repeats: int = 5) -> dict[str, float]:
    """Best-of-``repeats`` seconds per call of each function, timed in turns (each round times
    every function once), so that a state that drifts over the run weighs on all alike."""
    best = dict.fromkeys(fns, math.inf)
    for _ in range(repeats):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            for _ in range(calls):
                fn()
            best[name] = min(best[name], time.perf_counter() - t0)
    return {name: seconds / calls for name, seconds in best.items()}


class _Clock:
    """The communication time of consecutive steps of ``h`` (a master's t += h, exactly)."""

    def __init__(self, h: float) -> None:
        self.h, self.steps = h, 0

    def next(self) -> float:
        t = self.steps * self.h
        self.steps += 1
        return t


def _slave_in_process(extracted, start: dict[str, float]):
    """The FMU's own slave class, instantiated in this interpreter from the unpacked FMU (the
    code fmpy's instance runs, minus the C++ layer), initialised with ``start``."""
    resources = Path(extracted.unzip_dir) / "resources"
    spec = importlib.util.spec_from_file_location(
        "ravigneaux_bench_slave", resources / "RavigneauxGearset.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    slave = module.RavigneauxGearset(instance_name="bench", resources=str(resources))
    slave.setup_experiment(0.0)
    slave.enter_initialization_mode()
    for name, value in start.items():
        slave.set_real([extracted.variables[name].valueReference], [float(value)])
    slave.exit_initialization_mode()
    return slave


def breakdown(
    extracted, start: dict[str, float], period: float, per_period: int, steps: int
) -> dict[str, Any]:
    """Seconds per doStep (and per one-value read) of each layer, and the differences."""
    h = period / per_period
    vr = extracted.variables[OUTPUT].valueReference

    inst = extracted.instance("breakdown", logging=False)
    inst.initialize(start)
    clock = _Clock(h)
    raw, component = inst.slave.fmi2DoStep, inst.slave.component
    raw_read = inst.slave.fmi2GetReal
    refs, values = (ctypes.c_uint * 1)(vr), (ctypes.c_double * 1)()
    fmi = _interleaved(
        {
            "fmpy_step": lambda: inst.slave.doStep(clock.next(), h),
            "ctypes_step": lambda: raw(component, clock.next(), h, 1),
            "fmpy_read": lambda: inst.slave.getReal([vr]),
            "ctypes_read": lambda: raw_read(component, refs, 1, values),
        },
        steps,
    )
    fmpy_step, ctypes_step, fmpy_read = fmi["fmpy_step"], fmi["ctypes_step"], fmi["fmpy_read"]
    ctypes_read = fmi["ctypes_read"]
    inst.free()

    slave = _slave_in_process(extracted, start)
    model = slave._model
    read = model.readers()[OUTPUT]

    step, reals, ints = model._dostep, model._reals, model._ints

    slave.do_step(model.time, h)  # the first step lays the internal grid
    steps_per_call = round(h / model.h)
    inner = _interleaved(
        {
            "slave_step": lambda: slave.do_step(model.time, h),
            "model_step": lambda: model.step(model.time, h),
            "compiled_step": lambda: step(reals, ints, model.time, h),
            "compiled_empty": lambda: step(reals, ints, -1.0, h),
            "slave_read": lambda: slave.get_real([vr]),
            "reader": read,
        },
        steps,
    )
    slave_step, model_step = inner["slave_step"], inner["model_step"]
    compiled_step, compiled_empty = inner["compiled_step"], inner["compiled_empty"]
    slave_read, reader = inner["slave_read"], inner["reader"]
    slave.terminate()
    layers = {
        "fmpy_wrapper": fmpy_step - ctypes_step,
        "ctypes_and_pythonfmu": ctypes_step - slave_step,
        "slave_python": slave_step - model_step,
        "adapter_python": model_step - compiled_step,
        "numba_dispatch": compiled_empty,
        "kernel": compiled_step - compiled_empty,
    }
    return {
        "internal_steps_per_doStep": steps_per_call,
        "per_doStep_seconds": {
            "fmpy_doStep": fmpy_step,
            "ctypes_fmi2DoStep": ctypes_step,
            "slave_do_step": slave_step,
            "cosim_step": model_step,
            "compiled_call": compiled_step,
            "compiled_call_no_step": compiled_empty,
        },
        "per_doStep_layers_seconds": layers,
        "per_read_seconds": {
            "fmpy_getReal_one_value": fmpy_read,
            "ctypes_fmi2GetReal_one_value": ctypes_read,
            "slave_get_real_one_value": slave_read,
            "adapter_reader": reader,
        },
        "per_read_layers_seconds": {
            "fmpy_wrapper": fmpy_read - ctypes_read,
            "ctypes_and_pythonfmu": ctypes_read - slave_read,
            "slave_and_pythonfmu_python": slave_read - reader,
            "adapter_reader": reader,
        },
    }
