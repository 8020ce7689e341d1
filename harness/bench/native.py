"""The native FMU against the kernel and the pythonfmu FMU, ratios in one run.

Case: the paper's base study at Omega = 0.6 (harness.bench's), 32 communication steps per mesh
period, one output read after each step. Timed in turns, best of ``repeats`` each:
- the kernel alone over the same span (``Simulator.run``: the RK4 steps a doStep takes);
- the native FMU and the pythonfmu FMU through fmpy (the harness's stepping loop);
- the native FMU in the C master (only its doStep calls are timed, inside the master);
- a fresh instance's start-up in process (instantiate, initialise: the image is copied, no
  compile), the FMU's size, and two instances on two threads of the C master against the same
  two one after the other (THREAD_RUN times as many doSteps).
"""

from __future__ import annotations

import math
import tempfile
import time
import zipfile
from pathlib import Path
from typing import Any

from gearset import Simulator, assemble, scales

PER_PERIOD = 32
OUTPUT = "s2b[1].delta"
#: the threads' runs are this many times the timed run (about 0.25 s per instance)
THREAD_RUN = 10


def _thread_line(report: str) -> dict[str, float]:
    line = next(text for text in report.splitlines() if text.startswith("threads "))
    fields = line.split()
    return {
        key: float(fields[fields.index(key) + 1])
        for key in ("serial_seconds", "parallel_seconds", "identical")
    }


def run_native_benchmark(periods: int = 100, repeats: int = 5) -> dict[str, Any]:
    from gearset_fmu.interface import build_model_inputs
    from gearset_native.fmu import build_native
    from harness.bench import OMEGA, study_start_values
    from harness.fmi.c_host import build_c_host, extract, run_c_host
    from harness.fmi.fmu_runner import ExtractedFmu, build_dir, ensure_fmu
    from harness.fmi.native import native_assignments, native_fmu

    start = study_start_values()
    design, _ = build_model_inputs(start)
    system = assemble(design.network())
    w = scales(system.network).frequency_from_dimensionless(OMEGA)
    period = 2 * math.pi / w
    h, steps = period / PER_PERIOD, periods * PER_PERIOD
    values = {**start, "mesh_frequency": w}
    sim = Simulator(system)
    y0 = sim.static_state()
    sim.run(period, w)
    native = ExtractedFmu(native_fmu(start), build_dir() / "bench-unzip")
    python = ExtractedFmu(ensure_fmu(), build_dir() / "bench-unzip")

    def kernel() -> float:
        t0 = time.perf_counter()
        sim.run(periods * period, w, y0=y0)
        return time.perf_counter() - t0

    def through(fmu: ExtractedFmu):
        def run() -> float:
            inst = fmu.instance()
            inst.initialize(values)
            t0 = time.perf_counter()
            inst.run(periods * period, h, [OUTPUT])
            elapsed = time.perf_counter() - t0
            inst.free()
            return elapsed

        return run

    def startup() -> float:
        t0 = time.perf_counter()
        inst = native.instance()
        inst.initialize(values)
        elapsed = time.perf_counter() - t0
        inst.free()
        return elapsed

    with tempfile.TemporaryDirectory(prefix="native-bench-") as work:
        work = Path(work)
        host = build_c_host(work / "c_host")
        folder = extract(native.fmu, work / "fmu")
        step_ns = h * 1e9  # the C master takes the step in s; run_c_host's unit is ns

        def c_host() -> float:
            run = run_c_host(host, folder, step_ns, steps, (OUTPUT,), values, work, env={})
            if run.returncode != 0:
                raise RuntimeError(f"the C master failed: {run.log[-500:]}")
            return run.per_step_seconds * steps

        through(python)()  # warm-up: the pythonfmu FMU's kernel compiles (or loads) in process
        timings = {"kernel": kernel, "native_fmpy": through(native), "pythonfmu_fmpy": through(python),
                   "native_c_host": c_host, "native_startup": startup}  # fmt: skip
        best = dict.fromkeys(timings, math.inf)
        for _ in range(repeats):
            for name, fn in timings.items():
                best[name] = min(best[name], fn())
        threads = []
        for _ in range(
            3
        ):  # 10x the doSteps: a thread's start and its arenas' first touch are not the measure
            run = run_c_host(
                host, folder, step_ns, THREAD_RUN * steps, (OUTPUT,), values, work, env={}, extra=("-t", "2")
            )
            threads.append(_thread_line(run.report))
        full = build_native(work / "full.fmu", assignments=native_assignments(start))
        with zipfile.ZipFile(full) as z:
            members = {i.filename: i.file_size for i in z.infolist()}
        size = full.stat().st_size
    t_kernel = best["kernel"]
    fastest = min(threads, key=lambda t: t["parallel_seconds"] / t["serial_seconds"])
    return {
        "case": f"paper base study, Omega = {OMEGA}, {periods} mesh periods, {PER_PERIOD} doSteps per period",
        "doSteps": steps,
        "kernel_seconds": t_kernel,
        "per_doStep_us": {
            k: 1e6 * best[k] / steps for k in ("native_fmpy", "pythonfmu_fmpy", "native_c_host")
        },
        "native_fmpy_over_kernel": best["native_fmpy"] / t_kernel,
        "native_c_host_over_kernel": best["native_c_host"] / t_kernel,
        "pythonfmu_fmpy_over_kernel": best["pythonfmu_fmpy"] / t_kernel,
        "pythonfmu_over_native_fmpy": best["pythonfmu_fmpy"] / best["native_fmpy"],
        "startup_ms": 1e3 * best["native_startup"],
        "fmu_bytes": size,
        "binary_bytes": {k: v for k, v in members.items() if k.startswith("binaries/")},
        "image_bytes": members["resources/gearset.bin"],
        "two_threads_doSteps_per_instance": THREAD_RUN * steps,
        "two_threads_speedup": fastest["serial_seconds"] / fastest["parallel_seconds"],
        "two_threads_identical": all(t["identical"] == 1.0 for t in threads),
        "two_threads_runs": threads,
    }
