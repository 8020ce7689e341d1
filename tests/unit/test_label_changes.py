"""Every label the main job's sweeps change when the detection moves from communication samples
to the FMU's per-mesh-cycle outputs is a fragile one: a transient cut off at the 300-period limit
(not settled) or a steady state found only in the last fifth of it. So the robust counts do not
see the change of source.

The table is the main job's run (``python -m harness compare``, both studies, 334 points per
source) at the commit that moved the detection: for each point whose (status, order) differs,
the periods each detector ran and its verdict."""

from __future__ import annotations

import numpy as np
import pytest

from harness.sweeps.options import STATUS_CODES, SweepOptions
from harness.sweeps.robustness import at_period_limit
from harness.sweeps.steady import SteadyOptions

OPTIONS = SweepOptions(steady=SteadyOptions(tolerance=1e-4, max_periods=300))
P, NS, AP = STATUS_CODES["periodic"], STATUS_CODES["not_settled"], STATUS_CODES["aperiodic"]

#: study, direction, Omega | samples: status order periods | cycles: status order periods | why
TABLE = """
paper up 0.66     | aperiodic 0 300 | not_settled 0 300 | a long transient, aperiodic or decaying at the limit
paper up 0.68     | aperiodic 0 300 | not_settled 0 300 | a long transient, aperiodic or decaying at the limit
paper up 0.74     | aperiodic 0 300 | not_settled 0 300 | a long transient, aperiodic or decaying at the limit
paper up 1.38     | periodic 4 200  | not_settled 0 300 | period-4 reached slowly, unconfirmed by the cycles
paper up 1.70     | not_settled 0 300 | periodic 2 242  | period-2 found late by the cycles
paper up 1.82     | not_settled 0 300 | periodic 1 290  | a slow transient settled at the limit
paper down 1.44   | aperiodic 0 300 | not_settled 0 300 | a long transient, aperiodic or decaying at the limit
paper down 1.40   | not_settled 0 300 | aperiodic 0 300 | a long transient, aperiodic or decaying at the limit
paper down 1.36   | aperiodic 0 300 | periodic 4 268  | period-4 found late by the cycles
paper down 1.34   | aperiodic 0 300 | periodic 4 242  | period-4 found late by the cycles
paper down 0.24   | aperiodic 0 300 | periodic 1 280  | period-1 found at the limit
showcase down 0.38 | periodic 1 236 | not_settled 0 300 | a slow transient the cycles cut off at the limit
"""


def _verdict(text: str) -> tuple[int, int, int]:
    status, order, periods = text.split()
    return STATUS_CODES[status], int(order), int(periods)


CHANGES = [
    (*place.split(), _verdict(samples), _verdict(cycles), why.strip())
    for place, samples, cycles, why in (line.split("|") for line in TABLE.strip().splitlines())
]


def _fragile(status: int, periods: int) -> bool:
    columns = {"status": np.array([float(status)]), "periods": np.array([float(periods)])}
    return bool(at_period_limit(columns, OPTIONS)[0])


@pytest.mark.parametrize(("study", "direction", "omega", "samples", "cycles", "why"), CHANGES)
def test_each_label_the_source_changes_is_fragile_on_one_side(study, direction, omega, samples, cycles, why):
    assert samples[:2] != cycles[:2]
    assert _fragile(samples[0], samples[2]) or _fragile(cycles[0], cycles[2]), why


def test_the_rule_is_not_everything_fragile():
    """Steady states found early and aperiodic motion are robust: the rule must say no."""
    assert not _fragile(P, 24) and not _fragile(P, 200) and not _fragile(AP, 300)
    assert _fragile(NS, 300) and _fragile(P, 290)


def test_the_twin_differs_in_the_input_torque_only_and_its_label_changes_are_found():
    from harness.sweeps.model import FmuModel
    from harness.sweeps.robustness import INPUT_TORQUE, PERTURBATION, fragile, label_changes, perturbed

    model = FmuModel("x.fmu", "", {INPUT_TORQUE: 150.0, "mesh.backlash": 1e-4}, 3000.0, 1.0)
    twin = perturbed(model)
    assert twin.start_values["mesh.backlash"] == 1e-4 and twin.w_d == model.w_d
    assert twin.start_values[INPUT_TORQUE] != 150.0
    assert abs(twin.start_values[INPUT_TORQUE] / 150.0 - 1) == pytest.approx(PERTURBATION, rel=0.2)
    nominal = {
        "index": np.array([0.0, 1.0, 2.0]),
        "status": np.array([P, P, AP], dtype=float),
        "order": np.array([1.0, 2.0, 0.0]),
        "periods": np.array([40.0, 60.0, 300.0]),
    }
    other = dict(nominal, order=np.array([0.0, 4.0, 1.0]), index=np.array([2.0, 1.0, 0.0]))
    other["status"] = np.array([AP, P, P], dtype=float)  # by index: the same 0 and 2, 1 of order 4
    assert label_changes(nominal, other).tolist() == [False, True, False]
    assert fragile(nominal, other, OPTIONS).tolist() == [False, True, False]
