"""The README's runnable blocks run as printed, against a fresh build, and print what the README
shows; the generated interface page names every variable of the built FMU."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import numpy as np
from fmpy import read_model_description

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"


def _block(kind: str, name: str, text: str) -> str:
    match = re.search(rf"<!-- {kind}: {name} -->\s*```\w*\n(.*?)```", text, re.S)
    assert match, f"the README lost its {kind} block {name!r}"
    return match.group(1)


def _numbers(line: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", line.replace("s2-b1", ""))]


def test_every_runnable_readme_block_has_its_shown_output():
    text = README.read_text()
    names = re.findall(r"<!-- runnable: ([\w-]+) -->", text)
    assert names == ["fmpy-example", "quick-compare"]  # a new runnable block needs its run below
    assert all(_block("output", name, text) for name in names)


def test_readme_fmpy_example_prints_what_the_readme_shows(built_fmu, capsys):
    text = README.read_text()
    code = _block("runnable", "fmpy-example", text).replace(
        '"build/RavigneauxGearset.fmu"', repr(str(built_fmu))
    )
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102
    result, late = namespace["result"], namespace["late"]
    assert result["time"][-1] == 0.03 and len(result) == 15001
    delta, contact = late["s2b[1].delta_bar"], late["s2b[1].contact"]
    # the teeth leave the contact band |delta| > b/2 = 1 b_d and separate part of the time
    assert np.all(np.isfinite(delta)) and delta.max() - delta.min() > 2.0
    assert 0 < np.mean(contact == 0) < 1
    printed = capsys.readouterr().out.strip()
    shown = _block("output", "fmpy-example", text).strip()
    # the motion is chaotic: another CPU family's last-bit differences in the set-up may move the
    # extremes a little, so the numbers are compared within 0.05 b_d and 2 percentage points
    assert printed.split()[:2] == shown.split()[:2], (printed, shown)
    got, want = _numbers(printed), _numbers(shown)
    assert len(got) == len(want) == 3, (printed, shown)
    assert abs(got[0] - want[0]) <= 0.05 and abs(got[1] - want[1]) <= 0.05 and abs(got[2] - want[2]) <= 2, (
        printed,
        shown,
    )


def test_interface_page_names_every_variable_of_the_built_fmu(built_fmu):
    """Read against the built FMU's modelDescription, not the list the page is generated from:
    every variable appears (per-mesh ones as s2b[1], harmonic statistics as [h])."""
    page = (ROOT / "docs/interface.md").read_text()
    names = {v.name for v in read_model_description(str(built_fmu)).modelVariables}
    missing = []
    for name in names:
        shown = re.sub(r"^(s1a|s2b|rb|ab)\[\d+\]", "s2b[1]", name)
        shown = re.sub(r"(\.cycle\.\w+)\[\d+\]$", r"\1[h]", shown)
        if f"`{shown}`" not in page:
            missing.append(name)
    assert len(names) > 100 and not missing, missing


def test_readme_quick_compare_prints_the_summary_the_readme_shows(tmp_path, capsys):
    """The small-budget comparison, through the CLI in this process, with its output folder moved
    to a temporary one; the showcase is periodic, so its summary is the same on any machine."""
    from harness.cli import main

    text = README.read_text()
    argv = shlex.split(_block("runnable", "quick-compare", text))
    assert argv[:3] == ["python", "-m", "harness"] and argv[argv.index("--out") + 1] == "results/quick"
    argv[argv.index("--out") + 1] = str(tmp_path / "quick")
    assert main(argv[3:]) == 0
    printed = capsys.readouterr().out
    for line in _block("output", "quick-compare", text).strip().splitlines():
        assert line in printed, (line, printed)
