"""gearset_fmu: the gear set as an FMI 2.0 co-simulation FMU, on top of the physics in gearset.

cosim: co-simulation stepping (inputs, a fixed internal grid, outputs, saved state).
interface: the FMU's variable table (names, units, defaults, meaning, mapping to the design).
instance: one FMU instance's values and model, and what a master's calls do to them.
settings: build-time settings (planet count, design defaults), rewritten in each FMU's copy.
build: builds, completes and validates the FMU with pythonfmu and fmpy (not bundled).

Inside an FMU this package is loaded beside its own copy of gearset (see slave/bootstrap.py); it
imports gearset only at module level, so that copy is the one it binds to.
"""

from __future__ import annotations

import hashlib
import uuid
from pathlib import Path

from gearset.report import model_hash

from . import cosim, instance, interface

ADAPTER_DIR = Path(__file__).resolve().parent
#: adapter files that make the FMU but never run in it: not bundled, not in the model hash
BUILD_ONLY = ("build.py",)


def fmu_hash() -> str:
    """SHA-256 over the physics and the adapter sources an FMU runs (``BUILD_ONLY`` left out):
    identifies what an FMU executes, so a change to how it is built or documented keeps it."""
    return model_hash(ADAPTER_DIR, exclude=BUILD_ONLY)


def fmu_uuid(extra: bytes = b"") -> str:
    """A GUID derived from ``fmu_hash`` (and ``extra``, e.g. the slave's source): building twice
    from the same sources gives the same, any source change gives another."""
    extra_hash = hashlib.sha256(extra).hexdigest()
    return str(uuid.uuid5(uuid.NAMESPACE_URL, f"ravigneaux-fmu:{fmu_hash()}:{extra_hash}"))


__all__ = ["ADAPTER_DIR", "BUILD_ONLY", "cosim", "fmu_hash", "fmu_uuid", "instance", "interface"]
