"""The native FMU in hosts without Python: the C master of examples/c_host with an empty
environment, 200 instance lives and two threads under AddressSanitizer, and its Windows build
under wine, against the pythonfmu FMU through fmpy."""

from __future__ import annotations

import os
import shutil
import subprocess

import numpy as np
import pytest

from gearset_native.fmu import build_native
from harness.fmi.c_host import build_c_host, extract, run_c_host
from harness.fmi.masters import run_isolated

from ..support import RATTLING

STEP_NS = 10_000
STEPS = 300
OUTPUTS = ("s2b[1].delta", "s1a[2].force", "ab[3].delta_bar", "s1.w", "c.a", "mesh_phase", "s1a[1].cycle.max")
START = {**RATTLING, "mesh_frequency": 19000.0}
SCENARIO = (STEP_NS, STEPS, OUTPUTS, START)
SANITIZERS = ("-fsanitize=address,undefined", "-fno-omit-frame-pointer", "-g")
MINGW = "x86_64-w64-mingw32-gcc"


@pytest.fixture(scope="module")
def native_fmu(tmp_path_factory):
    """The native FMU for RATTLING's gear data, with both platforms' binaries."""
    assignments = tuple(f"{k}={v!r}" for k, v in RATTLING.items())
    return build_native(tmp_path_factory.mktemp("native") / "gear.fmu", assignments=assignments)


@pytest.fixture(scope="module")
def fmu_dir(native_fmu, tmp_path_factory):
    return extract(native_fmu, tmp_path_factory.mktemp("native_dir"))


@pytest.fixture(scope="module")
def c_host(tmp_path_factory):
    return build_c_host(tmp_path_factory.mktemp("host") / "c_host")


def test_a_c_host_with_an_empty_environment_runs_it_like_fmpy_runs_the_pythonfmu_fmu(
    c_host, fmu_dir, native_fmu, built_fmu, tmp_path
):
    run = run_c_host(c_host, fmu_dir, *SCENARIO, tmp_path, env={})  # env -i: no PYTHONHOME, no LD_PRELOAD
    assert run.returncode == 0, run.log
    assert run.rows.shape == (STEPS, len(OUTPUTS) + 1)
    assert np.ptp(run.rows[:, 1]) > 1e-4  # it rattles through the 100 um backlash
    native_fmpy = run_isolated("fmpy", native_fmu, *SCENARIO, tmp_path)
    pythonfmu = run_isolated("fmpy", built_fmu, *SCENARIO, tmp_path)
    assert native_fmpy.shape == pythonfmu.shape == run.rows.shape
    assert np.allclose(run.rows[:, 0], pythonfmu[:, 0], rtol=1e-15, atol=0)  # times: each master's sum
    # every output bit for bit (NaN: a cycle statistic before the first mesh cycle ends)
    assert np.array_equal(run.rows[:, 1:], native_fmpy[:, 1:], equal_nan=True)
    assert np.array_equal(run.rows[:, 1:], pythonfmu[:, 1:], equal_nan=True)
    # the comparison can fail: a mesh frequency one part in 1e9 higher is another run
    other = run_c_host(
        c_host, fmu_dir, STEP_NS, STEPS, OUTPUTS, {**START, "mesh_frequency": 19000.000019}, tmp_path, env={}
    )
    assert not np.array_equal(other.rows[:, 1:], run.rows[:, 1:], equal_nan=True)


def test_a_parameter_the_host_sets_is_the_models_and_a_bad_one_is_logged(
    c_host, fmu_dir, built_fmu, tmp_path
):
    """The host sets gear data before initialisation: the native FMU builds that model (the
    pythonfmu FMU's run, bit for bit); a value the checks refuse is logged, and every step is
    discarded."""
    changed = {
        **START,
        "mesh.backlash": 2e-4,
        "geometry.z_a": 22,
        "geometry.z_s1": 21,
        "mesh.phasing": "sequential",
    }
    run = run_c_host(c_host, fmu_dir, STEP_NS, 40, OUTPUTS, changed, tmp_path, env={})
    assert run.returncode == 0, run.log
    reference = run_isolated("fmpy", built_fmu, STEP_NS, 40, OUTPUTS, changed, tmp_path)
    assert np.array_equal(run.rows[:, 1:], reference[:, 1:], equal_nan=True)
    default = run_c_host(c_host, fmu_dir, STEP_NS, 40, OUTPUTS, START, tmp_path, env={})
    assert not np.array_equal(default.rows[:, 1:], run.rows[:, 1:], equal_nan=True)
    bad = run_c_host(
        c_host, fmu_dir, STEP_NS, 5, OUTPUTS, {**START, "mesh.backlash": -1e-5}, tmp_path, env={}
    )
    assert bad.returncode != 0, bad.log
    assert "[Error]" in bad.log and "backlash = -1e-05: must be >= 0" in bad.log
    assert "doStep refused: invalid parameters" in bad.log and len(bad.rows) == 0


