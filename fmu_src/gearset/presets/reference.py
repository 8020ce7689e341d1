"""The reconstructed reference set ``ravigneaux_reference`` and the calibration behind it.

The paper's Table 1 (tooth numbers, module, inertias, radii, damping) is missing, so this set is
a reconstruction; README "The reference parameter set" documents every value and its source.
The lumped shaft inertia of s1 and the carrier inertia are calibrated so that the two dominant
in-phase linear resonances in 0 <= Omega <= 2 fall at the paper's Omega = 0.389 and 1.287.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.optimize import least_squares

from ..assembly import assemble
from ..linear import dominant_in_phase_resonances
from ..scales import scales
from .common import with_dimensionless
from .ravigneaux import RavigneauxDesign

#: The paper's linear resonances (Fig. 4), dimensionless.
PAPER_RESONANCES = (0.389, 1.287)
#: The paper's base study (Sect. 4): b = 2, C_k = 0.25, e_m = 0.4, e_a = 2 (dimensionless).
PAPER_BASE_STUDY = {"backlash": 2.0, "stiffness_ratio": 0.25, "te_mean": 0.4, "te_amplitude": 2.0}
#: The paper's Fig. 8 cases: (b, Omega), dimensionless, three per backlash.
PAPER_FIG8_CASES = (
    (1, 0.65),
    (1, 0.95),
    (1, 1.5),
    (2, 0.52),
    (2, 0.95),
    (2, 1.5),
    (4, 0.55),
    (4, 0.88),
    (4, 1.5),
)


def dominant_resonances(design: RavigneauxDesign) -> np.ndarray:
    """The two dominant in-phase resonances in 0 <= Omega <= 2, dimensionless."""
    network = design.network()
    w_d = scales(network).frequency
    band = (0.0, 2.0 * w_d)
    return dominant_in_phase_resonances(assemble(network), 2, band) / w_d


def calibrate_lumped_inertias(
    design: RavigneauxDesign, targets: tuple[float, float] = PAPER_RESONANCES
) -> RavigneauxDesign:
    """Solve shaft_inertia_s1 and carrier_inertia (kg m^2) so that the dominant in-phase
    resonances hit ``targets``; everything else in ``design`` stays as given."""

    def with_inertias(x: np.ndarray) -> RavigneauxDesign:
        return dataclasses.replace(design, shaft_inertia_s1=math.exp(x[0]), carrier_inertia=math.exp(x[1]))

    def residual(x: np.ndarray) -> np.ndarray:
        found = dominant_resonances(with_inertias(x))
        if found.size < 2:
            return np.array([10.0, 10.0])
        return found / np.asarray(targets) - 1.0

    start = np.log([max(design.shaft_inertia_s1, 1e-6), design.carrier_inertia])
    fit = least_squares(residual, start, xtol=1e-12, ftol=1e-12)
    return with_inertias(fit.x)


def reference_gear_data() -> RavigneauxDesign:
    """The reconstructed gear data with the calibrated inertias, linear (no backlash, no TE)."""
    return RavigneauxDesign()


def ravigneaux_reference() -> RavigneauxDesign:
    """The reference set: reconstructed gear data plus the paper's base study values."""
    return with_dimensionless(reference_gear_data(), **PAPER_BASE_STUDY)
