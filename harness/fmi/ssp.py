"""SSP 1.0 archives (SystemStructure.ssd plus the FMUs in resources/) written and read with an
XML library: one parameter set per component, Real and String connectors, Jacobi connections."""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from harness.fmi.system import Component, CoSimSystem

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)

#: one name for the parameter sets of all components: Ecos applies a set by name at init
PARAMETER_SET = "parameters"


def _tag(prefix: str, name: str) -> str:
    return f"{{{NS[prefix]}}}{name}"


def _value_element(parent: ET.Element, value: Any) -> None:
    if isinstance(value, str):
        ET.SubElement(parent, _tag("ssv", "String"), value=value)
    elif isinstance(value, bool):
        ET.SubElement(parent, _tag("ssv", "Boolean"), value="true" if value else "false")
    elif isinstance(value, int):
        ET.SubElement(parent, _tag("ssv", "Integer"), value=str(value))
    else:
        ET.SubElement(parent, _tag("ssv", "Real"), value=repr(float(value)))


def system_structure(system: CoSimSystem, name: str, stop_time: float | None = None) -> bytes:
    """The SystemStructure.ssd of ``system``; each FMU is referenced as resources/<file name>."""
    root = ET.Element(_tag("ssd", "SystemStructureDescription"), version="1.0", name=name)
    elements = ET.SubElement(ET.SubElement(root, _tag("ssd", "System"), name=name), _tag("ssd", "Elements"))
    for comp in system.components:
        element = ET.SubElement(
            elements,
            _tag("ssd", "Component"),
            name=comp.name,
            type="application/x-fmu-sharedlibrary",
            source=f"resources/{comp.fmu.name}",
        )
        connectors = ET.SubElement(element, _tag("ssd", "Connectors"))
        for kind, names in (("input", system.inputs(comp.name)), ("output", comp.outputs)):
            for var in names:
                connector = ET.SubElement(connectors, _tag("ssd", "Connector"), name=var, kind=kind)
                ET.SubElement(connector, _tag("ssc", "Real"))
        values = ET.SubElement(
            ET.SubElement(
                ET.SubElement(element, _tag("ssd", "ParameterBindings")), _tag("ssd", "ParameterBinding")
            ),
            _tag("ssd", "ParameterValues"),
        )
        pset = ET.SubElement(values, _tag("ssv", "ParameterSet"), version="1.0", name=PARAMETER_SET)
        params = ET.SubElement(pset, _tag("ssv", "Parameters"))
        for key, value in comp.start_values.items():
            _value_element(ET.SubElement(params, _tag("ssv", "Parameter"), name=key), value)
    connections = ET.SubElement(root.find("ssd:System", NS), _tag("ssd", "Connections"))
    for (a, x), (b, y) in system.connections:
        ET.SubElement(
            connections,
            _tag("ssd", "Connection"),
            startElement=a,
            startConnector=x,
            endElement=b,
            endConnector=y,
        )
    if stop_time is not None:
        ET.SubElement(
            root, _tag("ssd", "DefaultExperiment"), startTime="0.0", stopTime=repr(float(stop_time))
        )
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def write_ssp(path: str | Path, system: CoSimSystem, name: str, stop_time: float | None = None) -> Path:
    """The SSP archive of ``system``: SystemStructure.ssd and resources/<FMU files>."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", system_structure(system, name, stop_time))
        for fmu in {c.fmu for c in system.components}:
            z.write(fmu, f"resources/{fmu.name}")
    return path


def _parse_value(element: ET.Element) -> Any:
    kind = element.tag.rpartition("}")[2]
    text = element.get("value")
    if kind == "Real":
        return float(text)
    if kind == "Integer":
        return int(text)
    if kind == "Boolean":
        return text == "true"
    return text


def read_ssp(path: str | Path, extract_to: str | Path) -> CoSimSystem:
    """The system of an SSP archive, its FMUs extracted into ``extract_to``."""
    path, extract_to = Path(path).resolve(), Path(extract_to)
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
        components = []
        for element in root.iterfind("ssd:System/ssd:Elements/ssd:Component", NS):
            source = element.get("source")
            fmu = Path(z.extract(source, extract_to)).resolve()
            start = {
                p.get("name"): _parse_value(p[0])
                for p in element.iterfind(".//ssv:Parameters/ssv:Parameter", NS)
            }
            outputs = tuple(
                c.get("name")
                for c in element.iterfind("ssd:Connectors/ssd:Connector", NS)
                if c.get("kind") == "output"
            )
            components.append(Component(element.get("name"), fmu, start, outputs))
    connections = tuple(
        ((c.get("startElement"), c.get("startConnector")), (c.get("endElement"), c.get("endConnector")))
        for c in root.iterfind("ssd:System/ssd:Connections/ssd:Connection", NS)
    )
    return CoSimSystem(tuple(components), connections, ssp=path)
