"""The stepping path does not depend on numpy's CPU dispatch: one chain of the paper's base
study (warm-started, up and down) with every dispatched SIMD target of numpy disabled, so numpy
runs its baseline code as on a CPU without AVX2 or AVX-512, gives the default run's rows bit for
bit."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

from harness.cli import main

CHAIN = (
    "-m harness sweep --b 2 --ck 0.25 --em 0.4 --ea 2 --omega-min 1.0 --omega-max 1.04 "
    "--omega-step 0.02 --max-periods 40 --serial"
).split()


def _dispatched_targets() -> list[str]:
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__
    except ImportError:  # numpy 1.x
        from numpy.core._multiarray_umath import __cpu_dispatch__
    return list(__cpu_dispatch__)


def _chain(out: Path, **env: str) -> dict[str, list[dict[str, str]]]:
    """The chain's rows: in this process, or in a fresh one with ``env``."""
    if env:
        run = subprocess.run(
            [sys.executable, *CHAIN, "--out", str(out)],
            env={**os.environ, **env},
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert run.returncode == 0, run.stderr[-3000:]
    else:
        assert main([*CHAIN[2:], "--out", str(out)]) == 0
    rows = {}
    for d in ("up", "down"):
        with (out / f"sweep_{d}.csv").open() as f:
            rows[d] = [{k: v for k, v in r.items() if k != "elapsed_s"} for r in csv.DictReader(f)]
    return rows


def test_a_paper_chain_does_not_depend_on_numpys_cpu_dispatch(tmp_path):
    targets = _dispatched_targets()
    probe = "from numpy._core._multiarray_umath import __cpu_features__ as f, __cpu_dispatch__ as d; "
    probe += "print(sum(bool(f.get(t)) for t in d))"
    limited = {"NPY_DISABLE_CPU_FEATURES": " ".join(targets)}
    check = subprocess.run(
        [sys.executable, "-c", probe], env={**os.environ, **limited}, capture_output=True, text=True
    )
    assert check.stdout.strip() == "0", check.stderr  # numpy really runs its baseline code only
    default, baseline = _chain(tmp_path / "default"), _chain(tmp_path / "baseline", **limited)
    assert len(default["up"]) == len(default["down"]) == 3
    assert baseline == default
