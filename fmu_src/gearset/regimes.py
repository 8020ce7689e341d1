"""Impact regimes of a mesh (Kahraman & Singh) from the extremes of its deflection."""

from __future__ import annotations

NO_IMPACT = "no_impact"
SINGLE_SIDED = "single_sided_impact"
DOUBLE_SIDED = "double_sided_impact"
#: the regime columns of the sweep and HBM tables
REGIME_CODES = {NO_IMPACT: 0, SINGLE_SIDED: 1, DOUBLE_SIDED: 2}


def impact_regime(minimum: float, maximum: float, half_backlash: float) -> str:
    """The regime from a mesh deflection's extremes (same units as the half backlash): never
    leaves drive-flank contact, separates but never touches the back flank, or does."""
    if minimum < -half_backlash or maximum < -half_backlash:
        return DOUBLE_SIDED if maximum > half_backlash else SINGLE_SIDED
    if minimum > half_backlash:
        return NO_IMPACT
    return SINGLE_SIDED
