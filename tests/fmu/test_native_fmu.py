"""The native FMU: the same numba source compiled ahead of time under a hand-written FMI 2.0
layer. Through fmpy it must give the pythonfmu FMU's outputs bit for bit, carry no Python, keep
each instance's state, and answer every master mistake with a status and a logged reason."""

from __future__ import annotations

import ctypes
import math
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from gearset_native.fmu import MODEL_IDENTIFIER, NativeBuildError, build_native
from harness.fmi.fmu_runner import FMI_OK, ExtractedFmu
from harness.fmi.native import native_assignments

from ..support import RATTLING
from . import output_record

FMI_DISCARD, FMI_ERROR = 2, 3
type_uint, type_double = ctypes.c_uint, ctypes.c_double
#: the co-simulation options output_record's cases start from, besides RATTLING
VARIANTS = {
    "torque": (),
    "motion": ("input_flange.mode=motion",),
    "off": ("cycle.statistics=off",),
}


def _variant(start: dict) -> str:
    if start.get("input_flange.mode") == "motion":
        return "motion"
    return "off" if start.get("cycle.statistics") == "off" else "torque"


CASE_VARIANT = {case: _variant(start) for case, (start, *_rest) in output_record.CASES.items()}


def _assignments(extra: tuple[str, ...] = ()) -> tuple[str, ...]:
    return tuple(f"{k}={v!r}" for k, v in RATTLING.items()) + extra


@pytest.fixture(scope="module")
def native_fmus(tmp_path_factory) -> dict:
    """A native FMU per variant, built for RATTLING's gear data (linux64: what fmpy runs here)."""
    folder = tmp_path_factory.mktemp("native")
    return {
        name: build_native(folder / f"{name}.fmu", assignments=_assignments(extra), platforms=("linux64",))
        for name, extra in VARIANTS.items()
    }


@pytest.fixture(scope="module")
def native(native_fmus):
    extracted = ExtractedFmu(native_fmus["torque"])
    yield extracted
    extracted.cleanup()


@pytest.fixture(scope="module")
def pythonfmu_records(extracted) -> dict:
    return {case: output_record.record(extracted, case) for case in output_record.CASES}


def test_every_output_bit_identical_to_the_pythonfmu_fmu(native_fmus, pythonfmu_records):
    records = {}
    for variant, fmu in native_fmus.items():
        extracted = ExtractedFmu(fmu)
        try:
            for case, wanted in CASE_VARIANT.items():
                if wanted == variant:
                    records[case] = output_record.record(extracted, case)
        finally:
            extracted.cleanup()
    assert set(records) == set(output_record.CASES)
    assert output_record.differences(records, pythonfmu_records) == []
    # the comparison can fail: one output one ulp off in one row is found
    shifted = {case: rows.copy() for case, rows in records.items()}
    shifted["grid"][7, 3] = np.nextafter(shifted["grid"][7, 3], math.inf)
    found = output_record.differences(shifted, pythonfmu_records)
    assert len(found) == 1 and found[0].startswith("grid: 1 cells differ, first at row 7 column 3")


def test_model_description_is_the_pythonfmu_fmus_as_a_native_fmu(native_fmus, built_fmu):
    def variables(fmu):
        with zipfile.ZipFile(fmu) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        rows = []
        for sv in root.find("ModelVariables"):
            element = next(iter(sv))
            rows.append(
                (
                    sv.get("name"),
                    sv.get("valueReference"),
                    sv.get("causality"),
                    sv.get("variability"),
                    sv.get("description"),
                    element.tag,
                    element.get("unit"),
                    element.get("start"),
                )
            )
        return root, rows

    native_root, native_rows = variables(native_fmus["torque"])
    python_root, python_rows = variables(built_fmu)
    cs = native_root.find("CoSimulation")
    assert cs.get("needsExecutionTool") == "false"
    assert cs.get("modelIdentifier") == MODEL_IDENTIFIER
    assert cs.get("canGetAndSetFMUstate") == cs.get("canSerializeFMUstate") == "true"
    assert native_root.get("guid") != python_root.get("guid")
    assert len(native_rows) == len(python_rows)
    for ours, theirs in zip(native_rows, python_rows):
        assert ours[:7] == theirs[:7]
        name, start, python_start = ours[0], ours[7], theirs[7]
        if name in RATTLING:
            assert float(start) == RATTLING[name]
        elif start is not None and theirs[5] == "Real":  # the same default, written to round-trip
            assert float(start) == pytest.approx(float(python_start), rel=1e-15), name
        else:
            assert start == python_start, name


