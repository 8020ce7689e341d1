"""The built FMU: a complete, valid modelDescription, documentation, reproducible builds."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
import zipfile

from fmpy.validation import validate_fmu


def _xml(fmu) -> ET.Element:
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def test_fmpy_validate_finds_no_problems_and_would_find_a_broken_description(built_fmu, tmp_path):
    assert validate_fmu(str(built_fmu)) == []
    # the same FMU with one Real's unit undeclared: the validation must say no
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(built_fmu) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.decode().replace('unit="N.m"', 'unit="N.mm"', 1).encode()
            dst.writestr(item, data)
    assert validate_fmu(str(broken)), "a unit that is not defined passed the validation"


def test_model_description_is_complete(built_fmu):
    root = _xml(built_fmu)
    cs = root.find("CoSimulation").attrib
    for flag in ("canHandleVariableCommunicationStepSize", "canGetAndSetFMUstate", "canSerializeFMUstate"):
        assert cs[flag] == "true"
    units = {u.get("name") for u in root.find("UnitDefinitions")}
    assert {"rad", "rad/s", "rad/s2", "N.m", "N", "m", "s", "Hz"} <= units
    rpm = root.find("UnitDefinitions/Unit[@name='rad/s']/DisplayUnit[@name='rpm']")
    assert rpm is not None and abs(float(rpm.get("factor")) - 60 / (2 * 3.141592653589793)) < 1e-12
    variables = root.find("ModelVariables").findall("ScalarVariable")
    for sv in variables:
        real = sv.find("Real")
        if real is not None:
            assert real.get("unit") in units, sv.get("name")
            assert sv.get("description"), sv.get("name")
    outputs = [i for i, sv in enumerate(variables, 1) if sv.get("causality") == "output"]
    listed = [int(u.get("index")) for u in root.find("ModelStructure/Outputs")]
    assert listed == outputs
    initial = [int(u.get("index")) for u in root.find("ModelStructure/InitialUnknowns")]
    assert initial == sorted(initial) and set(outputs) <= set(initial)
    assert root.find("DefaultExperiment").get("stepSize")
    names = {sv.get("name") for sv in variables}
    for required in (
        "mesh_frequency",
        "input_flange.tau",
        "output_flange.tau",
        "input_flange.phi",
        "s1.phi",
        "s2.w",
        "c.a",
        "s2b[1].delta",
        "s2b[1].force",
        "s2b[1].contact",
        "s2b[1].delta_bar",
        "mesh_phase",
        "input_flange.shaft_torque",
        "model_hash",
        "status_message",
    ):
        assert required in names
    fixed = {sv.get("name") for sv in variables if sv.get("variability") == "fixed"}
    tunable = {sv.get("name") for sv in variables if sv.get("variability") == "tunable"}
    assert {"geometry.n_planets", "geometry.z_r", "load.fixed", "excitation.mode"} <= fixed
    assert {"mesh.backlash", "mesh.stiffness_ratio", "mesh.te_amplitude", "mesh.damping_ratio"} <= tunable


def test_documentation_and_requirements_are_bundled(built_fmu):
    with zipfile.ZipFile(built_fmu) as z:
        docs = z.read("documentation/index.html").decode()
        requirements = z.read("resources/requirements.txt").decode()
        names = z.namelist()
    root = _xml(built_fmu)
    for sv in root.find("ModelVariables").findall("ScalarVariable"):
        # each variable's row states what the model description declares
        kind = next(child.tag for child in sv)
        cells = (f"<code>{sv.get('name')}</code>", sv.get("causality"), sv.get("variability"), kind)
        row = "</td><td>".join(cells) + "</td>"
        assert row in docs, sv.get("name")
    assert "numpy" in requirements
    assert "resources/gearset/kernel.py" in names and not any("__pycache__" in n for n in names)


def test_the_build_is_not_part_of_the_model(built_fmu, tmp_path):
    """build.py is neither bundled nor hashed: a change to the build or to the documentation it
    writes leaves the model hash (and with it the GUID and the kernel cache folder) alone, while
    a change to code the FMU runs does not."""
    import shutil

    from gearset.report import model_hash
    from gearset_fmu import ADAPTER_DIR, BUILD_ONLY, fmu_hash

    with zipfile.ZipFile(built_fmu) as z:
        names = z.namelist()
        bundled_hash = z.read("resources/model_hash.txt").decode().strip()
    assert "resources/gearset_fmu/cosim.py" in names
    assert not any(n.startswith("resources/gearset_fmu/") and n.endswith("build.py") for n in names)
    assert bundled_hash == fmu_hash()
    copy = shutil.copytree(
        ADAPTER_DIR, tmp_path / "gearset_fmu", ignore=shutil.ignore_patterns("__pycache__")
    )
    build = copy / "build.py"
    build.write_text(build.read_text().replace("Purely torsional model", "A purely torsional model"))
    assert model_hash(copy, exclude=BUILD_ONLY) == fmu_hash()
    cosim = copy / "cosim.py"
    cosim.write_text(cosim.read_text() + "\n# any change to code the FMU runs\n")
    assert model_hash(copy, exclude=BUILD_ONLY) != fmu_hash()


def test_building_twice_gives_the_same_model_description(built_fmu, tmp_path):
    from gearset_fmu import build as build_fmu

    again = build_fmu.build(tmp_path / "again.fmu")

    def text(fmu):
        with zipfile.ZipFile(fmu) as z:
            xml = z.read("modelDescription.xml").decode()
        return re.sub(r'generationDateAndTime="[^"]*"', "", xml)

    assert text(again) == text(built_fmu)
