"""The native FMU of a design: built once per parameter set and kept in build/native/.

The native FMU computes its set-up at build time (gearset_native.fmu), so a design with other
gear data is another FMU. They are named by a hash of the sources and the parameter values, so
a sweep, a grid or a study that returns to a design reuses its FMU, and a source change builds
afresh. The compiled model is shared by all of them (gearset_native.fmu keeps the objects), so a
new design costs its set-up and a link, a few seconds.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from harness.fmi.fmu_runner import build_dir


def native_assignments(start_values: dict[str, Any]) -> tuple[str, ...]:
    """``start_values`` (FMU name -> value, as gearset_fmu.interface.fmu_start_values gives
    them) as the native build's ``--set`` assignments: the parameters only (inputs stay inputs),
    floats written to round-trip exactly."""
    from gearset_fmu import interface

    parameters = {v.name for v in interface.parameters() if v.causality == "parameter"}
    return tuple(
        f"{name}={value!r}" if isinstance(value, float) else f"{name}={value}"
        for name, value in sorted(start_values.items())
        if name in parameters
    )


def native_fmu(start_values: dict[str, Any], folder: Path | None = None) -> Path:
    """The linux64 native FMU for ``start_values``: built if it is missing (or its sources
    changed), reused otherwise."""
    from gearset_fmu import fmu_hash
    from gearset_native.fmu import FMU_NAME, build_native, native_sources

    assignments = native_assignments(start_values)
    key = hashlib.sha256(
        json.dumps([fmu_hash(), hashlib.sha256(native_sources()).hexdigest(), assignments]).encode()
    ).hexdigest()[:16]
    path = (folder or build_dir() / "native") / key / FMU_NAME
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        build_native(path, assignments=assignments, platforms=("linux64",))
    return path
