"""What the numbers of a ``figures`` run say, as prose written from its ``claims.json`` and
``fit.json`` (so the findings page cannot drift from the run it describes).

Every number below is read from those files; the sentences only frame them. A claim the run
did not judge, or a file that is missing, leaves its sentence out rather than inventing a value.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

#: the paper's design the headline ranges are quoted for (the base study, b = 2)
BASE_BACKLASH = "2"
#: the cause names of claims_table, grouped by what they say about the paper or the methods
INCONSISTENT = "the paper is inconsistent"
NOT_EXPLAINED = "not explained"
ARTEFACT = "single-harmonic artefact"
METHOD_NAMES = {
    "describing_function": "the describing function",
    "hbm": "the converged HBM",
    "fmu": "the FMU",
}


def _ranges(ranges: list[list[float]]) -> str:
    return ", ".join(f"{lo:.3g}-{hi:.3g}" for lo, hi in ranges) or "none"


def _per_value(values: dict[str, Any]) -> str:
    """``{"0": 1.14, "0.5": None}`` as ``0: 1.14, 0.5: n/a`` (four digits: jumps move little)."""
    return ", ".join(f"{k}: {'n/a' if v is None else f'{v:.4g}'}" for k, v in values.items())


def _value(value: Any) -> str:
    if isinstance(value, dict) and all(v is None or isinstance(v, int | float) for v in value.values()):
        return _per_value(value)
    if isinstance(value, dict):
        return ", ".join(f"{k}: {v}" for k, v in value.items())
    return str(value)


def _claims_with(rows: list[dict[str, Any]], kind: str) -> list[str]:
    return [r["claim"] for r in rows if r["cause"] and r["cause"]["kind"] == kind]


def _unjudged(rows: list[dict[str, Any]], method: str) -> list[str]:
    """The claims the method has no evidence for, each with what was missing."""
    return [
        f"{r['claim']} (missing {r[method].get('missing') or 'evidence'})"
        for r in rows
        if not r["calibrated"] and r[method] is not None and r[method]["holds"] is None
    ]


def _rows(n: int) -> str:
    return f"{n} row" if n == 1 else f"{n} rows"


def _quoted(claims: list[str]) -> str:
    return "; ".join(f'"{c}"' for c in claims)


def method_findings(rows: list[dict[str, Any]]) -> list[str]:
    """Bullets on the paper's method at the base reconstruction."""
    by_key = {r["key"]: r for r in rows}
    out = []
    if "double_valued_b" in by_key:
        r = by_key["double_valued_b"]
        df = r["describing_function"]["value"] or {}
        if BASE_BACKLASH in df:
            out.append(
                f"- At b = {BASE_BACKLASH} the describing function's double-valued ranges are "
                f"{_ranges(df[BASE_BACKLASH])}, against the paper's "
                f"{_ranges(r['paper'][BASE_BACKLASH])}."
            )
    if "nonlinear_resonances" in by_key and "linear_resonances" in by_key:
        peak = (by_key["nonlinear_resonances"]["describing_function"]["value"] or {}).get("first_peak")
        linear = by_key["linear_resonances"]["paper"][0]
        if isinstance(peak, int | float):
            side = "below" if peak < linear else "above"
            out.append(
                f"- Its first peak lies {side} the linear resonance ({peak:.3g} against {linear:.3g})."
            )
    artefacts = [r for r in rows if r["cause"] and r["cause"]["kind"] == ARTEFACT]
    for r in artefacts:
        out.append(
            f'- Single-harmonic artefact, "{r["claim"]}": the describing function says no with '
            f"{_value(r['describing_function']['value'])}, the converged HBM holds with "
            f"{_value(r['hbm']['value'])}."
        )
    return out


def fit_findings(fit: dict[str, Any]) -> list[str]:
    """Bullets on the best reading of the open parameters."""
    residuals = {curve: max(ends) for curve, ends in fit["residuals_per_curve"].items() if ends}
    out = [
        f"- The best reading of the open parameters is {fit['best']['label']}. Its range ends lie "
        f"{fit['rms']:.2g} (rms) from the paper's; the largest distance is "
        f"{fit['largest_end_distance']:.2g}."
    ]
    if residuals:
        worst = max(residuals, key=residuals.get)
        best = min(residuals, key=residuals.get)
        out.append(
            f"- The farthest curve is {worst} ({residuals[worst]:.2g}), "
            f"the closest {best} ({residuals[best]:.2g})."
        )
    truth = fit.get("truth_at_fit")
    if isinstance(truth, str):
        out.append(f"- The converged truth at that reading: {truth}.")
    elif truth:
        out.append(f"- The converged truth was run at that reading for {', '.join(sorted(truth))}.")
    return out


def verdict_findings(rows: list[dict[str, Any]]) -> list[str]:
    """Bullets on the rows whose cause lies beyond the reconstruction, and on the unjudged."""
    out = []
    for kind, lead in (
        (INCONSISTENT, "The paper's own numbers conflict by more than the miss on"),
        (NOT_EXPLAINED, 'No measurement explains the "no" of'),
    ):
        claims = _claims_with(rows, kind)
        if claims:
            out.append(f"- {lead} {_rows(len(claims))}: {_quoted(claims)}.")
    for method in ("hbm", "fmu"):
        claims = _unjudged(rows, method)
        if claims:
            name = METHOD_NAMES[method]
            out.append(
                f"- {name[0].upper() + name[1:]} has no evidence on {_rows(len(claims))}: {_quoted(claims)}."
            )
    return out


def findings(claims: Path) -> str:
    """The findings block: the paper's method, the fit (if ``fit.json`` lies beside), the rest."""
    rows = json.loads(claims.read_text())
    lines = method_findings(rows)
    fit_path = claims.with_name("fit.json")
    if fit_path.exists():
        lines += fit_findings(json.loads(fit_path.read_text()))
    lines += verdict_findings(rows)
    return "\n".join(lines) + "\n"


__all__ = ["findings", "fit_findings", "method_findings", "verdict_findings"]
