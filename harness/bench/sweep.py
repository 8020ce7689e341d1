"""Benchmark of the main job's curve: the stepped-sine FMU sweep (up and down) of the reference set
(b = 2, C_k = 0.25, e_m = 0.4, e_a = 2) over Omega 0.1 .. 2.0, serially and with 2 Dask worker
processes, against the HBM (describing functions) for the same curve; and the FMU sweep through
its per-mesh-cycle outputs against the same sweep code driving the co-simulation model in this
process (the kernel without FMI), and against the sweep through communication samples.

The Omega step is 0.05 (39 points per direction; the main job uses 0.02) to keep the benchmark
at about a minute; points per second do not depend on the step beyond the warm start (a finer
step settles a little faster per point). The Dask time excludes the cluster start-up, which is
reported on its own.
"""

from __future__ import annotations

import time
from typing import Any

from harness.bench.hbm import CASE
from harness.sweeps.sweep import PointRunner, column_names

#: The Omega step of the benchmark sweep (coarser than the main job's 0.02).
STEP = 0.05


def sweep_case():
    """The benchmark's FMU model and stepped-sine options (the paper's base study)."""
    from gearset.presets import preset, with_dimensionless
    from harness.sweeps.sweep import SweepOptions, fmu_model

    design = with_dimensionless(
        preset(CASE["preset"]),
        backlash=CASE["backlash"],
        stiffness_ratio=CASE["stiffness_ratio"],
        te_mean=CASE["te_mean"],
        te_amplitude=CASE["te_amplitude"],
    )
    options = SweepOptions(omega_min=CASE["omega_min"], omega_max=CASE["omega_max"], step=STEP)
    return fmu_model(design), options


def _rate(points: int, seconds: float) -> dict[str, Any]:
    return {"points": points, "seconds": round(seconds, 3), "points_per_second": round(points / seconds, 3)}


def time_serial(model, options) -> dict[str, Any]:
    """Up then down in this process (what ``--serial`` does)."""
    from harness.sweeps.sweep import run_sweep

    t0 = time.perf_counter()
    result = run_sweep(model, options)
    seconds = time.perf_counter() - t0
    return _rate(sum(len(r) for r in result["directions"].values()), seconds)


def time_dask(model, options, workers: int = 2) -> dict[str, Any]:
    """Up and down as two tasks on a local cluster of ``workers`` processes."""
    from harness.cluster.local import dask_client
    from harness.sweeps.sweep import run_direction
    from harness.sweeps.tasks import run_tasks

    t0 = time.perf_counter()
    with dask_client(None, workers) as client:
        startup = time.perf_counter() - t0
        t1 = time.perf_counter()
        results = run_tasks([(run_direction, (model, options, d), {}) for d in options.directions], client)
        seconds = time.perf_counter() - t1
    return _rate(sum(len(r["rows"]) for r in results), seconds) | {
        "workers": workers,
        "cluster_startup_s": round(startup, 3),
    }


class InProcessSession:
    """The co-simulation model the FMU runs, behind the master session interface a sweep point
    uses (``harness.fmi.masters.Session``): the same stepping and outputs with no FMI, pythonfmu
    or ctypes in between."""

    def __init__(self, values: dict[str, Any]) -> None:
        from gearset_fmu.cosim import CoSimModel
        from gearset_fmu.interface import INPUT_ATTRIBUTES, build_model_inputs

        design, config = build_model_inputs(values)
        self.model = CoSimModel(design, config)
        self.model.input_torque, self.model.output_torque = (
            design.input_torque,
            self.model.output_torque_static,
        )
        self.set({k: v for k, v in values.items() if k in INPUT_ATTRIBUTES})
        self.model.initialize(0.0)
        self.time = 0.0
        self.readers = self.model.readers()
        self.length_scale = design.length_scale

    def set(self, values: dict[str, Any]) -> None:
        from gearset_fmu.interface import INPUT_ATTRIBUTES

        for name, value in values.items():
            setattr(self.model, INPUT_ATTRIBUTES[name], float(value))
            self.model.input_time = self.model.time

    def reader(self, names):
        readers = [self.readers.get(n, lambda: 0.0) for n in names]
        return lambda: [r() for r in readers]

    def read(self, names):
        return [self.length_scale if n == "mesh.length_scale" else self.readers[n]() for n in names]

    def read_string(self, name: str) -> str:
        return "in-process"

    def step(self, h: float | None = None) -> None:
        self.model.step(self.time, h)
        self.time += h

    def close(self) -> None:
        self.model = None


