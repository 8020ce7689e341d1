"""Build the drivetrain example: the engine and vehicle FMUs from the slaves in
examples/drivetrain/ (pythonfmu, with units and ModelStructure/InitialUnknowns added and
fmpy-validated), the gear-set FMU, and the SSP.

    python -m harness.drivetrain.fmus [--out build/drivetrain]

Writes DrivetrainEngine.fmu, DrivetrainVehicle.fmu, RavigneauxGearset.fmu and Drivetrain.ssp.
"""

from __future__ import annotations

import argparse
import ast
import shutil
import tempfile
import zipfile
from pathlib import Path

from gearset_fmu import build as tools
from harness.drivetrain.setup import RUN_UP
from harness.drivetrain.system import parameters as system_parameters
from harness.drivetrain.system import write_ssp
from harness.examples_path import example_path
from harness.fmi.fmu_runner import build_dir, ensure_fmu

HERE = example_path("drivetrain")
SLAVES = ("DrivetrainEngine", "DrivetrainVehicle")


def _slave_units(name: str) -> dict[str, str]:
    """The slave script's UNITS table, read as a literal (the script imports pythonfmu and its
    base module, which only the FMU's resources provide)."""
    tree = ast.parse((HERE / f"{name}.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "UNITS" for t in node.targets):
            return ast.literal_eval(node.value)
    raise ValueError(f"{name}.py defines no UNITS table")


def build_slave(name: str, out_dir: Path) -> Path:
    """One pythonfmu slave of this folder as a validated FMU in ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="drivetrain_fmu_") as tmp:
        built = tools.run_pythonfmu_builder(
            HERE / f"{name}.py",
            Path(tmp),
            [HERE / "inertia_slave.py"],
            needsExecutionTool=True,
            canHandleVariableCommunicationStepSize=True,
        )
        with zipfile.ZipFile(built) as z:
            xml_text = z.read("modelDescription.xml").decode()
        completed = tools.complete_model_description(xml_text, _slave_units(name))
        tools.rewrite_member(built, "modelDescription.xml", completed)
        target = out_dir / f"{name}.fmu"
        shutil.copy2(built, target)
    tools.check_fmu(target)
    return target


def default_out() -> Path:
    return build_dir() / "drivetrain"


#: how the gear set is packaged: the pythonfmu FMU, or the native one (no Python on the host)
GEAR_KINDS = ("python", "native")


def native_gear_assignments(setup) -> tuple[str, ...]:
    """The gear's parameters of ``setup`` as the native build's ``--set`` assignments: the
    native FMU's starts, so that a master that reads the defaults sees the SSP's values."""
    from harness.fmi.native import native_assignments

    return native_assignments(system_parameters(setup)["gear"])


def build(out_dir: Path | None = None, setup=None, gear: str = "python") -> dict[str, Path]:
    """All three FMUs and the SSP (for ``setup``, default: the run-up) in ``out_dir`` (default
    build/drivetrain); ``gear``: the gear set's FMU, "python" or "native" (GEAR_KINDS)."""
    if gear not in GEAR_KINDS:
        raise ValueError(f"gear = {gear!r}: choose from {', '.join(GEAR_KINDS)}")
    out_dir = Path(out_dir) if out_dir is not None else default_out()
    setup = setup or RUN_UP
    paths = {name: build_slave(name, out_dir) for name in SLAVES}
    if gear == "native":
        from gearset_native.fmu import FMU_NAME, build_native

        paths["RavigneauxGearset"] = build_native(
            out_dir / FMU_NAME, assignments=native_gear_assignments(setup)
        )
    else:
        paths["RavigneauxGearset"] = out_dir / "RavigneauxGearset.fmu"
        shutil.copy2(ensure_fmu(), paths["RavigneauxGearset"])
    paths["ssp"] = write_ssp(out_dir / "Drivetrain.ssp", setup, paths)
    return paths


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--out", type=Path, default=None, help="output folder (default build/drivetrain)")
    args = parser.parse_args(argv)
    for name, path in build(args.out).items():
        print(f"{name}: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
