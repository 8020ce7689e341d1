"""The sweep command's work: every direction of one design's sweep as tasks (Dask or here),
the points appended to their CSV files as they finish, then ``sweep.json``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from harness.sweeps.options import SweepOptions


def run_sweep_job(design, options: SweepOptions, out: str | Path, client=None, resume: bool = False) -> dict:
    """Sweep ``design`` into ``out`` (the client writes every file; ``resume`` continues an
    interrupted run). Returns the model hash, each direction's wall time and resumed points."""
    from harness.progress import FileProgress
    from harness.results import write_metadata
    from harness.sweeps.direction import sweep_metadata
    from harness.sweeps.files import csv_path
    from harness.sweeps.model import fmu_model
    from harness.sweeps.point_stream import DirectionJob, run_directions

    out = Path(out)
    model = fmu_model(design, packaging=options.fmu)
    jobs = [DirectionJob(model, options, d, str(out)) for d in options.directions]
    total = len(options.grid()) * len(options.directions)
    watcher = FileProgress([csv_path(out, d) for d in options.directions], total)
    try:
        results = run_directions(jobs, client, resume)
    finally:
        watcher.stop()
    summary: dict[str, Any] = {
        "model_hash": results[0]["model_hash"],
        "elapsed_s": {r["direction"]: r["elapsed_s"] for r in results},
        "resumed_points": {r["direction"]: r["resumed_points"] for r in results},
    }
    write_metadata(out / "sweep.json", design, **sweep_metadata(options, model, summary))
    return summary | {"out": str(out)}


__all__ = ["run_sweep_job"]