def _sanitized_environment() -> dict[str, str]:
    return {
        "ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0",
        "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1",
    }


def test_200_instance_lives_and_two_threads_under_address_sanitizer(fmu_dir, tmp_path):
    host = build_c_host(tmp_path / "c_host_asan", flags=SANITIZERS)
    run = run_c_host(host, fmu_dir, STEP_NS, 200, OUTPUTS, START, tmp_path, env=_sanitized_environment(),
                     extra=("-c", "200", "-t", "2"))  # fmt: skip
    assert run.returncode == 0, run.log[-3000:]
    assert "cycles 200" in run.report and "threads 2" in run.report
    assert "identical 1" in run.report, run.report
    for finding in ("AddressSanitizer", "LeakSanitizer", "runtime error"):
        assert finding not in run.log, run.log[-3000:]
    # the sanitizers are awake here: a leak in a program built the same way is reported
    leaky = tmp_path / "leaky.c"
    leaky.write_text("#include <stdlib.h>\nint main(void) { void *p = malloc(77); p = 0; return p != 0; }\n")
    compiler = shutil.which("cc") or "gcc"
    subprocess.run([compiler, *SANITIZERS, "-o", str(tmp_path / "leaky"), str(leaky)], check=True)
    found = subprocess.run(
        [str(tmp_path / "leaky")], env=_sanitized_environment(), capture_output=True, text=True
    )
    assert found.returncode != 0 and "LeakSanitizer" in found.stderr and "77 byte" in found.stderr


def test_two_instances_on_two_threads_step_as_they_do_serially(c_host, fmu_dir, tmp_path):
    run = run_c_host(c_host, fmu_dir, STEP_NS, 2000, OUTPUTS, START, tmp_path, env={}, extra=("-t", "2"))
    assert run.returncode == 0, run.log
    line = next(line for line in run.report.splitlines() if line.startswith("threads "))
    fields = line.split()
    assert fields[fields.index("identical") + 1] == "1"
    serial, parallel = (
        float(fields[fields.index("serial_seconds") + 1]),
        float(fields[fields.index("parallel_seconds") + 1]),
    )
    speedup = serial / parallel
    print(
        f"2 instances x 2000 doSteps: serial {serial:.4f} s, on 2 threads {parallel:.4f} s ({speedup:.2f}x)"
    )


def _wine_environment(prefix) -> dict[str, str]:
    return {"WINEPREFIX": str(prefix), "WINEDEBUG": "-all", "PATH": os.environ.get("PATH", "/usr/bin:/bin"),
            "HOME": str(prefix.parent)}  # fmt: skip


def test_the_win64_binary_under_wine_steps_bit_for_bit_like_linux64(c_host, fmu_dir, tmp_path):
    missing = [tool for tool in (MINGW, "wine") if shutil.which(tool) is None]
    if missing:
        pytest.skip(f"needs {missing} (Debian packages gcc-mingw-w64-x86-64, wine64)")
    exe = build_c_host(tmp_path / "c_host.exe", compiler=MINGW)
    env = _wine_environment(tmp_path / "wineprefix")
    windows = run_c_host(exe, fmu_dir, *SCENARIO, tmp_path, env=env, launcher=("wine",), extra=("-t", "2"))
    assert windows.returncode == 0, windows.log
    assert "identical 1" in windows.report
    linux = run_c_host(c_host, fmu_dir, *SCENARIO, tmp_path, env={})
    assert windows.rows.shape == linux.rows.shape == (STEPS, len(OUTPUTS) + 1)
    assert np.array_equal(windows.rows, linux.rows, equal_nan=True)
    assert np.isfinite(linux.rows[-1]).all()  # the cycle statistics are published by then
    us = windows.per_step_seconds * 1e6, linux.per_step_seconds * 1e6
    print(f"win64 under wine: {us[0]:.2f} us per doStep, linux64 {us[1]:.2f} us")
