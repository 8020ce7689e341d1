"""The Ctrl-C line says what a run left behind: its points, or else its files, and how to go on."""

from __future__ import annotations

from harness.cli_checks import interrupted_message


def test_a_run_without_points_counts_its_files_and_says_it_cannot_resume(tmp_path):
    (tmp_path / "boundary_00_single_sided_onset.csv").write_text("omega,p\n0.5,1e-7\n")
    (tmp_path / "boundary_01_fold.csv").write_text("omega,p\n")
    line = interrupted_message(tmp_path, can_resume=False)
    assert line == (
        f"interrupted: 2 files saved in {tmp_path}; this command cannot resume: "
        "re-run it with --overwrite to start again"
    )


def test_nothing_saved_when_the_folder_was_never_made(tmp_path):
    assert interrupted_message(tmp_path / "missing", can_resume=True) == "interrupted: nothing was saved"
