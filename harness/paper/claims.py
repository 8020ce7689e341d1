"""The paper's statements about its Figs. 4-8 and its conclusions, each a small function that
measures one answer and says whether the statement holds there.

A claim is judged three times (``answers``): by the paper's own method on our reconstructed set
(describing functions), by the converged truth (the seeded multi-harmonic HBM with Floquet
stability) and by the FMU's stepped sweeps and time histories. Every function returns a
``Verdict``: the measured value (JSON-able) and one of three answers: holds, says no, or no
evidence (the method has no solution of the kind the claim needs where it is judged; the
verdict then says what was missing). ``claims_table.evaluate`` makes the rows of claims.json and
names the cause of every "no" from the numbers.

Definitions shared by the claims:
- a range matches the paper's when both ends lie within ``RANGE_TOLERANCE`` (and each measured
  range matches one of the paper's, both ways);
- the nonlinearity of a curve is the total Omega width of its double-valued ranges;
- resonance windows split Omega at the geometric midpoints of neighbouring linear resonances; a
  nonlinear resonance's peak is the local maximum reached from its linear resonance along a
  branch or sweep (``Answer.resonance_peak``), never a window's edge or another mode's peak;
- a trend holds when every step goes the paper's way and the whole change exceeds the tolerance
  stated beside the claim (``SHIFT_TOLERANCE``, ``JUMP_FALL_TOLERANCE``, ``GROWTH_TOLERANCE``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from gearset.presets.reference import PAPER_FIG8_CASES
from harness.paper.answers import (
    EDGE,
    HARDENING,
    PEAK,
    SOFTENING,
    Answer,
    ResonancePeak,
    Solution,
    Window,
)
from harness.sweeps.postprocess import DOUBLE_SIDED, NO_IMPACT, SINGLE_SIDED

METHODS = ("describing_function", "hbm", "fmu")
#: Largest distance (Omega) of a range end from the paper's for the range to match.
RANGE_TOLERANCE = 0.01
#: Largest relative spread of the b = 1, 2, 4 amplitudes that still counts as overlapping.
OVERLAP_TOLERANCE = 0.10
#: delta_min at b = 1, Omega = 0.65 counts as "close to -2.5" within this (b_d).
DELTA_MIN_TOLERANCE = 0.25
#: Below this share of the ends-difference, three amplitudes count as linear in C_k.
LINEARITY_TOLERANCE = 0.10
#: A resonance peak moved left when it moved by more than this (Omega): the finest sweep step.
SHIFT_TOLERANCE = 0.005
#: The jump frequency fell when it fell by more than this from C_k = 0 to 0.5 (Omega): the
#: precision a range end is matched to.
JUMP_FALL_TOLERANCE = RANGE_TOLERANCE
#: An amplitude grew when it grew by more than this share of the smaller one.
GROWTH_TOLERANCE = 0.02

PAPER_RESONANCES = (0.389, 1.287)
PAPER_DOUBLE_VALUED_B = {1.0: [[0.56, 0.68]], 2.0: [[0.52, 0.535], [0.92, 0.985]], 4.0: [[0.88, 0.95]]}
PAPER_DOUBLE_VALUED_CK = {
    0.0: [[0.55, 0.57], [0.96, 0.99]],
    0.25: [[0.53, 0.535], [0.92, 0.985]],
    0.5: [[0.86, 0.9]],
}
PAPER_EFFECTS = {1.0: [HARDENING], 2.0: [HARDENING, SOFTENING], 4.0: [SOFTENING]}
NOT_DOUBLE_SIDED = "not double-sided"
#: Fig. 8: (b, Omega) -> the impact regime the paper reports, for the cases of ``PAPER_FIG8_CASES``
#: in their order (three Omega values per backlash b = 1, 2, 4)
PAPER_FIG8 = dict(
    zip(
        ((float(b), float(w)) for b, w in PAPER_FIG8_CASES),
        (DOUBLE_SIDED, SINGLE_SIDED, NO_IMPACT) * 2 + (NOT_DOUBLE_SIDED,) * 3,
        strict=True,
    )
)
#: The Fig. 8 cases (b, Omega), in the paper's order: the figures, the claims and the demo run these.
FIG8_CASES = tuple(PAPER_FIG8)
PAPER_DELTA_MIN = {(1.0, 0.65): -2.5}
#: Omega spans of Sect. 4.1 without contact loss
OFF_RESONANCE = ((0.0, 0.52), (1.1, 2.0))
#: Omega span "close to the resonant frequencies" where Fig. 4's regimes coexist
NEAR_RESONANCE = (0.52, 1.1)

#: The paper's own words where its statements disagree with each other.
GAP_QUOTES = (
    "eqs. 4 and 7c: f = delta -+ b/2 outside |delta| < b/2 (a gap of +-b/2); eq. 10b: "
    "mu = (+-b_k - delta_m)/delta_a (a gap of +-b); Sect. 4.4: 'double-sided impact exists' for "
    "delta_min < -b_k and 'single-sided' for -b_k < delta_min < 0 (a gap [-b, 0])"
)
BASE_RANGE_QUOTE = (
    "Sect. 4.1, b = 2 (C_k = 0.25, e_a = 2): 'the range of the double-valued solutions is "
    "0.52 <= Omega <= 0.535 and 0.92 <= Omega <= 0.985'; Sect. 4.2, the same design: "
    "'0.53 <= Omega <= 0.535 and 0.92 <= Omega <= 0.985'"
)
TE_NONLINEARITY_QUOTE = (
    "Sect. 4.3: 'when it comes to a certain value, the nonlinearity will get lower' and, of the "
    "same curves, 'the increasing of the transmission errors will strengthen the nonlinearity of "
    "the system when e_a = 2'"
)
S2B1_QUOTE = (
    "Sect. 3: 'the relative vibration of meshing pair rb1, a1b1 and s2b1 are intensive when "
    "Omega = 0.389' (linear); Sect. 4.3: 's2 and b1 is not excited near the resonance frequency "
    "w1 when e_a = 0.2', where the motion is nearly linear"
)
DF_GAIN_QUOTE = (
    "Sect. 3: 'the first [resonance] larger than the first natural frequency'; with the paper's "
    "describing function (eq. 10b) the dead-zone gain N^a = 1 - [H(mu+) - H(mu-)]/2 never exceeds "
    "1, so backlash alone lowers every effective stiffness"
)


@dataclass(frozen=True)
class MethodAnswers:
    """One method's answers for the claims. families: 'b', 'ck', 'ea' -> ((value, answer), ...)
    ascending in value, the other two at the base (b = 2, C_k = 0.25, e_a = 2). fig8:
    (b, Omega) -> the solutions there (b_d) with their half gap b/2 (b_d). linear_meshes:
    Omega -> {mesh: amplitude (b_d)} of the linear set (b = 0, C_k = 0) at the paper's linear
    resonances. resonances: the set's linear in-phase resonances in (0, ~2.5], ascending.
    omega_range: the range every answer covers. fig8_half_gap: b -> the reading's half gap
    (b_d). reference: the time integration's (FMU's) answers the method is compared with, point
    by point (None where none ran at this method's reading)."""

    method: str
    families: dict[str, tuple[tuple[float, Answer], ...]]
    fig8: dict[tuple[float, float], tuple[Solution, ...]]
    linear_meshes: dict[float, dict[str, float]]
    resonances: tuple[float, ...]
    omega_range: tuple[float, float] = (0.05, 2.0)
    fig8_half_gap: dict[float, float] | None = None
    reference: MethodAnswers | None = None

    def half_gap(self, b: float) -> float | None:
        """The half gap (b_d) of the reading at backlash b: that of the b family's answer, or
        the one given for the Fig. 8 cases (never a convention assumed here)."""
        a = self.curve("b", b)
        if a is not None:
            return a.half_gap
        return (self.fig8_half_gap or {}).get(b)

    def family(self, name: str) -> tuple[tuple[float, Answer], ...]:
        return self.families.get(name, ())

    def curve(self, name: str, value: float) -> Answer | None:
        return next((a for v, a in self.family(name) if abs(v - value) <= 1e-9), None)

    @property
    def base(self) -> Answer | None:
        return self.curve("b", 2.0)

    def windows(self) -> tuple[Window, Window]:
        """The Omega windows of the first two linear resonances."""
        return resonance_windows(self.resonances, *self.omega_range)


def resonance_windows(resonances: tuple[float, ...], lo: float, hi: float) -> tuple[Window, Window]:
    """[lo, sqrt(r1 r2)] and [sqrt(r1 r2), sqrt(r2 r3) or hi]: the span nearest each of the first
    two resonances on a log scale."""
    r = sorted(resonances)
    mid12 = math.sqrt(r[0] * r[1])
    mid23 = math.sqrt(r[1] * r[2]) if len(r) > 2 else hi
    return Window(lo, mid12), Window(mid12, min(hi, mid23))


HOLDS, SAYS_NO, NO_EVIDENCE = "holds", "says no", "no evidence"


@dataclass(frozen=True)
class Verdict:
    """What a claim measured on one answer (JSON-able) and whether the statement holds: True,
    False, or None where the answer has no solution of the kind the claim needs where it is
    judged (no evidence; ``missing`` then says what was missing, e.g. no steady FMU point in
    the span the claim is about)."""

    value: Any
    holds: bool | None
    missing: str | None = None

    def __post_init__(self) -> None:
        if self.holds is None and not self.missing:
            raise ValueError(f"a verdict without evidence must say what was missing (value {self.value!r})")

    @property
    def word(self) -> str:
        return {True: HOLDS, False: SAYS_NO, None: NO_EVIDENCE}[self.holds]


def no_evidence(value: Any, missing: str) -> Verdict:
    return Verdict(value, None, missing)


def combine(value: Any, parts: dict[str, bool | None], what: str) -> Verdict:
    """One verdict of several parts (e.g. per curve): no if any part says no, else no evidence
    if any part has none (naming those parts), else holds."""
    if any(v is False for v in parts.values()):
        return Verdict(value, False)
    unseen = [k for k, v in parts.items() if v is None]
    if unseen or not parts:
        return no_evidence(value, f"{what}: {', '.join(unseen) or 'none measured'}")
    return Verdict(value, True)


@dataclass(frozen=True)
class Claim:
    """key: stable name. figure: where the paper says it. text: the statement. paper: its value.
    measure: the function of one method's answers. calibrated: the reconstruction was fitted to
    it, so it cannot test anything. inconsistency: the paper's own contradicting words, if any.
    conflict: how far two of the paper's own numbers on it differ (in the unit of ``miss``),
    where they are numbers. miss: of a verdict, how far its value lies from the paper's (the
    paper's inconsistency explains a "no" only when conflict >= miss). methods: the methods
    judged (a comparison with the time integration has no FMU column: the FMU is its reference).
    contradicts: the key of a row whose statement of the paper excludes this one's (no answer
    can make both hold)."""

    key: str
    figure: str
    text: str
    paper: Any
    measure: Callable[[MethodAnswers], Verdict]
    calibrated: bool = False
    inconsistency: str | None = None
    conflict: float | None = None
    miss: Callable[[Verdict], float | None] | None = None
    methods: tuple[str, ...] = ("describing_function", "hbm", "fmu")
    contradicts: str | None = None


# --- measurements on one answer -------------------------------------------------------------------
def nonlinearity(answer: Answer | None) -> float:
    """Total Omega width of the double-valued ranges (NaN where the answer did not look at
    every Omega near the resonances, 0.52..1.1, where the paper's ranges lie)."""
    if answer is None or not answer.covers(*NEAR_RESONANCE):
        return math.nan
    return float(sum(hi - lo for lo, hi in answer.double_valued_ranges()))


def ranges_agree(paper: list[list[float]], measured: list[list[float]], tol: float = RANGE_TOLERANCE) -> bool:
    """Each range of one list has a range of the other with both ends within tol, both ways."""

    def near(r: list[float], others: list[list[float]]) -> bool:
        return any(abs(r[0] - o[0]) <= tol and abs(r[1] - o[1]) <= tol for o in others)

    return all(near(r, measured) for r in paper) and all(near(r, paper) for r in measured)


def range_residuals(paper: list[list[float]], measured: list[list[float]], cap: float = 0.25) -> list[float]:
    """Per end of each paper range, its distance to the closest measured range's end (that range
    chosen by the larger of its two end distances); ``cap`` where nothing was measured."""
    out = []
    for lo, hi in paper:
        if not measured:
            out += [cap, cap]
            continue
        best = min(measured, key=lambda m: max(abs(m[0] - lo), abs(m[1] - hi)))
        out += [min(cap, abs(best[0] - lo)), min(cap, abs(best[1] - hi))]
    return out


def _round(value: float, digits: int = 4) -> float | None:
    return None if value is None or not math.isfinite(value) else round(float(value), digits)


# --- the claims ---------------------------------------------------------------------------------
def claim_resonances(m: MethodAnswers) -> Verdict:
    got = sorted(m.resonances)[:2]
    ok = len(got) == 2 and all(abs(g / p - 1) <= 0.01 for g, p in zip(got, PAPER_RESONANCES))
    return Verdict([_round(g) for g in got], ok)


def claim_dominant_meshes(m: MethodAnswers) -> Verdict:
    """At 0.389 rb1, a1b1 and s2b1 each exceed s1a1; at 1.287 s1a1 is the largest."""
    first, second = (m.linear_meshes.get(w, {}) for w in PAPER_RESONANCES)
    names = ("s1a[1]", "s2b[1]", "rb[1]", "ab[1]")
    if not all(n in first and n in second for n in names):
        return no_evidence("not measured", "the linear mesh amplitudes at 0.389 and 1.287")
    ok = all(first[n] > first["s1a[1]"] for n in ("rb[1]", "ab[1]", "s2b[1]")) and second["s1a[1]"] == max(
        second[n] for n in names
    )
    value = {f"{w:g}": {n: _round(d[n]) for n in names} for w, d in zip(PAPER_RESONANCES, (first, second))}
    return Verdict(value, ok)


def _amplitudes(answer: Answer, omegas: list[float]) -> dict[float, list[float]]:
    """The counted solutions' amplitudes at each Omega where the answer has any."""
    out = {}
    for w in omegas:
        sols = answer.solutions_at(w)
        if sols:
            out[w] = [s.amplitude for s in sols]
    return out


def _set_distance(a: list[float], b: list[float]) -> float:
    """Hausdorff distance of two sets of amplitudes (coexisting solutions included)."""
    return max(max(min(abs(x - y) for y in b) for x in a), max(min(abs(x - y) for x in a) for y in b))


def off_resonance(omega: float) -> bool:
    """In Sect. 4.1's spans without contact loss: 0 < Omega < 0.52 or 1.1 <= Omega <= 2."""
    (a0, a1), (b0, b1) = OFF_RESONANCE
    return a0 < omega < a1 or b0 <= omega <= b1


def _off_resonance_grid(m: MethodAnswers, answers: list[Answer]) -> list[float]:
    lo, hi = m.omega_range
    if m.method == "fmu":  # the sweeps' own grid, steady or not
        grid = sorted({round(p.omega, 9) for a in answers for p in getattr(a, "up", ())})
    else:
        grid = [round(lo + 0.01 * i, 9) for i in range(int((hi - lo) / 0.01) + 1)]
    return [w for w in grid if off_resonance(w)]


def claim_overlap(m: MethodAnswers) -> Verdict:
    """At every Omega of the spans the three curves' solutions (all coexisting ones) lie within
    OVERLAP_TOLERANCE of the largest amplitude there (Hausdorff distance of the sets)."""
    curves = [a for _, a in m.family("b")]
    if len(curves) < 3:
        return no_evidence("not measured", "the b = 1, 2, 4 curves")
    grid = _off_resonance_grid(m, curves)
    amps = [_amplitudes(a, grid) for a in curves]
    common = sorted(set.intersection(*(set(a) for a in amps)))
    spread = []
    for w in common:
        top = max(max(a[w]) for a in amps)
        if top > 0:
            spread.append(max(_set_distance(a[w], b[w]) for a in amps for b in amps) / top)
    worst = max(spread) if spread else math.nan
    value = {
        "largest_spread": _round(worst),
        "frequencies_compared": len(spread),
        "frequencies_in_spans": len(grid),
    }
    if spread and worst > OVERLAP_TOLERANCE:
        return Verdict(value, False)  # apart where they can be compared
    if len(spread) < 0.5 * len(grid):  # too few frequencies with a counted solution on every curve
        return no_evidence(
            value, f"a counted solution on all three curves at {len(spread)} of {len(grid)} frequencies"
        )
    return Verdict(value, True)


def claim_no_contact_loss_off_resonance(m: MethodAnswers) -> Verdict:
    """Every counted solution off resonance is free of impacts, on every b curve."""
    found = {}
    for v, a in m.family("b"):
        found[f"{v:g}"] = sorted({s.regime(a.half_gap) for s in a.solutions() if off_resonance(s.omega)})
    parts = {f"b = {k}": (r == [NO_IMPACT]) if r else None for k, r in found.items()}
    return combine(found, parts, "a counted solution off resonance on")


def _ranges(answer: Answer | None) -> list[list[float]]:
    return [] if answer is None else [[_round(lo), _round(hi)] for lo, hi in answer.double_valued_ranges()]


def _near(r: list[float], others: list[list[float]], tol: float = RANGE_TOLERANCE) -> bool:
    return any(abs(r[0] - o[0]) <= tol and abs(r[1] - o[1]) <= tol for o in others)


def curve_ranges_agree(answer: Answer, paper: list[list[float]]) -> bool | None:
    """One curve's ranges against the paper's: no when the answer shows a range the paper has
    not, or shows none near a paper range it resolved (a counted solution of the kind ranges
    are read from at every Omega within the tolerance of it); no evidence where it did not."""
    got = answer.double_valued_ranges()
    if any(not _near(r, paper) for r in got):
        return False
    verdicts = []
    for lo, hi in paper:
        if _near([lo, hi], got):
            verdicts.append(True)
        elif answer.covers(lo - RANGE_TOLERANCE, hi + RANGE_TOLERANCE):
            verdicts.append(False)
        else:
            verdicts.append(None)
    if False in verdicts:
        return False
    return None if None in verdicts else True


def claim_double_valued(
    family: str, paper: dict[float, list[list[float]]]
) -> Callable[[MethodAnswers], Verdict]:
    def measure(m: MethodAnswers) -> Verdict:
        fam = dict(m.family(family))
        value = {f"{v:g}": _ranges(a) for v, a in fam.items()}
        parts = {
            f"{family} = {v:g}": curve_ranges_agree(fam[v], r) if v in fam else None for v, r in paper.items()
        }
        return combine(
            value, parts, "a steady (FMU) or stable (branch) solution at every Omega of the paper's ranges on"
        )

    return measure


def claim_effects(m: MethodAnswers) -> Verdict:
    """Near the resonances (0.52 <= Omega <= 1.1): exactly the paper's effects per b. An effect
    the answer shows and the paper has not is a no; one it misses is a no where the answer
    resolved the span (``covers``), else no evidence."""
    fam = dict(m.family("b"))
    got = {v: a.effects(*NEAR_RESONANCE) for v, a in fam.items()}
    parts: dict[str, bool | None] = {}
    for v, want in PAPER_EFFECTS.items():
        a = fam.get(v)
        if a is None:
            parts[f"b = {v:g}"] = None
        elif set(got[v]) - set(want):
            parts[f"b = {v:g}"] = False
        elif set(got[v]) == set(want):
            parts[f"b = {v:g}"] = True
        else:
            parts[f"b = {v:g}"] = False if a.covers(*NEAR_RESONANCE) else None
    return combine(
        {f"{v:g}": e for v, e in got.items()}, parts, "every Omega of 0.52-1.1 resolved (steady or stable) on"
    )


def claim_regimes_with_b(m: MethodAnswers) -> Verdict:
    """Near resonance: double-sided impacts at b = 1; at b = 4 single-sided ones only."""
    got = {v: sorted(a.regimes_in(*NEAR_RESONANCE)) for v, a in m.family("b")}
    small, large = got.get(1.0, []), got.get(4.0, [])
    value = {f"{v:g}": r for v, r in got.items()}
    parts = {
        "b = 1": (DOUBLE_SIDED in small) if small else None,
        "b = 4": (SINGLE_SIDED in large and DOUBLE_SIDED not in large) if large else None,
    }
    if large and DOUBLE_SIDED in large:
        parts["b = 4"] = False
    return combine(value, parts, "a counted solution in 0.52-1.1 on")


def claim_regimes_coexist(m: MethodAnswers) -> Verdict:
    """On the base curve near the resonances, no-impact, single- and double-sided motions."""
    base = m.base
    got = sorted(base.regimes_in(*NEAR_RESONANCE)) if base is not None else []
    if not got:
        return no_evidence(got, "a counted solution in 0.52-1.1 on the base curve")
    return Verdict(got, set(got) == {NO_IMPACT, SINGLE_SIDED, DOUBLE_SIDED})


def _peak(answer: Answer, m: MethodAnswers, k: int) -> ResonancePeak | None:
    """The k-th (0, 1) linear resonance's nonlinear peak on one answer."""
    return answer.resonance_peak(sorted(m.resonances)[k], m.windows()[k])


def _peak_value(p: ResonancePeak | None) -> Any:
    if p is None:
        return None
    if p.status == PEAK:
        return _round(p.solution.omega)
    return "no maximum" if p.status == EDGE else "not resolved"


def _peak_part(p: ResonancePeak | None) -> bool | None:
    """False where the resonance has no maximum of its own, None where it was not resolved,
    True where a peak was found (to be judged)."""
    if p is None or p.status not in (PEAK, EDGE):
        return None
    return p.status == PEAK


def claim_nonlinear_resonances(m: MethodAnswers) -> Verdict:
    """On the base curve the first resonance's peak lies above 0.389, the second's below 1.287."""
    base = m.base
    if base is None:
        return no_evidence("not measured", "the base curve")
    p1, p2 = _peak(base, m, 0), _peak(base, m, 1)
    value = {"first_peak": _peak_value(p1), "second_peak": _peak_value(p2)}
    parts = {"first resonance": _peak_part(p1), "second resonance": _peak_part(p2)}
    if parts["first resonance"]:
        parts["first resonance"] = p1.solution.omega > PAPER_RESONANCES[0]
    if parts["second resonance"]:
        parts["second resonance"] = p2.solution.omega < PAPER_RESONANCES[1]
    return combine(
        value, parts, "a resolved peak (its rise runs into unstable, aperiodic or absent points) at the"
    )


def claim_jumps_every_ck(m: MethodAnswers) -> Verdict:
    fam = m.family("ck")
    got = {v: len(a.double_valued_ranges()) for v, a in fam}
    value = {f"{v:g}": n for v, n in got.items()}
    parts = {
        f"C_k = {v:g}": True if got[v] > 0 else (False if a.covers(*NEAR_RESONANCE) else None) for v, a in fam
    }
    return combine(value, parts, "a range, or every Omega of 0.52-1.1 resolved, at")


def _second_window_jump(answer: Answer, window: Window) -> float | None:
    """The right end of the last double-valued range that meets the second resonance's window."""
    ends = [hi for lo, hi in answer.double_valued_ranges() if hi >= window.lo and lo <= window.hi]
    return max(ends) if ends else None


def claim_jump_frequencies_fall(m: MethodAnswers) -> Verdict:
    """The jump frequency of the second resonance (the right end of the last range in its
    window) falls at every step in C_k, by more than JUMP_FALL_TOLERANCE from C_k = 0 to 0.5."""
    fam = m.family("ck")
    window = m.windows()[1]
    ends = {v: _second_window_jump(a, window) for v, a in fam}
    value = {f"{v:g}": _round(e) if e is not None else None for v, e in ends.items()}
    missing = [v for v, a in fam if ends[v] is None]
    if len(fam) < 3:
        return no_evidence(value, "the three C_k curves")
    if missing:
        unresolved = [f"C_k = {v:g}" for v, a in fam if ends[v] is None and not a.covers(*NEAR_RESONANCE)]
        if unresolved:
            return no_evidence(
                value, f"a range of the second resonance, not every Omega resolved: {', '.join(unresolved)}"
            )
        return Verdict(value, False)  # a curve resolved there without a jump
    vals = [ends[v] for v, _ in fam]
    steps = [b - a for a, b in zip(vals, vals[1:])]
    value["fall"] = _round(vals[0] - vals[-1])
    return Verdict(value, all(s <= 0 for s in steps) and vals[0] - vals[-1] > JUMP_FALL_TOLERANCE)


def claim_peaks_shift_left(m: MethodAnswers) -> Verdict:
    """Each of the two resonances' peaks moves left as C_k grows: no step right by more than
    SHIFT_TOLERANCE, and left by more than SHIFT_TOLERANCE from C_k = 0 to 0.5."""
    fam = m.family("ck")
    peaks = {v: (_peak(a, m, 0), _peak(a, m, 1)) for v, a in fam}
    value = {f"{v:g}": [_peak_value(p) for p in ps] for v, ps in peaks.items()}
    if len(fam) < 3:
        return no_evidence(value, "the three C_k curves")
    parts: dict[str, bool | None] = {}
    for k, name in enumerate(("first resonance", "second resonance")):
        col = [peaks[v][k] for v, _ in fam]
        found = [_peak_part(p) for p in col]
        if False in found:
            parts[name] = False
        elif None in found:
            parts[name] = None
        else:
            w = [p.solution.omega for p in col]
            steps = [b - a for a, b in zip(w, w[1:])]
            parts[name] = all(s <= SHIFT_TOLERANCE for s in steps) and w[-1] - w[0] < -SHIFT_TOLERANCE
    return combine(value, parts, "a resolved peak on every C_k curve at the")


def claim_amplitude_grows_with_ck(m: MethodAnswers) -> Verdict:
    """The larger of the two resonance peaks per C_k: A(0) < A(0.25) < A(0.5), each step by more
    than GROWTH_TOLERANCE, and not on a line (the middle one off the ends' mean by more than
    LINEARITY_TOLERANCE of their difference)."""
    fam = m.family("ck")
    amp: dict[float, float] = {}
    parts: dict[str, bool | None] = {}
    for v, a in fam:
        ps = [_peak(a, m, 0), _peak(a, m, 1)]
        tops = [p.solution.amplitude for p in ps if p is not None and p.status == PEAK]
        amp[v] = max(tops) if tops else math.nan
        if any(p is None or p.status == "gap" for p in ps):
            parts[f"C_k = {v:g}"] = None  # an unresolved resonance might hold the maximum
    value = {f"{v:g}": _round(x) for v, x in amp.items()}
    if len(fam) < 3:
        return no_evidence(value, "the three C_k curves")
    if parts or not all(math.isfinite(x) for x in amp.values()):
        return no_evidence(value, f"both resonance peaks resolved: {', '.join(parts) or 'no peak found'}")
    vals = [amp[v] for v, _ in fam]
    ok = all(b > a * (1 + GROWTH_TOLERANCE) for a, b in zip(vals, vals[1:]))
    bend = abs(vals[1] - 0.5 * (vals[0] + vals[2])) / (vals[2] - vals[0]) if ok else math.nan
    value["off_linear"] = _round(bend)
    return Verdict(value, ok and bend > LINEARITY_TOLERANCE)


def claim_s2b1_not_excited(m: MethodAnswers) -> Verdict:
    """At e_a = 0.2 the s2b1 peak in the first resonance window stays below e_a itself (no
    dynamic amplification of the transmission error)."""
    a = m.curve("ea", 0.2)
    peak = a.peak(m.windows()[0]) if a is not None else None
    if peak is None:
        return no_evidence("not measured", "a counted solution in the first resonance window at e_a = 0.2")
    return Verdict(
        {"first_window_peak": _round(peak.amplitude), "at": _round(peak.omega)}, peak.amplitude < 0.2
    )


def claim_single_sided_jumps_ea1(m: MethodAnswers) -> Verdict:
    """At e_a = 1 double-valued ranges exist, with single-sided impacts in them and no
    double-sided ones."""
    a = m.curve("ea", 1.0)
    if a is None:
        return no_evidence("not measured", "the e_a = 1 curve")
    ranges = a.double_valued_ranges()
    regimes = set()
    for lo, hi in ranges:
        regimes |= a.regimes_in(lo, hi)
    value = {"ranges": _ranges(a), "regimes": sorted(regimes)}
    if not ranges and not a.covers(*NEAR_RESONANCE):
        return no_evidence(value, "a range, and not every Omega of 0.52-1.1 resolved")
    return Verdict(value, bool(ranges) and SINGLE_SIDED in regimes and DOUBLE_SIDED not in regimes)


def _unresolved(family: str, n: dict[float, float]) -> str:
    names = {"ck": "C_k", "ea": "e_a", "b": "b"}
    bad = [f"{names[family]} = {v:g}" for v, x in n.items() if not math.isfinite(x)]
    return f"every Omega of 0.52-1.1 resolved on {', '.join(bad) or 'every curve'}"


def claim_nonlinearity_rises_then_falls(m: MethodAnswers) -> Verdict:
    n = {v: nonlinearity(a) for v, a in m.family("ea")}
    vals = [n[v] for v in sorted(n)]
    value = {f"{v:g}": _round(x) for v, x in n.items()}
    if len(vals) != 3 or not all(math.isfinite(x) for x in vals):
        return no_evidence(value, _unresolved("ea", n))
    return Verdict(value, vals[1] > vals[0] and vals[1] > vals[2])


def claim_amplitude_grows_with_ea(m: MethodAnswers) -> Verdict:
    amp = {v: a.max_amplitude() for v, a in m.family("ea")}
    vals = [amp[v] for v in sorted(amp)]
    value = {f"{v:g}": _round(a) for v, a in amp.items()}
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        return no_evidence(value, "a counted solution on every e_a curve")
    return Verdict(value, all(b > a for a, b in zip(vals, vals[1:])))


def claim_tvms_and_te_enhance(m: MethodAnswers) -> Verdict:
    """Conclusion 3: with backlash, stiffness variation and TE make the set more nonlinear:
    nonlinearity at C_k = 0.25 above C_k = 0, at e_a = 2 above e_a = 0.2."""
    n = {
        "ck 0": nonlinearity(m.curve("ck", 0.0)),
        "ck 0.25": nonlinearity(m.curve("ck", 0.25)),
        "ea 0.2": nonlinearity(m.curve("ea", 0.2)),
        "ea 2": nonlinearity(m.curve("ea", 2.0)),
    }
    value = {k: _round(x) for k, x in n.items()}
    if not all(math.isfinite(x) for x in n.values()):
        bad = [k for k, x in n.items() if not math.isfinite(x)]
        return no_evidence(value, f"every Omega of 0.52-1.1 resolved on {', '.join(bad)}")
    return Verdict(value, n["ck 0.25"] > n["ck 0"] and n["ea 2"] > n["ea 0.2"])


def claim_fig8_regimes(m: MethodAnswers) -> Verdict:
    """Each case: some solution there has the paper's regime (any of coexisting ones), read
    against the half gap of the reading the answer was computed at."""
    got, parts = {}, {}
    for (b, w), want in PAPER_FIG8.items():
        name = f"b = {b:g}, Omega = {w:g}"
        sols = m.fig8.get((b, w), ())
        gap = m.half_gap(b)
        if not sols or gap is None:
            got[name], parts[name] = [], None
            continue
        regimes = sorted({s.regime(gap) for s in sols})
        got[name] = regimes
        parts[name] = any(r != DOUBLE_SIDED for r in regimes) if want == NOT_DOUBLE_SIDED else want in regimes
    return combine(got, parts, "a counted solution at")


def claim_fig8_delta_min(m: MethodAnswers) -> Verdict:
    """delta_s2b1's minimum at b = 1, Omega = 0.65 is close to -2.5 (some solution there)."""
    sols = m.fig8.get((1.0, 0.65), ())
    mins = sorted(_round(s.minimum) for s in sols)
    if not mins:
        return no_evidence(mins, "a counted solution at b = 1, Omega = 0.65")
    return Verdict(mins, any(abs(v - PAPER_DELTA_MIN[(1.0, 0.65)]) <= DELTA_MIN_TOLERANCE for v in mins))


def claim_resonances_close(m: MethodAnswers) -> Verdict:
    """Sect. 3: the two nonlinear resonances lie closer to each other than the linear ones (by
    more than SHIFT_TOLERANCE), on the base curve."""
    base = m.base
    if base is None:
        return no_evidence("not measured", "the base curve")
    p1, p2 = _peak(base, m, 0), _peak(base, m, 1)
    linear = PAPER_RESONANCES[1] - PAPER_RESONANCES[0]
    value = {"first_peak": _peak_value(p1), "second_peak": _peak_value(p2), "linear_distance": linear}
    parts = {"first resonance": _peak_part(p1), "second resonance": _peak_part(p2)}
    if not all(parts.values()):
        return combine(
            value, parts, "a resolved peak (its rise runs into unstable, aperiodic or absent points) at the"
        )
    value["distance"] = _round(p2.solution.omega - p1.solution.omega)
    return Verdict(value, p2.solution.omega - p1.solution.omega < linear - SHIFT_TOLERANCE)


def _near_resonance_folds(m: MethodAnswers) -> dict[float, list[tuple[str, str]]]:
    """Per b: (effect, regime of its upper branch at the jump) of every range near the resonances."""
    return {
        v: [(e, s.regime(a.half_gap)) for e, s in a.effect_folds(*NEAR_RESONANCE)] for v, a in m.family("b")
    }


def claim_contact_loss_in_ranges(m: MethodAnswers) -> Verdict:
    """Sect. 4.1: the double-valued ranges near the resonances mean contact loss: the upper
    branch of every range there, on any b curve, leaves the drive flank (single- or
    double-sided impact). Curves without a range there have nothing to check."""
    folds = _near_resonance_folds(m)
    value = {f"{v:g}": [r for _, r in f] for v, f in folds.items()}
    parts = {f"b = {v:g}": all(r != NO_IMPACT for _, r in f) for v, f in folds.items() if f}
    if not parts:  # a statement about the ranges there are: none, nothing to look into
        return no_evidence(value, "a double-valued range near the resonances on any b curve")
    return combine(value, parts, "")


#: Sect. 4.1: the impact regime each effect indicates
EFFECT_REGIME = {HARDENING: DOUBLE_SIDED, SOFTENING: SINGLE_SIDED}


def claim_effects_match_impacts(m: MethodAnswers) -> Verdict:
    """Sect. 4.1: hardening indicates double-sided impacts, softening single-sided ones: the
    upper branch of each range near the resonances, at its jump, has its effect's regime."""
    folds = _near_resonance_folds(m)
    value = {f"{v:g}": [f"{e}: {r}" for e, r in f] for v, f in folds.items()}
    parts = {f"b = {v:g}": all(EFFECT_REGIME[e] == r for e, r in f) for v, f in folds.items() if f}
    if not parts:
        return no_evidence(value, "a double-valued range near the resonances on any b curve")
    return combine(value, parts, "")


#: Sect. 4.1: at b = 2 both effects lie within this span
BOTH_EFFECTS_SPAN = (0.52, 0.535)


def claim_both_effects_b2(m: MethodAnswers) -> Verdict:
    """Sect. 4.1: at b = 2, hardening and softening both within 0.52 <= Omega <= 0.535 (ranges
    meeting it)."""
    a = m.curve("b", 2.0)
    if a is None:
        return no_evidence("not measured", "the b = 2 curve")
    got = a.effects(*BOTH_EFFECTS_SPAN)
    if set(got) == {HARDENING, SOFTENING}:
        return Verdict(got, True)
    lo, hi = BOTH_EFFECTS_SPAN
    if a.covers(lo - RANGE_TOLERANCE, hi + RANGE_TOLERANCE):
        return Verdict(got, False)
    return no_evidence(
        got, f"every Omega of {lo - RANGE_TOLERANCE:g}-{hi + RANGE_TOLERANCE:g} resolved at b = 2"
    )


#: Sect. 4.4's bounds of delta_min per Fig. 8 case, as (lower, upper) in units of b (the
#: paper's -b, 0 criteria): double-sided below -b, single-sided in (-b, 0), none above 0;
#: at b = 4 only "larger than -b".
PAPER_FIG8_BOUNDS = dict(
    zip(
        FIG8_CASES,
        ((-math.inf, -1.0), (-1.0, 0.0), (0.0, math.inf)) * 2 + ((-1.0, math.inf),) * 3,
        strict=True,
    )
)


def claim_fig8_delta_min_bounds(m: MethodAnswers) -> Verdict:
    """Sect. 4.4: at each case some solution's delta_min lies within the paper's bounds."""
    got, parts = {}, {}
    for (b, w), (lo, hi) in PAPER_FIG8_BOUNDS.items():
        name = f"b = {b:g}, Omega = {w:g}"
        mins = sorted(s.minimum for s in m.fig8.get((b, w), ()))
        got[name] = [_round(x) for x in mins]
        parts[name] = any(lo * b < x < hi * b for x in mins) if mins else None
    return combine(got, parts, "a counted solution at")


#: A method's amplitude coincides with the time integration's within this share of it, plus
#: COINCIDENT_FLOOR (b_d) for the smallest motions.
COINCIDENT_TOLERANCE = 0.10
COINCIDENT_FLOOR = 0.01
#: "Very coincident": this share of the compared points coincides.
COINCIDENT_SHARE = 0.9


def claim_matches_time_integration(m: MethodAnswers) -> Verdict:
    """Sect. 4.4: the method's results are 'very coincident' with numerical integration: at
    every Omega of every curve where the time integration has a counted (steady period-1)
    motion and the method a counted solution, some solution lies within COINCIDENT_TOLERANCE of
    it; at least COINCIDENT_SHARE of those points coincide. Points where the method has no
    counted solution are not compared (fewer than half compared: no evidence)."""
    ref = m.reference
    if ref is None:
        return no_evidence("not measured", "a time integration at this reading")
    per_curve, compared, matched, total = {}, 0, 0, 0
    for family, curves in ref.families.items():
        for v, r in curves:
            a = m.curve(family, v)
            if a is None or (family != "b" and abs(v - {"ck": 0.25, "ea": 2.0}[family]) <= 1e-9):
                continue  # the base design once, in the b family
            n = c = 0
            for s in r.solutions():
                total += 1
                mine = a.solutions_at(s.omega)
                if not mine:
                    continue
                n += 1
                tol = COINCIDENT_TOLERANCE * s.amplitude + COINCIDENT_FLOOR
                c += any(abs(x.amplitude - s.amplitude) <= tol for x in mine)
            compared, matched = compared + n, matched + c
            per_curve[f"{family} = {v:g}"] = f"{c} of {n}"
    value = {"coincide": matched, "compared": compared, "reference_points": total, "per_curve": per_curve}
    if total == 0 or compared < 0.5 * total:
        return no_evidence(
            value, f"a counted solution at {compared} of {total} steady time-integration points"
        )
    return Verdict(value, matched >= COINCIDENT_SHARE * compared)


def claim_ea2_strengthens(m: MethodAnswers) -> Verdict:
    """Sect. 4.3: 'the increasing of the transmission errors will strengthen the nonlinearity of
    the system when e_a = 2': N(e_a 2) > N(e_a 1) (against the row before it, which reads the
    same curves as falling from e_a = 1 to 2)."""
    n = {v: nonlinearity(a) for v, a in m.family("ea") if v in (1.0, 2.0)}
    value = {f"{v:g}": _round(x) for v, x in n.items()}
    if len(n) != 2 or not all(math.isfinite(x) for x in n.values()):
        return no_evidence(value, _unresolved("ea", n))
    return Verdict(value, n[2.0] > n[1.0])


def claim_tvms_no_impression(m: MethodAnswers) -> Verdict:
    """Sect. 4.2: 'time-varying mesh stiffness makes no impression on impact characteristic':
    the impact regimes near the resonances (0.52 <= Omega <= 1.1) are the same at every C_k."""
    fam = m.family("ck")
    got = {v: sorted(a.regimes_in(*NEAR_RESONANCE)) for v, a in fam}
    value = {f"{v:g}": r for v, r in got.items()}
    # only curves that resolve the whole span are compared: a partial one's regimes are a sample
    resolved = {v: tuple(got[v]) for v, a in fam if a.covers(*NEAR_RESONANCE)}
    if len(set(resolved.values())) > 1:
        return Verdict(value, False)
    if len(resolved) < 3:
        partial = [f"C_k = {v:g}" for v, _ in fam if v not in resolved]
        return no_evidence(
            value, f"every Omega of 0.52-1.1 resolved on {', '.join(partial) or 'three C_k curves'}"
        )
    return Verdict(value, True)


#: 0.52 (Sect. 4.1) against 0.53 (Sect. 4.2): the base design's first range's lower end.
BASE_RANGE_CONFLICT = 0.01
#: -b against -b/2 at b = 1 (b_d): where the paper's two gap readings put the back flank.
GAP_CONFLICT = 0.5


def range_miss(paper: dict[float, list[list[float]]]) -> Callable[[Verdict], float | None]:
    """The largest distance (Omega) of a range end from the other list's nearest range, both
    ways, over the curves of a double-valued verdict (None where a curve has no range)."""

    def miss(v: Verdict) -> float | None:
        if not isinstance(v.value, dict):
            return None
        worst = 0.0
        for key, want in paper.items():
            got = v.value.get(f"{key:g}")
            if not got:
                return None
            for a, b in ((want, got), (got, want)):
                for lo, hi in a:
                    worst = max(worst, min(max(abs(lo - o[0]), abs(hi - o[1])) for o in b))
        return worst

    return miss


def delta_min_miss(v: Verdict) -> float | None:
    mins = v.value if isinstance(v.value, list) else []
    return min((abs(x - PAPER_DELTA_MIN[(1.0, 0.65)]) for x in mins), default=None)


def _double_valued_claim(figure: str, family: str, what: str, paper: dict[float, list]) -> Claim:
    """The paper's double-valued ranges of one family (its base-range quote is inconsistent)."""
    return Claim(
        f"double_valued_{family}",
        figure,
        f"double-valued ranges per {what}",
        {f"{k:g}": v for k, v in paper.items()},
        claim_double_valued(family, paper),
        inconsistency=BASE_RANGE_QUOTE,
        conflict=BASE_RANGE_CONFLICT,
        miss=range_miss(paper),
    )


CLAIMS: tuple[Claim, ...] = (
    Claim(
        "linear_resonances",
        "Fig. 4",
        "linear resonances in 0 <= Omega <= 2",
        list(PAPER_RESONANCES),
        claim_resonances,
        calibrated=True,
    ),
    Claim(
        "dominant_meshes",
        "Fig. 4",
        "rb1, a1b1 and s2b1 vibrate most at 0.389; s1a1 at 1.287",
        {"0.389": ["rb[1]", "ab[1]", "s2b[1]"], "1.287": ["s1a[1]"]},
        claim_dominant_meshes,
    ),
    Claim(
        "nonlinear_resonances",
        "Fig. 4",
        "the first nonlinear resonance lies above 0.389, the second below 1.287",
        {"first_peak": "> 0.389", "second_peak": "< 1.287"},
        claim_nonlinear_resonances,
        inconsistency=DF_GAIN_QUOTE,
    ),
    Claim(
        "resonances_close",
        "Fig. 4",
        "the two nonlinear resonances are close to each other",
        f"peak distance < {PAPER_RESONANCES[1] - PAPER_RESONANCES[0]:.3g} - {SHIFT_TOLERANCE:g}",
        claim_resonances_close,
    ),
    Claim(
        "regimes_coexist",
        "Fig. 4",
        "no-impact, single- and double-sided impact motions coexist near the resonances",
        [NO_IMPACT, SINGLE_SIDED, DOUBLE_SIDED],
        claim_regimes_coexist,
    ),
    Claim(
        "overlap_off_resonance",
        "Fig. 5",
        "the b = 1, 2, 4 curves overlap for 0 < Omega < 0.52 and 1.1 <= Omega <= 2",
        f"spread <= {OVERLAP_TOLERANCE:g}",
        claim_overlap,
    ),
    Claim(
        "no_contact_loss_off_resonance",
        "Fig. 5",
        "no contact loss for 0 < Omega < 0.52 and 1.1 <= Omega <= 2",
        [NO_IMPACT],
        claim_no_contact_loss_off_resonance,
    ),
    _double_valued_claim("Fig. 5", "b", "backlash b", PAPER_DOUBLE_VALUED_B),
    Claim(
        "effects_b",
        "Fig. 5",
        "hardening at b = 1, hardening and softening at b = 2, softening at b = 4",
        {f"{k:g}": v for k, v in PAPER_EFFECTS.items()},
        claim_effects,
    ),
    Claim(
        "contact_loss_in_ranges",
        "Fig. 5",
        "the double-valued solutions near the resonances mean contact loss",
        "every range's upper branch impacts",
        claim_contact_loss_in_ranges,
    ),
    Claim(
        "effects_match_impacts",
        "Fig. 5",
        "hardening indicates double-sided impacts, softening single-sided ones",
        {HARDENING: DOUBLE_SIDED, SOFTENING: SINGLE_SIDED},
        claim_effects_match_impacts,
    ),
    Claim(
        "both_effects_b2",
        "Fig. 5",
        "at b = 2 softening and hardening both exist within 0.52 <= Omega <= 0.535",
        [HARDENING, SOFTENING],
        claim_both_effects_b2,
    ),
    Claim(
        "regimes_with_b",
        "Fig. 5",
        "double-sided impacts at small b; only single-sided ones at b = 4",
        {"1": [DOUBLE_SIDED], "4": [SINGLE_SIDED]},
        claim_regimes_with_b,
    ),
    _double_valued_claim("Fig. 6", "ck", "stiffness ratio C_k", PAPER_DOUBLE_VALUED_CK),
    Claim(
        "jumps_every_ck",
        "Fig. 6",
        "with backlash there are jumps for every C_k",
        "at least one double-valued range each",
        claim_jumps_every_ck,
    ),
    Claim(
        "tvms_no_impression",
        "Fig. 6",
        "time-varying stiffness makes no impression on the impact characteristic",
        "the same regimes near the resonances at every C_k",
        claim_tvms_no_impression,
    ),
    Claim(
        "jump_frequencies_fall",
        "Fig. 6",
        "the jump frequencies fall as C_k grows",
        {"0": 0.99, "0.25": 0.985, "0.5": 0.9, "test": f"no step up, fall > {JUMP_FALL_TOLERANCE:g}"},
        claim_jump_frequencies_fall,
    ),
    Claim(
        "peaks_shift_left",
        "Fig. 6",
        "the resonance peaks shift left as C_k grows",
        f"both peaks: no step right > {SHIFT_TOLERANCE:g}, left > {SHIFT_TOLERANCE:g} overall",
        claim_peaks_shift_left,
    ),
    Claim(
        "amplitude_grows_with_ck",
        "Fig. 6",
        "the maximum amplitude grows with C_k, but not linearly",
        f"A(0) < A(0.25) < A(0.5) (steps > {GROWTH_TOLERANCE:.0%}), off a line > {LINEARITY_TOLERANCE:g}",
        claim_amplitude_grows_with_ck,
    ),
    Claim(
        "s2b1_not_excited_ea02",
        "Fig. 7",
        "s2b1 is not excited near the first resonance at e_a = 0.2",
        "peak < e_a",
        claim_s2b1_not_excited,
        inconsistency=S2B1_QUOTE,
    ),
    Claim(
        "single_sided_jumps_ea1",
        "Fig. 7",
        "jumps with single-sided impacts at e_a = 1",
        {"regimes": [SINGLE_SIDED]},
        claim_single_sided_jumps_ea1,
    ),
    Claim(
        "nonlinearity_rises_then_falls",
        "Fig. 7",
        "the nonlinearity first rises, then falls, with e_a",
        "N(1) > N(0.2), N(1) > N(2)",
        claim_nonlinearity_rises_then_falls,
        inconsistency=TE_NONLINEARITY_QUOTE,
    ),
    Claim(
        "ea2_strengthens_nonlinearity",
        "Fig. 7",
        "the larger TE strengthens the nonlinearity at e_a = 2 (against e_a = 1)",
        "N(2) > N(1)",
        claim_ea2_strengthens,
        inconsistency=TE_NONLINEARITY_QUOTE,
        contradicts="nonlinearity_rises_then_falls",
    ),
    Claim(
        "amplitude_grows_with_ea",
        "Fig. 7",
        "the response amplitude grows with e_a",
        "A(0.2) < A(1) < A(2)",
        claim_amplitude_grows_with_ea,
    ),
    Claim(
        "tvms_and_te_enhance",
        "Conclusion 3",
        "stiffness variation and TE enhance the backlash nonlinearity",
        "N(C_k 0.25) > N(C_k 0), N(e_a 2) > N(e_a 0.2)",
        claim_tvms_and_te_enhance,
    ),
    Claim(
        "fig8_regimes",
        "Fig. 8",
        "impact regimes at the nine (b, Omega) cases",
        {f"b = {b:g}, Omega = {w:g}": r for (b, w), r in PAPER_FIG8.items()},
        claim_fig8_regimes,
        inconsistency=GAP_QUOTES,
    ),
    Claim(
        "fig8_delta_min",
        "Fig. 8",
        "delta_min of s2b1 is close to -2.5 at b = 1, Omega = 0.65",
        -2.5,
        claim_fig8_delta_min,
        inconsistency=GAP_QUOTES,
        conflict=GAP_CONFLICT,
        miss=delta_min_miss,
    ),
)


CLAIMS = (
    *CLAIMS,
    Claim(
        "matches_time_integration",
        "Sect. 4.4",
        "the method's results are very coincident with numerical integration",
        f"{COINCIDENT_SHARE:.0%} of the steady FMU points within {COINCIDENT_TOLERANCE:.0%} + "
        f"{COINCIDENT_FLOOR:g}",
        claim_matches_time_integration,
        methods=("describing_function", "hbm"),
    ),
    Claim(
        "fig8_delta_min_bounds",
        "Fig. 8",
        "delta_min per case against Sect. 4.4's bounds (-b, 0)",
        {f"b = {b:g}, Omega = {w:g}": [lo, hi] for (b, w), (lo, hi) in PAPER_FIG8_BOUNDS.items()},
        claim_fig8_delta_min_bounds,
    ),
)


def claim(key: str) -> Claim:
    return next(c for c in CLAIMS if c.key == key)


__all__ = [
    "CLAIMS",
    "METHODS",
    "Claim",
    "MethodAnswers",
    "Verdict",
    "claim",
    "nonlinearity",
    "range_residuals",
    "ranges_agree",
    "resonance_windows",
]
