"""The README's fmpy example runs as printed, against a fresh build, and shows the rattling the
README describes at the paper's base study."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[2] / "README.md"


def _example() -> str:
    text = README.read_text()
    match = re.search(r"<!-- fmpy-example -->\s*```python\n(.*?)```", text, re.S)
    assert match, "the README lost its fmpy example"
    return match.group(1)


def test_readme_fmpy_example_runs(built_fmu, capsys):
    code = _example().replace('"build/RavigneauxGearset.fmu"', repr(str(built_fmu)))
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102
    result, late = namespace["result"], namespace["late"]
    assert result["time"][-1] == 0.03 and len(result) == 15001
    delta, contact = late["s2b[1].delta_bar"], late["s2b[1].contact"]
    # the teeth leave the contact band |delta| > b/2 = 1 b_d and separate part of the time
    assert np.all(np.isfinite(delta)) and delta.max() - delta.min() > 2.0
    assert 0 < np.mean(contact == 0) < 1
    assert "teeth apart" in capsys.readouterr().out
