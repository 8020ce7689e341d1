"""The map's files: one CSV per boundary, the region raster as CSV, JSON metadata.

Units: omega dimensionless (w / w_d); the varied field in its SI unit (the design's), also as
the scaled continuation parameter p_scaled; arclength in scaled plane units."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from harness.hbm.family import ParameterAxis
from harness.maps.boundaries import Boundary
from harness.maps.regions import REGION_CODES, RegionRaster
from harness.results import write_csv


def boundary_name(index: int, boundary: Boundary) -> str:
    tag = boundary.grazing_kind or boundary.kind
    return f"boundary_{index:02d}_{tag}.csv"


def write_boundary(out: Path, index: int, boundary: Boundary, axis: ParameterAxis) -> Path:
    value = np.array([axis.physical(p) for p in boundary.p])
    columns = {
        "omega": boundary.omega,
        axis.key: value,
        "p_scaled": boundary.p,
        "arclength": boundary.arclength,
    }
    return write_csv(out / boundary_name(index, boundary), columns)


def write_raster(out: Path, raster: RegionRaster, axis: ParameterAxis) -> Path:
    om, pp = np.meshgrid(raster.omega, raster.p)
    value = np.vectorize(axis.physical)(pp)
    return write_csv(
        out / "regions.csv", {"omega": om.ravel(), axis.key: value.ravel(), "region": raster.codes.ravel()}
    )


def boundary_metadata(index: int, boundary: Boundary, axis: ParameterAxis) -> dict[str, Any]:
    return {
        "file": boundary_name(index, boundary),
        "kind": boundary.kind,
        "grazing_kind": boundary.grazing_kind or None,
        "mesh": boundary.mesh or None,
        "status": boundary.status,
        "ends": [{"status": s, "message": m} for s, m in boundary.ends],
        "points": int(len(boundary.omega)),
        "origin": {"omega": boundary.origin[1], axis.key: axis.physical(boundary.origin[0])},
        "meetings": [
            {"omega": m.omega, axis.key: axis.physical(m.p), "cusp": m.cusp, "planar_tangent": m.planar}
            for m in boundary.meetings
        ],
    }


REGION_UNITS = {"region": REGION_CODES}
