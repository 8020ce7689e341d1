"""``run_map``: the plan printed, the boundaries traced, regions labelled, files and figure written
(each boundary's CSV as soon as it is traced), optionally checked against an FMU grid."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

from harness.hbm.family import DesignFamily
from harness.hbm.options import HarmonicOptions
from harness.maps.boundaries import Boundary
from harness.maps.build import MapBoundaries, trace_boundaries
from harness.maps.files import (
    boundary_metadata,
    boundary_name,
    read_progress,
    write_boundary,
    write_progress,
    write_raster,
)
from harness.maps.plan import MapPlan
from harness.maps.plots import draw_map
from harness.maps.regions import REGION_CODES, RegionRaster, label_regions


def compute_map(
    plan: MapPlan,
    report: Callable[[str], None] = lambda _: None,
    on_boundary: Callable[[int, Boundary], None] | None = None,
    done: tuple[Boundary, ...] = (),
) -> tuple[DesignFamily, MapBoundaries, RegionRaster]:
    """The boundaries and the region raster of a plan (no files; ``on_boundary`` as each
    boundary is traced; ``done``: boundaries traced before, not traced again)."""
    plan.check()
    family = DesignFamily(plan.design, plan.axis, HarmonicOptions(harmonics=plan.harmonics))
    omega_range = (plan.omega_low, plan.omega_high)
    result = trace_boundaries(
        family,
        omega_range,
        plan.seed_values(),
        plan.trace,
        plan.doublings,
        plan.seed_points,
        plan.max_boundaries,
        report,
        plan.kinds,
        on_boundary,
        done,
    )
    raster = label_regions(
        list(result.boundaries), list(result.seeds), omega_range, plan.axis.span, family.half_backlash
    )
    return family, result, raster


def field_unit(key: str) -> str:
    """The SI unit of a design field as the FMU declares it ('1': dimensionless; '' unknown)."""
    from gearset_fmu.interface import parameters

    units = {v.target.partition(".")[2]: v.unit for v in parameters() if v.target.startswith("design.")}
    return units.get(key, "")


def axis_units(key: str, length: float) -> tuple[float, str]:
    """(scale, label) of the map's vertical axis: lengths in b_d (``length``, m), dimensionless
    fields marked '-', other fields in their SI unit."""
    unit = field_unit(key)
    if unit == "m":
        return length, "b_d"
    return 1.0, {"1": "-", "": ""}.get(unit, unit)


def run_map(
    plan: MapPlan,
    out: str | Path = "results/map",
    report: Callable[[str], None] = print,
    client=None,
    resume: bool = False,
) -> dict[str, Any]:
    """Compute and write the map: map.png, boundary_*.csv, regions.csv, map.json. resume: take
    the boundaries an interrupted run of the same plan wrote to ``out`` and trace the rest."""
    from harness.results import write_metadata

    out = Path(out)
    plan.check()
    report(plan.text())
    axis = plan.axis
    out.mkdir(parents=True, exist_ok=True)
    done = tuple(read_progress(out, plan.text(), axis)) if resume else ()
    traced = list(done)
    files: list[str] = [str(out / boundary_name(i, b)) for i, b in enumerate(done)]

    def on_boundary(index: int, boundary: Boundary) -> None:
        # each boundary's CSV as soon as it is traced, then the record: a long map keeps what it has
        files.append(str(write_boundary(out, index, boundary, axis)))
        traced.append(boundary)
        write_progress(out, plan.text(), traced, axis)

    t0 = time.perf_counter()
    family, result, raster = compute_map(plan, report, on_boundary, done)
    map_seconds = time.perf_counter() - t0
    files += [
        str(write_boundary(out, i, b, axis))
        for i, b in enumerate(result.boundaries)
        if b.kind == "period_doubling"
    ]
    write_raster(out, raster, axis)
    verification = None
    grid_points = None
    if plan.verify:
        from harness.maps.verify import verify_map

        verification = verify_map(plan, family, result, raster, out / "verify", client, report)
        grid_points = verification.pop("points")
    unit_scale, unit_label = axis_units(axis.key, family.length())
    png = draw_map(
        out / "map.png",
        raster,
        list(result.boundaries),
        axis,
        plan.text().splitlines()[0],
        grid_points,
        unit_scale=unit_scale,
        unit_label=unit_label,
    )
    meta = write_metadata(
        out / "map.json",
        plan.design,
        varied={"key": axis.key, "low": axis.low, "high": axis.high, "p_scaled_span": axis.span},
        omega=[plan.omega_low, plan.omega_high],
        harmonics=plan.harmonics,
        seeds=[axis.physical(p) for p in plan.seed_values()],
        doublings=plan.doublings,
        trace=asdict(plan.trace),
        boundaries=[boundary_metadata(i, b, axis) for i, b in enumerate(result.boundaries)],
        skipped_starts=result.skipped,
        notes=list(result.notes),
        region_codes=REGION_CODES,
        map_seconds=map_seconds,
        resumed_boundaries=len(done),
        verification=verification,
        units={
            "omega": "w / w_d",
            axis.key: field_unit(axis.key) or "SI (the design field's unit)",
            "arclength": "scaled plane units",
        },
    )
    report(f"map: {len(result.boundaries)} boundaries in {map_seconds:.1f} s -> {png}")
    return {
        "png": str(png),
        "json": str(meta),
        "boundaries": files,
        "map_seconds": map_seconds,
        "verification": verification,
    }
