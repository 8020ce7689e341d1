"""The generated documentation pages are what the generator writes from their data now: a hand
edit of a generated page, or a change of its data without regenerating, fails here."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from harness.docs_pages import CLAIMS_JSON, stale_pages, write_pages

ROOT = Path(__file__).resolve().parents[2]


def _copy_docs(tmp_path: Path) -> Path:
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    return tmp_path


def test_committed_generated_pages_are_current():
    stale = stale_pages(ROOT)
    assert not stale, f"stale generated pages {[str(p) for p in stale]}: run python -m harness docs"


def test_a_hand_edit_of_a_generated_page_is_found_and_regeneration_restores_it(tmp_path):
    root = _copy_docs(tmp_path)
    page = root / "docs/interface.md"
    original = page.read_text()
    page.write_text(original.replace("| `mesh.backlash` | tunable |", "| `mesh.backlash` | fixed |"))
    block_page = root / "docs/paper-claims.md"
    block_original = block_page.read_text()
    block_page.write_text(
        block_original.replace("| Fig. 6 | with backlash", "| Fig. 6 | without backlash", 1)
    )
    assert page.read_text() != original and block_page.read_text() != block_original
    assert set(stale_pages(root)) == {Path("docs/interface.md"), Path("docs/paper-claims.md")}
    assert set(write_pages(root)) == {Path("docs/interface.md"), Path("docs/paper-claims.md")}
    assert stale_pages(root) == []
    assert page.read_text() == original and block_page.read_text() == block_original


def test_a_change_of_the_data_makes_the_pages_stale(tmp_path):
    root = _copy_docs(tmp_path)
    rows = json.loads((root / CLAIMS_JSON).read_text())
    rows[0]["fmu"]["holds"] = False  # the FMU now says no to the calibrated resonances
    (root / CLAIMS_JSON).write_text(json.dumps(rows))
    assert set(stale_pages(root)) == {Path("docs/paper/claims.md"), Path("docs/paper-claims.md")}


def test_the_claims_page_is_the_table_figures_wrote():
    """docs/paper/claims.md came from the figures run; the generator writes it from that run's
    claims.json character for character, so the two writers agree."""
    from harness.paper.claims_table import markdown

    rows = json.loads((ROOT / CLAIMS_JSON).read_text())
    assert (ROOT / "docs/paper/claims.md").read_text() == markdown(rows) + "\n"
    assert markdown(rows) in (ROOT / "docs/paper-claims.md").read_text()


def test_docs_check_command_exit_codes(tmp_path, capsys):
    from harness.cli import main

    assert main(["docs", "--check"]) == 0
    root = _copy_docs(tmp_path)
    (root / "docs/interface.md").write_text("hand-written\n")
    assert main(["docs", "--check", "--root", str(root)]) == 1
    assert "stale: docs/interface.md" in capsys.readouterr().out
    assert main(["docs", "--root", str(root)]) == 0
    assert main(["docs", "--check", "--root", str(root)]) == 0
    capsys.readouterr()
    assert main(["docs", "--check", "--root", str(tmp_path / "nowhere")]) == 2
    assert "holds no README.md and docs/" in capsys.readouterr().err
