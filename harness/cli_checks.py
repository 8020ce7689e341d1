"""Checks of command-line input made before any work starts, so a mistake costs one `error:`
line (exit code 2) and never a run's results: output folders, worker counts and point counts;
and the one line a Ctrl-C prints."""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from gearset.errors import ParameterError
from harness.sweeps.options import MAX_POINTS, check_point_count, points_per_direction  # noqa: F401


def check_output_folder(
    out: str | Path, resume: bool = False, overwrite: bool = False, can_resume: bool = True
) -> Path:
    """The output folder, created if needed. Refused: a path that is a file or cannot be
    written, both --resume and --overwrite, and a folder that already holds files unless one of
    them says what to do with those files."""
    out = Path(out)
    if resume and overwrite:
        raise ParameterError(["--resume and --overwrite exclude each other: continue or replace"], "options")
    if out.exists() and not out.is_dir():
        raise ParameterError([f"--out {out} is a file, not a folder"], "output folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        raise ParameterError(
            [f"--out {out} cannot be written ({exc.strerror or exc})"], "output folder"
        ) from exc
    held = [p for p in out.iterdir() if not p.name.startswith(".")]
    if held and not (resume or overwrite):
        hint = "--resume to continue them or --overwrite" if can_resume else "--overwrite"
        count = f"{len(held)} {'entry' if len(held) == 1 else 'entries'}"
        problem = (
            f"--out {out} already holds results ({count}, e.g. {held[0].name}); "
            f"pass {hint} to replace them, or choose another --out"
        )
        raise ParameterError([problem], "output folder")
    return out


def check_workers(args: argparse.Namespace) -> None:
    workers = getattr(args, "workers", None)
    if workers is not None and workers < 1:
        raise ParameterError([f"--workers {workers}: must be at least 1 (or use --serial)"], "options")


def saved_points(out: str | Path) -> int:
    """Complete sweep rows (newline-terminated, header excluded) in the CSV files under ``out``."""
    total = 0
    for path in Path(out).rglob("sweep_*.csv"):
        try:
            total += max(0, path.read_bytes().count(b"\n") - 1)
        except OSError:
            continue
    return total


def interrupted_message(out: str | Path | None, can_resume: bool) -> str:
    """The one line printed for Ctrl-C."""
    if out is None or not Path(out).is_dir():
        return "interrupted: nothing was saved"
    again = (
        "; re-run the same command with --resume to continue"
        if can_resume
        else "; this command cannot resume: re-run it with --overwrite to start again"
    )
    points = saved_points(out)
    if points:
        return f"interrupted: {points} points saved in {out}{again}"
    files = sum(1 for f in Path(out).rglob("*") if f.is_file())
    return f"interrupted: {files} {'file' if files == 1 else 'files'} saved in {out}{again}"
