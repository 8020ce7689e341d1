"""Build build/RavigneauxGearset_native.fmu: the same model as the pythonfmu FMU, compiled ahead
of time, with no Python on the machine that runs it.

    python build_fmu.py --native [--out PATH] [--planets N] [--set KEY=VALUE ...] [--platform linux64 ...]

The FMU holds:
- modelDescription.xml: the pythonfmu FMU's (the same variables, value references, units,
  defaults and documentation, all from gearset_fmu.interface), as a native FMU
  (``needsExecutionTool="false"``, its own model identifier and GUID), the starts of the
  parameters set with ``--set`` changed to the built values;
- binaries/linux64 and binaries/win64: the numba source of the set-up (the parameters' checks,
  assembly, statics, damping, harmonics, the step bounds: gearset.problems, .cosim_setup), the
  step, the outputs, the initialisation and the per-mesh-cycle statistics, compiled ahead of time
  (gearset_native.exports, .toolchain), linked with the hand-written FMI 2.0 layer
  (fmi2_gearset.c), which holds no physics;
- resources/gearset.bin: the variable table (gearset_native.image).

The FMU builds its model at initialisation from the parameters a master set, and again, in its
state, when a tunable one changes, with the same compiled code the pythonfmu FMU runs in process:
so any parameter may be set, as in the pythonfmu FMU, and ``--set`` changes only the starts (the
defaults a master sees). The planet count is structural: the outputs are declared per planet
(``--planets``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import sys
import tempfile
import uuid
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from gearset import arena
from gearset.errors import ParameterError
from gearset_fmu import build as pyfmu_build
from gearset_fmu.slave.bootstrap import import_package

from . import exports, image, toolchain

NATIVE = Path(__file__).resolve().parent
FMI2_C = NATIVE / "fmi2_gearset.c"
MODEL_IDENTIFIER = "RavigneauxGearset_native"
FMU_NAME = f"{MODEL_IDENTIFIER}.fmu"
#: FMI platform folder -> target triple
PLATFORMS = {"linux64": toolchain.LINUX, "win64": toolchain.WINDOWS}
LOG_CATEGORIES = (
    ("logStatusWarning", "Log messages with fmi2Warning status."),
    ("logStatusDiscard", "Log messages with fmi2Discard status."),
    ("logStatusError", "Log messages with fmi2Error status."),
    ("logStatusFatal", "Log messages with fmi2Fatal status."),
    ("logAll", "Log all messages."),
)


class NativeBuildError(ParameterError):
    """The native FMU cannot be built: ``problems`` lists every reason."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__(problems, "native FMU build")


def _interface_parameters():
    from gearset_fmu import interface

    return {v.name: v for v in interface.parameters()}, interface.design_field_names()


def split_assignments(assignments: tuple[str, ...]) -> tuple[tuple[str, ...], dict[str, str], list[str]]:
    """(design assignments for the pythonfmu build's --set, other FMU parameters by name ->
    text, problems): a key is a design field, a design parameter's FMU name, or the FMU name of
    a co-simulation option (``input_flange.mode``, ``cycle.statistics``, ...)."""
    parameters, design_names = _interface_parameters()
    from gearset.presets import RavigneauxDesign

    fields = {f.name for f in dataclasses.fields(RavigneauxDesign)}
    design, options, problems = [], {}, []
    for item in assignments:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep:
            problems.append(f"{item!r}: expected KEY=VALUE")
        elif key in fields or key in design_names:
            design.append(item)
        elif key in parameters and parameters[key].causality == "parameter":
            options[key] = text.strip()
        else:
            problems.append(f"{key!r}: not a parameter of the FMU (nor a design field)")
    return tuple(design), options, problems


def _parse_options(iface, texts: dict[str, str]) -> tuple[dict, list[str]]:
    out, problems = {}, []
    for name, text in texts.items():
        kind = iface.variable(name).kind
        try:
            out[name] = int(text) if kind == "Integer" else float(text) if kind == "Real" else text
        except ValueError:
            problems.append(f"{name} = {text!r}: must be {'an integer' if kind == 'Integer' else 'a number'}")
    return out, problems


