"""Instances of the FMU stepped at once from several host threads give, bit for bit, what each
gives stepped alone, and never deadlock: N fmpy instances from N Python threads (each FMI call
runs with the GIL released by ctypes until pythonfmu takes it back), and two instances in one
libcosim execution, stepped by its worker pool."""

from __future__ import annotations

import json
import subprocess
import sys
import threading

import numpy as np
import pytest

from harness.fmi.masters import run_isolated

from ..support import RATTLING

OUTPUTS = ["s2b[1].delta", "s1a[2].force", "ab[3].delta_bar", "s1.w", "c.a", "mesh_phase"]
REPETITIONS = 20
STEPS = 64  # two mesh periods at 32 steps each
#: a different mesh frequency per instance: their results differ, so a mix-up shows
FREQUENCIES = (19000.0, 17500.0, 21000.0, 15800.0)


def _start(k: int) -> dict:
    return {**RATTLING, "mesh_frequency": FREQUENCIES[k]}


def _step(instance, k: int) -> np.ndarray:
    h = 2 * np.pi / FREQUENCIES[k] / 32
    return instance.run(STEPS * h, h, OUTPUTS)


@pytest.fixture(scope="module")
def alone(extracted) -> list[np.ndarray]:
    out = []
    for k in range(len(FREQUENCIES)):
        inst = extracted.instance(f"alone{k}", logging=False)
        inst.initialize(_start(k))
        out.append(_step(inst, k))
        inst.free()
    assert all(np.ptp(rows[:, 1]) > 1e-5 for rows in out)  # the meshes rattle
    return out


def _step_at_once(instances) -> tuple[list, int]:
    """Step every instance from its own thread, all released together: (results or the
    exception each raised, threads still running after 60 s)."""
    results: list = [None] * len(instances)
    start = threading.Barrier(len(instances))

    def work(k: int) -> None:
        try:
            start.wait()
            results[k] = _step(instances[k], k)
        except BaseException as exc:  # reported by the caller, with the repetition
            results[k] = exc

    threads = [threading.Thread(target=work, args=(k,), daemon=True) for k in range(len(instances))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    return results, sum(t.is_alive() for t in threads)


@pytest.mark.parametrize("n", [2, pytest.param(4, marks=pytest.mark.slow)])
def test_instances_stepped_from_threads_equal_serial_stepping(extracted, alone, n):
    differing = 0
    instances = [extracted.instance(f"thread{k}", logging=False) for k in range(n)]
    for rep in range(REPETITIONS):
        for k, inst in enumerate(instances):
            inst.reset()  # fmi2Reset, then a fresh initialisation: as a new instance
            inst.initialize(_start(k))
        results, hung = _step_at_once(instances)
        assert hung == 0, f"repetition {rep}: {hung} threads did not finish within 60 s"
        for k, rows in enumerate(results):
            assert isinstance(rows, np.ndarray), (rep, k, rows)
            differing += not np.array_equal(rows, alone[k])
    for inst in instances:
        inst.free()
    print(
        f"{n} threads x {REPETITIONS} repetitions: {differing} of {n * REPETITIONS} runs differ from serial"
    )
    assert differing == 0


_TWO_IN_ONE = """
import json, sys, numpy as np
from harness.fmi.masters import run
from harness.fmi.system import Component, CoSimSystem
spec = json.loads(sys.argv[1])
system = CoSimSystem(tuple(Component(f"g{k}", spec["fmu"], start) for k, start in enumerate(spec["starts"])))
outputs = [f"g{k}.{name}" for k in range(len(spec["starts"])) for name in spec["outputs"]]
np.save(spec["target"], run("libcosim", system, spec["step_ns"], spec["steps"], outputs))
"""


def test_two_instances_in_one_libcosim_execution_equal_each_alone(built_fmu, tmp_path):
    step_ns, steps = 10_000, 200
    starts = [_start(0), _start(1)]
    spec = {
        "fmu": str(built_fmu),
        "starts": starts,
        "outputs": OUTPUTS,
        "step_ns": step_ns,
        "steps": steps,
        "target": str(tmp_path / "both.npy"),
    }
    done = subprocess.run(
        [sys.executable, "-c", _TWO_IN_ONE, json.dumps(spec)], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-3000:]
    both = np.load(tmp_path / "both.npy")
    width = len(OUTPUTS)
    for k, start in enumerate(starts):
        (tmp_path / f"alone{k}").mkdir()
        single = run_isolated("libcosim", built_fmu, step_ns, steps, OUTPUTS, start, tmp_path / f"alone{k}")
        assert np.array_equal(both[:, 0], single[:, 0])
        assert np.array_equal(both[:, 1 + k * width : 1 + (k + 1) * width], single[:, 1:]), k
    assert not np.array_equal(both[:, 1 : 1 + width], both[:, 1 + width :])  # two different runs
