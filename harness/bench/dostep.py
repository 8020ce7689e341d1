"""Where one doStep's time goes, layer by layer, measured in one process on the bench case.

Each layer is timed alone over the same steps, from the outside in, and the breakdown is the
difference between neighbours:

- ``fmpy_wrapper``: fmpy's Python ``doStep`` around the library's function (its call logger
  hook and status check); the harness's own stepping loop (``FmuInstance.run``) calls the
  library's function itself and does not pay it;
- ``ctypes_and_pythonfmu``: the ctypes call into the FMU's C++ and pythonfmu's way back into
  Python (GIL, argument conversion, the method lookup);
- ``slave_python``: the slave's ``do_step`` (guard, the instance's step) around the compiled
  call (the in-process model's ``CoSimModel.step`` around it: ``cosim_step_python``, not a
  layer of the FMU's doStep);
- ``numba_dispatch``: the compiled call's entry (the overload bound once: the unboxing of its
  two arrays and the views of them), timed on a call that returns at once (a communication
  point other than the instance's time);
- ``kernel``: the compiled step itself (input check, grid arithmetic, RK4 steps, cycle
  statistics, outputs).

Reads are timed the same way for one Real per call: fmpy's ``getReal``, the library's
``fmi2GetReal`` on buffers bound once (what the harness's loop calls), the slave's ``get_real``
(pythonfmu's Python side), and the adapter's reader.
"""

from __future__ import annotations

import ctypes
import importlib.util
import math
import time
from pathlib import Path
from typing import Any

OUTPUT = "s2b[1].delta"
#: calls per timed batch
BATCH = 64