def test_fmpy_validation_and_both_platforms(tmp_path):
    from fmpy.validation import validate_fmu

    fmu = build_native(tmp_path / "both.fmu")
    assert validate_fmu(str(fmu)) == []
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
    assert f"binaries/linux64/{MODEL_IDENTIFIER}.so" in names
    assert f"binaries/win64/{MODEL_IDENTIFIER}.dll" in names
    assert "resources/gearset.bin" in names
    assert not [n for n in names if n.endswith(".py") or "python" in n.lower()]


def _library(native) -> str:
    return str(native.unzip_dir / "binaries" / "linux64" / f"{MODEL_IDENTIFIER}.so")


def _defined(library: str) -> set[str]:
    run = subprocess.run(["nm", "-D", "--defined-only", library], capture_output=True, text=True, check=True)
    return {line.split()[-1].split("@")[0] for line in run.stdout.splitlines() if line.strip()}


def test_the_library_needs_only_libc_and_libm(native):
    library = _library(native)
    run = subprocess.run(
        ["nm", "-D", "--undefined-only", library], capture_output=True, text=True, check=True
    )
    undefined = {line.split()[-1].split("@")[0] for line in run.stdout.splitlines() if line.strip()}
    system = _defined("/lib/x86_64-linux-gnu/libc.so.6") | _defined("/lib/x86_64-linux-gnu/libm.so.6")
    weak = {"__gmon_start__", "_ITM_deregisterTMCloneTable", "_ITM_registerTMCloneTable"}
    assert undefined - weak <= system, undefined - system
    print("nm -D --undefined-only:", " ".join(sorted(undefined)))
    dynamic = subprocess.run(["readelf", "-d", library], capture_output=True, text=True, check=True).stdout
    needed = {line.split("[")[1].rstrip("]") for line in dynamic.splitlines() if "(NEEDED)" in line}
    assert needed <= {"libc.so.6", "libm.so.6"}, needed
    data = open(library, "rb").read()
    assert b"libpython" not in data and b"Py_Initialize" not in data
    # the check can fail: the pythonfmu FMU's library needs libpython
    pythonfmu = subprocess.run(
        ["nm", "-D", "--undefined-only", _pythonfmu_library()], capture_output=True, text=True, check=True
    ).stdout
    assert not {line.split()[-1].split("@")[0] for line in pythonfmu.splitlines() if line.strip()} <= system


def _pythonfmu_library() -> str:
    from pathlib import Path

    import pythonfmu

    return str(next(Path(pythonfmu.__file__).parent.rglob("linux64/*.so")))


#: parameters a master sets before initialisation (over RATTLING, the native FMU's starts here),
#: fixed and tunable, numbers and strings: the
#: gear data, the load, the phasing, a ripple order the built FMU did not use, and (second case)
#: another fixed member and a motion-driven flange. Each changes the set-up the native FMU computes.
SET_BEFORE = (
    {
        **RATTLING, "geometry.module": 2.6e-3, "mesh.k_rb": 2.3e8, "mesh.backlash": 6e-5,
        "mesh.te_amplitude": 3e-6, "mesh.stiffness_ratio": 0.15, "mesh.damping_model": "contact",
        "load.input_torque": 90.0,
        "mesh.phasing": "sequential", "load.input_ripple_amplitude[2]": 4.0, "mesh_frequency": 17000.0,
    },
    {
        **RATTLING, "load.fixed": "c", "load.output_member": "r", "input_flange.mode": "motion",
        "input_flange.w": 40.0, "initial.input_speed": 40.0, "mesh_frequency": 15000.0,
    },
)  # fmt: skip
#: outputs compared: members, a mesh of each family and its cycle statistics, the shaft torques
COMPARED = [
    "s1.phi", "s2.w", "r.a", "c.w", "mesh_phase", "s1a[1].delta", "s2b[2].force", "rb[3].contact",
    "ab[1].te", "rb[1].cycle.max", "s2b[1].cycle.h[1]", "input_flange.shaft_torque",
    "output_flange.shaft_torque", "cycle.count",
]  # fmt: skip


