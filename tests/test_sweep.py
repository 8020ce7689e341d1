"""FMU sweeps end to end: resume after a killed run, serial vs Dask, hysteresis against the HBM."""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from gearset.presets import preset, with_dimensionless
from harness.steady import SteadyOptions
from harness.sweep import SweepOptions, fmu_model, load_sweep, run_direction

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable

# A clean softening jump through the real FMU (found with the FMU sweep itself): loaded ten
# times the reference torque so the static mesh deflection clears the gap, TE 0.8 b_d, C_k = 0.
# The up sweep jumps up between Omega 0.34 and 0.36, the down sweep falls between 0.32 and 0.30.
JUMP_SET = ["--ea", "0.8", "--ck", "0", "--set", "input_torque=1500"]


def jump_design():
    d = with_dimensionless(preset("ravigneaux_reference"), te_amplitude=0.8, stiffness_ratio=0.0)
    return dataclasses.replace(d, input_torque=1500.0)


JUMP_OPTIONS = SweepOptions(omega_min=0.28, omega_max=0.40, step=0.02, meshes=("s2b[1]",),
                            steady=SteadyOptions(max_periods=120))  # fmt: skip


def cli(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([PY, "-m", "harness", *args], cwd=ROOT, capture_output=True, text=True, **kw)


def test_resume_after_kill_redoes_and_loses_nothing(tmp_path):
    out = tmp_path / "sweep"
    args = ["sweep", "--serial", *JUMP_SET, "--omega-min", "0.28", "--omega-max", "0.40", "--mesh", "s2b[1]",
            "--max-periods", "120", "--out", str(out)]  # fmt: skip
    proc = subprocess.Popen([PY, "-m", "harness", *args], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)  # fmt: skip
    up = out / "sweep_up.csv"
    deadline = time.time() + 60
    while time.time() < deadline and (not up.exists() or up.read_text().count("\n") < 4):
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = up.read_text().splitlines()
    assert 2 <= len(before) - 1 < 7, "killed mid-way through the up sweep"
    done = cli(*args, "--resume")
    assert done.returncode == 0, done.stderr
    rows = load_sweep(out, JUMP_OPTIONS)
    for d in ("up", "down"):
        assert list(rows[d]["index"]) == list(range(7)), d  # every point once, in order
    after = up.read_text().splitlines()
    assert after[: len(before)] == before  # finished points were not redone
    # the resumed sweep continues from the checkpointed FMU state: same as an uninterrupted run
    straight = run_direction(fmu_model(jump_design()), JUMP_OPTIONS, "up")["rows"]
    keep = [i for i, n in enumerate(load_sweep_names()) if n not in ("elapsed_s",)]
    assert np.array_equal(np.array(straight)[:, keep], np.column_stack([rows["up"][n] for n in
                          np.array(load_sweep_names())[keep]]))  # fmt: skip


def load_sweep_names() -> list[str]:
    from harness.sweep import column_names

    return column_names(JUMP_OPTIONS)


def test_hysteresis_through_the_fmu_agrees_with_the_hbm(tmp_path):
    from harness.compare import HbmSpec, MetricOptions, run_compare

    spec = HbmSpec(budget_s=20.0, ends=("low", "high"))
    r = run_compare(jump_design(), JUMP_OPTIONS, spec, tmp_path, progress=False,
                    metric_options=MetricOptions(jump_threshold=0.5, fold_window=0.05))  # fmt: skip
    up, down = r["sweeps"]["up"], r["sweeps"]["down"]
    a_up, a_down = up["s2b[1].amplitude"], down["s2b[1].amplitude"][::-1]
    # hysteresis: at 0.32-0.34 the down sweep stays on the large-amplitude branch
    om = up["omega"]
    both = (om > 0.31) & (om < 0.35)
    assert np.all(a_down[both] > a_up[both] + 1.0)
    jumps = r["metrics"]["jumps"]
    assert any(j["direction"] == "up" and j["amplitude_change"] > 1 for j in jumps)
    assert any(j["direction"] == "down" and j["amplitude_change"] < -1 for j in jumps)
    # stated agreement: every sweep jump within 0.05 of an HBM fold (+ half the step), and the
    # period-1 amplitudes: median within 0.05 b_d of a coexisting stable HBM solution and at least
    # three quarters of them within 0.05 b_d (the single-harmonic HBM misses some impact branches)
    assert jumps and all(j["matched"] for j in jumps), r["table"]
    err = r["metrics"]["amplitude_error"]
    assert err["points_with_stable_hbm"] >= 6
    assert err["median_abs_b_d"] < 0.05, r["table"]
    close = [abs(p["error"]) < 0.05 for p in err["points"]]
    assert sum(close) >= 0.75 * len(close), r["table"]
    assert (tmp_path / "compare.png").stat().st_size > 10000
