"""claims.json and claims.md: every claim judged by the three methods, and the cause of each
"no", named from the numbers.

Causes:
- "calibrated": the reconstruction was fitted to the claim, so its row tests nothing;
- "single-harmonic artefact": the paper's method holds on our set, the converged truth does not;
- "reconstruction": the paper's method does not hold on the base reconstruction; either some
  reading of what the paper leaves open makes it hold (the claim turns on the missing data), or
  none does (then the claim is not reproducible from the paper's text with its own method);
- "the paper is inconsistent": none holds and the paper contradicts itself on the claim (quoted).
"""

from __future__ import annotations

from typing import Any

from harness.paper.claims import CLAIMS, METHODS, Claim, MethodAnswers, Verdict

CALIBRATED = "calibrated"
ARTEFACT = "single-harmonic artefact"
RECONSTRUCTION = "reconstruction"
INCONSISTENT = "the paper is inconsistent"
TRUTH_SPLIT = "the converged HBM and the FMU disagree"


def jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {f"{k:g}" if isinstance(k, float) else str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    return value


def cause(
    claim: Claim, verdicts: dict[str, Verdict], holds_at: list[str], readings: int
) -> dict[str, Any] | None:
    """The cause of the row's "no"s (None when every answer holds and nothing was fitted)."""

    def said(m: str) -> str:
        v = verdicts.get(m)
        if v is None:
            return "not run"
        word = {True: "yes", False: "no", None: "cannot judge"}[v.holds]
        return f"{word} ({_short(v.value)})"

    if claim.calibrated:
        return {
            "kind": CALIBRATED,
            "detail": "the inertias of s1 and the carrier are fitted to these resonances: the row "
            "cannot fail",
        }
    if not any(v.holds is False for v in verdicts.values()):
        return None
    df = verdicts.get("describing_function")
    truth = [v.holds for m, v in verdicts.items() if m != "describing_function" and v.holds is not None]
    answers = (
        f"describing function {said('describing_function')}; converged HBM {said('hbm')}; FMU {said('fmu')}"
    )
    if df is not None and df.holds:
        kind = ARTEFACT if truth and not any(truth) else TRUTH_SPLIT
        return {"kind": kind, "detail": answers}
    if holds_at:
        return {
            "kind": RECONSTRUCTION,
            "detail": f"the describing function holds at {len(holds_at)} of {readings} readings of the "
            f"open parameters, e.g. {holds_at[0]}, not at the base reconstruction "
            f"({said('describing_function')})",
            "holds_at": holds_at,
        }
    base = f"no reading of the open parameters makes the describing function hold ({readings} tried)"
    if truth and all(truth):  # the set shows it; the paper's method on the set does not
        return {"kind": RECONSTRUCTION, "detail": f"{base}, though the converged truth holds; {answers}"}
    if claim.inconsistency:
        return {"kind": INCONSISTENT, "detail": f"{claim.inconsistency}; {base}"}
    return {"kind": RECONSTRUCTION, "detail": f"{base}; base reconstruction {said('describing_function')}"}


def evaluate(
    answers: dict[str, MethodAnswers], readings: dict[str, MethodAnswers] | None = None
) -> list[dict[str, Any]]:
    """One row per claim: the paper's value, each method's {value, holds}, the readings of the
    open parameters at which the describing function holds, and the cause."""
    readings = readings or {}
    rows = []
    for c in CLAIMS:
        verdicts = {m: c.measure(answers[m]) for m in METHODS if m in answers}
        holds_at = [label for label, ans in readings.items() if c.measure(ans).holds]
        row: dict[str, Any] = {"claim": c.text, "key": c.key, "figure": c.figure, "paper": jsonable(c.paper)}
        for m in METHODS:
            v = verdicts.get(m)
            row[m] = None if v is None else {"value": jsonable(v.value), "holds": v.holds}
        row["describing_function_readings"] = {"tried": len(readings), "holds_at": holds_at}
        row["calibrated"] = c.calibrated
        row["cause"] = cause(c, verdicts, holds_at, len(readings))
        rows.append(row)
    return rows


def counts(rows: list[dict[str, Any]]) -> dict[str, dict[str, int]]:
    """Per method, over the rows that are not calibrated: claims that hold, that were judged
    (yes or no), and that the answer cannot judge."""
    out = {}
    for m in METHODS:
        rs = [r for r in rows if r.get(m) is not None and not r["calibrated"]]
        judged = [r for r in rs if r[m]["holds"] is not None]
        out[m] = {
            "holds": sum(bool(r[m]["holds"]) for r in judged),
            "judged": len(judged),
            "cannot_judge": len(rs) - len(judged),
        }
    return out


def markdown(rows: list[dict[str, Any]]) -> str:
    """The table the README embeds."""
    head = (
        "| figure | the paper says | its value | describing function | converged HBM | FMU | cause of a no |"
    )
    lines = [head, "|" + "---|" * 7]
    for r in rows:
        cells = [r["figure"], r["claim"], _clip(_short(r["paper"]))]
        for m in METHODS:
            v = r[m]
            word = "not run" if v is None else {True: "yes", False: "no", None: "n/a"}[v["holds"]]
            cells.append(word if v is None else f"**{word}**: {_clip(_short(v['value']))}")
        c = r["cause"]
        cells.append("" if c is None else f"{c['kind']}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _clip(text: str, width: int = 90) -> str:
    """A table cell of at most ``width`` characters (claims.json holds the whole value)."""
    return text if len(text) <= width else text[: width - 3].rstrip() + "..."


def _short(value: Any) -> str:
    if isinstance(value, dict):
        return "; ".join(f"{k}: {_short(v)}" for k, v in value.items())
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_short(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


__all__ = [
    "ARTEFACT",
    "CALIBRATED",
    "INCONSISTENT",
    "RECONSTRUCTION",
    "cause",
    "counts",
    "evaluate",
    "figures_report",
    "markdown",
]


def figures_report(result: dict) -> str:
    """What ``figures`` prints: a line per claim with each method's verdict, the counts, the
    fit and where the files went."""
    lines = ["claim | describing function | converged HBM | FMU | cause of a no"]
    for row in result["claims"]:
        verdicts = " | ".join(
            "-" if row[m] is None else {True: "yes", False: "no", None: "n/a"}[row[m]["holds"]]
            for m in ("describing_function", "hbm", "fmu")
        )
        cause = row["cause"]["kind"] if row["cause"] else ""
        lines.append(f"{row['key']} | {verdicts} | {cause}")
    counts = result["counts"]
    lines.append(
        "holds: "
        + ", ".join(f"{m} {c['holds']} of {c['judged']} ({c['cannot_judge']} n/a)" for m, c in counts.items())
    )
    if result["fit"] is not None:
        fit = result["fit"]
        lines.append(
            f"fit: {fit['best_label']}: rms {fit['rms']:.3g}, largest range-end distance "
            f"{fit['largest_end_distance']:.3g} (within {fit['tolerance']:g}: "
            f"{'yes' if fit['within_tolerance'] else 'no'})"
        )
    lines.append(
        f"wrote {result['out']}/ (claims.json, claims.md, fit.json, fig4-8 and open_parameters PNG with "
        f"their CSV, figures.json); total wall time {result['elapsed_s']:.1f} s"
    )
    return "\n".join(lines)
