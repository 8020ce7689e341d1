"""The paper's statements about its Figs. 4-8, each measured on a study and judged.

Every claim is a function of one study's figure data: the frequency-response curves of the
backlash, stiffness-ratio and TE families (FMU sweeps up and down, HBM reference) and the Fig. 8
time histories. Each returns what was measured and whether the statement holds there.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from harness.comparison.metrics import MetricOptions, sweep_jumps
from harness.comparison.types import SweepPoint

#: Ranges (Omega) where the paper reports double-valued solutions.
PAPER_DOUBLE_VALUED_B = {1.0: [[0.56, 0.68]], 2.0: [[0.52, 0.535], [0.92, 0.985]], 4.0: [[0.88, 0.95]]}
PAPER_DOUBLE_VALUED_CK = {
    0.0: [[0.55, 0.57], [0.96, 0.99]],
    0.25: [[0.53, 0.535], [0.92, 0.985]],
    0.5: [[0.86, 0.9]],
}
PAPER_EFFECTS = {1.0: ["hardening"], 2.0: ["hardening", "softening"], 4.0: ["softening"]}
#: Fig. 8: (b, Omega) -> the impact regime the paper reports ("not double-sided" for b = 4)
PAPER_FIG8 = {
    (1.0, 0.65): "double_sided_impact",
    (1.0, 0.95): "single_sided_impact",
    (1.0, 1.5): "no_impact",
    (2.0, 0.52): "double_sided_impact",
    (2.0, 0.95): "single_sided_impact",
    (2.0, 1.5): "no_impact",
    (4.0, 0.55): "not double-sided",
    (4.0, 0.88): "not double-sided",
    (4.0, 1.5): "not double-sided",
}
PAPER_RESONANCES = [0.389, 1.287]


@dataclass(frozen=True)
class FigureData:
    """One study's figure data. families: parameter name ('b', 'ck', 'ea') -> list of (value,
    sweeps) with sweeps as {'up': [...], 'down': [...]} SweepPoints. resonances: the linear
    in-phase resonances of its design. fig8: (b, Omega) -> regime label. step: sweep step."""

    families: dict[str, list[tuple[float, dict[str, list[SweepPoint]]]]]
    resonances: tuple[float, ...]
    fig8: dict[tuple[float, float], str]
    step: float


def double_valued_ranges(
    sweeps: dict[str, list[SweepPoint]], step: float, options: MetricOptions = MetricOptions()
) -> list[list[float]]:
    """Omega intervals where the up and down sweeps found different steady amplitudes (the
    hysteresis, i.e. double-valued solutions), merged when neighbouring."""
    up = {round(p.omega, 9): p for p in sweeps.get("up", []) if p.steady}
    down = {round(p.omega, 9): p for p in sweeps.get("down", []) if p.steady}
    hyst = sorted(
        w
        for w in up.keys() & down.keys()
        if abs(up[w].amplitude - down[w].amplitude)
        > options.hysteresis_relative * max(up[w].amplitude, down[w].amplitude) + options.hysteresis_absolute
    )
    out: list[list[float]] = []
    for w in hyst:
        if out and w - out[-1][1] <= step * 1.5:
            out[-1][1] = w
        else:
            out.append([w, w])
    return out


def effects(sweeps: dict[str, list[SweepPoint]], options: MetricOptions = MetricOptions()) -> list[str]:
    """Hardening (the up sweep jumps down at the right end of a hysteresis) and softening (it
    jumps up there), from the up sweep's jumps."""
    found = set()
    for a, b in sweep_jumps(sweeps.get("up", []), options, sweeps.get("down")):
        found.add("softening" if b.amplitude > a.amplitude else "hardening")
    return sorted(found)


def _ranges_agree(paper: list[list[float]], measured: list[list[float]], tol: float) -> bool:
    """Every range of one list lies within tol of a range of the other, both ways."""

    def near(r, others):
        return any(abs(r[0] - o[0]) <= tol and abs(r[1] - o[1]) <= tol for o in others)

    return all(near(r, measured) for r in paper) and all(near(r, paper) for r in measured)


def _steady_amplitude(sweeps, direction: str = "up") -> dict[float, float]:
    return {round(p.omega, 9): p.amplitude for p in sweeps.get(direction, []) if p.steady}


def claim_resonances(data: FigureData) -> dict[str, Any]:
    got = list(data.resonances)
    ok = len(got) == 2 and all(abs(g / p - 1) <= 0.01 for g, p in zip(got, PAPER_RESONANCES))
    return {"measured": [round(g, 4) for g in got], "holds": ok}


def claim_overlap(data: FigureData) -> dict[str, Any]:
    curves = [_steady_amplitude(s) for _, s in data.families["b"]]
    common = set.intersection(*(set(c) for c in curves))
    off = [w for w in common if 0 < w < 0.52 or 1.1 <= w <= 2.0]
    spread = [
        max(c[w] for c in curves) / min(c[w] for c in curves) - 1
        for w in off
        if min(c[w] for c in curves) > 0
    ]
    worst = max(spread) if spread else float("nan")
    return {
        "measured": f"largest spread of the b = 1, 2, 4 amplitudes off resonance: {100 * worst:.3g} % "
        f"over {len(spread)} frequencies where all three are steady",
        "holds": bool(spread) and worst <= 0.1,
    }


