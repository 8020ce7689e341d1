"""The findings prose is written from a figures run's files: a changed number in claims.json or
fit.json shows up in the page, a finding the run did not make is left out, and importing a run
without its claims.json is refused."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from gearset.errors import ParameterError
from harness.docs_findings import findings
from harness.docs_pages import CLAIMS_JSON, import_figures, stale_pages

ROOT = Path(__file__).resolve().parents[2]


def _rows() -> list[dict]:
    return json.loads((ROOT / CLAIMS_JSON).read_text())


def _write(tmp_path: Path, rows: list[dict], fit: dict | None = None) -> Path:
    claims = tmp_path / "claims.json"
    claims.write_text(json.dumps(rows))
    if fit is not None:
        (tmp_path / "fit.json").write_text(json.dumps(fit))
    return claims


def test_a_range_of_the_describing_function_is_quoted_from_the_claims(tmp_path):
    rows = _rows()
    row = next(r for r in rows if r["key"] == "double_valued_b")
    row["describing_function"]["value"]["2"] = [[0.4321, 0.5678]]
    text = findings(_write(tmp_path, rows))
    assert "ranges are 0.432-0.568, against the paper's 0.52-0.535, 0.92-0.985" in text


def test_the_fit_sentences_need_a_fit_and_name_its_farthest_curve(tmp_path):
    rows = _rows()
    assert "best reading" not in findings(_write(tmp_path, rows))
    fit = {
        "best": {"label": "xi = 0.07, gap +-b"},
        "rms": 0.123,
        "largest_end_distance": 0.31,
        "residuals_per_curve": {"b = 1": [0.01, 0.02], "b = 4": [0.31], "ck = 0.5": [0.004]},
        "truth_at_fit": "not run: too far",
    }
    text = findings(_write(tmp_path, rows, fit))
    assert "xi = 0.07, gap +-b" in text and "0.12 (rms)" in text
    assert "The farthest curve is b = 4 (0.31), the closest ck = 0.5 (0.004)." in text
    assert "not run: too far" in text


def test_a_row_without_a_cause_of_that_kind_drops_its_sentence(tmp_path):
    rows = _rows()
    for r in rows:
        if r["cause"] and r["cause"]["kind"] == "not explained":
            r["cause"] = None
    assert "No measurement explains" not in findings(_write(tmp_path, rows))
    assert "No measurement explains" in findings(_write(tmp_path, _rows()))


def test_importing_a_figures_run_copies_its_files_and_refuses_an_unfinished_run(tmp_path):
    root = tmp_path / "checkout"
    shutil.copytree(ROOT / "docs", root / "docs")
    shutil.copy(ROOT / "README.md", root / "README.md")
    run = tmp_path / "run"
    run.mkdir()
    with pytest.raises(ParameterError, match="no claims.json"):
        import_figures(run, root)
    rows = _rows()
    rows[0]["claim"] = "a claim no committed page names"
    (run / "claims.json").write_text(json.dumps(rows))
    copied = import_figures(run, root)
    assert copied == [root / CLAIMS_JSON]
    assert Path("docs/paper/claims.md") in stale_pages(root)


def test_the_readme_summary_counts_the_verdicts_and_causes_of_the_run(tmp_path):
    from harness.docs_pages import claims_summary

    rows = _rows()
    held = sum(r["describing_function"]["holds"] is True and not r["calibrated"] for r in rows)
    assert f"its own method holds on {held} on" in claims_summary(_write(tmp_path, rows))
    row = next(r for r in rows if r["describing_function"]["holds"] is False and not r["calibrated"])
    row["describing_function"]["holds"] = True
    assert f"its own method holds on {held + 1} on" in claims_summary(_write(tmp_path, rows))