def check_assignments(planets: int, assignments: tuple[str, ...], platforms: tuple[str, ...]) -> None:
    """Raise NativeBuildError listing every problem of the build's settings at once: unknown
    names, values that do not parse, and what the design and the co-simulation options say of
    the values (before anything is built)."""
    from gearset_fmu import interface

    design_items, option_texts, problems = split_assignments(assignments)
    problems += [
        f"platform {p!r}: choose from {', '.join(PLATFORMS)}" for p in platforms if p not in PLATFORMS
    ]
    problems += [
        f"{missing}; or build the other platforms only (--platform)"
        for missing in toolchain.missing_compilers([PLATFORMS[p] for p in platforms if p in PLATFORMS])
    ]
    try:
        pyfmu_build.build_settings(planets, design_items)
    except pyfmu_build.BuildError as exc:
        problems += exc.problems
    options, wrong = _parse_options(interface, option_texts)
    problems += wrong
    if not wrong:
        defaults = {v.name: v.start for v in interface.parameters() if v.target.startswith("config.")}
        _, config = interface.build_model_inputs({**defaults, **options})
        problems += config.problems()
    if problems:
        raise NativeBuildError(problems)


def native_model_description(xml_text: str, starts: dict, guid: str) -> str:
    """The pythonfmu FMU's modelDescription as the native FMU's: its identifier, GUID and
    capabilities, the log categories it implements, and ``starts`` (FMU name -> built value,
    written to round-trip exactly)."""
    root = ET.fromstring(xml_text)
    root.set("guid", "{" + guid + "}")
    root.set("generationTool", "ravigneaux-fmu native build (numba ahead of time, FMI 2.0 C layer)")
    root.set("modelName", MODEL_IDENTIFIER)
    cs = root.find("CoSimulation")
    cs.attrib.clear()
    cs.attrib.update(
        {
            "modelIdentifier": MODEL_IDENTIFIER,
            "needsExecutionTool": "false",
            "canHandleVariableCommunicationStepSize": "true",
            "canInterpolateInputs": "false",
            "canBeInstantiatedOnlyOncePerProcess": "false",
            "canNotUseMemoryManagementFunctions": "false",
            "canGetAndSetFMUstate": "true",
            "canSerializeFMUstate": "true",
            "providesDirectionalDerivative": "false",
        }
    )
    categories = root.find("LogCategories")
    if categories is None:
        categories = ET.Element("LogCategories")
        root.insert([c.tag for c in root].index("ModelVariables"), categories)
    for child in list(categories):
        categories.remove(child)
    for name, description in LOG_CATEGORIES:
        ET.SubElement(categories, "Category", name=name, description=description)
    for sv in root.find("ModelVariables").findall("ScalarVariable"):
        if sv.get("name") in starts:
            value = starts[sv.get("name")]
            next(iter(sv)).set("start", repr(value) if isinstance(value, float) else str(value))
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def native_sources() -> bytes:
    """The C layer, the runtime and the build's export table: what the binaries add to the model."""
    return b"".join(p.read_bytes() for p in (FMI2_C, toolchain.RUNTIME_C, Path(exports.__file__)))


def _object_cache(root: Path, code_hash: str) -> Path:
    key = hashlib.sha256(code_hash.encode() + native_sources() + Path(toolchain.__file__).read_bytes())
    return root / "native-objects" / key.hexdigest()[:16]


def compiled_objects(cache_root: Path, code_hash: str, triples: tuple[str, ...]) -> dict[str, Path]:
    """The compiled model's object file per triple, from the cache when the sources are the
    same (numba compiles the entry points afresh otherwise: about half a minute)."""
    folder = _object_cache(cache_root, code_hash)
    wanted = {t: folder / f"gearset-{t}.o" for t in triples}
    missing = [t for t, path in wanted.items() if not path.is_file()]
    if missing:
        folder.mkdir(parents=True, exist_ok=True)
        ir = toolchain.llvm_ir()
        for triple in missing:
            partial = folder / f".{triple}.{os.getpid()}.o"
            try:
                toolchain.emit_object(ir, triple, partial)
                os.replace(partial, wanted[triple])
            finally:  # interrupted: no half-written object is left behind
                partial.unlink(missing_ok=True)
    return wanted


