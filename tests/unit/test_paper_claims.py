"""The paper's claims on answers built to make them say yes, and built to make each say no.

The "paper world" below is a set of synthetic branch answers drawn to every statement the paper
makes (its double-valued ranges, hardening at b = 1, both effects at b = 2, softening at b = 4,
regimes, peaks, growth with C_k and e_a, the Fig. 8 cases). Every claim must hold on it; then
one change per claim, the smallest that contradicts the statement, must make that claim say no.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from harness.paper import claims_table
from harness.paper.answers import (
    EDGE,
    GAP,
    PEAK,
    Branch,
    BranchAnswer,
    Solution,
    SweepAnswer,
    SweepPointRow,
    Window,
)
from harness.paper.claims import (
    CLAIMS,
    FIG8_CASES,
    MethodAnswers,
    Verdict,
    claim,
    curve_ranges_agree,
    range_residuals,
    ranges_agree,
)
from harness.paper.designs import family_point
from harness.paper.figures import method_answers

RESONANCES = (0.389, 1.287, 2.0758)
LINEAR = {
    0.389: {"s1a[1]": 1.0, "s2b[1]": 3.0, "rb[1]": 4.0, "ab[1]": 5.0},
    1.287: {"s1a[1]": 5.0, "s2b[1]": 1.0, "rb[1]": 2.0, "ab[1]": 1.0},
}


def path(vertices: list[tuple[float, float]], mean: float, half_gap: float, per: int = 40) -> BranchAnswer:
    """A period-1 branch through the (Omega, amplitude) vertices, straight between them, with a
    constant mean deflection (b_d): folds wherever the path turns in Omega."""
    om, amp = [], []
    for (w0, a0), (w1, a1) in zip(vertices, vertices[1:]):
        t = np.linspace(0.0, 1.0, per, endpoint=False)
        om += list(w0 + t * (w1 - w0))
        amp += list(a0 + t * (a1 - a0))
    om.append(vertices[-1][0])
    amp.append(vertices[-1][1])
    om, amp = np.array(om), np.array(amp)
    branch = Branch(om, amp, mean - amp, mean + amp, np.full(om.size, np.nan))  # no stability
    return BranchAnswer("describing_function", (branch,), half_gap)


OFF = [(0.05, 0.3), (0.52, 0.3)]
CK_OFF = [(0.05, 0.3), (0.45, 0.3)]  # the C_k = 0.5 peak lies left of 0.52
TAIL = [(1.1, 0.3), (2.0, 0.3)]


def hardening(
    lo: float, hi: float, top: float, start: float = 2.0, at: float = 0.5201
) -> list[tuple[float, float]]:
    """Up the upper branch (from ``at``) to its fold at hi, back along the middle to the lower
    fold at lo."""
    return [(at, start), (hi, top), (lo, 0.8), (min(hi + 0.05, 0.7), 0.5), (0.7, 0.3)]


def softening(lo: float, hi: float, top: float) -> list[tuple[float, float]]:
    """Along the lower branch to its fold at hi, back to the upper fold at lo, then down."""
    return [(lo - 0.07, 0.3), (hi, 1.2), (lo, top), (hi + 0.015, 1.5)]


B2_JUMP = [(0.52, 3.5), (0.535, 4.0), (0.525, 0.8), (0.532, 1.0), (0.526, 1.4), (0.585, 0.5), (0.7, 0.3)]


def world() -> dict:
    """(family, value) -> vertex lists and means of every curve of the paper world."""
    return {
        ("b", 1.0): (OFF + hardening(0.56, 0.68, 4.2, 3.0) + [(0.95, 1.7)] + TAIL, 1.5),
        # the jump straight up at 0.52: double-sided there (delta_min below -b), none below; a
        # softening S inside the hardening one, within 0.52-0.535
        ("b", 2.0): (OFF + B2_JUMP + softening(0.92, 0.985, 2.0) + TAIL, 1.4),
        ("b", 4.0): (OFF + [(0.55, 0.5), (0.7, 0.5)] + softening(0.88, 0.95, 2.5) + TAIL, 3.0),
        ("ck", 0.0): (OFF + hardening(0.55, 0.57, 3.5, 2.0) + softening(0.96, 0.99, 1.6) + TAIL, 2.0),
        ("ck", 0.5): (CK_OFF + [(0.50, 6.0), (0.7, 0.3)] + softening(0.86, 0.90, 1.5) + TAIL, 2.0),
        ("ea", 0.2): ([(0.05, 0.05), (0.5, 0.15), (0.95, 0.19), (2.0, 0.05)], 2.0),
        ("ea", 1.0): ([(0.05, 0.3), (0.55, 0.5), (0.7, 1.5), (0.6, 1.55), (0.9, 0.3), (2.0, 0.3)], 2.0),
    }


def answers(curves: dict | None = None, **changes) -> object:
    curves = curves or world()
    per_design = {}
    for (family, value), (vertices, mean) in curves.items():
        p = family_point(family, value)
        per_design[p] = path(vertices, mean, p.b / 2)
    base = per_design[family_point("b", 2.0)]
    per_design.setdefault(family_point("ck", 0.25), base)
    per_design.setdefault(family_point("ea", 2.0), base)
    fields = {"linear": LINEAR, "resonances": RESONANCES} | changes
    m = method_answers(
        "describing_function", per_design, None, fields["linear"], fields["resonances"], (0.05, 2.0)
    )
    return dataclasses.replace(m, reference=m)  # the world's time integration: the world itself


def holds(key: str, m) -> bool:
    return claim(key).measure(m).holds


#: rows whose statements of the paper exclude each other: on the paper world one of each pair holds
CONTRADICTING = {c.key for c in CLAIMS if c.contradicts} | {c.contradicts for c in CLAIMS if c.contradicts}


def test_every_claim_holds_on_the_paper_world():
    m = answers()
    failed = {c.key: c.measure(m).value for c in CLAIMS if not c.measure(m).holds}
    assert set(failed) <= CONTRADICTING
    for c in CLAIMS:
        if c.contradicts:  # exactly one of the pair: the paper says both
            assert holds(c.key, m) != holds(c.contradicts, m), c.key


def _with(key: tuple[str, float], vertices=None, mean=None) -> dict:
    curves = world()
    v, mu = curves[key]
    curves[key] = (vertices if vertices is not None else v, mean if mean is not None else mu)
    return curves


def _shift(vertices, lo: float, hi: float, by: float):
    return [(w + by if lo <= w <= hi else w, a) for w, a in vertices]


BREAKS = {
    "linear_resonances": lambda: answers(resonances=(0.40, 1.287, 2.0758)),
    "dominant_meshes": lambda: answers(
        linear={0.389: {**LINEAR[0.389], "s2b[1]": 0.5}, 1.287: LINEAR[1.287]}
    ),
    # the first peak at 0.35, below the linear resonance
    "nonlinear_resonances": lambda: answers(
        _with(("b", 2.0), [(0.05, 0.3), (0.35, 5.0), (0.52, 0.3)] + world()[("b", 2.0)][0][2:])
    ),
    # the base curve never reaches the back flank
    "regimes_coexist": lambda: answers(
        _with(("b", 2.0), [(w, min(a, 2.3)) for w, a in world()[("b", 2.0)][0]])
    ),
    # b = 4 off resonance 40 % above the others
    "overlap_off_resonance": lambda: answers(
        _with(("b", 4.0), [(w, a * 1.4 if w < 0.52 or w >= 1.1 else a) for w, a in world()[("b", 4.0)][0]])
    ),
    # b = 1 separates at low Omega
    "no_contact_loss_off_resonance": lambda: answers(
        _with(("b", 1.0), [(0.05, 0.3), (0.3, 1.2), (0.52, 0.3)] + world()[("b", 1.0)][0][2:])
    ),
    # b = 1's range 0.02 to the right
    "double_valued_b": lambda: answers(_with(("b", 1.0), _shift(world()[("b", 1.0)][0], 0.55, 0.7, 0.02))),
    # b = 4 bent to the right
    "effects_b": lambda: answers(
        _with(("b", 4.0), OFF + [(0.55, 0.5), (0.7, 0.5), (0.8, 0.6), (0.95, 2.0), (0.88, 0.7)] + TAIL)
    ),
    # b = 4 hits the back flank
    "regimes_with_b": lambda: answers(_with(("b", 4.0), mean=0.0)),
    "double_valued_ck": lambda: answers(_with(("ck", 0.5), _shift(world()[("ck", 0.5)][0], 0.8, 0.92, 0.02))),
    "jumps_every_ck": lambda: answers(_with(("ck", 0.5), CK_OFF + [(0.50, 6.0), (0.7, 0.3)] + TAIL)),
    # C_k = 0.5's jump above C_k = 0.25's
    "jump_frequencies_fall": lambda: answers(
        _with(("ck", 0.5), CK_OFF + [(0.50, 6.0), (0.7, 0.3)] + softening(0.99, 1.0, 1.5) + TAIL)
    ),
    # C_k = 0.5's second peak right of the others
    "peaks_shift_left": lambda: answers(
        _with(("ck", 0.5), CK_OFF + [(0.50, 6.0), (0.7, 0.3), (1.05, 2.5)] + TAIL)
    ),
    # the three maxima on a line: 3.5, 4, 4.5
    "amplitude_grows_with_ck": lambda: answers(
        _with(("ck", 0.5), CK_OFF + [(0.50, 4.5), (0.7, 0.3)] + softening(0.86, 0.90, 1.5) + TAIL)
    ),
    "s2b1_not_excited_ea02": lambda: answers(_with(("ea", 0.2), [(0.05, 0.05), (0.5, 0.3), (2.0, 0.05)])),
    # e_a = 1's jump reaches the back flank
    "single_sided_jumps_ea1": lambda: answers(_with(("ea", 1.0), mean=0.4)),
    # e_a = 1's range narrower than the base's 0.075
    "nonlinearity_rises_then_falls": lambda: answers(
        _with(("ea", 1.0), [(0.05, 0.3), (0.55, 0.5), (0.7, 1.5), (0.66, 1.55), (0.9, 0.3), (2.0, 0.3)])
    ),
    "amplitude_grows_with_ea": lambda: answers(
        _with(("ea", 1.0), [(0.05, 0.3), (0.55, 0.5), (0.7, 5.0), (0.6, 1.55), (0.9, 0.3), (2.0, 0.3)])
    ),
    # C_k = 0 more nonlinear than the base
    "tvms_and_te_enhance": lambda: answers(
        _with(("ck", 0.0), OFF + hardening(0.50, 0.60, 3.0, 2.0) + softening(0.96, 0.99, 1.6) + TAIL)
    ),
    # b = 1 at Omega = 0.65 stays on the drive flank
    "fig8_regimes": lambda: answers(_with(("b", 1.0), mean=5.0)),
    # delta_min -1.5 instead of -2.5 at b = 1, Omega = 0.65
    "fig8_delta_min": lambda: answers(_with(("b", 1.0), mean=2.5)),
    # the second peak at 1.43: the two resonances as far apart as the linear ones
    "resonances_close": lambda: answers(
        _with(("b", 2.0), OFF + B2_JUMP + [(1.0, 0.3)] + softening(1.43, 1.45, 2.0) + [(2.0, 0.3)])
    ),
    # b = 4's range without contact loss: its upper branch stays on the drive flank
    "contact_loss_in_ranges": lambda: answers(_with(("b", 4.0), mean=5.0)),
    # b = 1's hardening without a back-flank impact
    "effects_match_impacts": lambda: answers(_with(("b", 1.0), mean=5.0)),
    # b = 2 without the softening S inside 0.52-0.535
    "both_effects_b2": lambda: answers(
        _with(
            ("b", 2.0), OFF + hardening(0.525, 0.535, 4.0, 3.5, at=0.52) + softening(0.92, 0.985, 2.0) + TAIL
        )
    ),
    # the time integration's b curves 40 % above the method's
    "matches_time_integration": lambda: dataclasses.replace(
        answers(),
        reference=answers(
            {
                k: ([(w, 1.4 * a) for w, a in v], mu) if k[0] == "b" else (v, mu)
                for k, (v, mu) in world().items()
            }
        ),
    ),
    # (a pair with nonlinearity_rises_then_falls: the world keeps that one, so this change, e_a =
    # 1's range narrower than the base's 0.075, must make this one hold)
    "ea2_strengthens_nonlinearity": lambda: answers(
        _with(("ea", 1.0), [(0.05, 0.3), (0.55, 0.5), (0.7, 1.5), (0.66, 1.55), (0.9, 0.3), (2.0, 0.3)])
    ),
    # C_k = 0.5 without the back-flank impacts the other curves have near resonance
    "tvms_no_impression": lambda: answers(_with(("ck", 0.5), mean=8.0)),
    # b = 2 lifted: delta_min above -b at 0.52 and above 0 at 0.95
    "fig8_delta_min_bounds": lambda: answers(_with(("b", 2.0), mean=2.5)),
}


def test_every_claim_has_a_case_that_makes_it_say_no():
    assert set(BREAKS) == {c.key for c in CLAIMS}


@pytest.mark.parametrize("key", sorted(BREAKS))
def test_each_claim_says_no_when_the_world_contradicts_it(key):
    if key in CONTRADICTING and not holds(key, answers()):
        # the world keeps the other of the pair: the change makes this one hold instead
        assert holds(key, BREAKS[key]())
        return
    assert holds(key, answers())
    assert not holds(key, BREAKS[key]())


def test_fold_pairs_give_the_middle_of_each_s_and_its_lean():
    hard = path([(0.4, 0.3), (0.6, 3.0), (0.5, 0.8), (0.8, 0.3)], 2.0, 1.0)
    soft = path([(0.4, 0.3), (0.6, 1.0), (0.5, 3.0), (0.8, 0.3)], 2.0, 1.0)
    assert [[round(x, 6) for x in r] for r in hard.double_valued_ranges()] == [[0.5, 0.6]]
    assert hard.effects() == ["hardening"] and soft.effects() == ["softening"]
    # two S-curves on one branch: the forward stretch between them is single-valued
    two = path([(0.4, 0.3), (0.6, 3.0), (0.5, 0.8), (0.9, 1.0), (0.8, 2.0), (1.2, 0.3)], 2.0, 1.0)
    assert [[round(x, 6) for x in r] for r in two.double_valued_ranges()] == [[0.5, 0.6], [0.8, 0.9]]
    assert path([(0.4, 0.3), (1.2, 2.0)], 2.0, 1.0).double_valued_ranges() == []


def test_unstable_hbm_solutions_do_not_count_for_amplitudes():
    b = path([(0.4, 0.3), (0.6, 3.0), (0.5, 0.8), (0.8, 0.3)], 2.0, 1.0).branches[0]
    stable = np.where(b.amplitude > 2.0, 0.0, 1.0)
    a = BranchAnswer("hbm", (dataclasses.replace(b, stable=stable),), 1.0)
    assert a.max_amplitude() <= 2.0 + 1e-12


def _with_stability(answer: BranchAnswer, middle_stable: bool) -> BranchAnswer:
    """The branch with known stability: stable outside its folds' middle stretch, the middle
    stable or not."""
    b = answer.branches[0]
    f = b.folds
    stable = np.ones(b.omega.size)
    if not middle_stable:
        stable[f[0] + 1 : f[1]] = 0.0
    return BranchAnswer("hbm", (dataclasses.replace(b, stable=stable),), answer.half_gap)


def test_a_range_needs_a_stable_unstable_fold_pair_wider_than_the_sweep_step():
    s_curve = path([(0.4, 0.3), (0.6, 3.0), (0.5, 0.8), (0.8, 0.3)], 2.0, 1.0)
    assert len(_with_stability(s_curve, middle_stable=False).double_valued_ranges()) == 1
    assert _with_stability(s_curve, middle_stable=True).double_valued_ranges() == []
    micro = path([(0.4, 0.3), (0.6, 3.0), (0.598, 2.9), (0.8, 0.3)], 2.0, 1.0)  # a 0.002 fold pair
    assert micro.double_valued_ranges() == [] and micro.effects() == []


def rows(direction: str, amplitudes: list[float], steady: list[bool] | None = None) -> tuple:
    grid = [round(0.40 + 0.01 * i, 6) for i in range(len(amplitudes))]
    steady = steady or [True] * len(amplitudes)
    pts = [SweepPointRow(w, s, 1, a, 2.0 - a, 2.0 + a) for w, a, s in zip(grid, amplitudes, steady)]
    return tuple(pts if direction == "up" else pts[::-1])


LOW = [0.10, 0.11, 0.12, 0.13, 0.14, 0.15, 0.16, 0.90, 0.80, 0.70, 0.60]
HIGH = [0.10, 0.11, 0.12, 1.30, 1.20, 1.10, 1.00, 0.90, 0.80, 0.70, 0.60]


def test_sweep_hysteresis_and_jump_direction():
    soft = SweepAnswer(rows("up", LOW), rows("down", HIGH), 1.0)
    assert soft.double_valued_ranges() == [[0.43, 0.46]] and soft.effects() == ["softening"]
    up = [0.50, 0.55, 0.60, 0.66, 0.72, 0.80, 0.90, 0.20, 0.18, 0.16, 0.15]
    down = [0.50, 0.55, 0.60, 0.66, 0.12, 0.13, 0.14, 0.20, 0.18, 0.16, 0.15]
    hard = SweepAnswer(rows("up", up), rows("down", down), 1.0)
    assert hard.effects() == ["hardening"] and hard.double_valued_ranges() == [[0.44, 0.46]]
    assert SweepAnswer(rows("up", LOW), rows("down", LOW), 1.0).double_valued_ranges() == []


def test_aperiodic_sweep_points_count_for_no_range_and_no_amplitude():
    flags = [True] * 3 + [False] * 4 + [True] * 4
    soft = SweepAnswer(rows("up", LOW, flags), rows("down", HIGH, flags), 1.0)
    assert soft.double_valued_ranges() == [] and soft.max_amplitude() == pytest.approx(0.90)


def test_range_matching_both_ways_and_residuals():
    paper = [[0.52, 0.535], [0.92, 0.985]]
    assert ranges_agree(paper, [[0.525, 0.53], [0.925, 0.98]])
    assert not ranges_agree(paper, [[0.525, 0.53]])  # one missing
    assert not ranges_agree(paper, [[0.525, 0.53], [0.925, 0.98], [1.2, 1.3]])  # one extra
    assert not ranges_agree(paper, [[0.535, 0.55], [0.92, 0.985]])  # 0.015 off
    assert range_residuals(paper, [[0.525, 0.53]]) == pytest.approx([0.005, 0.005, 0.25, 0.25])


def _kind(c, df, hbm, fmu, holds_at=()):
    verdicts = {"describing_function": df, "hbm": hbm, "fmu": fmu}
    got = claims_table.cause(c, verdicts, list(holds_at), 3)
    return None if got is None else got["kind"]


Y, N, E = Verdict(["x"], True), Verdict(["y"], False), Verdict([], None, "nothing")


def test_a_single_harmonic_artefact_is_the_df_saying_no_where_the_converged_hbm_holds():
    c = claim("effects_b")
    assert _kind(c, N, Y, N) == "single-harmonic artefact"
    assert _kind(c, N, Y, E) == "single-harmonic artefact"
    # the HBM without evidence and only the FMU saying no: no measurement of an artefact
    assert _kind(c, Y, E, N) == "not explained"
    assert _kind(c, Y, N, N) == "not explained"


def test_a_reconstruction_is_a_reading_at_which_the_df_holds():
    c = claim("effects_b")
    assert _kind(c, N, N, N, ["a reading"]) == "reconstruction"
    assert _kind(c, N, N, N) == "not explained"
    assert _kind(c, Y, Y, Y) is None and _kind(c, Y, E, E) is None
    assert _kind(claim("linear_resonances"), Y, Y, Y) == "calibrated"


def test_the_paper_is_inconsistent_only_where_its_conflict_is_larger_than_the_miss():
    c = claim("double_valued_b")
    paper = {"1": [[0.56, 0.68]], "2": [[0.52, 0.535], [0.92, 0.985]], "4": [[0.88, 0.95]]}
    near = Verdict(paper | {"2": [[0.528, 0.535], [0.92, 0.985]]}, False)  # 0.008 off: within 0.01
    far = Verdict(paper | {"2": [[0.6, 0.7], [0.92, 0.985]]}, False)
    assert c.miss(near) == pytest.approx(0.008)
    assert _kind(c, near, N, N) == "the paper is inconsistent"
    assert _kind(c, far, N, N) == "not explained"
    # words that conflict, but no two numbers: never "inconsistent"
    assert _kind(claim("fig8_regimes"), N, N, N) == "not explained"
    assert _kind(claim("fig8_delta_min"), Verdict([-2.2], False), N, N) == "the paper is inconsistent"
    assert _kind(claim("fig8_delta_min"), Verdict([0.14], False), N, N) == "not explained"


def test_a_verdict_without_evidence_says_what_was_missing():
    with pytest.raises(ValueError, match="missing"):
        Verdict({}, None)
    assert [v.word for v in (Y, N, E)] == ["holds", "says no", "no evidence"]


def test_an_answer_without_steady_points_cannot_judge_an_amplitude_claim():
    aperiodic = SweepAnswer(rows("up", LOW, [False] * 11), rows("down", HIGH, [False] * 11), 1.0)
    per_design = {family_point("ea", v): aperiodic for v in (0.2, 1.0, 2.0)}
    m = method_answers("fmu", per_design, {}, {}, RESONANCES, (0.05, 2.0))
    for key in ("amplitude_grows_with_ea", "s2b1_not_excited_ea02"):
        assert claim(key).measure(m).holds is None, key
    rows_ = claims_table.evaluate({"fmu": m})
    c = claims_table.counts(rows_)["fmu"]
    assert c["no_evidence"] >= 2 and c["holds"] + c["says_no"] + c["no_evidence"] == sum(
        "fmu" in k.methods and not k.calibrated for k in CLAIMS
    )
    row = next(r for r in rows_ if r["key"] == "amplitude_grows_with_ea")
    assert row["cause"] is None  # nothing said no
    assert row["fmu"]["verdict"] == "no evidence" and row["fmu"]["missing"]


def test_a_branch_method_that_never_reached_the_resonances_cannot_judge_its_ranges():
    short = _with(("ea", 1.0), [(0.05, 0.3), (0.4, 0.5)])  # the budget ended at Omega 0.4
    m = answers(short)
    assert not m.curve("ea", 1.0).covers(0.52, 1.1) and m.curve("ea", 2.0).covers(0.52, 1.1)
    for key in ("nonlinearity_rises_then_falls", "single_sided_jumps_ea1"):
        assert claim(key).measure(m).holds is None, key
    gap = _with(("ck", 0.5), CK_OFF + [(0.50, 6.0), (0.6, 0.3)])  # C_k = 0.5 stops at 0.6
    assert claim("jump_frequencies_fall").measure(answers(gap)).holds is None


# --- each defect's test: yes, no and no evidence --------------------------------------------------
def test_a_resonance_peak_is_a_local_maximum_not_a_windows_edge():
    window = Window(0.7, 1.6)
    peaked = path([(0.7, 0.3), (1.2, 2.0), (1.6, 0.3), (2.0, 0.3)], 2.0, 1.0)
    got = peaked.resonance_peak(1.287, window)
    assert got.status == PEAK and got.solution.omega == pytest.approx(1.2)
    rising = path([(0.7, 0.3), (2.0, 3.0)], 2.0, 1.0)  # towards the next mode: no maximum here
    assert rising.resonance_peak(1.287, window).status == EDGE
    # the maximum lies on unstable solutions only: not resolved
    b = peaked.branches[0]
    hbm = BranchAnswer("hbm", (dataclasses.replace(b, stable=np.where(b.amplitude > 1.5, 0.0, 1.0)),), 1.0)
    assert hbm.resonance_peak(1.287, window).status == GAP


def _second_mode_rising(vertices):
    """The curve without its second resonance: above 0.75 it only rises, to the next mode above
    1.634."""
    return [(w, a) for w, a in vertices if w < 0.7] + [(0.75, 0.3), (2.0, 4.0)]


def test_nonlinear_resonances_says_no_where_the_curve_only_rises_to_the_next_mode():
    assert holds("nonlinear_resonances", answers())
    rising = answers(_with(("b", 2.0), _second_mode_rising(world()[("b", 2.0)][0])))
    v = claim("nonlinear_resonances").measure(rising)
    assert v.holds is False and v.value["second_peak"] == "no maximum"
    # the base curve without solutions in the second window: no evidence
    short = answers(_with(("b", 2.0), [(w, a) for w, a in world()[("b", 2.0)][0] if w < 0.7]))
    assert claim("nonlinear_resonances").measure(short).holds is None


def test_amplitude_grows_with_ck_reads_the_named_resonances_not_a_third_modes_peak():
    third = {("ck", v): (world()[("ck", v)][0][:-1] + [(1.9, 12.0), (2.0, 11.0)], 2.0) for v in (0.0, 0.5)}
    curves = world() | third
    curves[("b", 2.0)] = (world()[("b", 2.0)][0][:-1] + [(1.9, 12.0), (2.0, 11.0)], 2.0)
    m = answers(curves)
    assert m.curve("ck", 0.0).max_amplitude() == pytest.approx(12.0)  # the global maximum
    assert holds("amplitude_grows_with_ck", m)
    aperiodic = _with(("ck", 0.0), [(0.05, 0.3), (0.3, 0.3)])  # never reached a resonance
    assert claim("amplitude_grows_with_ck").measure(answers(aperiodic)).holds is None


def test_jump_frequencies_must_fall_by_more_than_the_stated_tolerance():
    drift = _with(("ck", 0.5), CK_OFF + [(0.50, 6.0), (0.7, 0.3)] + softening(0.915, 0.982, 1.5) + TAIL)
    v = claim("jump_frequencies_fall").measure(answers(drift))  # 0.99 -> 0.985 -> 0.982
    assert v.holds is False and v.value["fall"] == pytest.approx(0.008)
    assert holds("jump_frequencies_fall", answers())


def test_effects_are_read_at_the_resonances():
    # a softening S far below the resonances at b = 1 does not count against its hardening
    low = softening(0.2, 0.25, 2.0)
    b1 = world()[("b", 1.0)][0]
    curves = _with(("b", 1.0), [(0.05, 0.3)] + low + [(0.3, 0.3)] + b1[1:])
    m = answers(curves)
    assert "softening" in m.curve("b", 1.0).effects() and holds("effects_b", m)


def _fig8_answers(half_gap_b1: float, minimum: float):
    sols = {(b, w): () for b, w in FIG8_CASES}
    sols[(1.0, 0.65)] = (Solution(0.65, 1.0, minimum, minimum + 2.0),)
    return MethodAnswers("hbm", {}, sols, {}, RESONANCES, (0.05, 2.0), {1.0: half_gap_b1})


def test_fig8_regimes_reads_the_gap_edge_of_the_reading_and_says_no_evidence_for_missing_cases():
    # delta_min -0.8 at b = 1: double-sided behind a +-b/2 gap, single-sided behind +-b
    half, full = _fig8_answers(0.5, -0.8), _fig8_answers(1.0, -0.8)
    assert claim("fig8_regimes").measure(half).value["b = 1, Omega = 0.65"] == ["double_sided_impact"]
    assert claim("fig8_regimes").measure(full).value["b = 1, Omega = 0.65"] == ["single_sided_impact"]
    assert claim("fig8_regimes").measure(half).holds is None  # 8 of 9 cases without a solution
    assert claim("fig8_regimes").measure(full).holds is False  # the one case says no
    assert holds("fig8_regimes", answers())


def _sweep_family(up_amps, down_amps, steady):
    up, down = rows("up", up_amps, steady), rows("down", down_amps, steady)
    return SweepAnswer(up, down, 1.0)


def test_a_sweep_without_steady_motion_across_the_papers_ranges_has_no_evidence():
    flags = [True] * 3 + [False] * 4 + [True] * 4
    aperiodic = _sweep_family(LOW, HIGH, flags)
    steady_same = _sweep_family(LOW, LOW, None)
    hysteresis = _sweep_family(LOW, HIGH, None)  # 0.43-0.46
    assert not aperiodic.covers(0.42, 0.47) and steady_same.covers(0.42, 0.47)
    paper = [[0.43, 0.46]]
    assert curve_ranges_agree(aperiodic, paper) is None
    assert curve_ranges_agree(steady_same, paper) is False
    assert curve_ranges_agree(hysteresis, paper) is True
    # an extra range the answer does show is a no whatever else it missed
    assert curve_ranges_agree(hysteresis, [[0.48, 0.49]]) is False
    per = {family_point("b", v): aperiodic for v in (1.0, 2.0, 4.0)}
    m = method_answers("fmu", per, {}, {}, RESONANCES, (0.05, 2.0))
    for key in ("double_valued_b", "effects_b"):
        v = claim(key).measure(m)
        assert v.holds is None and v.missing, key


def test_a_resonance_peak_is_the_largest_maximum_over_every_pass_through_the_resonance():
    # the point nearest 0.389 in Omega sits on a small fold of the lower branch; the branch's
    # first pass through 0.389 climbs to the resonance's peak at 0.45
    curve = path([(0.2, 0.3), (0.45, 5.0), (0.35, 1.0), (0.389, 1.3), (0.38, 1.2), (0.6, 0.3)], 2.0, 1.0)
    got = curve.resonance_peak(0.389, Window(0.05, 0.7))
    assert got.status == PEAK and got.solution.omega == pytest.approx(0.45)
    assert got.solution.amplitude == pytest.approx(5.0)


def test_the_new_rows_have_no_evidence_where_nothing_was_resolved():
    # no curve of the b family reaches the resonances: no range to look into, no peak
    short = world()
    for v in (1.0, 2.0, 4.0):
        short[("b", v)] = ([(0.05, 0.3), (0.3, 0.3)], 2.0)
    m = answers(short)
    for key in ("contact_loss_in_ranges", "effects_match_impacts", "both_effects_b2", "resonances_close"):
        v = claim(key).measure(m)
        assert v.holds is None and v.missing, key
    # Fig. 8 bounds: one case with a solution that holds, the rest missing
    sols = {(b, w): () for b, w in FIG8_CASES}
    sols[(1.0, 0.65)] = (Solution(0.65, 2.0, -2.5, 1.5),)
    few = MethodAnswers("hbm", {}, sols, {}, RESONANCES, (0.05, 2.0), {1.0: 0.5})
    v = claim("fig8_delta_min_bounds").measure(few)
    assert v.holds is None and "b = 4, Omega = 1.5" in v.missing
    sols[(1.0, 0.65)] = (Solution(0.65, 2.0, -0.5, 1.5),)  # above -b: the paper's bound fails
    assert claim("fig8_delta_min_bounds").measure(dataclasses.replace(few, fig8=sols)).holds is False


def test_a_curve_without_ranges_has_nothing_to_check_for_what_the_ranges_mean():
    flat = answers(_with(("b", 1.0), OFF + [(0.7, 0.3)] + TAIL))
    for key in ("contact_loss_in_ranges", "effects_match_impacts"):
        assert holds(key, flat), key


def test_a_method_compared_with_time_integration_where_it_has_solutions_only():
    m = answers()
    assert claim("matches_time_integration").measure(dataclasses.replace(m, reference=None)).holds is None
    # the method reached only Omega < 0.3 on every curve: most reference points uncompared
    short = {k: ([(0.05, 0.3), (0.3, 0.3)], mu) for k, (_, mu) in world().items()}
    v = claim("matches_time_integration").measure(dataclasses.replace(answers(short), reference=m))
    assert v.holds is None and "steady time-integration points" in v.missing
    rows_ = claims_table.evaluate({"describing_function": m, "fmu": m})
    row = next(r for r in rows_ if r["key"] == "matches_time_integration")
    assert row["fmu"] is None and row["describing_function"]["holds"] is True


def test_the_te_and_stiffness_rows_have_no_evidence_off_the_resonances():
    short = world()
    for key in (("ck", 0.0), ("ck", 0.5), ("ea", 1.0), ("b", 2.0)):
        short[key] = ([(0.05, 0.3), (0.4, 0.3)], 2.0)  # the base (C_k 0.25, e_a 2) is b = 2's curve
    m = answers(short)
    for key in ("tvms_no_impression", "ea2_strengthens_nonlinearity"):
        v = claim(key).measure(m)
        assert v.holds is None and v.missing, key
