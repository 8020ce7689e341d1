"""A master's mistakes through fmpy: each is a logged error (never fmi2Fatal), the instance keeps
running and its results are those of a run without the mistake."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from gearset_fmu import fmu_hash
from harness.fmi.fmu_runner import FMI_DISCARD, FMI_ERROR, FMI_OK

from ..support import RATTLING, mesh_period

NAMES = ["s2b[1].delta", "s1.w", "mesh_phase"]


def _errors(inst, since: int = 0) -> list[str]:
    return [m.message for m in inst.messages[since:] if m.status == FMI_ERROR]


def _steps(inst, n: int, h: float) -> np.ndarray:
    out = []
    for _ in range(n):
        assert inst.step(h) == FMI_OK
        out.append(inst.get(NAMES))
    return np.array(out)


def _clean_run(extracted, n: int) -> np.ndarray:
    inst = extracted.instance("clean")
    inst.initialize(RATTLING)
    rows = _steps(inst, n, mesh_period(inst) / 8)
    inst.free()
    return rows


def test_master_mistakes_are_logged_errors_and_change_nothing(extracted):
    inst = extracted.instance()
    inst.initialize(RATTLING)
    h = mesh_period(inst) / 8
    slave, variables = inst.slave, extracted.variables
    first = _steps(inst, 4, h)
    state = inst.get_state()
    blob = inst.serialize(state)
    inst.slave.freeFMUstate(state)
    # every call below returned fmi2Fatal (fmpy raises for it) before; now none raises
    assert slave.getReal([10**6]) == [0.0]
    slave.setReal([10**6], [1.0])
    slave.setReal([variables["geometry.z_s1"].valueReference], [30.0])  # an Integer through setReal
    slave.setInteger([variables["mesh.backlash"].valueReference], [1])  # a Real through setInteger
    slave.setReal([variables["s1.w"].valueReference], [5.0])  # an output
    slave.getString([variables["s1.w"].valueReference])
    saved = json.loads(blob)
    for bad in (
        blob[: len(blob) // 2],
        b"\x00garbage",
        b"[1, 2]",
        b'{"values": {"x": 1}, "model": null, "dirty": false}',  # an older layout
        json.dumps({**saved, "values": {"x": 1}}).encode(),
        json.dumps({**saved, "model_hash": "0" * 64}).encode(),  # saved by another model
    ):
        slave.setFMUstate(slave.deSerializeFMUstate(bad))
    errors = _errors(inst)
    expected = [
        "value reference 1000000 is unknown",
        "(geometry.z_s1) is of type Integer, not Real",
        "(mesh.backlash) is of type Real, not Integer",
        "s1.w (causality output) cannot be set",
        "(s1.w) is of type Real, not String",
        "truncated or corrupt",
        "not a saved state",
        "not a saved state of this FMU (no model_hash, explicit, initialised)",
        "do not belong to this FMU",
        "saved by another model (model hash 0000000000000000...",
    ]
    for fragment in expected:
        assert any(fragment in e for e in errors), fragment
    second = _steps(inst, 12, h)
    inst.free()
    assert np.array_equal(np.vstack([first, second]), _clean_run(extracted, 16))


def test_fixed_parameter_after_initialisation_is_refused(extracted):
    inst = extracted.instance()
    inst.initialize(RATTLING)
    h = mesh_period(inst) / 8
    first = _steps(inst, 4, h)
    inst.set({"mesh.k_s1a": 1.0e8})
    assert any("mesh.k_s1a = 100000000.0 rejected: a fixed parameter" in e for e in _errors(inst))
    assert inst.get(["mesh.k_s1a"])[0] == 5.028e8
    second = _steps(inst, 12, h)
    assert np.array_equal(np.vstack([first, second]), _clean_run(extracted, 16))
    n = len(inst.messages)
    inst.set({"mesh.backlash": 0.0})  # tunable: accepted, and the motion changes
    assert _errors(inst, n) == []
    assert not np.array_equal(_steps(inst, 4, h), _clean_run(extracted, 20)[16:])
    inst.free()


@pytest.mark.parametrize("offset", [-1.0, 1.0], ids=["behind", "ahead"])
def test_do_step_at_a_time_other_than_the_fmu_s_is_refused(extracted, offset):
    inst = extracted.instance()
    inst.initialize(RATTLING)
    h = mesh_period(inst) / 8
    first = _steps(inst, 4, h)
    wrong = inst.time + offset * 3 * h
    with pytest.raises(Exception) as info:
        inst.slave.doStep(currentCommunicationPoint=wrong, communicationStepSize=h)
    assert getattr(info.value, "status", None) == FMI_DISCARD
    side = "behind" if offset < 0 else "ahead of"
    assert f"currentCommunicationPoint = {wrong!r} s is {side} the FMU's time" in inst.messages[-1].message
    second = _steps(inst, 12, h)  # the right time continues as if nothing happened
    inst.free()
    assert np.array_equal(np.vstack([first, second]), _clean_run(extracted, 16))


def _fresh_process(script: str, **env: str) -> dict:
    run = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(script)],
        capture_output=True,
        text=True,
        env=os.environ | env,
        check=True,
    )
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_interpreted_kernel_is_announced_once(extracted):
    report = _fresh_process(
        f"""
        import json
        from harness.fmi.fmu_runner import ExtractedFmu
        inst = ExtractedFmu({str(extracted.fmu)!r}, {str(extracted.root)!r}).instance()
        inst.initialize({{}})
        inst.step(1e-6)
        print(json.dumps([(m.status, m.message) for m in inst.messages]))
    """,
        GEARSET_DISABLE_NUMBA="1",
    )
    warnings = [text for status, text in report if status == 1]
    assert len(warnings) == 1
    assert "interpreted, about 80x slower" in warnings[0] and "GEARSET_DISABLE_NUMBA" in warnings[0]


def test_package_runs_from_a_per_hash_cache_folder_and_never_from_a_tampered_one(extracted, tmp_path):
    script = f"""
        import json, sys
        from harness.fmi.fmu_runner import ExtractedFmu
        inst = ExtractedFmu({str(extracted.fmu)!r}, {str(extracted.root)!r}).instance()
        inst.initialize({{}})
        print(json.dumps({{"hash": inst.get(["model_hash"])[0],
                           "file": sys.modules["ravigneaux_fmu_gearset"].__file__}}))
    """
    cache = tmp_path / "cache"
    first = _fresh_process(script, RAVIGNEAUX_FMU_CACHE=str(cache))
    copy = cache / fmu_hash()[:16] / "gearset"
    assert first == {"hash": fmu_hash(), "file": str(copy / "__init__.py")}
    assert list((copy / "__pycache__").glob("stepper.*.nbi"))  # the compiled co-simulation step
    with (copy / "scales.py").open("a") as f:
        f.write("\n# tampered\n")
    second = _fresh_process(script, RAVIGNEAUX_FMU_CACHE=str(cache))
    assert second["hash"] == fmu_hash()
    assert Path(second["file"]).is_relative_to(extracted.unzip_dir)  # the bundled copy instead


def test_cli_says_when_the_kernel_runs_interpreted():
    run = subprocess.run(
        [sys.executable, "-m", "harness", "params"],
        capture_output=True,
        text=True,
        env=os.environ | {"GEARSET_DISABLE_NUMBA": "1"},
        check=True,
    )
    warnings = [line for line in run.stderr.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and "interpreted, about 80x slower" in warnings[0]


@pytest.mark.slow
def test_300_fresh_host_processes_exit_cleanly(built_fmu):
    """Valid runs, invalid parameters and a master's mistakes, each in a fresh fmpy process that
    frees the instance and unloads the library: none may abort or crash."""
    from harness.bench.host_safety import count_aborts

    report = count_aborts(built_fmu, processes=300)
    print(f"{report['not_clean']} of {report['processes']} processes did not exit cleanly")
    assert report["not_clean"] == 0, report["failures"]


def test_simulate_fmu_twice_in_one_process_with_fresh_extractions(built_fmu):
    """fmpy deletes each extraction after its run, while pythonfmu re-executes the slave script
    at every instantiation in the globals of its first import (whose folder is gone by then): an
    exception there would crash the host, so the second run must not depend on those files."""
    report = _fresh_process(f"""
        import json
        from fmpy import simulate_fmu
        rows = [len(simulate_fmu({str(built_fmu)!r}, stop_time=1e-4, output_interval=1e-5,
                                 output=["s1.w"])) for _ in range(3)]
        print(json.dumps(rows))
    """)
    assert report == [11, 11, 11]
