"""The paper's statements about its Figs. 4-8 and its conclusions, each a small function that
measures one answer and says whether the statement holds there.

A claim is judged three times (``answers``): by the paper's own method on our reconstructed set
(describing functions), by the converged truth (the seeded multi-harmonic HBM with Floquet
stability) and by the FMU's stepped sweeps and time histories. Every function returns a
``Verdict`` (the measured value, JSON-able, and holds yes or no); ``evaluate`` makes the rows of
claims.json and names the cause of every "no" from the numbers (``causes``).

Definitions shared by the claims:
- a range matches the paper's when both ends lie within ``RANGE_TOLERANCE`` (and each measured
  range matches one of the paper's, both ways);
- the nonlinearity of a curve is the total Omega width of its double-valued ranges;
- resonance windows split Omega at the geometric midpoints of neighbouring linear resonances, so
  a nonlinear peak is sought wherever its resonance moved, jumps included.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from gearset.presets.reference import PAPER_FIG8_CASES
from harness.paper.answers import (
    HARDENING,
    SOFTENING,
    Answer,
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
    omega_range: the range every answer covers."""

    method: str
    families: dict[str, tuple[tuple[float, Answer], ...]]
    fig8: dict[tuple[float, float], tuple[Solution, ...]]
    linear_meshes: dict[float, dict[str, float]]
    resonances: tuple[float, ...]
    omega_range: tuple[float, float] = (0.05, 2.0)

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


@dataclass(frozen=True)
class Verdict:
    """What a claim measured on one answer (JSON-able) and whether the statement holds: True,
    False, or None where the answer has nothing to judge it on (e.g. no steady FMU point in
    the span the claim is about)."""

    value: Any
    holds: bool | None


@dataclass(frozen=True)
class Claim:
    """key: stable name. figure: where the paper says it. text: the statement. paper: its value.
    measure: the function of one method's answers. calibrated: the reconstruction was fitted to
    it, so it cannot test anything. inconsistency: the paper's own contradicting words, if any."""

    key: str
    figure: str
    text: str
    paper: Any
    measure: Callable[[MethodAnswers], Verdict]
    calibrated: bool = False
    inconsistency: str | None = None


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


def _ranges(answer: Answer | None) -> list[list[float]]:
    return [] if answer is None else [[_round(lo), _round(hi)] for lo, hi in answer.double_valued_ranges()]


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
        return Verdict("not measured", None)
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
        return Verdict("not measured", None)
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
        return Verdict(value, None)
    return Verdict(value, True)


def claim_no_contact_loss_off_resonance(m: MethodAnswers) -> Verdict:
    found = {}
    for v, a in m.family("b"):
        found[f"{v:g}"] = sorted({s.regime(a.half_gap) for s in a.solutions() if off_resonance(s.omega)})
    if not found or not all(found.values()):
        return Verdict(found, None)
    return Verdict(found, all(r == [NO_IMPACT] for r in found.values()))


def claim_double_valued(
    family: str, paper: dict[float, list[list[float]]]
) -> Callable[[MethodAnswers], Verdict]:
    def measure(m: MethodAnswers) -> Verdict:
        got = {v: _ranges(a) for v, a in m.family(family)}
        ok = bool(got) and set(got) == set(paper) and all(ranges_agree(paper[v], r) for v, r in got.items())
        return Verdict({f"{v:g}": r for v, r in got.items()}, ok)

    return measure


def claim_effects(m: MethodAnswers) -> Verdict:
    got = {v: a.effects() for v, a in m.family("b")}
    ok = bool(got) and all(got.get(v) == e for v, e in PAPER_EFFECTS.items())
    return Verdict({f"{v:g}": e for v, e in got.items()}, ok)


def claim_regimes_with_b(m: MethodAnswers) -> Verdict:
    """Near resonance: double-sided impacts at b = 1; at b = 4 single-sided ones only."""
    got = {v: sorted(a.regimes_in(*NEAR_RESONANCE)) for v, a in m.family("b")}
    small, large = got.get(1.0, []), got.get(4.0, [])
    if not (small and large):
        return Verdict({f"{v:g}": r for v, r in got.items()}, None)
    ok = DOUBLE_SIDED in small and SINGLE_SIDED in large and DOUBLE_SIDED not in large
    return Verdict({f"{v:g}": r for v, r in got.items()}, ok)


def claim_regimes_coexist(m: MethodAnswers) -> Verdict:
    """On the base curve near the resonances, no-impact, single- and double-sided motions."""
    base = m.base
    got = sorted(base.regimes_in(*NEAR_RESONANCE)) if base is not None else []
    return Verdict(got, set(got) == {NO_IMPACT, SINGLE_SIDED, DOUBLE_SIDED} if got else None)


