"""Model options through the command line: a 1-DOF backlash oscillator driven by torque ripple,
set up with --set alone, against its hand-derived linear response; the new parameters in
``python -m harness params``."""

from __future__ import annotations

import csv
import math
import subprocess
import sys

import numpy as np

from gearset import scales
from gearset.presets import SpurPairDesign

from ..support import ROOT

STEEL = 7850.0


def _spur_pair_by_hand(d: SpurPairDesign) -> dict[str, float]:
    """Inertias (kg m^2) and base radii (m) of the spur pair, from its gear data."""
    out = {}
    for i, z in ((1, d.z_1), (2, d.z_2)):
        pitch = 0.5 * d.module * z
        out[f"I{i}"] = 0.5 * STEEL * math.pi * d.face_width * pitch**4
        out[f"r{i}"] = pitch * math.cos(d.pressure_angle)
    return out


def test_torque_ripple_through_the_cli_matches_the_1dof_linear_response(tmp_path):
    """A spur pair with backlash driven by torque ripple on both gears, set up with --set
    alone; the ripple is small enough to keep the mesh in contact, so the response is that of
    the linear 1-DOF oscillator delta'' + s (c delta' + k delta) = r1 T1 / I1 + r2 T2 / I2."""
    sets = [
        "backlash=1e-4",
        "input_ripple_amplitude_1=5",
        "input_ripple_phase_1=0.3",
        "output_ripple_amplitude_1=-3",
        "output_ripple_phase_1=-1.1",
        "damping_ratio=0.04",
    ]
    cmd = [
        sys.executable,
        "-m",
        "harness",
        "hbm",
        "--preset",
        "spur_pair",
        "--mode",
        "sweep",
        "--omega-min",
        "0.4",
        "--omega-max",
        "1.6",
        "--sweep-step",
        "0.1",
        "--harmonics",
        "3",
        "--no-stability",
        "--out",
        str(tmp_path),
    ]
    for item in sets:
        cmd += ["--set", item]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "hbm.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["converged"] == "1"]
    assert len(rows) >= 20

    d = SpurPairDesign()
    g = _spur_pair_by_hand(d)
    s = g["r1"] ** 2 / g["I1"] + g["r2"] ** 2 / g["I2"]  # 1 / effective mass, 1/kg
    k = d.stiffness
    c = 2 * 0.04 * math.sqrt(k / s)  # eq. 3b
    drive = g["r1"] / g["I1"] * 5 * np.exp(0.3j) + g["r2"] / g["I2"] * (-3) * np.exp(-1.1j)
    worst, omegas = 0.0, set()
    for r in rows:
        w = float(r["omega_rad_per_s"])
        x = drive / (s * k - w**2 + 1j * w * s * c)
        hbm = float(r["g12.delta.a1"]) - 1j * float(r["g12.delta.b1"])  # a1 cos + b1 sin
        worst = max(worst, abs(hbm - x) / abs(x))
        assert float(r["g12.min"]) > 0.5e-4  # in contact throughout: the linear regime
        omegas.add(round(float(r["omega"]), 6))
    assert worst < 1e-6
    # the sweep crosses the resonance w^2 = s k, where the amplitude peaks
    assert (
        min(omegas) * scales(d.network()).frequency
        < math.sqrt(s * k)
        < max(omegas) * scales(d.network()).frequency
    )


def test_new_parameters_appear_in_harness_params():
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "harness",
            "params",
            "--preset",
            "ravigneaux",
            "--set",
            "mesh.damping_model=contact",
            "--set",
            "load.output_ripple_amplitude[2]=7.5",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    lines = {
        line.split("=")[0].strip(): line.split("=", 1)[1].strip()
        for line in done.stdout.splitlines()
        if "=" in line
    }
    assert lines["damping_model"] == "contact" and lines["output_ripple_amplitude_2"] == "7.5"
    assert lines["fixed_member_damping"] == "own_inertia" and lines["input_ripple_phase_1"] == "0.0"
