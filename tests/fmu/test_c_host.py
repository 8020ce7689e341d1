"""The FMU in a host without Python: the C master of examples/c_host, in a fresh process whose
environment holds only the documented host lines, against fmpy on the same scenario."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.fmi.c_host import build_c_host, extract, run_c_host
from harness.fmi.host_env import host_environment
from harness.fmi.masters import run_isolated

from ..support import RATTLING, relative_difference

STEP_NS = 10_000  # the scenario of test_fmu_masters
STEPS = 300
OUTPUTS = ("s2b[1].delta", "s1a[2].force", "ab[3].delta_bar", "s1.w", "c.a", "mesh_phase")
START = {**RATTLING, "mesh_frequency": 19000.0}
SCENARIO = (STEP_NS, STEPS, OUTPUTS, START)
UNLOADED = "unloaded the FMU library"  # the C master prints it after dlclose returned


@pytest.fixture(scope="module")
def c_host(tmp_path_factory):
    if host_environment().problems:
        pytest.fail(f"this environment cannot serve a host without Python: {host_environment().problems}")
    return build_c_host(tmp_path_factory.mktemp("c_host") / "c_host")


@pytest.fixture(scope="module")
def fmu_dir(built_fmu, tmp_path_factory):
    return extract(built_fmu, tmp_path_factory.mktemp("c_host_fmu"))


def test_c_host_agrees_with_fmpy_and_exits_cleanly(c_host, fmu_dir, built_fmu, tmp_path):
    reference = run_isolated("fmpy", built_fmu, *SCENARIO, tmp_path)
    run = run_c_host(c_host, fmu_dir, *SCENARIO, tmp_path)
    assert run.returncode == 0, run.log
    assert UNLOADED in run.log  # freed, unloaded with dlclose, then exited with 0
    assert run.rows.shape == reference.shape
    assert np.ptp(reference[:, 1]) > 1e-4  # the scenario rattles through the 100 um backlash
    assert np.allclose(run.rows[:, 0], reference[:, 0], rtol=1e-15, atol=0)
    difference = relative_difference(run.rows[:, 1:], reference[:, 1:])
    print(
        f"C host vs fmpy: max relative difference {difference:.2e}, "
        f"max abs {np.abs(run.rows[:, 1:] - reference[:, 1:]).max():.2e}"
    )
    assert difference < 1e-12
    # the comparison can say no: a mesh frequency 1e-6 higher is visible at this tolerance
    shifted = {**START, "mesh_frequency": 19000.0 * (1 + 1e-6)}
    other = run_c_host(c_host, fmu_dir, STEP_NS, STEPS, OUTPUTS, shifted, tmp_path)
    assert other.returncode == 0, other.log
    assert relative_difference(other.rows[:, 1:], reference[:, 1:]) > 1e-9


def test_invalid_parameter_reaches_the_logger_and_discards(c_host, fmu_dir, tmp_path):
    bad = {"mesh.backlash": -1e-4, "mesh.damping_ratio": -0.5}
    run = run_c_host(c_host, fmu_dir, STEP_NS, 5, ("s2b[1].delta",), bad, tmp_path)
    assert run.returncode == 3, run.log  # the C master's code for a non-OK FMI status, not a signal
    errors = [line for line in run.log.splitlines() if line.startswith("[Error]")]
    assert any("backlash" in line and "-0.0001" in line for line in errors), run.log
    assert any("damping_ratio" in line for line in errors), run.log
    assert "returned fmi2Discard" in run.log
    assert len(run.rows) == 0  # no step was taken
    assert UNLOADED in run.log


def test_wrong_environment_is_a_logged_error_not_a_crash(c_host, fmu_dir, tmp_path):
    env = host_environment().variables()
    # a PYTHONPATH whose numpy does not import (as one from another Python version)
    broken = tmp_path / "broken" / "numpy"
    broken.mkdir(parents=True)
    (broken / "__init__.py").write_text("raise ImportError('numpy built for another interpreter')\n")
    wrong = {**env, "PYTHONPATH": f"{broken.parent}:{env['PYTHONPATH']}"}
    run = run_c_host(c_host, fmu_dir, *SCENARIO, tmp_path, env=wrong)
    assert run.returncode == 3, run.log
    assert "[Fatal]" in run.log and "numpy built for another interpreter" in run.log
    # no libpython preloaded: the library cannot even be loaded, and the master says why
    run = run_c_host(
        c_host, fmu_dir, *SCENARIO, tmp_path, env={k: v for k, v in env.items() if k != "LD_PRELOAD"}
    )
    assert run.returncode == 1, run.log
    assert "undefined symbol" in run.log


@pytest.mark.slow
def test_pythonfmu_deploy_makes_an_environment_for_the_c_host(c_host, fmu_dir, built_fmu, tmp_path):
    """`pythonfmu deploy` installs the FMU's resources/requirements.txt into a fresh virtual
    environment, which then serves the C master alone (pip needs a package index)."""
    import subprocess
    import venv

    scratch = tmp_path / "venv"
    venv.create(scratch, with_pip=True)
    python = scratch / "bin" / "python"
    subprocess.run([python, "-m", "pip", "install", "-q", "pythonfmu==0.7.0"], check=True)
    subprocess.run([scratch / "bin" / "pythonfmu", "deploy", "-f", built_fmu], check=True)
    site_packages = subprocess.run(
        [python, "-c", "import site; print(site.getsitepackages()[0])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    for module in ("numpy", "scipy", "numba"):
        assert any(Path(site_packages).glob(f"{module}-*.dist-info")), module
    env = {**host_environment().variables(), "PYTHONPATH": site_packages}
    reference = run_isolated("fmpy", built_fmu, *SCENARIO, tmp_path)
    run = run_c_host(c_host, fmu_dir, *SCENARIO, tmp_path, env=env)
    assert run.returncode == 0, run.log
    assert "numba is not installed" not in run.log
    assert relative_difference(run.rows[:, 1:], reference[:, 1:]) < 1e-12


def test_host_env_command_prints_this_environment():
    import subprocess
    import sys

    import numpy

    run = subprocess.run([sys.executable, "-m", "harness", "host-env"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    lines = dict(
        line.removeprefix("export ").split("=", 1)
        for line in run.stdout.splitlines()
        if line.startswith("export ")
    )
    assert set(lines) == {"LD_PRELOAD", "PYTHONHOME", "PYTHONPATH"}
    version = f"{sys.version_info.major}.{sys.version_info.minor}"
    assert Path(lines["LD_PRELOAD"]).is_file() and Path(lines["LD_PRELOAD"]).name.startswith(
        f"libpython{version}"
    )
    assert (Path(lines["PYTHONHOME"]) / "lib" / f"python{version}" / "os.py").is_file()
    assert str(Path(numpy.__file__).parent.parent) in lines["PYTHONPATH"].split(":")