def _interleaved(fns: dict[str, Any], calls: int, repeats: int = 5, batch: int = BATCH) -> dict[str, float]:
    """Seconds per call of each function: ``repeats`` x ``calls`` calls each, timed in turns in
    batches of ``batch`` calls (each turn times one batch of every function), and the fastest
    batch of each kept. The clock is this thread's CPU time (every layer, pythonfmu's C++
    included, runs on it). The layers are differences of a few microseconds: on a shared
    machine the time a thread waits for a core, or a burst of another process on the same
    core, would swamp them, and the fastest of many short batches taken in turns sees the
    calls' own cost."""
    best = dict.fromkeys(fns, math.inf)
    size = max(1, min(batch, calls))
    for _ in range(repeats * max(1, calls // size)):
        for name, fn in fns.items():
            t0 = time.thread_time()
            for _ in range(size):
                fn()
            best[name] = min(best[name], time.thread_time() - t0)
    return {name: seconds / size for name, seconds in best.items()}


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
        var = extracted.variables[name]
        if var.type == "String":
            slave.set_string([var.valueReference], [str(value)])
        else:
            slave.set_real([var.valueReference], [float(value)])
    slave.exit_initialization_mode()
    return slave


def breakdown(
    extracted, start: dict[str, float], period: float, per_period: int, steps: int, kernel=None
) -> dict[str, Any]:
    """Seconds per doStep (and per one-value read) of each layer, and the differences; with
    ``kernel`` (a call integrating the span of BATCH doSteps with the plain kernel, from the same
    state each time) also the kernel per doStep on the same clock, the harness loop's ratio to
    it, and the floor: pythonfmu's own cost per step (``floor``) on top of the kernel's."""
    h = period / per_period
    vr = extracted.variables[OUTPUT].valueReference

    inst = extracted.instance("breakdown", logging=False)
    inst.initialize(start)
    clock = _Clock(h)
    raw, component = inst.slave.dll.fmi2DoStep, inst.slave.component
    raw_read = inst.slave.dll.fmi2GetReal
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
    inst.free()

    slave = _slave_in_process(extracted, start)
    model = slave._fmu.model
    read = model.readers()[OUTPUT]

    step = model.stepper()  # the call the slave makes: the compiled step, arenas bound

    slave.do_step(model.time, h)  # the first step lays the internal grid
    steps_per_call = round(h / model.h)
    inner = _interleaved(
        {
            "slave_step": lambda: slave.do_step(model.time, h),
            "model_step": lambda: model.step(model.time, h),
            "compiled_step": lambda: step(model.time, h),
            "compiled_empty": lambda: step(-1.0, h),
            "slave_read": lambda: slave.get_real([vr]),
            "reader": read,
        },
        steps,
    )
    slave.terminate()
    out = _layers({**fmi, **inner}, steps_per_call, floor(steps, h))
    if kernel is not None:
        per_step = _interleaved({"kernel": kernel}, max(1, steps // BATCH), batch=1)["kernel"] / BATCH
        fixed = out["pythonfmu_floor_seconds"]["per_communication_step"]
        out["kernel_per_doStep_seconds"] = per_step
        out["harness_loop_over_kernel"] = out["per_doStep_harness_loop_seconds"] / per_step
        # the best an FMU through pythonfmu can do when its step costs what the kernel's does
        out["lowest_fmu_over_kernel_with_pythonfmu"] = (per_step + fixed) / per_step
    return out


def _layers(v: dict[str, float], steps_per_call: int, floor_cost: dict[str, float]) -> dict[str, Any]:
    """The breakdown's JSON from ``breakdown``'s timings ``v`` (seconds per call, by name)."""
    fmpy_step, ctypes_step, slave_step, model_step = (
        v["fmpy_step"], v["ctypes_step"], v["slave_step"], v["model_step"]
    )  # fmt: skip
    compiled_step, compiled_empty = v["compiled_step"], v["compiled_empty"]
    fmpy_read, ctypes_read = v["fmpy_read"], v["ctypes_read"]
    slave_read, reader = v["slave_read"], v["reader"]
    layers = {
        "fmpy_wrapper": fmpy_step - ctypes_step,
        "ctypes_and_pythonfmu": ctypes_step - slave_step,
        "slave_python": slave_step - compiled_step,
        "numba_dispatch": compiled_empty,
        "kernel": compiled_step - compiled_empty,
    }
    return {
        "clock": "thread CPU time, fastest of batches of 64 calls timed in turns",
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
        "cosim_step_python_seconds": model_step - compiled_step,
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
        # a communication step of the harness's stepping loop: the library's doStep, one read
        "per_doStep_harness_loop_seconds": ctypes_step + ctypes_read,
        "pythonfmu_floor_seconds": floor_cost,
    }


def empty_fmu() -> Path:
    """The do-nothing pythonfmu FMU (``empty_slave``), built once into the build folder."""
    from gearset_fmu.build import run_pythonfmu_builder
    from harness.fmi.fmu_runner import build_dir

    dest = build_dir() / "bench-empty"
    fmu = dest / "EmptySlave.fmu"
    script = Path(__file__).with_name("empty_slave.py")
    if not fmu.exists() or fmu.stat().st_mtime < script.stat().st_mtime:
        dest.mkdir(parents=True, exist_ok=True)
        run_pythonfmu_builder(script, dest)
    return fmu


def floor(steps: int, h: float) -> dict[str, float]:
    """pythonfmu's fixed cost per communication step: the library's fmi2DoStep and a one-value
    fmi2GetReal on the do-nothing slave, through fmpy's instance, timed like ``breakdown``."""
    from harness.fmi.fmu_runner import ExtractedFmu

    extracted = ExtractedFmu(empty_fmu())
    try:
        inst = extracted.instance("floor", logging=False)
        inst.initialize({})
        clock = _Clock(h)
        component = inst.slave.component
        do_step, get_real = inst.slave.dll.fmi2DoStep, inst.slave.dll.fmi2GetReal
        refs, values = (ctypes.c_uint * 1)(extracted.variables["y"].valueReference), (ctypes.c_double * 1)()
        best = _interleaved(
            {
                "doStep": lambda: do_step(component, clock.next(), h, 1),
                "getReal": lambda: get_real(component, refs, 1, values),
            },
            steps,
        )
        inst.free()
    finally:
        extracted.cleanup()
    return {
        "empty_slave_fmi2DoStep": best["doStep"],
        "empty_slave_fmi2GetReal_one_value": best["getReal"],
        "per_communication_step": best["doStep"] + best["getReal"],
    }
