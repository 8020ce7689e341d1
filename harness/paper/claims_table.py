"""claims.json and claims.md: every claim judged by the three methods, and the cause of each
"no", named from the numbers.

Verdicts: "holds", "says no", or "no evidence" (the answer has no solution of the kind the claim
needs where it is judged; the row says what was missing). They are counted apart.

Causes of a row's "no"s, each a measurement:
- "calibrated": the reconstruction was fitted to the claim, so its row tests nothing;
- "single-harmonic artefact": the describing function says no and the converged HBM says yes at
  the same reading (the base reconstruction);
- "reconstruction": the describing function holds at some reading of the reconstructed set's
  free parameters (the readings of what the paper leaves open, the fitted one included);
- "the paper is inconsistent": two of the paper's own numbers on the claim conflict by more
  than the miss they would explain (``Claim.conflict`` against ``Claim.miss``);
- otherwise "not explained", with the answers' numbers.
"""

from __future__ import annotations

from typing import Any

from harness.paper.claims import CLAIMS, METHODS, Claim, MethodAnswers, Verdict

CALIBRATED = "calibrated"
ARTEFACT = "single-harmonic artefact"
RECONSTRUCTION = "reconstruction"
INCONSISTENT = "the paper is inconsistent"
NOT_EXPLAINED = "not explained"
WORDS = {True: "holds", False: "says no", None: "no evidence"}


def jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {f"{k:g}" if isinstance(k, float) else str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    return value


def cause(
    claim: Claim, verdicts: dict[str, Verdict], holds_at: list[str], readings: int
) -> dict[str, Any] | None:
    """The cause of the row's "no"s (None when no answer says no and nothing was fitted)."""

    def said(m: str) -> str:
        v = verdicts.get(m)
        if v is None:
            return "not run"
        return f"{WORDS[v.holds]} ({_short(v.value)})"

    if claim.calibrated:
        return {
            "kind": CALIBRATED,
            "detail": "the inertias of s1 and the carrier are fitted to these resonances: the row "
            "cannot fail",
        }
    if not any(v.holds is False for v in verdicts.values()):
        return None
    df, hbm = verdicts.get("describing_function"), verdicts.get("hbm")
    answers = (
        f"describing function {said('describing_function')}; converged HBM {said('hbm')}; FMU {said('fmu')}"
    )
    if df is not None and df.holds is False and hbm is not None and hbm.holds is True:
        return {
            "kind": ARTEFACT,
            "detail": f"at the base reconstruction the describing function says no and the converged "
            f"HBM holds; {answers}",
        }
    if df is not None and df.holds is True:
        return {
            "kind": NOT_EXPLAINED,
            "detail": f"the describing function holds at the base reconstruction and a converged "
            f"answer says no; {answers}",
        }
    if holds_at:
        return {
            "kind": RECONSTRUCTION,
            "detail": f"the describing function holds at {len(holds_at)} of {readings} readings of the "
            f"open parameters, e.g. {holds_at[0]}; {answers}",
            "holds_at": holds_at,
        }
    none = f"no reading of the open parameters makes the describing function hold ({readings} tried)"
    if claim.conflict is not None and df is not None and claim.miss is not None:
        miss = claim.miss(df)
        conflict = claim.conflict
        if miss is not None and miss <= conflict:
            return {
                "kind": INCONSISTENT,
                "detail": f"{claim.inconsistency}: the paper's numbers differ by {conflict:g}, more than "
                f"the describing function's miss {miss:.3g}; {answers}",
                "conflict": conflict,
                "miss": miss,
            }
        why = (
            f"the paper's own conflict ({conflict:g}) is smaller than the describing function's miss "
            f"({miss:.3g}), so it does not explain it"
            if miss is not None
            else "the describing function's miss is not measured"
        )
        return {"kind": NOT_EXPLAINED, "detail": f"{none}; {why}; {answers}"}
    quote = (
        f"; the paper's words conflict ({claim.inconsistency}) but not in numbers"
        if claim.inconsistency
        else ""
    )
    return {"kind": NOT_EXPLAINED, "detail": f"{none}{quote}; {answers}"}


def evaluate(
    answers: dict[str, MethodAnswers], readings: dict[str, MethodAnswers] | None = None
) -> list[dict[str, Any]]:
    """One row per claim: the paper's value, each method's {value, holds}, the readings of the
    open parameters at which the describing function holds, and the cause."""
    readings = readings or {}
    rows = []
    for c in CLAIMS:
        verdicts = {m: c.measure(answers[m]) for m in c.methods if m in answers}
        holds_at = [label for label, ans in readings.items() if c.measure(ans).holds]
        row: dict[str, Any] = {"claim": c.text, "key": c.key, "figure": c.figure, "paper": jsonable(c.paper)}
        for m in METHODS:
            v = verdicts.get(m)
            row[m] = None if v is None else _verdict_json(v)
        row["describing_function_readings"] = {"tried": len(readings), "holds_at": holds_at}
        row["calibrated"] = c.calibrated
        row["cause"] = cause(c, verdicts, holds_at, len(readings))
        rows.append(row)
    return rows


def _verdict_json(v: Verdict) -> dict[str, Any]:
    out = {"value": jsonable(v.value), "holds": v.holds, "verdict": WORDS[v.holds]}
    if v.holds is None:
        out["missing"] = v.missing
    return out


def counts(rows: list[dict[str, Any]]) -> dict[str, dict[str, int]]:
    """Per method, over the rows that are not calibrated: claims that hold, that say no, and
    with no evidence (and judged = holds + says no)."""
    out = {}
    for m in METHODS:
        rs = [r for r in rows if r.get(m) is not None and not r["calibrated"]]
        held = sum(r[m]["holds"] is True for r in rs)
        no = sum(r[m]["holds"] is False for r in rs)
        out[m] = {"holds": held, "says_no": no, "no_evidence": len(rs) - held - no, "judged": held + no}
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
            if v is None:
                cells.append("-")
            elif v["holds"] is None:
                cells.append(f"**no evidence**: missing {_clip(v['missing'])}")
            else:
                cells.append(f"**{WORDS[v['holds']]}**: {_clip(_short(v['value']))}")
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
    "NOT_EXPLAINED",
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
            "-" if row[m] is None else WORDS[row[m]["holds"]] for m in ("describing_function", "hbm", "fmu")
        )
        cause = row["cause"]["kind"] if row["cause"] else ""
        lines.append(f"{row['key']} | {verdicts} | {cause}")
    counts = result["counts"]
    lines.append(
        "holds: "
        + ", ".join(
            f"{m} {c['holds']}, says no {c['says_no']}, no evidence {c['no_evidence']}"
            for m, c in counts.items()
        )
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
