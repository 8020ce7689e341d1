"""Building the FMU once per test session, and running scenarios through it and in-process."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def built_fmu(tmp_path_factory) -> Path:
    """A fresh build of the current sources (so tests never run a stale FMU)."""
    import build_fmu

    return build_fmu.build(tmp_path_factory.mktemp("fmu") / "RavigneauxGearset.fmu")


@pytest.fixture(scope="session")
def extracted(built_fmu):
    from harness.fmu_runner import ExtractedFmu

    # stable folder: numba's cache next to the bundled sources survives between processes
    return ExtractedFmu(built_fmu, ROOT / "build" / "test-unzip")


def mesh_period(instance) -> float:
    return 2 * math.pi / instance.get(["mesh_frequency"])[0]


OUTPUTS = ["s1.phi", "s1.w", "s1.a", "s2.w", "c.w", "s2b[1].delta", "s2b[1].force", "s1a[2].delta",
           "ab[3].force", "rb[1].delta_bar", "mesh_phase", "mesh_rate"]  # fmt: skip

RATTLING = {"mesh.backlash": 2 * 50e-6, "mesh.te_amplitude": 2 * 50e-6, "mesh.stiffness_ratio": 0.25,
            "mesh.te_mean": 0.4 * 50e-6}  # fmt: skip


def relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    scale = np.maximum(np.abs(a).max(axis=0), 1e-300)
    return float(np.max(np.abs(a - b) / scale))
