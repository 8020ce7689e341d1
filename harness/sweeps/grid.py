"""Parameter grids: every combination of dimensionless values (b, C_k, e_m, e_a) and SI
field values is swept through the FMU (up and down, or independent points), the points running
as Dask tasks (``harness.sweeps.point_stream``), into one tidy table ``grid.csv``: one row
per combination x Omega x direction with the per-point statistics, the steady-state label and
the impact regime of the s2-b1 mesh (the paper's; else the first recorded mesh).
``grid.json`` holds the metadata.

Each combination's raw sweep files live in ``<out>/data/<combination>/`` (so ``resume`` works
per combination as it does for ``sweep``).
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.results import CsvAppender
from harness.sweeps.options import DIRECTION_CODES, STATUS_CODES, SweepOptions, column_names
from harness.sweeps.postprocess import REGIME_CODES
from harness.sweeps.steady import NOT_SETTLED, period_label

#: dimensionless grid names -> with_dimensionless keyword
DIMENSIONLESS = {"b": "backlash", "ck": "stiffness_ratio", "em": "te_mean", "ea": "te_amplitude"}
_DIRECTIONS = {v: k for k, v in DIRECTION_CODES.items()}
_REGIMES = {v: k for k, v in REGIME_CODES.items()}


@dataclass(frozen=True)
class Combination:
    """One grid point: dimensionless values (name -> value) and SI field overrides."""

    dimensionless: tuple[tuple[str, float], ...]
    si: tuple[tuple[str, str], ...]

    @property
    def key(self) -> str:
        parts = [f"{k}{v:g}" for k, v in self.dimensionless] + [f"{k}={v}" for k, v in self.si]
        return "_".join(parts).replace("/", "-") or "base"

    def design(self, base):
        from gearset.params_io import apply_overrides
        from gearset.presets import with_dimensionless
        from gearset_fmu.interface import design_field_names

        design = apply_overrides(base, [f"{k}={v}" for k, v in self.si], design_field_names())
        design = with_dimensionless(design, **{DIMENSIONLESS[k]: v for k, v in self.dimensionless})
        design.network()  # validate now: one clear message for out-of-range values
        return design


def combinations(dimensionless: dict[str, list[float]], si: dict[str, list[str]]) -> list[Combination]:
    """The Cartesian product of the given values (names with no values are left at the preset's)."""
    dim = [(k, v) for k, v in dimensionless.items() if v]
    grid = [(k, v) for k, v in si.items() if v]
    out = []
    for values in itertools.product(*[v for _, v in dim], *[v for _, v in grid]):
        d = tuple((k, float(x)) for (k, _), x in zip(dim, values[: len(dim)]))
        s = tuple((k, str(x)) for (k, _), x in zip(grid, values[len(dim) :]))
        out.append(Combination(d, s))
    return out


def parse_grid(items: list[str] | None) -> dict[str, list[str]]:
    """``KEY=V1,V2,...`` SI grid arguments -> {KEY: [V1, V2, ...]}."""
    from gearset.errors import ParameterError

    out: dict[str, list[str]] = {}
    for item in items or []:
        key, sep, values = item.partition("=")
        if not sep or not key or not values:
            raise ParameterError([f"--grid {item!r}: expected KEY=V1,V2,..."], "study grid")
        out[key.strip()] = [v.strip() for v in values.split(",") if v.strip()]
    return out


def _label(status: float, order: float) -> str:
    if int(status) == STATUS_CODES["periodic"]:
        return period_label(int(order))
    return {v: k for k, v in STATUS_CODES.items()}.get(int(status), NOT_SETTLED)


def tidy_rows(combos: list[Combination], results: list[dict[str, Any]], options: SweepOptions):
    """(header, rows) of the tidy table: parameter columns, the sweep columns, label, regime."""
    names = column_names(options)
    dim_names = sorted({k for c in combos for k, _ in c.dimensionless}, key=list(DIMENSIONLESS).index)
    si_names = sorted({k for c in combos for k, _ in c.si})
    regime_col = names.index(f"{regime_mesh(options)}.regime")
    header = ["combination", *dim_names, *si_names, "direction_name", *names, "label", "regime_name"]
    rows = []
    per_combo = len(options.directions)
    for i, result in enumerate(results):
        c = combos[i // per_combo]
        dim, si = dict(c.dimensionless), dict(c.si)
        for row in result["rows"]:
            label = _label(row[names.index("status")], row[names.index("order")])
            rows.append(
                [
                    c.key,
                    *[dim.get(k, "") for k in dim_names],
                    *[si.get(k, "") for k in si_names],
                    result["direction"],
                    *row,
                    label,
                    _REGIMES[int(row[regime_col])],
                ]
            )
    return header, rows


def regime_mesh(options: SweepOptions) -> str:
    """The mesh whose regime is named in the table: the paper's s2-b1 when recorded."""
    return "s2b[1]" if "s2b[1]" in options.meshes else options.meshes[0]


def write_table(path: Path, header: list[str], rows: list[list[Any]]) -> Path:
    table = CsvAppender(path, header)
    for row in rows:
        table.append(row)
    return table.path


def run_grid(
    base,
    combos: list[Combination],
    options: SweepOptions,
    out: str | Path = "results/grid",
    client=None,
    resume: bool = False,
) -> dict[str, Any]:
    """Sweep every combination (each point one task on Dask; the client writes every file) and
    write grid.csv + grid.json."""
    from harness.progress import Progress
    from harness.results import write_metadata
    from harness.sweeps.point_stream import DirectionJob, run_directions
    from harness.sweeps.sweep import fmu_model

    out = Path(out)
    t0 = time.perf_counter()
    designs = [c.design(base) for c in combos]  # all validated before any work starts
    jobs = [
        DirectionJob(fmu_model(design, packaging=options.fmu), options, d, str(out / "data" / c.key))
        for c, design in zip(combos, designs)
        for d in options.directions
    ]
    bar = Progress(len(jobs) * len(options.grid()), "grid points")
    results = run_directions(jobs, client, resume, on_point=lambda row: bar.advance())
    bar.close()
    header, rows = tidy_rows(combos, results, options)
    table = write_table(out / "grid.csv", header, rows)
    from dataclasses import asdict

    elapsed = time.perf_counter() - t0
    write_metadata(
        out / "grid.json",
        base,
        sweep=asdict(options),
        combinations=[
            {"key": c.key, "dimensionless": dict(c.dimensionless), "si": dict(c.si)} for c in combos
        ],
        fmu_model_hash=results[0]["model_hash"] if results else None,
        rows=len(rows),
        columns=header,
        regime_mesh=regime_mesh(options),
        elapsed_s=elapsed,
        units={
            "dimensionless": "b, e_m, e_a in b_d; C_k -",
            "si": "design fields, SI",
            "omega": "w / w_d",
            "mesh statistics": "delta / b_d",
        },
        codes={"direction": DIRECTION_CODES, "status": STATUS_CODES, "regime": REGIME_CODES},
        dask=None if client is None else str(client.scheduler_info().get("address")),
    )
    return {"table": str(table), "rows": len(rows), "combinations": len(combos), "elapsed_s": elapsed}


__all__ = ["Combination", "combinations", "parse_grid", "run_grid", "tidy_rows", "write_table"]