def in_process_direction(model, options, direction: str) -> list[list[float]]:
    """One sweep direction with the FMU's sweep code (``PointRunner``) on InProcessSession."""
    from gearset_fmu.interface import outputs

    omegas = options.omegas(direction)
    session = InProcessSession(model.start_values | {"mesh_frequency": float(omegas[0]) * model.w_d})
    meshes = tuple(v.name[: -len(".delta_bar")] for v in outputs() if v.name.endswith(".delta_bar"))
    runner = PointRunner(session, model, options, meshes)
    return [runner.point(float(w), direction, i) for i, w in enumerate(omegas)]


def time_cycle_sweeps(model, options) -> dict[str, Any]:
    """Points per second of the cycle-output sweep through the FMU, the same through the
    in-process model, and the FMU sweep through communication samples (all serial, up and down)."""
    import dataclasses

    from harness.sweeps.sweep import run_direction

    cycles = dataclasses.replace(options, source="cycles")
    samples = dataclasses.replace(options, source="samples")
    warm = dataclasses.replace(cycles, omega_max=cycles.omega_min + cycles.step)
    in_process_direction(model, warm, "up")  # compile (or load) the in-process kernel untimed
    run_direction(model, warm, "up")
    out: dict[str, Any] = {}
    rows: dict[str, list] = {}

    def through(run, opts):
        return lambda: [r for d in opts.directions for r in run(model, opts, d)]

    def fmu_rows(model, opts, d):
        return run_direction(model, opts, d)["rows"]

    runs = {
        "fmu": through(fmu_rows, cycles),
        "kernel": through(in_process_direction, cycles),
        "fmu_samples": through(fmu_rows, samples),
    }
    for key, run in runs.items():
        t0 = time.perf_counter()
        rows[key] = run()
        out[key] = _rate(len(rows[key]), time.perf_counter() - t0)
    elapsed = column_names(cycles).index("elapsed_s")
    same = [r[:elapsed] + r[elapsed + 1 :] for r in rows["fmu"]] == [
        r[:elapsed] + r[elapsed + 1 :] for r in rows["kernel"]
    ]
    return {
        "fmu_points_per_second": out["fmu"]["points_per_second"],
        "kernel_points_per_second": out["kernel"]["points_per_second"],
        "fmu_over_kernel_throughput": round(
            out["fmu"]["points_per_second"] / out["kernel"]["points_per_second"], 3
        ),
        "fmu_samples_points_per_second": out["fmu_samples"]["points_per_second"],
        "cycles_over_samples_throughput": round(
            out["fmu"]["points_per_second"] / out["fmu_samples"]["points_per_second"], 3
        ),
        "fmu_rows_equal_kernel_rows": same,
        "runs": out,
        "note": "same stepped-sine points (up and down, serial); kernel = the sweep code driving the "
        "FMU's co-simulation model in this process (no FMI); fmu_samples = the FMU sweep through 32 "
        "communication samples per period",
    }


def run_sweep_benchmark() -> dict:
    """Points per second of the main job's sweep, serial and on 2 Dask workers, and the HBM
    (describing functions, whole range, no stability) for the same curve."""
    from harness.bench.hbm import time_describing_function

    model, options = sweep_case()
    cycles = time_cycle_sweeps(model, options)
    serial = time_serial(model, options)
    dask = time_dask(model, options)
    hbm = time_describing_function()
    return {
        "case": CASE | {"omega_step": STEP, "directions": list(options.directions)},
        "serial": serial,
        "dask_2_workers": dask,
        "dask_speedup": round(serial["seconds"] / dask["seconds"], 3),
        "hbm_df": {k: hbm[k] for k in ("method", "seconds", "points", "folds", "omega_reached", "status")},
        "sweep_serial_over_hbm_time": round(serial["seconds"] / max(hbm["seconds"], 1e-9), 2),
        **cycles,
    }


__all__ = [
    "STEP",
    "InProcessSession",
    "in_process_direction",
    "run_sweep_benchmark",
    "time_cycle_sweeps",
    "time_dask",
    "time_serial",
]