def _split_design_items(items: tuple[str, ...]) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(structural, tunable) design assignments: the FMU's fixed design parameters (geometry,
    stiffness, string options) shape the template FMU; the tunable ones only the set-up."""
    from gearset_fmu import interface

    names = interface.design_field_names()
    field_to_name = {field: name for name, field in names.items()}
    fixed = {v.name for v in interface.parameters() if v.variability == "fixed"}
    structural, tunable = [], []
    for item in items:
        key = item.partition("=")[0].strip()
        (structural if field_to_name.get(key, key) in fixed else tunable).append(item)
    return tuple(structural), tuple(tunable)


def template_fmu(planets: int, structural: tuple[str, ...]) -> Path:
    """The pythonfmu FMU whose modelDescription and adapter the native FMU starts from: one per
    planet count, structural settings and sources, kept in build/native-templates/ (the
    tunable parameters only change the set-up, so a study over them builds it once)."""
    from gearset_fmu import fmu_hash

    key = hashlib.sha256(json.dumps([fmu_hash(), planets, sorted(structural)]).encode()).hexdigest()[:16]
    path = pyfmu_build.default_build_dir() / "native-templates" / key / "RavigneauxGearset.fmu"
    if not path.is_file():
        try:
            pyfmu_build.build(path, planets, structural)
        except pyfmu_build.BuildError as exc:
            raise NativeBuildError(exc.problems) from None
    return path


def _design_values(iface, items: tuple[str, ...]) -> dict:
    """The tunable design assignments as FMU parameter values (by FMU name), parsed as the
    pythonfmu build parses them."""
    from gearset.params_io import apply_overrides

    names = iface.design_field_names()
    design = apply_overrides(iface.REFERENCE, list(items), names)
    keys = {item.partition("=")[0].strip() for item in items}
    return {name: getattr(design, field) for name, field in names.items() if name in keys or field in keys}


def _documentation(iface, starts: dict, output_torque: float, code_hash: str) -> bytes:
    """documentation/index.html of the pythonfmu FMU's, with the native FMU's starts."""

    class Built:
        @staticmethod
        def all_variables():
            out = []
            for v in iface.all_variables():
                start = output_torque if v.name == "load.output_torque" else starts.get(v.name, v.start)
                out.append(dataclasses.replace(v, start=start))
            return out

    return pyfmu_build.documentation_html(Built, code_hash).encode()


def fmi_include_dir() -> Path:
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def build_native(
    out: Path | None = None,
    planets: int = 3,
    assignments: tuple[str, ...] = (),
    platforms: tuple[str, ...] = tuple(PLATFORMS),
) -> Path:
    """Build and validate the native FMU (default build/RavigneauxGearset_native.fmu) for
    ``planets`` planet pairs with the parameters set by ``assignments`` (``KEY=VALUE``), with
    binaries for ``platforms`` (linux64, win64). Raises NativeBuildError listing every problem."""
    check_assignments(planets, tuple(assignments), platforms)
    design_items, option_texts, _ = split_assignments(tuple(assignments))
    structural, tunable = _split_design_items(design_items)
    out = Path(out) if out is not None else pyfmu_build.default_build_dir() / FMU_NAME
    with tempfile.TemporaryDirectory(prefix="ravigneaux_native_") as tmp:
        tmp = Path(tmp)
        with zipfile.ZipFile(template_fmu(planets, structural)) as z:
            xml_text = z.read("modelDescription.xml").decode()
            code_hash = z.read("resources/model_hash.txt").decode().strip()
            z.extractall(tmp / "python", [n for n in z.namelist() if n.startswith("resources/gearset_fmu/")])
        copy = import_package(
            tmp / "python" / "resources" / "gearset_fmu", f"ravigneaux_native_{code_hash[:16]}"
        )
        iface = copy.interface
        values = {**_design_values(iface, tunable), **_parse_options(iface, option_texts)[0]}
        try:
            model = copy.cosim.CoSimModel(*iface.build_model_inputs(values))
            model.place_static_state()
        except Exception as exc:  # noqa: BLE001 - parameter problems, every one reported
            raise NativeBuildError(getattr(exc, "problems", [f"{type(exc).__name__}: {exc}"])) from None
        # every start exactly (pythonfmu writes 16 digits): the values the set-up ran with; the
        # torque inputs start at the design's static load case, as in the pythonfmu FMU
        starts = {
            v.name: v.start
            for v in iface.parameters() + iface.inputs()
            if v.causality in ("parameter", "input")
        }
        starts.update(values)
        starts["input_flange.tau"] = float(model.design.input_torque)
        starts["output_flange.tau"] = float(model.output_torque_static)
        documentation = _documentation(iface, starts, model.output_torque_static, code_hash)
        entries = {v.name: v.target.partition(".")[2] for v in iface.parameters() if v.target}
        tunable = {v.name for v in iface.parameters() if v.variability == "tunable"}
        slots = _slots_by_fixed_member(copy, values)
        provisional = native_model_description(xml_text, starts, "0")
        args = (slots, entries, tunable, copy.cosim.INPUT_INDEX, model.output_torque_static)
        state = image.state_hash(code_hash, native_sources(), image.variable_table(provisional, *args))
        guid = str(uuid.uuid5(uuid.NAMESPACE_URL, f"ravigneaux-fmu-native:{state}"))
        description = native_model_description(xml_text, starts, guid)
        table = image.variable_table(description, *args)
        headers = tmp / "include"
        headers.mkdir()
        (headers / "gearset_arena.h").write_text(arena.c_header())  # the one layout table's
        (headers / "gearset_native.h").write_text(exports.header())
        (headers / "gearset_setup.h").write_text(exports.setup_header())
        triples = tuple(PLATFORMS[p] for p in platforms)
        try:
            objects = compiled_objects(pyfmu_build.default_build_dir(), code_hash, triples)
            libraries = {
                p: toolchain.link_shared(
                    [objects[PLATFORMS[p]]],
                    [FMI2_C, toolchain.RUNTIME_C],
                    PLATFORMS[p],
                    tmp / toolchain.library_name(PLATFORMS[p], MODEL_IDENTIFIER),
                    [headers, fmi_include_dir()],
                )
                for p in platforms
            }
        except toolchain.ToolchainError as exc:
            raise NativeBuildError([str(exc)]) from None
        out.parent.mkdir(parents=True, exist_ok=True)
        partial = out.with_name(f".{out.name}.{os.getpid()}.partial")
        try:  # written beside and renamed: a process reading ``out`` never sees half an FMU
            with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
                z.writestr("modelDescription.xml", description)
                for platform, library in libraries.items():
                    z.write(library, f"binaries/{platform}/{library.name}")
                z.writestr(
                    "resources/gearset.bin", image.image_bytes(table, (state, code_hash), "{" + guid + "}")
                )
                z.writestr("documentation/index.html", documentation)
            os.replace(partial, out)
        finally:
            partial.unlink(missing_ok=True)
    check_native_fmu(out, platforms)
    return out


def _slots_by_fixed_member(copy, values: dict) -> dict[str, tuple[int, int, int, int]]:
    """Every output's float arena index with s1, s2, r and c fixed (a member's coordinate follows
    which one is): from a model of each, the load case's roles on the other central members."""
    central = copy.interface.CENTRAL
    by_fixed = []
    for fixed in central:
        others = [m for m in central if m != fixed]
        roles = {"load.fixed": fixed, "load.input_member": others[0], "load.output_member": others[1]}
        model = copy.cosim.CoSimModel(*copy.interface.build_model_inputs({**values, **roles}))
        by_fixed.append({**model.real_slots(), **model.integer_slots()})
    return {name: tuple(slots[name] for slots in by_fixed) for name in by_fixed[0]}


