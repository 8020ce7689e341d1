"""Steady-state post-processing of mesh signals (periodic windows)."""

from __future__ import annotations

import numpy as np

NO_IMPACT = "no_impact"
SINGLE_SIDED = "single_sided_impact"
DOUBLE_SIDED = "double_sided_impact"
#: the regime columns of the sweep and HBM tables
REGIME_CODES = {NO_IMPACT: 0, SINGLE_SIDED: 1, DOUBLE_SIDED: 2}


def impact_regime(minimum: float, maximum: float, half_backlash: float) -> str:
    """Kahraman & Singh's regimes from a mesh deflection's extremes (same units):
    never leaves drive-flank contact, separates but never touches the back flank, or does."""
    if minimum < -half_backlash or maximum < -half_backlash:
        return DOUBLE_SIDED if maximum > half_backlash else SINGLE_SIDED
    if minimum > half_backlash:
        return NO_IMPACT
    return SINGLE_SIDED


def poincare_spread(samples_once_per_period: np.ndarray) -> float:
    """Peak-to-peak spread of a once-per-period sampled signal: ~0 for a period-1 motion."""
    return float(np.ptp(samples_once_per_period))