def _run(fmu, name: str, start: dict, steps: int, changes: dict | None = None) -> tuple[list, list]:
    """(COMPARED after each step, the parameters and the calculated output torque read back):
    ``changes`` set halfway."""
    inst = fmu.instance(name)
    try:
        inst.initialize(start)
        h = 2 * math.pi / start["mesh_frequency"] / 16
        rows = []
        for k in range(steps):
            if changes and k == steps // 2:
                inst.set(changes)
            assert inst.step(h) == FMI_OK, inst.messages[-3:]
            rows.append(inst.get(COMPARED))
        read = inst.get([n for n in start if n != "mesh_frequency"] + ["load.output_torque"])
        assert not [m for m in inst.messages if m.status >= FMI_ERROR]
        return rows, read
    finally:
        inst.free()


@pytest.mark.parametrize("start", SET_BEFORE, ids=("gear-data", "fixed-carrier-motion"))
def test_parameters_set_before_initialisation_run_as_in_the_pythonfmu_fmu(start, native, extracted):
    """The set-up runs in the native FMU, compiled from the same source: any parameter a master sets
    before initialisation gives the pythonfmu FMU's run bit for bit."""
    ours = _run(native, "set-before", start, 64)
    theirs = _run(extracted, "set-before", start, 64)
    assert repr(ours) == repr(theirs)  # repr: every bit, NaN equal to NaN
    assert ours[1][-1] != native.variables["load.output_torque"].start or start.get("load.output_member")


def test_a_tunable_change_mid_run_rebuilds_the_model_as_the_pythonfmu_fmu_does(native, extracted):
    start = {**RATTLING, "mesh_frequency": 19000.0}
    # a ripple of order 2 adds a harmonic: the rebuilt model has larger arenas
    changes = {"mesh.te_amplitude": 4e-6, "mesh.damping_ratio": 0.08, "load.input_ripple_amplitude[2]": 3.0}
    ours = _run(native, "tunable", start, 48, changes)
    assert repr(ours) == repr(_run(extracted, "tunable", start, 48, changes))
    unchanged = _run(native, "unchanged", start, 48)[0]
    assert repr(ours[0][:24]) == repr(unchanged[:24]) and ours[0][24][0] != unchanged[24][0]  # it took effect


def test_a_fixed_parameter_is_refused_after_initialisation_and_kept(native):
    inst = native.instance("fixed")
    try:
        inst.initialize({"mesh_frequency": 19000.0})
        dll, c = inst.slave.dll, inst.slave.component
        vr = native.variables["geometry.z_s1"].valueReference
        assert dll.fmi2SetInteger(c, (type_uint * 1)(vr), 1, (ctypes.c_int * 1)(20)) == FMI_ERROR
        message = inst.messages[-1].message
        assert (
            "set geometry.z_s1 = 20 rejected: a fixed parameter cannot change after initialisation" in message
        )
        assert "(it stays 18;" in message
        vr = native.variables["mesh.damping_model"].valueReference
        text = (ctypes.c_char_p * 1)(b"contact")
        assert dll.fmi2SetString(c, (type_uint * 1)(vr), 1, text) == FMI_ERROR
        assert "set mesh.damping_model = 'contact' rejected" in inst.messages[-1].message
        assert inst.get(["geometry.z_s1", "mesh.damping_model"]) == [18, "viscous"]
        assert inst.step(1e-5) == FMI_OK
        vr = native.variables["load.output_torque"].valueReference
        assert dll.fmi2SetReal(c, (type_uint * 1)(vr), 1, (type_double * 1)(1.0)) == FMI_ERROR
        assert "load.output_torque is a calculated parameter and cannot be set" in inst.messages[-1].message
        assert inst.get(["load.output_torque"])[0] == pytest.approx(178.125, rel=1e-12)
    finally:
        inst.free()


def test_bad_steps_are_discarded_with_their_reason(native):
    inst = native.instance("steps")
    try:
        inst.initialize({})
        h = 1e-5
        assert inst.step(h) == FMI_OK
        saved = inst.get(["s1.w", "mesh_phase"])
        inst.time = 0.0  # behind the FMU's time
        assert inst.step(h) == FMI_DISCARD
        assert (
            "currentCommunicationPoint = 0 s is behind the FMU's time 1.0000000000000001e-05 s"
            in inst.messages[-1].message
        )
        inst.time = h
        assert (
            inst.step(-h) == FMI_DISCARD
            and "communication step -1.0000000000000001e-05 s: must be > 0" in inst.messages[-1].message
        )
        inst.set({"input_flange.tau": math.nan, "mesh_frequency": -5.0})
        assert inst.step(h) == FMI_DISCARD
        message = inst.messages[-1].message
        assert (
            "input input_flange.tau = nan is not finite" in message
            and "input mesh_frequency = -5: must be >= 0" in message
        )
        assert inst.get(["s1.w", "mesh_phase"]) == saved  # nothing changed
        inst.set({"input_flange.tau": 150.0, "mesh_frequency": 19000.0})
        assert inst.step(h) == FMI_OK
    finally:
        inst.free()