def check_native_fmu(path: Path, platforms: tuple[str, ...]) -> None:
    """Fail unless the FMU carries a binary per platform and fmpy's validation finds nothing."""
    from fmpy.validation import validate_fmu

    with zipfile.ZipFile(path) as z:
        names = z.namelist()
    missing = [p for p in platforms if not any(n.startswith(f"binaries/{p}/") for n in names)]
    problems = [f"{path} has no {p} binary" for p in missing]
    problems += [f"fmpy validate: {p}" for p in validate_fmu(str(path))]
    if problems:
        raise NativeBuildError(problems)


def source_files() -> list[Path]:
    """Every file the native FMU is built from: newer ones make it stale."""
    return [*pyfmu_build.source_files(), FMI2_C, toolchain.RUNTIME_C, *NATIVE.glob("*.py")]


def ensure_native(path: Path | None = None) -> Path:
    """Build the native FMU for the default parameters (default: build/RavigneauxGearset_native.fmu)
    if it is missing or older than any of its sources."""
    path = Path(path) if path is not None else pyfmu_build.default_build_dir() / FMU_NAME
    newest = max(p.stat().st_mtime for p in source_files())
    if not path.exists() or path.stat().st_mtime < newest:
        build_native(path)
    return path


def main_native(out: Path | None, planets: int, assignments: tuple[str, ...], platforms=None) -> int:
    """``build_fmu.py --native``: build, validate and say where; every problem on stderr."""
    try:
        path = build_native(out, planets, assignments, tuple(platforms or PLATFORMS))
    except NativeBuildError as exc:
        print(f"error: cannot build the native FMU: {'; '.join(exc.problems)}", file=sys.stderr)
        return 2
    print(f"built and validated {path} (fmpy validate: no problems)")
    return 0


__all__ = ["FMU_NAME", "MODEL_IDENTIFIER", "NativeBuildError", "build_native"]
