"""Wall time per doStep of the FMU in the C master (a host without Python) against fmpy, on the
same scenario, each in fresh processes (best of ``repeats``). Only the doStep calls are timed,
inside each master; reading the outputs after every step is outside the timed part in both."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path
from typing import Any

STEP_NS = 10_000
STEPS = 3000
OUTPUTS = ("s2b[1].delta", "s1.w")
#: the paper's base study (b = 2, C_k = 0.25, e_m = 0.4, e_a = 2 in b_d = 50 um), rattling
START = {
    "mesh.backlash": 1e-4,
    "mesh.te_amplitude": 1e-4,
    "mesh.stiffness_ratio": 0.25,
    "mesh.te_mean": 2e-5,
    "mesh_frequency": 19000.0,
}

_FMPY_CHILD = textwrap.dedent("""
    import json, sys, time
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave
    spec = json.loads(sys.argv[1])
    md = read_model_description(spec["dir"])
    refs = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=spec["dir"],
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="gear")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    for name, value in spec["start_values"].items():
        slave.setReal([refs[name]], [value])
    slave.exitInitializationMode()
    outputs = [refs[n] for n in spec["outputs"]]
    stepping = 0.0
    for i in range(spec["steps"]):
        started = time.perf_counter()
        slave.doStep(currentCommunicationPoint=i * spec["step"], communicationStepSize=spec["step"])
        stepping += time.perf_counter() - started
        slave.getReal(outputs)
    slave.terminate()
    slave.freeInstance()
    print(json.dumps({"per_step_seconds": stepping / spec["steps"]}))
""")


def _fmpy_per_step(fmu_dir: Path) -> float:
    spec = {
        "dir": str(fmu_dir),
        "step": STEP_NS * 1e-9,
        "steps": STEPS,
        "outputs": list(OUTPUTS),
        "start_values": START,
    }
    run = subprocess.run(
        [sys.executable, "-c", _FMPY_CHILD, json.dumps(spec)], capture_output=True, text=True, check=True
    )
    return json.loads(run.stdout.strip().splitlines()[-1])["per_step_seconds"]


def run_c_host_benchmark(fmu: Path | None = None, repeats: int = 3) -> dict[str, Any]:
    """Microseconds per doStep in the C master and in fmpy, and their ratio (C / fmpy)."""
    from harness.fmi.c_host import build_c_host, extract, run_c_host
    from harness.fmi.fmu_runner import ensure_fmu

    fmu = Path(fmu) if fmu else ensure_fmu()
    with tempfile.TemporaryDirectory(prefix="c-host-bench-") as work:
        work = Path(work)
        executable = build_c_host(work / "c_host")
        fmu_dir = extract(fmu, work / "fmu")
        c_times, exit_codes = [], []
        for _ in range(repeats):
            run = run_c_host(executable, fmu_dir, STEP_NS, STEPS, OUTPUTS, START, work)
            exit_codes.append(run.returncode)
            c_times.append(run.per_step_seconds)
        fmpy_times = [_fmpy_per_step(fmu_dir) for _ in range(repeats)]
    c_best, fmpy_best = min(c_times), min(fmpy_times)
    return {
        "case": f"{STEPS} doSteps of {STEP_NS * 1e-9:g} s, rattling base study, fresh processes",
        "c_host_us_per_step": round(1e6 * c_best, 2),
        "fmpy_us_per_step": round(1e6 * fmpy_best, 2),
        "ratio_c_host_over_fmpy": round(c_best / fmpy_best, 3),
        "c_host_exit_codes": exit_codes,
    }


if __name__ == "__main__":
    json.dump(run_c_host_benchmark(), sys.stdout, indent=2)
    print()
