"""FMU start-up: a fresh process extracts the FMU into a new folder, instantiates, initialises
and takes one step. The first such process on a machine compiles the numba kernel; the second,
with its own fresh extraction, loads the compiled kernel from the per-model-hash cache."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path
from typing import Any

_CHILD = textwrap.dedent("""
    import json, sys, time
    t0 = time.perf_counter()
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    fmu = sys.argv[1]
    md = read_model_description(fmu)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="startup")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-5)
    seconds = time.perf_counter() - t0
    slave.terminate()
    slave.freeInstance()
    print(json.dumps({"seconds": seconds}))
""")


def _fresh_process(fmu: Path, cache: Path) -> float:
    env = os.environ | {"RAVIGNEAUX_FMU_CACHE": str(cache)}
    run = subprocess.run(
        [sys.executable, "-c", _CHILD, str(fmu)], capture_output=True, text=True, env=env, check=True
    )
    return json.loads(run.stdout.strip().splitlines()[-1])["seconds"]


def run_startup_benchmark(fmu: Path | None = None) -> dict[str, Any]:
    """Seconds from a fresh process's first fmpy import to its first finished doStep, for the
    first process (empty kernel cache) and a second one (fresh extraction, warm cache)."""
    from harness.fmi.fmu_runner import ensure_fmu

    fmu = Path(fmu) if fmu else ensure_fmu()
    with tempfile.TemporaryDirectory(prefix="fmu-cache-") as cache:
        first = _fresh_process(fmu, Path(cache))
        second = _fresh_process(fmu, Path(cache))
    what = "fresh process: fmpy import, new extraction, instantiate, initialise, one doStep"
    return {"first_seconds": first, "second_seconds": second, "what": what}
