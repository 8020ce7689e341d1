"""The reference studies of the comparison, both on the reconstructed Ravigneaux set.

- ``paper``: the paper's base study (b = 2, C_k = 0.25, e_m = 0.4, e_a = 2, T_s1 = 150 N m).
  With 100 um of transmission error against a static mesh deflection of 4.7 um the set rattles,
  and most of the response is aperiodic: a hard case for any comparison.
- ``showcase``: ours, not the paper's. A realistic transmission error of 3 um (e_a = 0.06), a
  milder stiffness fluctuation (C_k = 0.05) and a heavier input torque (200 N m). The motion is
  period-1 almost everywhere, the meshes lose contact near the resonances, and the softening
  there gives a hysteresis with jumps: the paper's effects, where they can be checked point by
  point.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from gearset.presets import preset, with_dimensionless
from gearset.presets.reference import PAPER_BASE_STUDY


@dataclass(frozen=True)
class Study:
    """name / title: how it is called and shown. dimensionless: the paper's study values
    (backlash b, stiffness_ratio C_k, te_mean e_m, te_amplitude e_a). input_torque: on s1, N m
    (None: the preset's). omega_min / omega_max / step: the swept range (dimensionless)."""

    name: str
    title: str
    dimensionless: dict[str, float] = field(default_factory=dict)
    input_torque: float | None = None
    omega_min: float = 0.1
    omega_max: float = 2.0
    step: float = 0.02

    def design(self):
        design = with_dimensionless(preset("ravigneaux_reference"), **self.dimensionless)
        if self.input_torque is not None:
            design = dataclasses.replace(design, input_torque=self.input_torque, output_torque=None)
        return design

    def label(self) -> str:
        d = self.dimensionless
        torque = f", T_s1 = {self.input_torque:g} N m" if self.input_torque is not None else ""
        return (
            f"{self.title}: b = {d['backlash']:g}, C_k = {d['stiffness_ratio']:g}, "
            f"e_m = {d['te_mean']:g}, e_a = {d['te_amplitude']:g}{torque}"
        )


STUDIES: dict[str, Study] = {
    "paper": Study("paper", "the paper's base study", dict(PAPER_BASE_STUDY)),
    "showcase": Study(
        "showcase",
        "showcase (ours)",
        {"backlash": 2.0, "stiffness_ratio": 0.05, "te_mean": 0.4, "te_amplitude": 0.06},
        input_torque=200.0,
        omega_min=0.2,
        omega_max=1.6,
    ),
}


def study(name: str) -> Study:
    if name not in STUDIES:
        raise ValueError(f"unknown study {name!r}; choose from {', '.join(STUDIES)}")
    return STUDIES[name]