def _peaks(answer: Answer, m: MethodAnswers) -> list[float | None]:
    out = []
    for w in m.windows():
        s = answer.peak(w)
        out.append(None if s is None else _round(s.omega))
    return out


def claim_nonlinear_resonances(m: MethodAnswers) -> Verdict:
    """On the base curve the first peak lies above 0.389, the second below 1.287."""
    base = m.base
    if base is None:
        return Verdict("not measured", None)
    p1, p2 = _peaks(base, m)
    if p1 is None or p2 is None:
        return Verdict({"first_peak": p1, "second_peak": p2}, None)
    return Verdict(
        {"first_peak": p1, "second_peak": p2}, p1 > PAPER_RESONANCES[0] and p2 < PAPER_RESONANCES[1]
    )


def claim_jumps_every_ck(m: MethodAnswers) -> Verdict:
    fam = m.family("ck")
    got = {v: len(a.double_valued_ranges()) for v, a in fam}
    value = {f"{v:g}": n for v, n in got.items()}
    if not got:
        return Verdict(value, None)
    if all(n > 0 for n in got.values()):
        return Verdict(value, True)
    unseen = [v for v, a in fam if got[v] == 0 and not a.covers(*NEAR_RESONANCE)]
    return Verdict(value, None if unseen else False)


def claim_jump_frequencies_fall(m: MethodAnswers) -> Verdict:
    """The highest jump frequency (the right end of the last range) falls as C_k grows."""
    fam = m.family("ck")
    ends = {v: (a.double_valued_ranges()[-1][1] if a.double_valued_ranges() else None) for v, a in fam}
    if any(not a.covers(*NEAR_RESONANCE) for _, a in fam):
        return Verdict({f"{v:g}": _round(e) if e is not None else None for v, e in ends.items()}, None)
    vals = [ends[v] for v in sorted(ends)]
    ok = len(vals) >= 3 and all(v is not None for v in vals) and all(b < a for a, b in zip(vals, vals[1:]))
    return Verdict({f"{v:g}": _round(e) if e is not None else None for v, e in ends.items()}, ok)


def claim_peaks_shift_left(m: MethodAnswers) -> Verdict:
    peaks = {v: _peaks(a, m) for v, a in m.family("ck")}
    cols = [peaks[v] for v in sorted(peaks)]
    if len(cols) < 3 or any(p is None for c in cols for p in c):
        return Verdict({f"{v:g}": p for v, p in peaks.items()}, None)
    steps = [b - a for c0, c1 in zip(cols, cols[1:]) for a, b in zip(c0, c1)]
    ok = all(s <= 0 for s in steps) and any(s < 0 for s in steps)
    return Verdict({f"{v:g}": p for v, p in peaks.items()}, ok)


def claim_amplitude_grows_with_ck(m: MethodAnswers) -> Verdict:
    """A(0) < A(0.25) < A(0.5), and not on a line: the middle one off the ends' mean by more
    than LINEARITY_TOLERANCE of their difference."""
    amp = {v: a.max_amplitude() for v, a in m.family("ck")}
    vals = [amp[v] for v in sorted(amp)]
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        return Verdict({f"{v:g}": _round(a) for v, a in amp.items()}, None)
    ok = vals[0] < vals[1] < vals[2]
    bend = abs(vals[1] - 0.5 * (vals[0] + vals[2])) / (vals[2] - vals[0]) if ok else math.nan
    ok = ok and bend > LINEARITY_TOLERANCE
    value = {f"{v:g}": _round(a) for v, a in amp.items()} | {"off_linear": _round(bend)}
    return Verdict(value, ok)


def claim_s2b1_not_excited(m: MethodAnswers) -> Verdict:
    """At e_a = 0.2 the s2b1 peak in the first resonance window stays below e_a itself (no
    dynamic amplification of the transmission error)."""
    a = m.curve("ea", 0.2)
    peak = a.peak(m.windows()[0]) if a is not None else None
    if peak is None:
        return Verdict("not measured", None)
    return Verdict(
        {"first_window_peak": _round(peak.amplitude), "at": _round(peak.omega)}, peak.amplitude < 0.2
    )


def claim_single_sided_jumps_ea1(m: MethodAnswers) -> Verdict:
    """At e_a = 1 double-valued ranges exist, with single-sided impacts in them and no
    double-sided ones."""
    a = m.curve("ea", 1.0)
    if a is None:
        return Verdict("not measured", None)
    ranges = a.double_valued_ranges()
    regimes = set()
    for lo, hi in ranges:
        regimes |= a.regimes_in(lo, hi)
    value = {"ranges": _ranges(a), "regimes": sorted(regimes)}
    if not ranges and not a.covers(*NEAR_RESONANCE):
        return Verdict(value, None)
    return Verdict(value, bool(ranges) and SINGLE_SIDED in regimes and DOUBLE_SIDED not in regimes)


