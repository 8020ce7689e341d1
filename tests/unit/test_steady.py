"""Steady-state detector and whole-period statistics on synthetic signals with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.sweeps import steady
from harness.sweeps.postprocess import DOUBLE_SIDED, NO_IMPACT, SINGLE_SIDED
from harness.sweeps.steady import APERIODIC, NOT_SETTLED, SteadyOptions, detect

SPP = 32
OPTS = SteadyOptions(samples_per_period=SPP, max_order=6)


def times(periods: int) -> np.ndarray:
    """Sample times in mesh periods, sampled at the end of each step as a sweep records them."""
    return np.arange(1, periods * SPP + 1) / SPP


def test_period_1_with_harmonics():
    t = times(60)
    x = 0.3 + np.sin(2 * np.pi * t) + 0.2 * np.cos(4 * np.pi * t + 0.4)
    v = detect(x, OPTS)
    assert (v.label, v.order, v.settled) == ("period-1", 1, True)
    s = steady.period_stats(steady.window(x, SPP, v.order, 8), SPP, harmonics=4)
    assert s.mean == pytest.approx(0.3, abs=1e-12)
    assert s.harmonics[:2] == pytest.approx((1.0, 0.2), abs=1e-12)
    assert s.harmonics[2:] == pytest.approx((0.0, 0.0), abs=1e-12)
    assert s.rms == pytest.approx(math.sqrt(0.09 + 0.5 + 0.02), rel=1e-12)
    assert s.rms_ac == pytest.approx(math.sqrt(0.5 + 0.02), rel=1e-12)


def test_period_2_is_found_and_not_mistaken_for_period_1():
    t = times(60)
    x = np.sin(2 * np.pi * t) + 0.5 * np.sin(np.pi * t + 0.3)
    v = detect(x, OPTS)
    assert (v.label, v.order) == ("period-2", 2)
    assert steady.window(x, SPP, 2, 7).size == 8 * SPP  # whole two-period cycles
    # +-0.5 sin 0.3
    assert steady.once_per_period_spread(x, SPP, 20) == pytest.approx(math.sin(0.3), rel=1e-9)


def test_period_3_subharmonic():
    t = times(80)
    x = np.cos(2 * np.pi * t) + 0.1 * np.cos(2 * np.pi * t / 3)
    assert detect(x, OPTS).label == "period-3"


@pytest.mark.parametrize(
    "signal",
    [
        # quasi-periodic: a second, incommensurate frequency (golden ratio)
        lambda t: np.sin(2 * np.pi * t) + 0.3 * np.sin(2 * np.pi * t * (1 + math.sqrt(5)) / 2),
        # chaotic: the amplitude of each period follows the logistic map at r = 3.9
        lambda t: _logistic_amplitude(t) * np.sin(2 * np.pi * t),
    ],
    ids=["quasi_periodic", "chaotic"],
)
def test_aperiodic_signals_are_never_called_steady(signal):
    v = detect(signal(times(200)), OPTS)
    assert not v.settled
    assert v.label == APERIODIC
    assert v.order == 0


def _logistic_amplitude(t: np.ndarray) -> np.ndarray:
    k = np.ceil(t - 1e-9).astype(int)
    a = np.empty(k.max() + 1)
    a[0] = 0.3
    for i in range(1, a.size):
        a[i] = 3.9 * a[i - 1] * (1 - a[i - 1])
    return 0.5 + a[k]


def test_slowly_decaying_transient_is_not_settled_even_when_steps_are_small():
    # consecutive periods differ by ~5e-4 < tolerance, but the record is 0.14 from its limit
    t = times(100)
    x = np.sin(2 * np.pi * t) + 0.2 * np.exp(-t / 300)
    assert abs(x[-SPP:] - x[-2 * SPP : -SPP]).max() < OPTS.tolerance  # a naive test would pass
    v = detect(x, OPTS)
    assert v.label == NOT_SETTLED and not v.settled
    assert v.ratio == pytest.approx(math.exp(-1 / 300), abs=1e-4)


def test_fast_transient_settles():
    t = times(100)
    x = np.sin(2 * np.pi * t) + 0.5 * np.exp(-t / 4)
    assert detect(x, OPTS).label == "period-1"


def test_non_finite_record_is_aperiodic_and_bad_lengths_are_refused():
    x = np.sin(2 * np.pi * times(30))
    x[-5] = np.nan
    assert detect(x, OPTS).label == APERIODIC
    with pytest.raises(ValueError, match="whole number"):
        detect(np.zeros(SPP * 3 + 1), OPTS)
    with pytest.raises(ValueError):
        SteadyOptions(min_periods=50, max_periods=10)


def test_multichannel_record_needs_every_channel_periodic():
    t = times(80)
    a = np.sin(2 * np.pi * t)
    b = np.sin(2 * np.pi * t) + 0.4 * np.sin(np.pi * t)
    assert detect(np.column_stack([a, a]), OPTS).label == "period-1"
    assert detect(np.column_stack([a, b]), OPTS).label == "period-2"


@pytest.mark.parametrize(
    "mean, amplitude, regime",
    [(2.0, 0.5, NO_IMPACT), (0.5, 1.0, SINGLE_SIDED), (0.0, 2.0, DOUBLE_SIDED)],
)
def test_regime_and_amplitude_of_analytic_signals(mean, amplitude, regime):
    t = times(4)
    x = mean + amplitude * np.cos(2 * np.pi * t)
    s = steady.period_stats(x, SPP, harmonics=2, half_backlash=1.0)
    assert s.regime == regime
    assert s.amplitude == pytest.approx(amplitude, rel=1e-12)
    assert (s.minimum, s.maximum) == pytest.approx((mean - amplitude, mean + amplitude), rel=1e-12)
    assert s.harmonics == pytest.approx((amplitude, 0.0), abs=1e-12)


def test_the_largest_order_tried_is_found():
    """A period-6 motion with OPTS.max_order = 6: found, and every divisor's blocks differ."""
    t = times(80)
    x = np.sin(2 * np.pi * t) + 0.5 * np.cos(2 * np.pi * t / OPTS.max_order)
    v = detect(x, OPTS)
    assert (v.label, v.order) == (f"period-{OPTS.max_order}", OPTS.max_order)


def test_a_period_2_part_of_a_few_tolerances_is_not_called_period_2():
    """Alternate periods differing by 4 tolerances: too close to period-1 to tell from a beating
    transient (a period-n answer needs every divisor at least SUBHARMONIC_MARGIN tolerances off)."""
    t = times(60)
    tol = OPTS.tolerance + OPTS.rel_tolerance * 2.0  # the record's range is about 2
    x = np.sin(2 * np.pi * t) + 2 * tol * np.cos(np.pi * t)
    v = detect(x, OPTS)
    assert not v.settled, v


def test_a_short_record_gives_a_window_of_whole_n_period_cycles():
    x = np.sin(2 * np.pi * times(8))
    assert steady.window(x, SPP, 3, 8).size == 6 * SPP  # 8 periods hold two whole 3-period cycles
