"""Every common mistake on the command line, through the real CLI in a subprocess: exit code 2
and exactly one line on stderr, starting with `error:`, before any work is done."""

from __future__ import annotations

import subprocess
import sys

import pytest

QUICK = ["--serial", "--omega-min", "0.5", "--omega-max", "0.6"]


def _cases(tmp):
    """(id, command line after `python -m harness`, fragment the message must contain)."""
    (tmp / "empty.json").write_text("")
    (tmp / "broken.json").write_text('{"format": ')
    (tmp / "list.json").write_text("[1, 2]")
    (tmp / "a_file").write_text("not a folder")
    (tmp / "full").mkdir()
    (tmp / "full" / "sweep_up.csv").write_text('"omega"\n0.5\n')
    out = ["--out", str(tmp / "out")]
    return [
        ("unknown preset", ["sweep", "--preset", "nope", *out], "--preset 'nope' is unknown"),
        ("tongue grid", ["params", "--tongues", "0", "2", "-0.1"], "MIN = 0.0: must be > 0; --tongues STEP"),
        ("unknown study", ["compare", "--study", "nope", *out], "--study nope"),
        ("params missing", ["sweep", "--params", str(tmp / "missing.json"), *out], "cannot be read"),
        ("params empty", ["sweep", "--params", str(tmp / "empty.json"), *out], "the file is empty"),
        ("params malformed", ["sweep", "--params", str(tmp / "broken.json"), *out], "not valid JSON"),
        ("params not an object", ["sweep", "--params", str(tmp / "list.json"), *out], "JSON object"),
        ("out is a file", ["sweep", *QUICK, "--out", str(tmp / "a_file")], "is a file, not a folder"),
        ("out cannot be written", ["sweep", *QUICK, "--out", str(tmp / "a_file" / "x")], "cannot be written"),
        ("out holds results", ["compare", "--serial", "--out", str(tmp / "full")], "--resume"),
        ("resume and overwrite", ["sweep", *QUICK, "--resume", "--overwrite", *out], "exclude each other"),
        ("hbm harmonics 0", ["compare", "--hbm-harmonics", "0", *out], "harmonics = 0: must be >= 1"),
        ("hbm method misspelt", ["hbm", "--method", "dff", *out], "method = 'dff': choose from"),
        ("workers 0", ["compare", "--workers", "0", *out], "--workers 0"),
        ("workers negative", ["study", "--workers", "-3", *out], "--workers -3"),
        ("omega step too fine", ["sweep", "--omega-step", "1e-9", *out], "pass --force"),
        ("negative budget", ["compare", "--hbm-points", "-5", *out], "max_points = -5: must be >= 1"),
        ("negative figures budget", ["figures", "--hbm-points", "-1", *out], "hbm_points = -1: must be >= 1"),
        ("figures fine step 0", ["figures", "--fine-step", "0", *out], "fine_step = 0.0: must be positive"),
        (
            "describing function with doublings",
            ["hbm", "--method", "df", "--doublings", "1", *out],
            "doublings = 1: the describing-function method has period-1 solutions only",
        ),
        ("fmu name of no design field", ["sweep", "--set", "input_flange.mode=motion", *out], "not a design"),
    ]


N_CASES = 21


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    made = _cases(tmp_path_factory.mktemp("cli"))
    assert len(made) == N_CASES  # one test per case below
    return made


@pytest.mark.parametrize("index", range(N_CASES))
def test_mistake_is_one_error_line_and_exit_2(cases, index):
    name, argv, fragment = cases[index]
    run = subprocess.run(
        [sys.executable, "-m", "harness", *argv], capture_output=True, text=True, timeout=120
    )
    lines = run.stderr.splitlines()
    assert run.returncode == 2, (name, run.stderr[-2000:])
    assert len(lines) == 1 and lines[0].startswith("error: "), (name, run.stderr[-2000:])
    assert fragment in lines[0], (name, lines[0])
    print(f"{name}: {lines[0]}")
