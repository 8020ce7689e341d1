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

from harness.sweeps.steady import SteadyOptions
from harness.sweeps.sweep import SweepOptions, fmu_model, load_sweep, run_direction

from ..support import jump_design

ROOT = Path(__file__).resolve().parents[2]
PY = sys.executable

# A clean softening jump through the real FMU (found with the FMU sweep itself): loaded ten
# times the reference torque so the static mesh deflection clears the gap, TE 0.8 b_d, C_k = 0.
# The up sweep jumps up between Omega 0.34 and 0.36, the down sweep falls between 0.32 and 0.30.
JUMP_SET = ["--ea", "0.8", "--ck", "0", "--set", "input_torque=1500"]


JUMP_OPTIONS = SweepOptions(
    omega_min=0.28, omega_max=0.40, step=0.02, meshes=("s2b[1]",), steady=SteadyOptions(max_periods=120)
)


def cli(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([PY, "-m", "harness", *args], cwd=ROOT, capture_output=True, text=True, **kw)


def test_resume_after_kill_redoes_and_loses_nothing(tmp_path):
    out = tmp_path / "sweep"
    args = [
        "sweep",
        "--serial",
        *JUMP_SET,
        "--omega-min",
        "0.28",
        "--omega-max",
        "0.40",
        "--mesh",
        "s2b[1]",
        "--max-periods",
        "120",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(
        [PY, "-m", "harness", *args], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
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
    assert np.array_equal(
        np.array(straight)[:, keep],
        np.column_stack([rows["up"][n] for n in np.array(load_sweep_names())[keep]]),
    )


def load_sweep_names() -> list[str]:
    from harness.sweeps.sweep import column_names

    return column_names(JUMP_OPTIONS)


def test_hysteresis_through_the_fmu_agrees_with_the_hbm(tmp_path):
    """The stepped FMU sweeps over a softening jump against the HBM seeded by their own steady
    states: every jump matched to a fold of the branch the sweep was on, amplitudes within 1 %."""
    from harness.comparison.hbm_reference import ReferenceSpec, run_reference
    from harness.comparison.metrics import compare
    from harness.comparison.pipeline import model_state_size
    from harness.comparison.sweep_points import points_and_seeds

    options = dataclasses.replace(JUMP_OPTIONS, state_size=model_state_size(jump_design()))
    model = fmu_model(jump_design())
    for d in options.directions:
        run_direction(model, options, d, tmp_path)
    sweeps, seeds = points_and_seeds(tmp_path, options, "s2b[1]")
    up, down = ({p.omega: p.amplitude for p in sweeps[d]} for d in ("up", "down"))
    # hysteresis: at 0.32-0.34 the down sweep stays on the large-amplitude branch
    assert all(down[w] > up[w] + 1.0 for w in (0.32, 0.34))
    assert len(seeds) == sum(p.steady for pts in sweeps.values() for p in pts) >= 10
    ref = run_reference(
        jump_design(), options.omega_min, options.omega_max, ReferenceSpec(harmonics=8), tuple(seeds)
    )
    m = compare(sweeps, ref)
    jumps = m["jumps"]
    assert any(j["direction"] == "up" and j["omega_from"] == 0.34 for j in jumps), jumps
    assert m["unmatched_jumps"] == 0, jumps
    # the down sweep falls between 0.32 and 0.30; next to the fold the motion before the fall may
    # be aperiodic rattling, which is a change of attractor rather than a fold jump
    falls = jumps + m["jumps_from_unsteady_motion"]
    assert any(j["direction"] == "down" and j["omega_from"] == 0.32 and j["omega_to"] == 0.30 for j in falls)
    for j in jumps:  # the fold lies between the two sweep points of its jump
        assert min(j["omega_from"], j["omega_to"]) <= j["matched_fold"] <= max(j["omega_from"], j["omega_to"])
    assert m["points"]["steady_with_hbm"] == m["points"]["steady"]
    assert m["amplitude_error"]["median_relative"] < 0.01, m["amplitude_error"]