def test_states_continue_bit_for_bit_and_a_foreign_state_is_refused(native, native_fmus):
    outputs = ["s2b[1].delta", "mesh_phase", "c.a", "s1a[2].cycle.max"]
    inst = native.instance("states")
    other = ExtractedFmu(native_fmus["motion"])
    foreign = other.instance("foreign")
    try:
        inst.initialize({"mesh_frequency": 19000.0})
        h = 2 * math.pi / 19000.0 / 27.7
        for _ in range(40):
            assert inst.step(h) == FMI_OK
        state, t_saved = inst.get_state(), inst.time
        data = inst.serialize(state)
        ahead = [inst.step(h) for _ in range(60)]
        wanted = inst.get(outputs)
        assert set(ahead) == {FMI_OK}
        inst.set_state(state)
        inst.time = t_saved
        for _ in range(60):
            assert inst.step(h) == FMI_OK
        assert inst.get(outputs) == wanted
        restored = inst.deserialize(data)
        inst.set_state(restored)
        inst.time = t_saved
        for _ in range(60):
            assert inst.step(h) == FMI_OK
        assert inst.get(outputs) == wanted
        inst.slave.freeFMUstate(restored)
        inst.slave.freeFMUstate(state)
        # another set-up's state: the motion-driven FMU has the same arena sizes, another model
        foreign.initialize({})
        alien = foreign.serialize(foreign.get_state())
        assert len(alien) == len(data)
        pointer = ctypes.c_void_p()
        buffer = (ctypes.c_char * len(alien)).from_buffer_copy(alien)
        status = inst.slave.dll.fmi2DeSerializeFMUstate(
            inst.slave.component, buffer, len(alien), ctypes.byref(pointer)
        )
        assert status == FMI_ERROR
        assert "saved by another model" in inst.messages[-1].message
        garbage = (ctypes.c_char * 100)()
        status = inst.slave.dll.fmi2DeSerializeFMUstate(
            inst.slave.component, garbage, 100, ctypes.byref(pointer)
        )
        assert status == FMI_ERROR and "not a serialized state" in inst.messages[-1].message
        assert inst.get(outputs) == wanted  # the instance kept its state
    finally:
        inst.free()
        foreign.free()
        other.cleanup()


def test_bad_gear_data_fails_the_build_with_every_problem(tmp_path):
    with pytest.raises(NativeBuildError) as failure:
        build_native(
            tmp_path / "bad.fmu",
            assignments=("mesh.backlash=-1e-4", "mesh.damping_ratio=-0.5"),
            platforms=("linux64",),
        )
    text = "; ".join(failure.value.problems)
    assert "backlash" in text and "-0.0001" in text and "damping_ratio" in text
    with pytest.raises(NativeBuildError) as failure:
        build_native(
            tmp_path / "bad.fmu",
            assignments=("cycle.statistics=sometimes", "no.such=1", "solver.steps_per_mesh_period=x"),
            platforms=("linux64",),
        )
    problems = failure.value.problems
    assert any("no.such" in p for p in problems) and not (tmp_path / "bad.fmu").exists()


def _fmutool_errors(fmu) -> list[str]:
    # the toolbox's own command, run by this interpreter (the venv need not be on PATH)
    command = [sys.executable, "-m", "fmu_manipulation_toolbox", "-input", str(fmu), "-check"]
    run = subprocess.run(command, capture_output=True, text=True)
    return [line for line in (run.stdout + run.stderr).splitlines() if line.startswith("ERROR")]


def test_fmu_manipulation_toolbox_finds_no_problem(native_fmus, built_fmu, tmp_path):
    assert _fmutool_errors(native_fmus["torque"]) == []
    assert _fmutool_errors(built_fmu) == []
    # the check can fail: a start value on a calculated output is against FMI 2.0
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(native_fmus["torque"]) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'<Real unit="rad" />', b'<Real start="1.0" unit="rad" />', 1)
            dst.writestr(item, data)
    assert any("a start value is not allowed" in line for line in _fmutool_errors(broken))


