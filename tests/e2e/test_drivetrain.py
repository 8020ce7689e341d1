"""The drivetrain SSP (engine -> gear set in rolling mode -> vehicle) in libcosim, Ecos and
fmpy: the masters agree, power balances, and the mesh frequency follows z (w_s1 - w_c)."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from harness import drivetrain as dt

ROOT = Path(__file__).resolve().parents[2]
MASTERS = ("libcosim", "ecos", "fmpy")
#: outputs that depend directly on the gear's inputs: read after the new inputs were passed on
#: they would differ from a read right after doStep by one step's input change (2e-3 of range)
FEEDTHROUGH = ("gear.input_flange.shaft_torque", "gear.output_flange.shaft_torque")


@pytest.fixture(scope="module")
def ssp(tmp_path_factory) -> Path:
    from harness.drivetrain.fmus import build

    return build(tmp_path_factory.mktemp("drivetrain"), dt.SHORT)["ssp"]


RUNNER = """
import sys, tempfile, numpy as np
from harness import drivetrain as dt
with tempfile.TemporaryDirectory() as extract_to:
    r = dt.run(sys.argv[1], sys.argv[2], dt.SHORT, extract_to)
np.savez(sys.argv[3], **r)
"""


def _runs(ssp: Path, masters: tuple[str, ...], folder: Path) -> dict[str, dict[str, np.ndarray]]:
    # each master in its own process: loading and unloading the pythonfmu binaries in-process
    # leaves the host unable to instantiate that FMU again (later tests would fail)
    out = {}
    for name in masters:
        target = folder / f"{name}.npz"
        subprocess.run([sys.executable, "-c", RUNNER, name, str(ssp), str(target)], check=True, cwd=ROOT)
        with np.load(target) as data:
            out[name] = {k: data[k] for k in data.files}
    return out


@pytest.fixture(scope="module")
def runs(ssp, tmp_path_factory) -> dict[str, dict[str, np.ndarray]]:
    return _runs(ssp, MASTERS, tmp_path_factory.mktemp("runs"))


def test_the_native_gear_fmu_gives_the_same_run_in_libcosim_and_ecos(runs, tmp_path):
    """The same SSP with the native gear FMU (built for the SSP's gear parameters): every
    recorded output of every step bit-identical to the pythonfmu gear FMU's run, in each master."""
    from harness.drivetrain.fmus import build

    native_ssp = build(tmp_path / "fmus", dt.SHORT, gear="native")["ssp"]
    with zipfile.ZipFile(native_ssp) as z:
        assert "resources/RavigneauxGearset_native.fmu" in z.namelist()
    native = _runs(native_ssp, ("libcosim", "ecos"), tmp_path)
    for master, rows in native.items():
        reference = runs[master]
        assert set(rows) == set(reference)
        different = [k for k in reference if not np.array_equal(rows[k], reference[k])]
        assert different == [], (master, different)
        assert np.ptp(rows["gear.s1.w"]) > 10.0  # the run-up moved


def test_masters_agree(runs):
    """Every recorded output agrees to 2e-10 of its range (measured: ~3e-12): all three step
    the same FMUs in the same Jacobi order with the same inputs and sample at the same point of
    the cycle, the direct-feedthrough shaft torques included (harness.fmi.masters)."""
    reference = runs["fmpy"]
    for name in ("libcosim", "ecos"):
        rows = runs[name]
        assert np.array_equal(rows["time"], reference["time"])
        for key, ref in reference.items():
            scale = max(np.ptp(ref), np.abs(ref).max(), 1e-30)
            diff = np.abs(rows[key] - ref).max() / scale
            assert diff < 2e-10, (name, key, diff)
    assert set(FEEDTHROUGH) <= set(reference)


@pytest.mark.parametrize("master", MASTERS)
def test_power_balance(runs, master):
    """Engine work = road work + kinetic-energy change + shaft energy + damper dissipation, to
    0.2 % of the engine work (measured: ~6e-5; the remainder is the sample-and-hold coupling
    error and the sampling error of the dissipation integrals)."""
    balance = dt.energy_balance(runs[master], dt.SHORT)
    print(master, balance)
    assert balance.engine_work > 1000.0 and balance.road_work > 0.0
    assert balance.shaft_dissipation > 0.0 and balance.mesh_dissipation >= 0.0
    assert abs(balance.relative_residual) < 2e-3


def test_mesh_frequency_follows_the_motion(runs):
    r = runs["libcosim"]
    check = dt.mesh_frequency_check(r, dt.kinematics(dt.SHORT).z_s1)
    assert check["max_relative_difference"] < 1e-9
    # and the motion is the kinematic one: s2 follows s1 through the ratio (within shaft wind-up)
    late = r["time"] > 0.15
    ratio = r["gear.s2.w"][late] / r["gear.s1.w"][late]
    assert np.median(ratio) == pytest.approx(dt.kinematics().ratio, rel=0.02)


@pytest.mark.slow
def test_run_up_crosses_the_resonances_where_predicted(tmp_path):
    """The full run-up (about 1.5 min in libcosim): the mesh-order track of the mesh force peaks
    where the mesh order meets the first in-phase gear mode, within 2 %."""
    from harness.drivetrain.cli import analyse
    from harness.drivetrain.fmus import build

    paths = build(tmp_path / "fmus", dt.RUN_UP)
    target = tmp_path / "run_up.npz"
    runner = RUNNER.replace("dt.SHORT", "dt.RUN_UP")
    subprocess.run(
        [sys.executable, "-c", runner, "libcosim", str(paths["ssp"]), str(target)], check=True, cwd=ROOT
    )
    with np.load(target) as data:
        records = {k: data[k] for k in data.files}
    summary = analyse(records, dt.RUN_UP, tmp_path / "out")
    kin = dt.kinematics()
    wn = dt.natural_frequencies(dt.RUN_UP)
    first_gear_mode = wn[wn > 5000][0]
    assert summary["peak_speeds_rad_s"]["gear.s1a[1].force mesh"] == pytest.approx(
        first_gear_mode / kin.mesh_order, rel=0.02
    )
    assert abs(summary["energy_balance"]["relative_residual"]) < 2e-3
    assert (tmp_path / "out" / "campbell.png").stat().st_size > 10_000


def test_ssd_validates_and_reads_back_as_the_same_system(ssp, tmp_path):
    """fmpy's SSD reader validates the written file against the SSP 1.0 schema; reading it back
    gives every component's start values (String ones included), outputs and connections."""
    from fmpy.ssp.ssd import read_ssd

    from harness.fmi.ssp import read_ssp

    ssd = read_ssd(str(ssp), validate=True)
    assert {c.name for c in ssd.system.elements} == {"engine", "gear", "vehicle"}
    back = read_ssp(ssp, tmp_path)
    expected = dt.system(dt.SHORT, {c.fmu.stem: c.fmu for c in back.components})
    assert back.connections == expected.connections
    for got, want in zip(back.components, expected.components):
        assert (got.name, got.outputs) == (want.name, want.outputs)
        assert got.start_values == want.start_values
        assert got.fmu.read_bytes()[:4] == b"PK\x03\x04"
    assert back.component("gear").start_values["excitation.mode"] == "rolling"
