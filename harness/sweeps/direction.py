"""Sweep directions in this process: every point of a direction in order, its rows appended to
``sweep_<direction>.csv`` as they finish; a stepped sweep also checkpoints the FMU state after
every point, so ``resume=True`` continues an interrupted run without redoing or losing a point.

Stepped-sine sweeps change ``mesh_frequency`` between points and keep stepping, so every point
starts from the state the previous one ended in (the mesh phase stays continuous): the response
follows a branch until it jumps, which is what makes hysteresis visible. The independent-point
mode resets the FMU for each point instead (the response from rest).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from harness.results import complete_rows
from harness.sweeps.files import DirectionFiles, csv_path
from harness.sweeps.model import FmuModel
from harness.sweeps.options import (
    DIRECTION_CODES,
    INDEPENDENT,
    STATUS_CODES,
    SweepOptions,
    column_names,
    rows_to_columns,
)
from harness.sweeps.point import PointRunner
from harness.sweeps.postprocess import REGIME_CODES


def run_direction(
    model: FmuModel,
    options: SweepOptions,
    direction: str,
    out: str | Path | None = None,
    resume: bool = False,
    on_point: Callable[[list[float]], None] | None = None,
) -> dict[str, Any]:
    """Run one sweep direction (``up``/``down`` warm-started, or ``independent``).

    With ``out``, rows are appended to ``sweep_<direction>.csv`` as they finish (and the FMU
    state checkpointed for stepped sweeps); ``resume`` continues from those files. Returns
    {"direction", "rows", "model_hash", "elapsed_s", "resumed_points"}."""
    omegas = options.omegas(direction)
    stepped = options.mode == "stepped"
    files = None if out is None else direction_files(model, options, direction, out, resume)
    missing = files.missing if files else list(range(len(omegas)))
    state = files.state if files else None
    t0 = time.perf_counter()
    runner = PointRunner.open(model, options, float(omegas[missing[0] if missing else -1]))
    try:
        if state is not None:
            runner.restore(*state)
        rows = []
        for k, index in enumerate(missing):
            if direction == INDEPENDENT and k > 0:
                runner.restart(float(omegas[index]))
            row = runner.point(float(omegas[index]), direction, index)
            if files is not None:
                files.record(index, row, runner.checkpoint() if stepped else None)
            rows.append(row)
            if on_point is not None:
                on_point(row)
        model_hash = runner.model_hash()
    finally:
        runner.close()
    return {
        "direction": direction,
        "rows": files.sorted_rows() if files else rows,
        "model_hash": model_hash,
        "elapsed_s": time.perf_counter() - t0,
        "resumed_points": len(omegas) - len(missing),
    }


def direction_files(
    model: FmuModel, options: SweepOptions, direction: str, out: str | Path, resume: bool
) -> DirectionFiles:
    """The files of one direction in ``out``, new or resumed."""
    return DirectionFiles(
        out,
        direction,
        column_names(options),
        len(options.omegas(direction)),
        model.signature(options),
        options.mode == "stepped",
        resume,
    )


def load_sweep(out: str | Path, options: SweepOptions) -> dict[str, dict[str, np.ndarray]]:
    """Per-direction columns from a sweep folder."""
    names = column_names(options)
    index = names.index("index")
    paths = {d: csv_path(out, d) for d in options.directions}
    rows = {d: complete_rows(p, len(names)) for d, p in paths.items() if p.exists()}
    return {d: rows_to_columns(sorted(r, key=lambda row: row[index]), options) for d, r in rows.items()}


def run_sweep(model: FmuModel, options: SweepOptions, out: str | Path | None = None) -> dict[str, Any]:
    """All directions of a sweep in this process (into ``out``, if given). Each direction starts
    from rest at its first frequency, so a direction's result does not depend on which process
    or order runs it."""
    results = [run_direction(model, options, d, out) for d in options.directions]
    return {
        "directions": {r["direction"]: r["rows"] for r in results},
        "model_hash": results[0]["model_hash"],
        "elapsed_s": {r["direction"]: r["elapsed_s"] for r in results},
        "resumed_points": {r["direction"]: r["resumed_points"] for r in results},
    }


def sweep_metadata(options: SweepOptions, model: FmuModel, result: dict[str, Any]) -> dict[str, Any]:
    return {
        "sweep": asdict(options),
        "fmu": model.fmu,
        "fmu_model_hash": result["model_hash"],
        "fmu_start_values": model.start_values,
        "w_d_rad_per_s": model.w_d,
        "half_backlash_b_d": model.half_backlash,
        "timings_s": result["elapsed_s"],
        "resumed_points": result["resumed_points"],
        "units": {
            "omega": "w / w_d",
            "omega_rad_per_s": "rad/s",
            "mesh statistics": "delta / b_d",
            "h<k>": "amplitude of the k-th mesh harmonic, delta / b_d",
        },
        "codes": {
            "direction": DIRECTION_CODES,
            "status": STATUS_CODES,
            "regime": REGIME_CODES,
            "order": "n of a period-n motion, 0 when not steady",
        },
    }
