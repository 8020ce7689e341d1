"""Build build/RavigneauxGearset.fmu with pythonfmu, complete its modelDescription (units,
ModelStructure/InitialUnknowns) and validate it with fmpy; any problem fails the build.

    python build_fmu.py [--out build/RavigneauxGearset.fmu] [--planets N] [--set KEY=VALUE ...]
    python build_fmu.py --native [--out build/RavigneauxGearset_native.fmu] [--planets N] [--set ...]

The FMU bundles the slave script, its own copies of gearset and gearset_fmu (without this
module: building is not part of the model, so neither the copy nor the model hash nor the GUID
changes when only the build or the documentation does), requirements.txt and model_hash.txt
(the hash that names the machine-wide copy keeping numba's compiled kernel). Every problem is
raised as a BuildError.

--planets N declares the outputs of N planet pairs (4N meshes) and makes N the default of
geometry.n_planets; --set changes the defaults of design parameters (field or FMU names), e.g.
``--planets 4 --set z_s1=19`` (the reference tooth counts cannot be assembled with 4 planets).
"""

from __future__ import annotations

import argparse
import html
import json
import os
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from gearset.errors import ParameterError
from gearset.report import PACKAGE_DIR, model_hash

from . import BUILD_ONLY
from .interface import design_field_names
from .slave.bootstrap import import_package


class BuildError(ParameterError):
    """The FMU cannot be built: ``problems`` lists every reason (bad settings, a failed
    pythonfmu build, a validation finding)."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__(problems, "FMU build")


#: the FMU is built from the packages as imported: a source checkout or an installed wheel
PHYSICS = PACKAGE_DIR
ADAPTER = Path(__file__).resolve().parent
SLAVE = ADAPTER / "slave" / "RavigneauxGearset.py"
#: the source checkout holding these packages (fmu_src/ inside it), None for an installed package
CHECKOUT = ADAPTER.parents[1] if (ADAPTER.parents[1] / "pyproject.toml").is_file() else None


def default_build_dir() -> Path:
    """Where built FMUs go by default: the checkout's build/ folder, else build/ in the working
    directory (an installed package never writes into its site-packages)."""
    return (CHECKOUT or Path.cwd()) / "build"


def source_files() -> list[Path]:
    """Every file the FMU is built from (physics, adapter, slave): newer ones make it stale."""
    return [p for folder in (PHYSICS, ADAPTER) for p in folder.rglob("*.py") if "__pycache__" not in p.parts]


FMU_NAME = "RavigneauxGearset.fmu"

#: unit name -> (SI base-unit exponents, display units {name: factor})
UNITS = {
    "rad": ({"rad": 1}, {"deg": 57.29577951308232}),
    "rad/s": ({"rad": 1, "s": -1}, {"rpm": 9.549296585513721}),
    "rad/s2": ({"rad": 1, "s": -2}, {}),
    "N.m": ({"kg": 1, "m": 2, "s": -2}, {}),
    "N": ({"kg": 1, "m": 1, "s": -2}, {}),
    "m": ({"m": 1}, {"mm": 1000.0, "um": 1e6}),
    "s": ({"s": 1}, {}),
    "Hz": ({"s": -1}, {}),
    "1": ({}, {}),
    "kg.m2": ({"kg": 1, "m": 2}, {}),
    "kg/m3": ({"kg": 1, "m": -3}, {}),
    "N/m": ({"kg": 1, "s": -2}, {}),
    "N.m/rad": ({"kg": 1, "m": 2, "s": -2, "rad": -1}, {}),
    "N.m.s/rad": ({"kg": 1, "m": 2, "s": -1, "rad": -1}, {}),
    "J": ({"kg": 1, "m": 2, "s": -2}, {"kJ": 1e-3}),
    "kg": ({"kg": 1}, {}),
    "m2": ({"m": 2}, {}),
    "m/s": ({"m": 1, "s": -1}, {"km/h": 3.6}),
}
DISPLAY_UNIT = {"rad/s": "rpm", "m/s": "km/h"}
#: units the gear FMU's modelDescription defines even where no variable uses them
REQUIRED_UNITS = ("rad", "rad/s", "rad/s2", "N.m", "N", "m", "s", "Hz")


def _adapter_copy(adapter: Path):
    """The adapter package at ``adapter`` (a copy with its own build settings), loaded under its
    own module name so that it never mixes with the installed one."""
    return import_package(adapter, "ravigneaux_fmu_build_copy")


def build_settings(planets: int = 3, assignments: tuple[str, ...] = ()) -> dict:
    """The design defaults (field -> value) of an FMU for ``planets`` planet pairs with the
    ``--set`` assignments applied; every problem of the resulting design is reported at once."""
    import dataclasses

    from gearset.errors import ParameterError
    from gearset.params_io import apply_overrides
    from gearset.presets import RavigneauxDesign

    problems = []
    if not isinstance(planets, int) or planets < 1:
        problems.append(f"--planets {planets!r}: must be an integer >= 1")
    base = RavigneauxDesign()
    try:
        design = apply_overrides(
            dataclasses.replace(base, n_planets=planets), list(assignments), design_field_names()
        )
    except ParameterError as exc:
        problems += exc.problems
        design = None
    if design is not None and not problems:
        problems += design.problems()
        if design.n_planets != planets:
            problems.append(f"n_planets = {design.n_planets}: set the planet count with --planets")
    if problems:
        raise BuildError(problems)
    return {
        f.name: getattr(design, f.name)
        for f in dataclasses.fields(design)
        if f.name != "n_planets" and getattr(design, f.name) != getattr(base, f.name)
    }


def write_build_settings(adapter: Path, planets: int, defaults: dict) -> None:
    """Rewrite the copy's settings.py with these settings (the sources keep theirs)."""
    path = adapter / "settings.py"
    text = path.read_text()
    head = text[: text.index("#: planet pairs N")]
    path.write_text(
        head + "#: planet pairs N the FMU's outputs are declared for\n"
        f"N_PLANETS = {planets!r}\n"
        "#: design fields (RavigneauxDesign) whose defaults the FMU's parameters start from, besides N\n"
        f"DESIGN_DEFAULTS: dict = {defaults!r}\n"
    )


