"""The map's files: one CSV per boundary, the region raster as CSV, JSON metadata, and the
record of the boundaries traced so far (``boundaries.json``, rewritten after each one) from which
an interrupted map resumes.

Units: omega dimensionless (w / w_d); the varied field in its SI unit (the design's), also as
the scaled continuation parameter p_scaled; arclength in scaled plane units."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from gearset.errors import ParameterError
from harness.hbm.family import ParameterAxis
from harness.maps.boundaries import GRAZING, Boundary, Meeting
from harness.maps.regions import REGION_CODES, RegionRaster
from harness.results import read_csv, write_csv

#: the boundaries traced so far and the plan they belong to
PROGRESS = "boundaries.json"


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
    if boundary.leading is not None:  # 1 where its mesh grazes first (the region's edge)
        columns["leading"] = boundary.leading.astype(float)
    if boundary.sides is not None:  # +1 where the fold's two solutions lie at larger Omega
        columns["side"] = boundary.sides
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
        "leading_points": None if boundary.leading is None else int(boundary.leading.sum()),
        "bridges": boundary.bridges,
        "sign": boundary.sign,
        "origin": {
            "omega": boundary.origin[1],
            axis.key: axis.physical(boundary.origin[0]),
            "p_scaled": boundary.origin[0],
        },
        "meetings": [
            {
                "omega": m.omega,
                axis.key: axis.physical(m.p),
                "p_scaled": m.p,
                "cusp": m.cusp,
                "planar_tangent": m.planar,
            }
            for m in boundary.meetings
        ],
    }


REGION_UNITS = {"region": REGION_CODES}


def write_progress(out: Path, plan_text: str, boundaries: list[Boundary], axis: ParameterAxis) -> Path:
    """The record of the traced boundaries (after their CSVs: a boundary counts once listed)."""
    path = out / PROGRESS
    listed = [boundary_metadata(i, b, axis) for i, b in enumerate(boundaries)]
    record = {"plan": plan_text, "boundaries": listed}
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(record, indent=1))
    tmp.replace(path)  # whole or not at all, even when killed while writing
    return path


def read_progress(out: Path, plan_text: str, axis: ParameterAxis) -> list[Boundary]:
    """The boundaries an interrupted map of the same plan traced (none if it traced none)."""
    path = out / PROGRESS
    if not path.exists():
        return []
    record = json.loads(path.read_text())
    if record["plan"] != plan_text:
        raise ParameterError(
            [f"--resume: {out} holds a map of another plan ({record['plan'].splitlines()[0]})"], "map"
        )
    return [_read_boundary(out, meta) for meta in record["boundaries"]]


def _read_boundary(out: Path, meta: dict[str, Any]) -> Boundary:
    table = read_csv(out / meta["file"])
    return Boundary(
        meta["kind"],
        table["omega"],
        table["p_scaled"],
        table["arclength"],
        meta["status"],
        tuple((e["status"], e["message"]) for e in meta["ends"]),
        (meta["origin"]["p_scaled"], meta["origin"]["omega"]),
        grazing_kind=meta["grazing_kind"] or "",
        mesh=meta["mesh"] or "",
        meetings=tuple(
            Meeting(m["omega"], m["p_scaled"], m["cusp"], m["planar_tangent"]) for m in meta["meetings"]
        ),
        sign=meta["sign"],
        sides=table.get("side"),
        leading=table["leading"] > 0.5 if meta["kind"] == GRAZING and "leading" in table else None,
        bridges=meta["bridges"],
    )
