"""Fixtures shared by the unit, FMU and end-to-end tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from gearset import Simulator, assemble, scales

from .support import ROOT, backlash_oscillator_system, reference


@pytest.fixture(scope="session")
def linear_reference():
    """Reference set, linear: no backlash, constant stiffness, in-phase TE of 0.2 b_d."""
    design = reference(backlash=0.0, stiffness_ratio=0.0, te_mean=0.4, te_amplitude=0.2)
    system = assemble(design.network())
    return design, system, Simulator(system), scales(system.network)


@pytest.fixture(scope="session")
def backlash_oscillator():
    """Builder of the 1-DOF backlash oscillator with torque ripple (support.backlash_oscillator_system)."""
    return backlash_oscillator_system


@pytest.fixture(scope="session")
def built_fmu(tmp_path_factory) -> Path:
    """A fresh build of the current sources (so tests never run a stale FMU)."""
    from gearset_fmu import build as build_fmu

    return build_fmu.build(tmp_path_factory.mktemp("fmu") / "RavigneauxGearset.fmu")


@pytest.fixture(scope="session")
def extracted(built_fmu):
    from harness.fmi.fmu_runner import ExtractedFmu

    # stable folder: numba's cache next to the bundled sources survives between processes
    return ExtractedFmu(built_fmu, ROOT / "build" / "test-unzip")
