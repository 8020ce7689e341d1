"""Frequency sweeps of the gear-set FMU: the public names of the sweep modules in one place.

- ``harness.sweeps.options``: what a sweep is asked to do, and its result columns;
- ``harness.sweeps.model``: the FMU behind a sweep and the master session that runs it;
- ``harness.sweeps.point``: one point stepped to steady state through a session;
- ``harness.sweeps.direction``: a direction of points in this process, with its files;
- ``harness.sweeps.point_stream``: directions as point tasks on Dask.
"""

from __future__ import annotations

from harness.sweeps.direction import (
    direction_files,
    load_sweep,
    run_direction,
    run_sweep,
    sweep_metadata,
)
from harness.sweeps.files import ResumeError, csv_path
from harness.sweeps.model import (
    FmuModel,
    fmu_model,
    model_meshes,
    open_session,
    time_history,
)
from harness.sweeps.options import (
    DIRECTION_CODES,
    DIRECTIONS,
    DOWN,
    INDEPENDENT,
    PLANET_1_MESHES,
    STATUS_CODES,
    UP,
    SweepOptions,
    column_names,
    poincare_names,
    rows_to_columns,
    state_names,
)
from harness.sweeps.point import PointDiverged, PointRunner

__all__ = [
    "DIRECTIONS",
    "DIRECTION_CODES",
    "DOWN",
    "INDEPENDENT",
    "PLANET_1_MESHES",
    "STATUS_CODES",
    "UP",
    "FmuModel",
    "PointDiverged",
    "PointRunner",
    "ResumeError",
    "SweepOptions",
    "column_names",
    "csv_path",
    "direction_files",
    "fmu_model",
    "load_sweep",
    "model_meshes",
    "open_session",
    "poincare_names",
    "rows_to_columns",
    "run_direction",
    "run_sweep",
    "state_names",
    "sweep_metadata",
    "time_history",
]
