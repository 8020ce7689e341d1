"""cycle.statistics = off through fmpy: every other output is the default FMU's, bit for bit,
and the per-mesh-cycle outputs say they were not computed; a bad value is a listed problem."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearset_fmu.cosim import CYCLE_COUNT_OFF, CoSimConfig
from harness.fmi.fmu_runner import FMI_OK

from ..support import RATTLING, mesh_period

#: communication steps per mesh period: on the internal grid (2 steps each), and between grid
#: points (a partial step to every communication point)
PER_PERIOD = (32, 27.7)
STEPS = 200


def _real_outputs(extracted) -> tuple[list[str], list[str]]:
    """(the Real outputs besides the cycle statistics, the cycle statistics)."""
    variables = extracted.description.modelVariables
    names = [v.name for v in variables if v.causality == "output" and v.type == "Real"]
    cycles = [n for n in names if ".cycle." in n or n == "cycle.end_time"]
    return [n for n in names if n not in cycles], cycles


@pytest.mark.parametrize("per_period", PER_PERIOD)
def test_statistics_off_leaves_every_other_output_bit_for_bit(extracted, per_period):
    states, cycles = _real_outputs(extracted)
    on = extracted.instance("on")
    on.initialize(RATTLING)
    h = mesh_period(on) / per_period
    rows = on.run(STEPS * h, h, states + cycles)  # the harness's stepping loop
    assert on.get(["cycle.count"])[0] > 5
    on.free()

    off = extracted.instance("off")
    off.initialize({**RATTLING, "cycle.statistics": "off"})
    seen = [off.get(states)]
    for i in range(STEPS):  # stepped and read one call at a time: another path than run()
        off.time = i * h  # the communication points run() uses (no accumulated rounding)
        assert off.step(h) == FMI_OK
        seen.append(off.get(states))
    count, end_time, stats = off.get(["cycle.count"])[0], *off.get(["cycle.end_time", cycles[0]])
    off.free()

    expected = rows[:, 1 : 1 + len(states)]
    assert np.array_equal(np.array(seen), expected)
    assert np.ptp(expected[:, states.index("s2b[1].delta")]) > 2 * 50e-6  # the meshes rattle
    # with the statistics on they are numbers; off they are documented as not computed
    assert np.all(np.isfinite(rows[-1, 1 + len(states) :]))
    assert count == CYCLE_COUNT_OFF and math.isnan(end_time) and math.isnan(stats)


def test_statistics_off_is_declared_and_documented(extracted):
    variable = extracted.variables["cycle.statistics"]
    assert (variable.causality, variable.variability, variable.type) == ("parameter", "fixed", "String")
    assert variable.start == "on"
    assert "NaN" in variable.description and f"cycle.count is {CYCLE_COUNT_OFF}" in variable.description
    assert f"{CYCLE_COUNT_OFF} with cycle.statistics = off" in extracted.variables["cycle.count"].description


def test_a_bad_statistics_value_is_listed():
    problems = CoSimConfig(cycle_statistics="sometimes").problems()
    assert problems == ["cycle.statistics = 'sometimes': must be 'on' or 'off'"]
