"""Results as files: fmpy-compatible CSV plus JSON metadata (parameters, model hash, versions,
command line). No pickles."""

from __future__ import annotations

import json
import platform
import sys
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np


def write_csv(path: str | Path, columns: dict[str, np.ndarray]) -> Path:
    """CSV with a quoted header (time first, as fmpy writes and reads it)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    header = ",".join(f'"{n}"' for n in names)
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.17g")
    return path


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    path = Path(path)
    with path.open() as f:
        names = [n.strip().strip('"') for n in f.readline().strip().split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {n: data[:, i] for i, n in enumerate(names)}


def versions() -> dict[str, str]:
    import numpy
    import scipy

    out = {"python": platform.python_version(), "numpy": numpy.__version__, "scipy": scipy.__version__}
    for name in ("numba", "fmpy", "pythonfmu"):
        try:
            out[name] = __import__(name).__version__
        except (ImportError, AttributeError):
            pass
    return out


def write_metadata(path: str | Path, design=None, **extra: Any) -> Path:
    """JSON metadata: the resolved parameter set, model hash, versions and the command line."""
    from gearset.params_io import design_to_dict
    from gearset.report import model_hash

    meta: dict[str, Any] = {
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "command_line": [Path(sys.argv[0]).name, *sys.argv[1:]],
        "model_hash": model_hash(),
        "versions": versions(),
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
