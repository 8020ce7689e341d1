"""One sweep point through the masters' common session interface: fmpy, libcosim and Ecos run
the same point runner on the same FMU and give the same row."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from harness.sweeps.options import INDEPENDENT, column_names

from ..support import reference

#: a short point from rest on the reference set (b = 2, C_k = 0.25): it settles to period-1
POINT = {"omega": 0.5, "min_periods": 20, "max_periods": 150}

_CHILD = """
import json, sys
from harness.sweeps.model import FmuModel, model_meshes, open_session
from harness.sweeps.options import INDEPENDENT, SweepOptions
from harness.sweeps.point import PointRunner
from harness.sweeps.steady import SteadyOptions
spec = json.loads(sys.argv[1])
model = FmuModel(**spec["model"])
omega = spec["omega"]
steady = SteadyOptions(min_periods=spec["min_periods"], max_periods=spec["max_periods"])
options = SweepOptions(omega_min=omega, omega_max=2 * omega, mode="independent", steady=steady)
session = open_session(model, omega, spec["master"], step=spec["period"])
try:
    runner = PointRunner(session, model, options, model_meshes(model))
    row = runner.point(omega, INDEPENDENT, 0)
    print(json.dumps({"row": row, "hash": runner.model_hash()}))
finally:
    session.close()
"""


def _point(master: str, model, omega: float, period: float) -> dict:
    from dataclasses import asdict

    spec = {"master": master, "model": asdict(model), **POINT, "omega": omega, "period": period}
    done = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(spec)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.splitlines()[-1])


def _fmpy_point(model, omega: float) -> dict:
    from harness.sweeps.options import SweepOptions
    from harness.sweeps.point import PointRunner
    from harness.sweeps.steady import SteadyOptions

    steady = SteadyOptions(min_periods=POINT["min_periods"], max_periods=POINT["max_periods"])
    options = SweepOptions(omega_min=omega, omega_max=2 * omega, mode=INDEPENDENT, steady=steady)
    runner = PointRunner.open(model, options, omega)
    try:
        return {"row": runner.point(omega, INDEPENDENT, 0), "hash": runner.model_hash()}
    finally:
        runner.close()


def test_fmpy_libcosim_and_ecos_run_the_same_sweep_point(built_fmu, extracted):
    pytest.importorskip("libcosimpy")
    pytest.importorskip("ecospy")
    from harness.sweeps.model import fmu_model

    # fmpy in this process, in the tests' stable unpacked folder (its compiled kernels cached)
    model = fmu_model(reference(backlash=2.0, stiffness_ratio=0.25), built_fmu, extracted.root)
    # libcosim counts whole nanoseconds: an Omega whose mesh period is a whole number of them
    period_ns = round(2 * math.pi / (POINT["omega"] * model.w_d) * 1e9)
    omega = 2 * math.pi / (period_ns * 1e-9 * model.w_d)
    rows = {m: _point(m, model, omega, period_ns * 1e-9) for m in ("libcosim", "ecos")}
    rows["fmpy"] = _fmpy_point(model, omega)
    names = column_names_for(omega)
    status, elapsed = names.index("status"), names.index("elapsed_s")
    reference_row = np.array(rows["fmpy"]["row"])
    assert reference_row[status] == 1  # settled: the rows compare a steady state, not a transient
    for master in ("libcosim", "ecos"):
        row = np.array(rows[master]["row"])
        assert rows[master]["hash"] == rows["fmpy"]["hash"], master
        keep = np.arange(len(names)) != elapsed
        # every master passes the FMU the same communication points (an Omega whose period is
        # a whole number of ns): the rows agree bit for bit, NaN where fmpy's has NaN
        np.testing.assert_array_equal(row[keep], reference_row[keep], err_msg=master)


def column_names_for(omega: float) -> list[str]:
    from harness.sweeps.options import SweepOptions

    return column_names(SweepOptions(omega_min=omega, omega_max=2 * omega, mode=INDEPENDENT))