def documentation_html(iface, digest: str) -> str:
    """documentation/index.html, generated from the variable list."""
    from gearset.presets.reference import PAPER_RESONANCES

    rows = []
    for var in iface.all_variables():
        start = "" if var.start is None else html.escape(str(var.start))
        rows.append(
            f"<tr><td><code>{html.escape(var.name)}</code></td><td>{var.causality}</td>"
            f"<td>{var.variability}</td><td>{var.kind}</td><td>{html.escape(var.unit)}</td>"
            f"<td>{start}</td><td>{html.escape(var.description)}</td></tr>"
        )
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>RavigneauxGearset</title>
<style>body{{font-family:sans-serif;max-width:75em}}
td,th{{border-bottom:1px solid #ccc;padding:2px 6px;text-align:left}}</style>
</head><body>
<h1>RavigneauxGearset (FMI 2.0 co-simulation)</h1>
<p>Purely torsional model of a Ravigneaux compound planetary gear set: suns s1 and s2, ring r,
carrier c and N pairs of short planets a<sub>n</sub> and long planets b<sub>n</sub>, with the
4N meshes s1-a, s2-b, r-b and a-b. Each mesh has backlash (a dead zone), time-varying stiffness
k(t) = k<sub>m</sub>(1 + C<sub>k</sub> cos(&phi; + &psi;)) and static transmission error, with
damping from eq. 3b of Xiang et al. (Nonlinear Dynamics, 2015). Equations in physical rotations:
M q'' + G<sup>T</sup>[k f(Gq - e) + c(Gq' - e')] = T; internal fixed-step RK4, step bounded by the
mesh period and the highest natural frequency; results do not depend on the communication step.</p>
<p><b>Excitation.</b> <code>prescribed</code>: mesh phase = integral of the input
<code>mesh_frequency</code> (as in the paper; the phase stays continuous when it changes).
<code>rolling</code>: mesh phase = z times the relative rotation of the reference mesh (s1-a1).</p>
<p><b>Flanges.</b> Torque mode: torque inputs on the input and output members. Motion mode: angle and
speed inputs drive the member through a shaft (stiffness, damping); the shaft torque is an output.</p>
<p><b>Reference parameter set (reconstructed).</b> The paper's Table 1 is missing. Tooth counts,
module, face widths and steel inertias are a documented reconstruction; the mean mesh
stiffnesses, T<sub>s1</sub> = 150 N m and b<sub>d</sub> = 50 &micro;m are the paper's; the s1 shaft
and carrier inertias are calibrated so that the two dominant in-phase linear resonances fall at
the paper's &Omega; = {PAPER_RESONANCES[0]} and {PAPER_RESONANCES[1]}. The paper's output torque of
392 N m is not in equilibrium with these tooth counts; the output torque follows from the
kinematics. See the project README for every value and its source.</p>
<p>Model hash: <code>{digest}</code></p>
<table><tr><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>default</th><th>meaning</th></tr>
{chr(10).join(rows)}
</table></body></html>
"""


def complete_model_description(xml_text: str, units: dict[str, str], required: tuple[str, ...] = ()) -> str:
    """Add UnitDefinitions, unit/displayUnit on every Real (``units``: name -> unit, "" for 1),
    and ModelStructure/InitialUnknowns: what pythonfmu 0.7.0 leaves out."""
    root = ET.fromstring(xml_text)
    used = set()
    variables = root.find("ModelVariables")
    unknowns = []
    for index, sv in enumerate(variables.findall("ScalarVariable"), start=1):
        real = sv.find("Real")
        if real is not None:
            unit = units[sv.get("name")] or "1"
            real.set("unit", unit)
            if unit in DISPLAY_UNIT:
                real.set("displayUnit", DISPLAY_UNIT[unit])
            used.add(unit)
        causality, initial = sv.get("causality"), sv.get("initial")
        if causality == "calculatedParameter" or (
            causality == "output" and initial in (None, "approx", "calculated")
        ):
            unknowns.append(index)
    unit_defs = ET.Element("UnitDefinitions")
    for name in sorted(used | set(required)):
        base, display = UNITS[name]
        unit = ET.SubElement(unit_defs, "Unit", name=name)
        if base:
            ET.SubElement(unit, "BaseUnit", {k: str(v) for k, v in base.items()})
        for dname, factor in display.items():
            ET.SubElement(unit, "DisplayUnit", name=dname, factor=repr(factor))
    position = [c.tag for c in root].index("CoSimulation") + 1
    root.insert(position, unit_defs)
    initial = ET.SubElement(root.find("ModelStructure"), "InitialUnknowns")
    for index in unknowns:
        ET.SubElement(initial, "Unknown", index=str(index))
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def rewrite_member(fmu: Path, member: str, text: str) -> None:
    temp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(temp, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = text.encode() if item.filename == member else src.read(item.filename)
            dst.writestr(item, data)
    temp.replace(fmu)


_BUILDER = """
import json, sys
from pythonfmu.builder import FmuBuilder
spec = json.loads(sys.argv[1])
print(FmuBuilder.build_FMU(spec.pop("script"), **spec))
"""


def run_pythonfmu_builder(
    script: Path, dest: Path, project_files=(), documentation_folder=None, **options: bool
) -> Path:
    """Run pythonfmu's builder in a fresh interpreter: a process that has run a pythonfmu FMU has
    that FMU's bundled pythonfmu (which has no binaries) first on sys.path, and building with it
    silently produces an FMU without binaries."""
    spec = {
        "script": str(script),
        "dest": str(dest),
        "project_files": [str(p) for p in project_files],
        "documentation_folder": None if documentation_folder is None else str(documentation_folder),
        **options,
    }
    result = subprocess.run(
        [sys.executable, "-c", _BUILDER, json.dumps(spec)],
        capture_output=True,
        text=True,
        cwd=str(Path(script).parent),
    )
    if result.returncode != 0:
        last = [line for line in result.stderr.splitlines() if line.strip()][-1:] or ["no message"]
        raise BuildError([f"pythonfmu's build of {script} failed: {last[0].strip()}"])
    return Path(result.stdout.strip().splitlines()[-1])


def check_fmu(path: Path) -> None:
    """Fail unless the FMU carries its linux64 binary and fmpy's validation finds no problem."""
    from fmpy.validation import validate_fmu

    with zipfile.ZipFile(path) as z:
        if not any(n.startswith("binaries/linux64/") and n.endswith(".so") for n in z.namelist()):
            raise BuildError([f"{path} has no linux64 binary: pythonfmu's builder did not bundle it"])
    problems = validate_fmu(str(path))
    if problems:
        raise BuildError([f"fmpy validate: {p}" for p in problems])


def build(out: Path | None = None, planets: int = 3, assignments: tuple[str, ...] = ()) -> Path:
    """Build and validate the FMU (default: RavigneauxGearset.fmu in ``default_build_dir()``) for
    ``planets`` planet pairs with the design defaults changed by ``assignments`` (``key=value``,
    as ``--set``)."""
    defaults = build_settings(planets, tuple(assignments))
    out = Path(out) if out is not None else default_build_dir() / FMU_NAME
    with tempfile.TemporaryDirectory(prefix="ravigneaux_fmu_") as tmp:
        tmp = Path(tmp)
        ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
        shutil.copytree(PHYSICS, tmp / "gearset", ignore=ignore)
        shutil.copytree(
            ADAPTER, tmp / "gearset_fmu", ignore=shutil.ignore_patterns("__pycache__", "*.pyc", *BUILD_ONLY)
        )
        script = shutil.copy2(SLAVE, tmp / SLAVE.name)  # the builder imports it from its folder
        if planets != 3 or defaults:  # the default FMU keeps the sources' file, and their hash
            write_build_settings(tmp / "gearset_fmu", planets, defaults)
        copy = _adapter_copy(tmp / "gearset_fmu")
        iface = copy.interface
        digest = model_hash(tmp / "gearset_fmu")  # the installed physics: the same sources as the copy
        for cache in list((tmp / "gearset_fmu").rglob("__pycache__")):  # written by that import
            shutil.rmtree(cache)
        (tmp / "requirements.txt").write_text("numpy>=1.26\nscipy>=1.11\nnumba>=0.59\n")
        # names the machine-wide copy of the packages that keeps numba's compiled kernel
        (tmp / "model_hash.txt").write_text(digest + "\n")
        docs = tmp / "documentation"
        docs.mkdir()
        (docs / "index.html").write_text(documentation_html(iface, digest))
        built = run_pythonfmu_builder(
            Path(script),
            tmp / "out",
            [tmp / "gearset", tmp / "gearset_fmu", tmp / "requirements.txt", tmp / "model_hash.txt"],
            docs,
            needsExecutionTool=True,
            canHandleVariableCommunicationStepSize=True,
            canGetAndSetFMUstate=True,
            canSerializeFMUstate=True,
        )
        with zipfile.ZipFile(built) as z:
            xml_text = z.read("modelDescription.xml").decode()
        units = {v.name: v.unit for v in iface.all_variables()}
        completed = complete_model_description(xml_text, units, REQUIRED_UNITS)
        rewrite_member(built, "modelDescription.xml", completed)
        out.parent.mkdir(parents=True, exist_ok=True)
        # written beside and renamed: a process reading ``out`` never sees half an FMU
        partial = out.with_name(f".{out.name}.{os.getpid()}.partial")
        shutil.copy2(built, partial)
        os.replace(partial, out)
    check_fmu(out)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--out", type=Path, default=None, help=f"FMU file to write (default build/{FMU_NAME})"
    )
    parser.add_argument("--planets", type=int, default=3, help="planet pairs N the outputs are declared for")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="default of a design parameter (field or FMU name), e.g. z_s1=19",
    )
    parser.add_argument(
        "--native",
        action="store_true",
        help="build RavigneauxGearset_native.fmu instead: the same model compiled ahead of time, no "
        "Python on the host (--set then takes every FMU parameter; see gearset_native.fmu)",
    )
    parser.add_argument(
        "--platform",
        action="append",
        choices=("linux64", "win64"),
        help="--native: the binaries to build (default: linux64 and win64)",
    )
    args = parser.parse_args(argv)
    if args.native:
        from gearset_native.fmu import main_native

        return main_native(args.out, args.planets, tuple(args.set), args.platform)
    try:
        path = build(args.out, args.planets, tuple(args.set))
    except BuildError as exc:
        print(f"error: cannot build the FMU: {'; '.join(exc.problems)}", file=sys.stderr)
        return 2
    print(f"built and validated {path} (fmpy validate: no problems)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
