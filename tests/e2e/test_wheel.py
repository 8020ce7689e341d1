"""The package as a user gets it: a wheel. It carries everything the FMU is built from (the
physics, the adapter, the slave) and the examples; installed into a fresh virtual environment
and run from an unrelated folder it builds the FMU, sweeps and runs the main job."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from ..support import ROOT


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", str(ROOT), "-w", str(out)],
        check=True,
        capture_output=True,
        cwd=out,
    )
    return next(out.glob("ravigneaux_fmu-*.whl"))


def _sources(folder: Path, pattern: str = "*.py") -> set[str]:
    return {p.relative_to(folder).as_posix() for p in folder.rglob(pattern) if "__pycache__" not in p.parts}


def test_the_wheel_holds_the_fmu_sources_and_the_examples(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    expected = {f"gearset/{p}" for p in _sources(ROOT / "fmu_src" / "gearset")}
    expected |= {f"gearset_fmu/{p}" for p in _sources(ROOT / "fmu_src" / "gearset_fmu")}
    # the native FMU's build: its Python and the C sources it compiles
    native = ROOT / "fmu_src" / "gearset_native"
    expected |= {f"gearset_native/{p}" for p in _sources(native) | _sources(native, "*.c")}
    assert "gearset_native/fmi2_gearset.c" in expected
    # every harness module: a subpackage missing from pyproject's list breaks the installed CLI
    expected |= {f"harness/{p}" for p in _sources(ROOT / "harness")}
    assert "harness/maps/cli.py" in expected
    examples = _sources(ROOT / "examples", "*")  # sources, not a built c_host or hidden files
    expected |= {f"harness/examples/{p}" for p in examples if "/." not in p and ("." in p or "Makefile" in p)}
    assert "gearset_fmu/slave/RavigneauxGearset.py" in expected  # the slave rides in the adapter
    assert {"harness/examples/c_host/c_host.c", "harness/examples/drivetrain/DrivetrainEngine.py"} <= expected
    assert expected - names == set()


@pytest.mark.slow
def test_the_wheel_in_a_fresh_venv_builds_sweeps_and_compares(wheel, tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = str(venv / "bin" / "python")
    install = subprocess.run(
        [python, "-m", "pip", "install", "-q", str(wheel)], capture_output=True, text=True
    )
    assert install.returncode == 0, install.stderr[-3000:]
    work = tmp_path / "elsewhere"  # no checkout in sight: the installed package alone
    work.mkdir()

    def harness(*args: str) -> subprocess.CompletedProcess:
        run = subprocess.run(
            [python, "-m", "harness", *args], cwd=work, capture_output=True, text=True, timeout=1200
        )
        print(f"$ python -m harness {' '.join(args)}\n{run.stdout}{run.stderr[-2000:]}")
        assert run.returncode == 0, run.stderr[-3000:]
        return run

    where = subprocess.run(
        [python, "-c", "import gearset_fmu; print(gearset_fmu.__file__)"],
        cwd=work,
        capture_output=True,
        text=True,
    )
    assert str(venv) in where.stdout, where.stdout  # the wheel's copy, not the checkout
    built = harness("build")
    assert Path(built.stdout.strip()) == work / "build" / "RavigneauxGearset.fmu"
    harness(*"sweep --omega-min 0.8 --omega-max 0.84 --max-periods 40 --serial --out sweep".split())
    assert (work / "sweep" / "sweep_up.csv").read_text().count("\n") == 4  # header + 3 points
    harness(*"compare --study showcase --omega-step 0.7 --hbm-points 20 --serial --out compare".split())
    assert (work / "compare" / "showcase" / "metrics.json").is_file()
    native = harness("build", "--native")
    assert Path(native.stdout.strip()) == work / "build" / "RavigneauxGearset_native.fmu"
    harness(
        *"sweep --fmu native --omega-min 0.8 --omega-max 0.84 --max-periods 40 --serial --out native".split()
    )
    for name in ("sweep_up.csv", "sweep_down.csv"):  # the same rows as the pythonfmu FMU's, time aside
        rows = [(work / folder / name).read_text().splitlines() for folder in ("sweep", "native")]
        elapsed = rows[0][0].split(",").index('"elapsed_s"')
        strip = [
            [",".join(c for i, c in enumerate(line.split(",")) if i != elapsed) for line in r] for r in rows
        ]
        assert strip[0] == strip[1]
