"""The stepping path does not depend on the BLAS/LAPACK kernels OpenBLAS picks for the CPU.

OpenBLAS chooses its kernels at load time (SkylakeX, Haswell, Zen, ...), and they sum in
different orders. Forcing another kernel family with OPENBLAS_CORETYPE in a fresh process, as
another CPU would pick it, must give the same set-up (mass inverse, natural step bound, static
state) and the same trajectory, kernel and co-simulation alike, bit for bit. Before the set-up
went through ``gearset.exact_order``, Zen kernels moved 5 of the 19 initial-state entries by up
to 6 ulps here, and a chaotic trajectory parted from them."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

SCRIPT = """
import json, math
from gearset import Simulator, assemble, scales
from gearset.presets import preset, with_dimensionless
from gearset.presets.reference import PAPER_BASE_STUDY
from gearset_fmu.cosim import CoSimModel
from gearset_fmu.interface import build_model_inputs

design = with_dimensionless(preset("ravigneaux_reference"), **PAPER_BASE_STUDY)
sim = Simulator(assemble(design.network()))
y0 = sim.static_state()
w = scales(sim.system.network).frequency_from_dimensionless(0.6)
run = sim.run(30 * 2 * math.pi / w, w, y0=y0).states[-1]
design, config = build_model_inputs({"input_flange.mode": "motion", "initial.input_speed": 100.0})
model = CoSimModel(design, config)
model.mesh_frequency, model.input_speed = 6000.0, 100.0
model.initialize(0.0)
for _ in range(40):
    model.step(model.time, 2.5e-5)
print(json.dumps({
    "minv": sim.data.minv.ravel().tolist(), "h_natural": sim.natural_step_bound(),
    "static_state": y0.tolist(), "kernel_run": run.tolist(), "cosim_run": model.y.tolist(),
}))
"""


#: the instruction set each forced kernel family needs (forced on a CPU without it, OpenBLAS
#: dies of SIGILL)
NEEDS = {"Zen": "avx2", "Haswell": "avx2", "Sandybridge": "avx", "SkylakeX": "avx512f"}


def _cpu_flags() -> set[str]:
    try:
        with open("/proc/cpuinfo") as f:
            return {flag for line in f if line.startswith("flags") for flag in line.split(":", 1)[1].split()}
    except OSError:
        return set()


def _runnable(coretype: str) -> None:
    flags = _cpu_flags()
    if flags and NEEDS[coretype] not in flags:
        pytest.skip(f"this CPU lacks {NEEDS[coretype]}, which OpenBLAS's {coretype} kernels need")


def _run(coretype: str | None) -> dict:
    env = dict(os.environ)
    env.pop("OPENBLAS_CORETYPE", None)
    if coretype:
        env["OPENBLAS_CORETYPE"] = coretype
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def default_run() -> dict:
    return _run(None)


def _differences(a: dict, b: dict) -> dict[str, int]:
    out = {}
    for key, values in a.items():
        values = values if isinstance(values, list) else [values]
        other = b[key] if isinstance(b[key], list) else [b[key]]
        out[key] = sum(x != y for x, y in zip(values, other))  # floats from JSON: exact repr
    return out


def test_zen_kernels_give_the_same_set_up_and_trajectory(default_run):
    """Zen: what an AMD EPYC picks (the machine whose paper-study counts differed)."""
    _runnable("Zen")
    assert _differences(default_run, _run("Zen")) == dict.fromkeys(default_run, 0)


@pytest.mark.slow
@pytest.mark.parametrize("coretype", ["Haswell", "Sandybridge", "SkylakeX"])
def test_other_kernel_families_give_the_same_set_up_and_trajectory(default_run, coretype):
    _runnable(coretype)
    assert _differences(default_run, _run(coretype)) == dict.fromkeys(default_run, 0)
