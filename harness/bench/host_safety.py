"""Host safety: the gear FMU run by fmpy in many fresh processes, each of which loads the FMU's
library, runs a scenario (valid runs, invalid parameters, a master's mistakes), frees the
instance, unloads the library and exits. A process that aborts or crashes at any point (for
example ``corrupted double-linked list`` at exit, exit code 134) is counted.

    python -m harness.bench.host_safety --processes 300
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

#: One child process: runs scenario ``argv[2]`` on the FMU ``argv[1]`` and exits normally.
CHILD = textwrap.dedent("""
    import sys
    from fmpy import extract, read_model_description, simulate_fmu
    from fmpy.fmi2 import FMU2Slave

    fmu, scenario = sys.argv[1], sys.argv[2]
    if scenario in ("valid", "invalid"):
        start = {} if scenario == "valid" else {"mesh.backlash": -1e-5, "geometry.z_r": 80}
        simulate_fmu(fmu, stop_time=2e-3, output_interval=1e-4, start_values=start,
                     output=["s2b[1].delta"], debug_logging=True, logger=lambda *a: None)
    else:  # a master's mistakes on one instance, which is then freed and its library unloaded
        md = read_model_description(fmu)
        unzip = extract(fmu)
        slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="m")
        slave.instantiate(loggingOn=True)
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        by_name = {v.name: v.valueReference for v in md.modelVariables}

        def blob():
            state = slave.getFMUstate()
            data = bytes(slave.serializeFMUstate(state))
            slave.freeFMUstate(state)
            return data

        mistakes = [
            lambda: slave.getReal([10**6]),
            lambda: slave.setReal([by_name["geometry.z_s1"]], [1.0]),
            lambda: slave.setReal([by_name["mesh.k_s1a"]], [1.0]),
            lambda: slave.setFMUstate(slave.deSerializeFMUstate(blob()[:100])),
            lambda: slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-5),
            lambda: slave.doStep(currentCommunicationPoint=1.0, communicationStepSize=1e-5),
        ]
        for mistake in mistakes:
            try:
                mistake()
            except Exception:
                pass  # a refused call (fmi2Discard; fmi2Fatal in a fragile FMU) is not what we count
        slave.terminate()
        slave.freeInstance()
    print("clean")
""")
SCENARIOS = ("valid", "invalid", "mistakes")


def _one(fmu: str, scenario: str) -> dict[str, Any]:
    run = subprocess.run([sys.executable, "-c", CHILD, fmu, scenario], capture_output=True, text=True)
    ok = run.returncode == 0 and run.stdout.strip().endswith("clean")
    return {
        "scenario": scenario,
        "returncode": run.returncode,
        "ok": ok,
        "stderr_tail": "" if ok else run.stderr[-400:],
    }


def count_aborts(fmu: str | Path, processes: int = 300, parallel: int = 2) -> dict[str, Any]:
    """Run ``processes`` fresh processes, cycling through SCENARIOS; count those that did not
    exit cleanly (abort, crash, or any non-zero exit)."""
    jobs = [SCENARIOS[i % len(SCENARIOS)] for i in range(processes)]
    with ThreadPoolExecutor(parallel) as pool:
        results = list(pool.map(lambda s: _one(str(fmu), s), jobs))
    failed = [r for r in results if not r["ok"]]
    return {
        "processes": processes,
        "scenarios": {s: jobs.count(s) for s in SCENARIOS},
        "not_clean": len(failed),
        "not_clean_by_scenario": {s: sum(r["scenario"] == s for r in failed) for s in SCENARIOS},
        "aborts_134": sum(r["returncode"] in (134, -6) for r in failed),
        "crashes_139": sum(r["returncode"] in (139, -11) for r in failed),
        "failures": failed[:10],
    }


def main(argv: list[str] | None = None) -> int:
    from harness.fmi.fmu_runner import ensure_fmu

    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--processes", type=int, default=300, help="fresh processes to run")
    parser.add_argument("--parallel", type=int, default=2, help="processes at a time")
    parser.add_argument("--fmu", help="FMU to run (default: build it if needed)")
    args = parser.parse_args(argv)
    report = count_aborts(args.fmu or ensure_fmu(), args.processes, args.parallel)
    print(json.dumps(report, indent=2))
    return 0 if report["not_clean"] == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
