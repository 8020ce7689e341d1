"""The steady-state detector on per-mesh-cycle outputs agrees with the one on communication
samples: on slow transients (the settling period), on a weak period-2 motion and on a motion
that never repeats. The cycle statistics are computed here from a dense record of the same
signal (min, max, mean and Fourier coefficients per period), independently of the FMU."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearset.cycles import CYCLE_HARMONICS
from harness.sweeps.point import CYCLE_READS, check_now, cycle_features
from harness.sweeps.robustness import LATE_FRACTION
from harness.sweeps.steady import SteadyOptions, detect, detect_cycles

DENSE = 256  # samples per period of the signal the cycle statistics are taken from
OPTIONS = SteadyOptions(tolerance=1e-4, max_periods=300)


def signal(periods: int, ratio: float, amplitude: float, doubling: float = 0.0, chaos: bool = False):
    """A period-1 motion (mean 1, three harmonics) plus a transient decaying by ``ratio`` per
    mesh period at an incommensurate frequency, plus a period-2 part ``doubling``; ``chaos``
    adds a non-repeating quasi-random wobble instead. Dense samples over ``periods`` periods."""
    t = np.arange(1, periods * DENSE + 1) / DENSE  # in mesh periods, the sample at each step's end
    phi = 2 * math.pi * t
    x = 1.0 + 0.5 * np.cos(phi) + 0.1 * np.sin(2 * phi) + 0.02 * np.cos(3 * phi + 0.3)
    x = x + amplitude * ratio**t * np.cos(0.37 * phi + 0.5) + doubling * np.cos(phi / 2)
    if chaos:
        x = x + 0.01 * np.sin(phi * math.sqrt(2)) * np.sin(phi * math.sqrt(3) / 7)
    return x


def cycle_reads(x: np.ndarray) -> np.ndarray:
    """Per period: the deflection at its end, then min, max, mean, rms, a_h, b_h (as the FMU)."""
    blocks = x.reshape(-1, DENSE)
    phase = 2 * math.pi * np.arange(1, DENSE + 1) / DENSE
    stats = {
        "min": blocks.min(axis=1),
        "max": blocks.max(axis=1),
        "mean": blocks.mean(axis=1),
        "rms": np.sqrt((blocks**2).mean(axis=1)),
    }
    for h in range(1, CYCLE_HARMONICS + 1):
        stats[f"a[{h}]"] = 2 * (blocks * np.cos(h * phase)).mean(axis=1)
        stats[f"b[{h}]"] = 2 * (blocks * np.sin(h * phase)).mean(axis=1)
    return np.column_stack([blocks[:, -1], *[stats[name] for name in CYCLE_READS]])


def first_verdicts(x: np.ndarray):
    """(samples verdict, cycles verdict) as a sweep point takes them: checked while stepping,
    stopping at the first settled one or at max_periods."""
    st, spp = OPTIONS, OPTIONS.samples_per_period
    samples = x[DENSE // spp - 1 :: DENSE // spp]
    reads = cycle_reads(x)
    out = {}
    for source in ("samples", "cycles"):
        verdict = None
        for done in range(1, st.max_periods + 1):
            if not check_now(done, st):
                continue
            first = max(0, done - st.history_periods)
            if source == "samples":
                verdict = detect(samples[first * spp : done * spp], st)
            else:
                verdict = detect_cycles(cycle_features(reads[first:done], 1, 1.0, spp), st)
            if verdict.settled:
                break
        out[source] = (verdict.label, done)
    return out["samples"], out["cycles"]


@pytest.mark.parametrize("ratio", [0.9, 0.93, 0.95, 0.96])
def test_a_slow_transient_settles_at_about_the_same_period_from_samples_and_from_cycles(ratio):
    """The two compare other numbers of the motion, so they settle a few periods apart: within
    the margin before the period limit inside which a steady label counts as fragile."""
    samples, cycles = first_verdicts(signal(OPTIONS.max_periods, ratio, 0.3))
    assert samples[0] == cycles[0] == "period-1"
    assert abs(samples[1] - cycles[1]) <= (1 - LATE_FRACTION) * max(samples[1], cycles[1]), (samples, cycles)


def test_a_transient_too_slow_for_the_limit_is_not_settled_from_both():
    samples, cycles = first_verdicts(signal(OPTIONS.max_periods, 0.995, 0.3))
    assert samples == cycles == ("not_settled", OPTIONS.max_periods)


def test_a_weak_period_doubling_is_period_2_from_both():
    """A period-2 part of 0.5 % of the motion: each period's min, max and mean barely change
    from one period to the next, the waveform does by 10 tolerances."""
    samples, cycles = first_verdicts(signal(OPTIONS.max_periods, 0.9, 0.3, doubling=5e-3))
    assert samples[0] == cycles[0] == "period-2"


def test_a_motion_that_never_repeats_is_aperiodic_from_both():
    samples, cycles = first_verdicts(signal(OPTIONS.max_periods, 0.9, 0.0, chaos=True))
    assert samples[0] == cycles[0] == "aperiodic"


def test_the_detector_runs_from_min_periods_every_check_every_and_at_the_limit():
    st = SteadyOptions(min_periods=20, max_periods=25, check_every=2)
    assert [done for done in range(1, st.max_periods + 1) if check_now(done, st)] == [20, 22, 24, 25]


def test_the_rebuilt_waveform_is_the_signal_at_the_sample_phases():
    """For a motion with harmonics up to the FMU's last one, the waveform the detector compares
    is the motion itself at the communication samples' phases."""
    t = np.arange(1, 3 * DENSE + 1) / DENSE
    phi = 2 * math.pi * t
    x = 0.3 + sum((0.5 / h) * np.cos(h * phi + 0.2 * h) for h in range(1, CYCLE_HARMONICS + 1))
    spp = OPTIONS.samples_per_period
    features = cycle_features(cycle_reads(x), 1, 1.0, spp)
    samples = x.reshape(3, DENSE)[:, DENSE // spp - 1 :: DENSE // spp]
    assert np.max(np.abs(features[:, 3:, 0] - samples)) < 1e-12
