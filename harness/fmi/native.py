"""The native FMU for a design: one per planet count, kept in build/native/.

The native FMU computes its set-up at initialisation from the parameters a master sets (the
compiled gearset.cosim_setup), like the pythonfmu FMU, so one FMU serves every design with the
same planet count (the outputs are declared per planet): a sweep passes the design's values as
start values, as it does to the pythonfmu FMU. The FMU is named by a hash of the sources and the
planet count, so a source change builds afresh.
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
    """The linux64 native FMU that runs a design of ``start_values`` (instantiated with them):
    built if it is missing (or its sources changed), reused otherwise."""
    from gearset_fmu import fmu_hash
    from gearset_native.fmu import FMU_NAME, build_native, native_sources

    planets = int(start_values.get("geometry.n_planets", 3))
    key = hashlib.sha256(
        json.dumps([fmu_hash(), hashlib.sha256(native_sources()).hexdigest(), planets]).encode()
    ).hexdigest()[:16]
    path = (folder or build_dir() / "native") / key / FMU_NAME
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        build_native(path, planets=planets, platforms=("linux64",))
    return path