def claim_nonlinearity_rises_then_falls(m: MethodAnswers) -> Verdict:
    n = {v: nonlinearity(a) for v, a in m.family("ea")}
    vals = [n[v] for v in sorted(n)]
    if len(vals) != 3 or not all(math.isfinite(x) for x in vals):
        return Verdict({f"{v:g}": _round(x) for v, x in n.items()}, None)
    ok = vals[1] > vals[0] and vals[1] > vals[2]
    return Verdict({f"{v:g}": _round(x) for v, x in n.items()}, ok)


def claim_amplitude_grows_with_ea(m: MethodAnswers) -> Verdict:
    amp = {v: a.max_amplitude() for v, a in m.family("ea")}
    vals = [amp[v] for v in sorted(amp)]
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        return Verdict({f"{v:g}": _round(a) for v, a in amp.items()}, None)
    return Verdict({f"{v:g}": _round(a) for v, a in amp.items()}, all(b > a for a, b in zip(vals, vals[1:])))


def claim_tvms_and_te_enhance(m: MethodAnswers) -> Verdict:
    """Conclusion 3: with backlash, stiffness variation and TE make the set more nonlinear:
    nonlinearity at C_k = 0.25 above C_k = 0, at e_a = 2 above e_a = 0.2."""
    ck0, ck25 = nonlinearity(m.curve("ck", 0.0)), nonlinearity(m.curve("ck", 0.25))
    ea02, ea2 = nonlinearity(m.curve("ea", 0.2)), nonlinearity(m.curve("ea", 2.0))
    value = {"ck 0": _round(ck0), "ck 0.25": _round(ck25), "ea 0.2": _round(ea02), "ea 2": _round(ea2)}
    if not all(math.isfinite(x) for x in (ck0, ck25, ea02, ea2)):
        return Verdict(value, None)
    ok = ck25 > ck0 and ea2 > ea02
    value = {"ck 0": _round(ck0), "ck 0.25": _round(ck25), "ea 0.2": _round(ea02), "ea 2": _round(ea2)}
    return Verdict(value, ok)


def claim_fig8_regimes(m: MethodAnswers) -> Verdict:
    """Each case: some solution there has the paper's regime (any of coexisting ones)."""
    got, ok = {}, True
    for (b, w), want in PAPER_FIG8.items():
        sols = m.fig8.get((b, w), ())
        regimes = sorted({s.regime(b / 2) for s in sols})
        got[f"b = {b:g}, Omega = {w:g}"] = regimes
        if want == NOT_DOUBLE_SIDED:
            ok &= bool(regimes) and any(r != DOUBLE_SIDED for r in regimes)
        else:
            ok &= want in regimes
    return Verdict(got, ok)


def claim_fig8_delta_min(m: MethodAnswers) -> Verdict:
    """delta_s2b1's minimum at b = 1, Omega = 0.65 is close to -2.5 (some solution there)."""
    sols = m.fig8.get((1.0, 0.65), ())
    mins = sorted(_round(s.minimum) for s in sols)
    if not mins:
        return Verdict(mins, None)
    return Verdict(mins, any(abs(v - PAPER_DELTA_MIN[(1.0, 0.65)]) <= DELTA_MIN_TOLERANCE for v in mins))


def _double_valued_claim(figure: str, family: str, what: str, paper: dict[float, list]) -> Claim:
    """The paper's double-valued ranges of one family (its base-range quote is inconsistent)."""
    return Claim(
        f"double_valued_{family}",
        figure,
        f"double-valued ranges per {what}",
        {f"{k:g}": v for k, v in paper.items()},
        claim_double_valued(family, paper),
        inconsistency=BASE_RANGE_QUOTE,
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
        "jump_frequencies_fall",
        "Fig. 6",
        "the jump frequencies fall as C_k grows",
        {"0": 0.99, "0.25": 0.985, "0.5": 0.9},
        claim_jump_frequencies_fall,
    ),
    Claim(
        "peaks_shift_left",
        "Fig. 6",
        "the resonance peaks shift left as C_k grows",
        "left shift",
        claim_peaks_shift_left,
    ),
    Claim(
        "amplitude_grows_with_ck",
        "Fig. 6",
        "the maximum amplitude grows with C_k, but not linearly",
        "A(0) < A(0.25) < A(0.5), not on a line",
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