def _setter(inst, kind: str, value):
    """The library's fmi2Set<kind> and ``value`` as its one-element array (no fmpy check)."""
    dll = inst.slave.dll
    if kind == "Real":
        return dll.fmi2SetReal, (type_double * 1)(value)
    if kind == "Integer":
        return dll.fmi2SetInteger, (ctypes.c_int * 1)(value)
    return dll.fmi2SetString, (ctypes.c_char_p * 1)(value.encode())


#: the parameter mistakes the pythonfmu FMU's tests try (test_fmu_runtime, test_fmu_host_safety)
MISTAKES = (
    {"mesh.damping_ratio": -1.0, "geometry.z_r": 80, "mesh.k_s1a": 0.0},
    {"mesh.backlash": -1e-5},
    {"cycle.statistics": "sometimes", "input_flange.shaft_stiffness": -1.0},
)


@pytest.mark.parametrize("mistake", MISTAKES, ids=lambda m: ",".join(m))
def test_the_pythonfmu_fmus_parameter_mistakes_give_the_same_problems(mistake, extracted, native, tmp_path):
    inst = extracted.instance("mistake")
    try:
        inst.initialize(mistake)
        logged = {m.message for m in inst.messages if m.status == FMI_ERROR}
        assert inst.step(1e-5) == FMI_DISCARD
    finally:
        inst.free()
    assert logged
    # the native FMU runs the same checks at initialisation: the same problems, every one, and the
    # same refusal to step
    run = native.instance("mistakes")
    try:
        run.initialize(mistake)
        assert {m.message for m in run.messages if m.status == FMI_ERROR} == logged
        assert run.step(1e-5) == FMI_DISCARD
        assert "doStep refused: invalid parameters" in run.messages[-1].message
    finally:
        run.free()
    # and a build for those values lists them before building anything
    with pytest.raises(NativeBuildError) as failure:
        build_native(
            tmp_path / "mistake.fmu", assignments=native_assignments(mistake), platforms=("linux64",)
        )
    assert set(failure.value.problems) == logged


