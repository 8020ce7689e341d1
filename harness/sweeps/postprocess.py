"""Steady-state post-processing of mesh signals (periodic windows)."""

from __future__ import annotations

import numpy as np

from gearset.regimes import DOUBLE_SIDED, NO_IMPACT, REGIME_CODES, SINGLE_SIDED, impact_regime

__all__ = ["DOUBLE_SIDED", "NO_IMPACT", "REGIME_CODES", "SINGLE_SIDED", "impact_regime", "poincare_spread"]


def poincare_spread(samples_once_per_period: np.ndarray) -> float:
    """Peak-to-peak spread of a once-per-period sampled signal: ~0 for a period-1 motion."""
    return float(np.ptp(samples_once_per_period))
