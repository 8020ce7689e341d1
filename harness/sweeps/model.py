"""The FMU behind a sweep: one design's FMU, and a session that runs it.

``FmuModel`` is what a worker needs to run the FMU for one design; ``open_session`` starts the
FMU at one Omega through any master of ``harness.fmi.masters`` (fmpy by default: the one with
variable steps and checkpoints, which stepped sweeps need).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from gearset.errors import ParameterError
from harness.fmi.masters import MASTERS, FmpySession, Session
from harness.fmi.system import CoSimSystem
from harness.sweeps.options import SweepOptions

#: the component name of the FMU in a sweep's one-component system
COMPONENT = "gear"


@dataclass(frozen=True)
class FmuModel:
    """What a worker needs to run the FMU for one design: fmu / unzip_dir paths, FMU start
    values (SI, by FMU name), w_d (rad/s) and b/2 in b_d (for the impact regime).
    ``fmu_sha256`` names an FMU shipped to the workers (``harness.cluster.fmu_shipping``); its paths
    are then empty and each worker runs its own extracted copy."""

    fmu: str
    unzip_dir: str
    start_values: dict[str, Any]
    w_d: float
    half_backlash: float
    fmu_sha256: str = ""

    def signature(self, options: SweepOptions) -> str:
        """Hash of everything that determines the results (for resume consistency)."""
        text = json.dumps([self.start_values, asdict(options)], sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def fmu_model(
    design, fmu: str | Path | None = None, unzip_dir: str | Path | None = None, packaging: str = "python"
) -> FmuModel:
    """Validate the design, build the FMU if needed and unpack it once (stable folder).
    ``packaging`` (when no ``fmu`` is given): "python", the pythonfmu FMU, or "native", the
    native FMU built for this design's parameters (harness.fmi.native)."""
    from gearset import scales
    from gearset_fmu.interface import fmu_start_values
    from harness.fmi.fmu_runner import ExtractedFmu, build_dir, ensure_fmu

    network = design.network()  # raises ParameterError listing every problem
    if fmu:
        fmu = Path(fmu)
    elif packaging == "native":
        from harness.fmi.native import native_fmu

        fmu = native_fmu(fmu_start_values(design))
    else:
        fmu = ensure_fmu()
    unzip = Path(unzip_dir) if unzip_dir else build_dir() / "sweep-unzip"
    ExtractedFmu(fmu, unzip)  # unpack here, once, so parallel workers never race to extract
    sc = scales(network)
    return FmuModel(
        str(fmu),
        str(unzip),
        fmu_start_values(design),
        sc.frequency,
        0.5 * design.backlash / sc.length,
    )


def model_meshes(model: FmuModel) -> tuple[str, ...]:
    """The meshes of the model's FMU, from its own variables."""
    from harness.cluster.fmu_cache import local_fmu
    from harness.fmi.fmu_runner import mesh_names

    return mesh_names(local_fmu(model)[0])


def open_session(model: FmuModel, omega: float, master: str = "fmpy", step: float = 0.0) -> Session:
    """The model's FMU initialised at Omega = ``omega`` (from rest), run by ``master``. A
    fixed-step master (libcosim, Ecos) steps ``step`` s (libcosim: rounded to whole ns)."""
    from harness.cluster.fmu_cache import local_fmu

    fmu, unzip = local_fmu(model)
    system = CoSimSystem.single(fmu, model.start_values | {"mesh_frequency": omega * model.w_d}, COMPONENT)
    if master == "fmpy":
        return FmpySession(system, unzip_dirs={COMPONENT: unzip}, logging=False)
    if master not in MASTERS:
        raise ParameterError([f"master = {master!r}: choose from {', '.join(MASTERS)}"], "sweep master")
    if not (step > 0 and math.isfinite(step)):
        raise ParameterError([f"step = {step} s: a fixed-step master needs a positive step"], "sweep master")
    return MASTERS[master](system, round(step * 1e9))


def time_history(
    model: FmuModel,
    omega: float,
    mesh: str = "s2b[1]",
    settle_periods: int = 300,
    keep_periods: int = 5,
    samples_per_period: int = 64,
):
    """Response from rest at one Omega through the FMU: (tau = w_d t, delta_bar, its rate
    d delta_bar / d tau) over the last ``keep_periods`` periods after ``settle_periods``."""
    import numpy as np

    from harness.fmi.history import time_history as session_history

    session = open_session(model, omega)
    try:
        rows = session_history(
            session,
            omega * model.w_d,
            [f"{mesh}.delta_bar"],
            settle_periods,
            keep_periods,
            samples_per_period,
        )
    finally:
        session.close()
    tau = rows[:, 0] * model.w_d
    delta = rows[:, 1]
    return tau, delta, np.gradient(delta, tau)