def test_master_mistakes_are_logged_errors_and_change_nothing(native):
    outputs = ["s2b[1].delta", "s1.w", "mesh_phase"]
    h = 2 * math.pi / 19000.0 / 8

    def steps(inst, n):
        rows = []
        for _ in range(n):
            assert inst.step(h) == FMI_OK
            rows.append(inst.get(outputs))
        return rows

    clean = native.instance("clean")
    clean.initialize({"mesh_frequency": 19000.0})
    reference = steps(clean, 16)
    clean.free()
    inst = native.instance("mistakes")
    dll, c = inst.slave.dll, inst.slave.component
    assert dll.fmi2DoStep(c, 0.0, h, 1) == FMI_ERROR  # before initialisation
    assert "fmi2DoStep is not allowed in instantiated" in inst.messages[-1].message
    inst.initialize({"mesh_frequency": 19000.0})
    first = steps(inst, 4)
    one = type_uint * 1
    value = (type_double * 1)()
    v = native.variables

    def ref(name):
        return one(v[name].valueReference)

    real, integer = (type_double * 1), (ctypes.c_int * 1)
    calls = [
        (dll.fmi2GetReal(c, one(10**6), 1, value), "no Real variable with value reference 1000000"),
        (dll.fmi2SetReal(c, ref("geometry.z_s1"), 1, real(30.0)), "no Real variable"),
        (dll.fmi2SetInteger(c, ref("mesh.backlash"), 1, integer(1)), "no Integer variable"),
        (dll.fmi2SetReal(c, ref("s1.w"), 1, real(5.0)), "s1.w is an output and cannot be set"),
        (dll.fmi2GetString(c, ref("s1.w"), 1, (ctypes.c_char_p * 1)()), "no String variable"),
        (dll.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment is not allowed in step mode"),
        (dll.fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode is not allowed in step mode"),
        (dll.fmi2SetFMUstate(c, None), "no state given"),
    ]
    for status, fragment in calls:
        assert status == FMI_ERROR
        assert any(fragment in m.message for m in inst.messages), fragment
    second = steps(inst, 12)
    inst.free()
    assert first + second == reference


def test_instantiation_mistakes_return_null_with_a_logged_reason(native, tmp_path):
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    inst = native.instance("probe")
    dll = inst.slave.dll
    seen = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(
        lambda env, name, status, category, message: seen.append(message)
    )
    callbacks.allocateMemory = inst._callbacks.allocateMemory
    callbacks.freeMemory = inst._callbacks.freeMemory
    guid = native.description.guid.encode()
    resources = (native.unzip_dir / "resources").as_uri().encode()
    dll.fmi2Instantiate.restype = ctypes.c_void_p
    model_exchange, co_simulation = 0, 1
    cases = [
        (model_exchange, guid, resources, b"Co-Simulation only"),
        (co_simulation, b"{00000000-0000-0000-0000-000000000000}", resources, b"GUID does not match"),
        (co_simulation, guid, (tmp_path / "nowhere").as_uri().encode(), b"cannot read resources/gearset.bin"),
    ]
    for kind, wanted_guid, location, fragment in cases:
        seen.clear()
        handle = dll.fmi2Instantiate(b"x", kind, wanted_guid, location, ctypes.byref(callbacks), 0, 0)
        assert handle is None
        assert any(fragment in m for m in seen), (fragment, seen)
    corrupt = tmp_path / "corrupt"
    corrupt.mkdir()
    (corrupt / "gearset.bin").write_bytes(
        (native.unzip_dir / "resources" / "gearset.bin").read_bytes()[:5000]
    )
    seen.clear()
    assert (
        dll.fmi2Instantiate(b"x", 1, guid, corrupt.as_uri().encode(), ctypes.byref(callbacks), 0, 0) is None
    )
    assert any(b"truncated or corrupt" in m for m in seen)
    dll.fmi2FreeInstance(None)  # a no-op, not a crash
    inst.free()


def test_the_kernel_state_in_a_saved_state_reads_alike_from_both_fmus(native, extracted):
    from harness.fmi.states import kernel_state

    states = []
    for fmu in (native, extracted):
        inst = fmu.instance("kernel-state")
        try:
            inst.initialize({**RATTLING, "mesh_frequency": 19000.0})
            before = kernel_state(inst.serialize(inst.get_state()))
            for _ in range(37):
                assert inst.step(2 * math.pi / 19000.0 / 27.7) == FMI_OK
            states.append(
                (before, kernel_state(inst.serialize(inst.get_state())), inst.get(["s1.w", "mesh_phase"]))
            )
        finally:
            inst.free()
    (nb, native_state, native_out), (pb, python_state, python_out) = states
    assert nb == pb and native_state == python_state and len(native_state) % 2 == 1 and len(native_state) > 2
    assert native_state[-1] == native_out[1]  # the state's last entry is the mesh phase output
    assert native_state != nb


def test_a_missing_cross_compiler_is_said_before_anything_is_built(tmp_path, monkeypatch):
    import shutil

    from gearset_native import toolchain

    which = shutil.which
    monkeypatch.setattr(toolchain.shutil, "which", lambda name: None if "mingw" in name else which(name))
    with pytest.raises(NativeBuildError) as failure:
        build_native(tmp_path / "x.fmu", assignments=("mesh.backlash=-1",))
    problems = failure.value.problems
    assert any("gcc-mingw-w64-x86-64" in p and "--platform" in p for p in problems)
    assert any("backlash = -1.0" in p for p in problems)  # listed together
    assert not list(tmp_path.iterdir())
    # the linux64 binary alone needs no cross compiler
    assert build_native(tmp_path / "linux.fmu", platforms=("linux64",)).is_file()


def test_outputs_in_initialization_mode_reset_and_two_instances_match_the_pythonfmu_fmu(
    native_fmus, extracted
):
    """Outputs read in Initialization Mode are the start's (and follow an input set then), two
    instances in one process are independent, and reset starts afresh: in both FMUs alike."""
    names = ["input_flange.shaft_torque", "s2b[1].delta", "s1.w", "cycle.count"]
    start = {**RATTLING, "input_flange.mode": "motion", "input_flange.phi": 1e-4}
    motion = ExtractedFmu(native_fmus["motion"])

    def story(fmu) -> list:
        a, b = fmu.instance("a"), fmu.instance("b")
        try:
            a.slave.setupExperiment(startTime=0.0)
            a.slave.enterInitializationMode()
            a.set(start)
            early = a.get(names)
            a.set({"input_flange.phi": 2e-4})
            later = a.get(names)
            a.slave.exitInitializationMode()
            rows = [early, later, a.get(names)]
            b.initialize({**start, "input_flange.w": 50.0})
            for _ in range(24):
                assert a.step(1e-5) == FMI_OK and b.step(1e-5) == FMI_OK
                rows += [a.get(names), b.get(names)]
            a.reset()
            a.initialize(start)
            for _ in range(24):
                assert a.step(1e-5) == FMI_OK
                rows.append(a.get(names))
            return rows
        finally:
            a.free()
            b.free()

    try:
        native_rows = story(motion)
    finally:
        motion.cleanup()
    python_rows = story(extracted)
    assert native_rows == python_rows
    assert (
        native_rows[0][0] != 0.0
        and native_rows[1][0] != native_rows[0][0]
        and native_rows[1] == native_rows[2]
    )
    assert native_rows[-1] != native_rows[-2] and native_rows[3] != native_rows[4]  # it moved; a and b differ


@pytest.fixture(scope="module")
def four_planet_fmu(tmp_path_factory):
    """A native FMU with outputs for four planet pairs (z_s1 = 19 assembles evenly with four)."""
    folder = tmp_path_factory.mktemp("four")
    return build_native(folder / "four.fmu", planets=4, assignments=("z_s1=19",), platforms=("linux64",))


def test_a_four_planet_native_fmu_declares_and_steps_its_meshes(four_planet_fmu):
    extracted = ExtractedFmu(four_planet_fmu)
    try:
        assert "s2b[4].delta" in extracted.variables and "s2b[5].delta" not in extracted.variables
        inst = extracted.instance("four")
        inst.initialize({"geometry.n_planets": 4, "geometry.z_s1": 19})
        for _ in range(10):
            assert inst.step(1e-5) == FMI_OK
        assert all(math.isfinite(x) for x in inst.get(["s2b[4].delta", "ab[4].force"]))
        inst.free()
    finally:
        extracted.cleanup()


def test_the_c_layer_compiles_without_a_warning(tmp_path):
    from gearset import arena
    from gearset_native import exports
    from gearset_native.fmu import FMI2_C, fmi_include_dir

    (tmp_path / "gearset_arena.h").write_text(arena.c_header())
    (tmp_path / "gearset_native.h").write_text(exports.header())
    (tmp_path / "gearset_setup.h").write_text(exports.setup_header())
    flags = [
        "-std=c11",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-O2",
        "-c",
        f"-I{tmp_path}",
        f"-I{fmi_include_dir()}",
    ]
    for compiler in ("cc", "x86_64-w64-mingw32-gcc"):
        if shutil.which(compiler) is None:
            continue
        run = subprocess.run(
            [compiler, *flags, str(FMI2_C), "-o", str(tmp_path / "fmi2.o")], capture_output=True, text=True
        )
        assert run.returncode == 0, (compiler, run.stderr)


def test_a_state_of_a_model_with_other_arenas_is_refused_everywhere(native, four_planet_fmu):
    four = ExtractedFmu(four_planet_fmu)
    a, b = native.instance("three"), four.instance("four")
    try:
        a.initialize({})
        b.initialize({"geometry.n_planets": 4, "geometry.z_s1": 19})
        assert b.step(1e-5) == FMI_OK
        other = b.get_state()  # four planets: larger arenas
        dll, c = a.slave.dll, a.slave.component
        assert dll.fmi2SetFMUstate(c, other) == FMI_ERROR
        assert "saved by another model" in a.messages[-1].message
        pointer = ctypes.c_void_p(other.value if hasattr(other, "value") else other)
        assert dll.fmi2GetFMUstate(c, ctypes.byref(pointer)) == FMI_ERROR
        assert "belongs to another model" in a.messages[-1].message
        size = ctypes.c_size_t()
        assert dll.fmi2SerializedFMUstateSize(c, other, ctypes.byref(size)) == FMI_OK
        buffer = (ctypes.c_char * size.value)()
        assert dll.fmi2SerializeFMUstate(c, other, buffer, size.value) == FMI_ERROR
        assert a.step(1e-5) == FMI_OK  # unharmed
        b.slave.freeFMUstate(other)
    finally:
        a.free()
        b.free()
        four.cleanup()
