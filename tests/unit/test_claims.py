"""The claims' measurements on sweeps built to give a known answer, and built to make them say no."""

from __future__ import annotations

import dataclasses

from harness.comparison import claims
from harness.comparison.types import PERIODIC, SweepPoint

GRID = [round(0.40 + 0.02 * i, 6) for i in range(11)]  # 0.40 .. 0.60


def _points(direction: str, amplitudes: list[float], grid: list[float]) -> list[SweepPoint]:
    return [SweepPoint(direction, i, w, PERIODIC, 1, a) for i, (w, a) in enumerate(zip(grid, amplitudes))]


def sweeps(up: list[float], down: list[float]) -> dict[str, list[SweepPoint]]:
    """Up and down sweeps on GRID (down given in ascending Omega, like up)."""
    return {"up": _points("up", up, GRID), "down": _points("down", down[::-1], GRID[::-1])}


# a softening hysteresis over 0.46..0.52: the up sweep stays low and jumps up at 0.52 -> 0.54;
# the down sweep stays high and falls at 0.46 -> 0.44
LOW = [0.10, 0.11, 0.12, 0.13, 0.14, 0.15, 0.16, 0.90, 0.80, 0.70, 0.60]
HIGH = [0.10, 0.11, 0.12, 1.30, 1.20, 1.10, 1.00, 0.90, 0.80, 0.70, 0.60]
SOFT = sweeps(LOW, HIGH)


def test_double_valued_range_and_softening_are_found():
    assert claims.double_valued_ranges(SOFT, 0.02) == [[0.46, 0.52]]
    assert claims.effects(SOFT) == ["softening"]


def test_a_hardening_curve_is_not_called_softening():
    # bent to the right: the up sweep climbs the upper branch and falls at its right end
    up = [0.50, 0.55, 0.60, 0.66, 0.72, 0.80, 0.90, 0.20, 0.18, 0.16, 0.15]
    down = [0.50, 0.55, 0.60, 0.66, 0.12, 0.13, 0.14, 0.20, 0.18, 0.16, 0.15]
    hard = sweeps(up, down)
    assert claims.effects(hard) == ["hardening"]
    assert claims.double_valued_ranges(hard, 0.02) == [[0.48, 0.52]]


def test_single_valued_curves_have_no_double_valued_range():
    assert claims.double_valued_ranges(sweeps(LOW, LOW), 0.02) == []


def data(fig8=None, ea_peaks=(0.1, 0.5, 1.0)):
    fams = {
        "b": [(v, SOFT) for v in (1.0, 2.0, 4.0)],
        "ck": [(v, SOFT) for v in (0.0, 0.25, 0.5)],
        "ea": [(v, sweeps([a] * 11, [a] * 11)) for v, a in zip((0.2, 1.0, 2.0), ea_peaks)],
    }
    return claims.FigureData(
        fams, (0.389, 1.287), fig8 or dict.fromkeys(claims.PAPER_FIG8, "no_impact"), 0.02
    )


def test_each_claim_can_say_yes_and_no():
    assert claims.claim_resonances(data())["holds"]
    assert not claims.claim_resonances(dataclasses.replace(data(), resonances=(0.40, 1.287)))["holds"]
    assert claims.claim_growth_with_te(data())["holds"]
    assert not claims.claim_growth_with_te(data(ea_peaks=(0.1, 0.5, 0.4)))["holds"]
    right = {
        k: ("single_sided_impact" if v == "not double-sided" else v) for k, v in claims.PAPER_FIG8.items()
    }
    assert claims.claim_fig8(data(fig8=right))["holds"]
    wrong = dict(right) | {(4.0, 0.55): "double_sided_impact"}
    assert not claims.claim_fig8(data(fig8=wrong))["holds"]
    # identical b curves overlap; the paper's double-valued ranges are not SOFT's
    assert claims.claim_overlap(data())["holds"]
    assert not claims.claim_double_valued("b", claims.PAPER_DOUBLE_VALUED_B)(data())["holds"]
    same = {v: [[0.46, 0.52]] for v in (1.0, 2.0, 4.0)}
    assert claims.claim_double_valued("b", same)(data())["holds"]


def test_the_claims_table_has_a_row_per_statement():
    rows = claims.evaluate({"paper": data(), "showcase": data()})
    assert len(rows) == len(claims.CLAIMS)
    table = claims.markdown(rows, ["paper", "showcase"])
    assert table.count("\n") == len(rows) + 1 and "| yes |" in table and "| no |" in table