def claim_double_valued(family: str, paper: dict[float, list[list[float]]]) -> Callable[[FigureData], dict]:
    def measure(data: FigureData) -> dict[str, Any]:
        got = {v: double_valued_ranges(s, data.step) for v, s in data.families[family]}
        ok = all(_ranges_agree(paper.get(v, []), r, 2 * data.step) for v, r in got.items())
        return {"measured": {f"{v:g}": r for v, r in got.items()}, "holds": ok}

    return measure


def claim_effects(data: FigureData) -> dict[str, Any]:
    got = {v: effects(s) for v, s in data.families["b"]}
    return {
        "measured": {f"{v:g}": e for v, e in got.items()},
        "holds": all(got.get(v) == e for v, e in PAPER_EFFECTS.items()),
    }


def _peaks(sweeps, resonances) -> list[float]:
    amp = _steady_amplitude(sweeps) or {round(p.omega, 9): p.amplitude for p in sweeps.get("up", [])}
    out = []
    for r in resonances:
        near = {w: a for w, a in amp.items() if abs(w - r) <= 0.2 * r}
        out.append(max(near, key=near.get) if near else float("nan"))
    return out


def claim_left_shift(data: FigureData) -> dict[str, Any]:
    peaks = {v: _peaks(s, data.resonances) for v, s in sorted(data.families["ck"])}
    cols = np.array(list(peaks.values()))
    ok = bool(cols.size) and bool(np.all(np.diff(cols, axis=0) <= 0) and np.any(np.diff(cols, axis=0) < 0))
    return {"measured": {f"{v:g}": [round(w, 4) for w in p] for v, p in peaks.items()}, "holds": ok}


def claim_growth_with_te(data: FigureData) -> dict[str, Any]:
    peak = {v: max(p.amplitude for d in s.values() for p in d) for v, s in sorted(data.families["ea"])}
    vals = list(peak.values())
    return {
        "measured": {f"{v:g}": round(a, 4) for v, a in peak.items()},
        "holds": all(b > a for a, b in zip(vals, vals[1:])),
    }


def claim_fig8(data: FigureData) -> dict[str, Any]:
    ok = True
    for key, want in PAPER_FIG8.items():
        got = data.fig8.get(key)
        ok &= got is not None and (
            got != "double_sided_impact" if want == "not double-sided" else got == want
        )
    return {"measured": {f"b = {b:g}, Omega = {w:g}": r for (b, w), r in data.fig8.items()}, "holds": ok}


CLAIMS: list[tuple[str, Any, Callable[[FigureData], dict]]] = [
    ("linear resonances in 0 <= Omega <= 2", PAPER_RESONANCES, claim_resonances),
    (
        "the b = 1, 2, 4 curves overlap for 0 < Omega < 0.52 and 1.1 <= Omega <= 2 (no contact loss)",
        "overlap",
        claim_overlap,
    ),
    (
        "double-valued ranges per backlash b",
        PAPER_DOUBLE_VALUED_B,
        claim_double_valued("b", PAPER_DOUBLE_VALUED_B),
    ),
    (
        "double-valued ranges per stiffness ratio C_k",
        PAPER_DOUBLE_VALUED_CK,
        claim_double_valued("ck", PAPER_DOUBLE_VALUED_CK),
    ),
    (
        "hardening at b = 1, hardening and softening at b = 2, softening at b = 4",
        PAPER_EFFECTS,
        claim_effects,
    ),
    ("the resonance peaks shift left as C_k grows (0, 0.25, 0.5)", "left shift", claim_left_shift),
    ("the response amplitude grows with the TE amplitude e_a", "grows", claim_growth_with_te),
    (
        "Fig. 8: impact regimes at the nine (b, Omega) cases",
        {f"b = {b:g}, Omega = {w:g}": r for (b, w), r in PAPER_FIG8.items()},
        claim_fig8,
    ),
]


def evaluate(studies: dict[str, FigureData]) -> list[dict[str, Any]]:
    """One row per claim: the paper's value, what each study measured, and whether it holds."""
    rows = []
    for text, paper, measure in CLAIMS:
        row = {"claim": text, "paper_says": _jsonable(paper)}
        for name, data in studies.items():
            row[name] = measure(data)
        rows.append(row)
    return rows


def _jsonable(value):
    if isinstance(value, dict):
        return {f"{k:g}" if isinstance(k, float) else str(k): v for k, v in value.items()}
    return value


def markdown(rows: list[dict[str, Any]], studies: list[str]) -> str:
    """The claims as a Markdown table (what the README shows)."""
    head = (
        "| the paper says | its value | " + " | ".join(f"{s} study: measured | holds" for s in studies) + " |"
    )
    sep = "|" + "---|" * (2 + 2 * len(studies))
    lines = [head, sep]
    for r in rows:
        cells = [r["claim"], _short(r["paper_says"])]
        for s in studies:
            cells += [_short(r[s]["measured"]), "yes" if r[s]["holds"] else "no"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _short(value) -> str:
    if isinstance(value, dict):
        return "; ".join(f"{k}: {_short(v)}" for k, v in value.items())
    if isinstance(value, list):
        return "[" + ", ".join(_short(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)
