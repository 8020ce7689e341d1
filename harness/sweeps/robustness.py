"""Which sweep points have a fragile label: one that a last-bit change of the run could flip.

A point's label (periodic of order n, not settled, aperiodic) is a verdict on a finite record.
Two kinds of point can get another label from a run that differs only in the last bits:

- a motion that is sensitive by nature (chaos, or a basin boundary between coexisting
  attractors): the same sweep with the input torque changed by ``PERTURBATION`` relative (a
  few ulps, as another CPU's BLAS kernels or a reordered sum would give) ends elsewhere;
- a slow transient that the detector settles only near the period limit (``max_periods``), or
  not at all: a detector comparing other numbers of the same motion, or a run a few ulps off,
  can put it on the other side of the limit.

Counts a result is judged by (steady points, matched jumps) are taken over the robust points
only, and the fragile ones are reported beside them.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.sweeps.model import FmuModel
from harness.sweeps.options import STATUS_CODES, SweepOptions

#: relative change of the input torque of the perturbed twin sweep
PERTURBATION = 1e-15
#: the FMU input the perturbation acts on (N m)
INPUT_TORQUE = "input_flange.tau"
#: a steady point that took more than this fraction of max_periods to settle is near the limit
#: (the sampled and the cycle detector settle the same slow transient up to ~10 % apart)
LATE_FRACTION = 0.8


def perturbed(model: FmuModel, relative: float = PERTURBATION) -> FmuModel:
    """The model with its input torque changed by ``relative`` (the perturbed twin)."""
    torque = model.start_values.get(INPUT_TORQUE)
    if torque is None:
        from fmpy import read_model_description

        from harness.cluster.fmu_cache import local_fmu

        variables = {v.name: v for v in read_model_description(local_fmu(model)[0]).modelVariables}
        torque = float(variables[INPUT_TORQUE].start)
    return dataclasses.replace(
        model, start_values=model.start_values | {INPUT_TORQUE: torque * (1 + relative)}
    )


def at_period_limit(columns: dict[str, np.ndarray], options: SweepOptions) -> np.ndarray:
    """Per point: a transient cut off at the limit, or a steady state found only near it."""
    st = options.steady
    status, periods = columns["status"], columns["periods"]
    late = (status == STATUS_CODES["periodic"]) & (periods > LATE_FRACTION * st.max_periods)
    return late | (status == STATUS_CODES["not_settled"])


def label_changes(columns: dict[str, np.ndarray], twin: dict[str, np.ndarray]) -> np.ndarray:
    """Per point (matched by index): whether the twin sweep gave it another status or order."""
    where = {int(i): k for k, i in enumerate(twin["index"])}
    out = np.zeros(len(columns["index"]), dtype=bool)
    for k, i in enumerate(columns["index"]):
        j = where.get(int(i))
        same = j is not None and (columns["status"][k], columns["order"][k]) == (
            twin["status"][j],
            twin["order"][j],
        )
        out[k] = not same
    return out


def fragile(
    columns: dict[str, np.ndarray], twin: dict[str, np.ndarray] | None, options: SweepOptions
) -> np.ndarray:
    """Per point: a fragile label (near the period limit, or changed in the perturbed twin)."""
    out = at_period_limit(columns, options)
    return out if twin is None else out | label_changes(columns, twin)
