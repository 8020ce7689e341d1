"""Results as files: fmpy-compatible CSV plus JSON metadata (parameters, model hash, versions,
command line). No pickles."""

from __future__ import annotations

import json
import os
import platform
import sys
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np


def _format(value: Any) -> str:
    if isinstance(value, str):
        return f'"{value}"' if any(c in value for c in ',"\n') else value
    return f"{float(value):.17g}"


class CsvAppender:
    """The project's one CSV writer: a quoted header (fmpy writes and reads this form), numbers
    as %.17g, strings as they are. Each ``append`` writes one row and flushes it to disk, so a
    long run loses at most the row being written when it is killed.

    resume: keep the rows already in the file (``rows``, complete ones only); a last line
    without its newline was cut by a kill and is dropped, so the next row starts a line of its
    own. A file with another header is refused rather than extended."""

    def __init__(self, path: str | Path, names: list[str], resume: bool = False) -> None:
        self.path = Path(path)
        self.width = len(names)
        self.rows: list[list[Any]] = []
        header = ",".join(f'"{n}"' for n in names) + "\n"
        if resume and self.path.exists() and self.path.stat().st_size:
            text = self.path.read_text()
            complete = text[: text.rfind("\n") + 1]
            if complete and not complete.startswith(header):
                raise ValueError(f"{self.path}: its header is not {header.strip()}")
            if len(complete.encode()) != self.path.stat().st_size:
                with self.path.open("r+b") as f:
                    f.truncate(len(complete.encode()))
            if not complete:
                self.path.write_text(header)
            self.rows = _numeric_rows(complete, self.width)
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.path.write_text(header)

    def append(self, values: list[Any]) -> None:
        if len(values) != self.width:
            raise ValueError(f"row has {len(values)} values, header has {self.width}")
        with self.path.open("a") as f:
            f.write(",".join(_format(v) for v in values) + "\n")
            f.flush()
            os.fsync(f.fileno())
        self.rows.append(list(values))


def _numeric_rows(text: str, width: int) -> list[list[float]]:
    rows = []
    for line in text.split("\n")[1:]:
        parts = line.split(",")
        if len(parts) == width:
            try:
                rows.append([float(v) for v in parts])
            except ValueError:
                continue
    return rows


def complete_rows(path: str | Path, width: int) -> list[list[float]]:
    """The complete numeric rows of a CSV that may still be written (or was cut by a kill)."""
    path = Path(path)
    if not path.exists():
        return []
    text = path.read_text()
    return _numeric_rows(text[: text.rfind("\n") + 1], width)


def write_csv(path: str | Path, columns: dict[str, np.ndarray]) -> Path:
    """A whole table at once (time first, as fmpy writes and reads it), columns of numbers."""
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    table = CsvAppender(path, names)
    with table.path.open("a") as f:
        f.writelines(",".join(_format(v) for v in row) + "\n" for row in data)
    return table.path


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    path = Path(path)
    with path.open() as f:
        names = [n.strip().strip('"') for n in f.readline().strip().split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {n: data[:, i] for i, n in enumerate(names)}


def versions() -> dict[str, str]:
    """The resolved versions of the package and of every library that can change a result."""
    import importlib.metadata

    out = {"python": platform.python_version()}
    for name in (
        "ravigneaux-fmu",
        "numpy",
        "scipy",
        "numba",
        "llvmlite",
        "fmpy",
        "pythonfmu",
        "dask",
        "distributed",
    ):
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            pass
    return out


def write_metadata(path: str | Path, design=None, **extra: Any) -> Path:
    """JSON metadata: the resolved parameter set, model hash, versions and the command line."""
    from gearset.params_io import design_to_dict
    from gearset_fmu import fmu_hash
    from harness.numerics import numerics

    meta: dict[str, Any] = {
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "command_line": [Path(sys.argv[0]).name, *sys.argv[1:]],
        "model_hash": fmu_hash(),  # the FMU reports the same in its model_hash output
        "versions": versions(),
        "numerics": numerics(),  # CPU, numpy SIMD targets, OpenBLAS kernels: they decide last bits
    }
    if design is not None:
        meta["parameters"] = design_to_dict(design)
    meta.update(extra)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(meta, indent=2, default=_jsonable) + "\n")
    return path


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")
