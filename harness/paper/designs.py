"""The designs the paper's Figs. 4-8 need, on the reconstructed set, and where each one's FMU
sweep is refined.

Fig. 4 is the base study (b = 2, C_k = 0.25, e_a = 2); Fig. 5 varies b (1, 2, 4), Fig. 6 C_k
(0, 0.25, 0.5), Fig. 7 e_a (0.2, 1, 2), each with the others at the base: seven distinct designs.
Fig. 8 is nine (b, Omega) time histories on the b family.
"""

from __future__ import annotations

from dataclasses import dataclass

from gearset.presets.reference import PAPER_BASE_STUDY, reference_gear_data
from harness.intervals import merge
from harness.paper.claims import FIG8_CASES, PAPER_DOUBLE_VALUED_B, PAPER_DOUBLE_VALUED_CK
from harness.paper.open_parameters import BASE, OpenParameters, apply

BASE_POINT = (
    PAPER_BASE_STUDY["backlash"],
    PAPER_BASE_STUDY["stiffness_ratio"],
    PAPER_BASE_STUDY["te_amplitude"],
)
#: figure -> (family, values)
FAMILIES = {
    "fig5": ("b", (1.0, 2.0, 4.0)),
    "fig6": ("ck", (0.0, 0.25, 0.5)),
    "fig7": ("ea", (0.2, 1.0, 2.0)),
}


@dataclass(frozen=True)
class PaperDesign:
    """One (b, C_k, e_a) of the figures (dimensionless, the paper's values)."""

    b: float
    ck: float
    ea: float

    @property
    def key(self) -> str:
        return f"b{self.b:g}_ck{self.ck:g}_ea{self.ea:g}"

    def design(self, open_: OpenParameters = BASE):
        return apply(reference_gear_data(), self.b, self.ck, self.ea, open_)

    def paper_ranges(self) -> list[list[float]]:
        """Every double-valued range the paper reports for this design (Figs. 5 and 6)."""
        out = []
        if (self.ck, self.ea) == BASE_POINT[1:]:
            out += PAPER_DOUBLE_VALUED_B.get(self.b, [])
        if (self.b, self.ea) == (BASE_POINT[0], BASE_POINT[2]):
            out += PAPER_DOUBLE_VALUED_CK.get(self.ck, [])
        return out

    def refine_windows(self, margin: float) -> tuple[tuple[float, float], ...]:
        """The paper's ranges widened by ``margin`` on both sides, merged."""
        spans = merge((lo - margin, hi + margin) for lo, hi in self.paper_ranges())
        return tuple((round(lo, 9), round(hi, 9)) for lo, hi in spans)


def family_point(family: str, value: float) -> PaperDesign:
    b, ck, ea = BASE_POINT
    return {
        "b": PaperDesign(value, ck, ea),
        "ck": PaperDesign(b, value, ea),
        "ea": PaperDesign(b, ck, value),
    }[family]


def figure_designs(figures: tuple[str, ...]) -> list[PaperDesign]:
    """The distinct designs the figures need, the base first."""
    out = [PaperDesign(*BASE_POINT)]
    for fig, (family, values) in FAMILIES.items():
        if fig in figures or "fig8" in figures and family == "b":
            for v in values:
                p = family_point(family, v)
                if p not in out:
                    out.append(p)
    return out


#: Designs whose describing-function ranges the fit compares with the paper's.
def fitted_designs() -> list[PaperDesign]:
    return [p for p in figure_designs(tuple(FAMILIES)) if p.paper_ranges()]


__all__ = [
    "BASE_POINT",
    "FAMILIES",
    "FIG8_CASES",
    "PaperDesign",
    "family_point",
    "figure_designs",
    "fitted_designs",
]
