"""Parameter sets as JSON (SI units) and ``key=value`` overrides, with every problem reported."""

from __future__ import annotations

import dataclasses
import json
import math
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .errors import ParameterError
from .presets import DESIGN_CLASSES, MeshStudy

FORMAT = "ravigneaux-fmu/parameters/1"
#: structured names of RavigneauxDesign fields (``mesh.backlash`` -> ``backlash``), such as an
#: FMU's parameter names; a key with a dot is looked up here (see gearset_fmu.interface)
Aliases = Mapping[str, str]


def design_to_dict(design: MeshStudy) -> dict[str, Any]:
    return {
        "format": FORMAT,
        "design": type(design).__name__,
        "units": "SI",
        "parameters": dataclasses.asdict(design),
    }


def design_from_dict(data: dict[str, Any], aliases: Aliases | None = None) -> MeshStudy:
    problems = []
    if data.get("format") != FORMAT:
        problems.append(f"format = {data.get('format')!r}: expected {FORMAT!r}")
    cls = DESIGN_CLASSES.get(data.get("design", ""))
    if cls is None:
        problems.append(f"design = {data.get('design')!r}: one of {', '.join(DESIGN_CLASSES)}")
    if problems:
        raise ParameterError(problems, "parameter file")
    values = data.get("parameters", {})
    if not isinstance(values, dict):
        raise ParameterError([f"parameters = {values!r}: must be a JSON object"], "parameter file")
    values, problems = _field_names(cls, values, aliases)
    if problems:
        raise ParameterError(problems, "parameter file")
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ParameterError(
            [f"unknown parameter {k!r} for {cls.__name__}" for k in unknown], "parameter file"
        )
    return cls(**values)


def save_design(design: MeshStudy, path: str | Path) -> None:
    Path(path).write_text(json.dumps(design_to_dict(design), indent=2) + "\n")


def load_design(path: str | Path, aliases: Aliases | None = None) -> MeshStudy:
    """The design in a parameter file; a missing, unreadable, empty, malformed or non-object file
    is a ParameterError that names the file and what is wrong with it."""
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(
            [f"{path}: cannot be read ({getattr(exc, 'strerror', None) or exc})"], "parameter file"
        ) from exc
    if not text.strip():
        raise ParameterError([f"{path}: the file is empty"], "parameter file")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ParameterError(
            [f"{path}: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"], "parameter file"
        ) from exc
    if not isinstance(data, dict):
        kind = type(data).__name__
        raise ParameterError([f"{path}: must hold a JSON object, not a JSON {kind}"], "parameter file")
    return design_from_dict(data, aliases)


def _field_names(
    cls: type, values: dict[str, Any], aliases: Aliases | None
) -> tuple[dict[str, Any], list[str]]:
    """``values`` keyed by design field, with the FMU's structured names (``mesh.backlash``)
    translated; FMU names that configure the co-simulation rather than the design are problems."""
    if "." not in "".join(values):
        return values, []
    from .presets import RavigneauxDesign

    fields = dict(aliases or {}) if issubclass(cls, RavigneauxDesign) else {}
    out, problems = {}, []
    for key, value in values.items():
        if key in fields:
            out[fields[key]] = value
        elif "." in key:
            problems.append(
                f"{key!r}: not a design parameter of {cls.__name__} (FMU names known here: "
                f"{', '.join(fields) or 'none'})"
            )
        else:
            out[key] = value
    return out, problems


def _parse(text: str, annotation: Any) -> Any:
    """Parse ``text`` as the field type (int, float, str, bool, or Optional of those)."""
    args = typing.get_args(annotation)
    if isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is typing.Union:
        if text.strip().lower() in ("none", "null", ""):
            return None
        annotation = next(a for a in args if a is not type(None))
    if annotation is bool:
        if text.lower() in ("1", "true", "yes", "on"):
            return True
        if text.lower() in ("0", "false", "no", "off"):
            return False
        raise ValueError("expected true or false")
    if annotation is int:
        return int(text)
    if annotation is float:
        value = float(text)
        if not math.isfinite(value):
            return value  # reported by the design's own validation, with its name
        return value
    return text


def apply_overrides(design: MeshStudy, assignments: list[str], aliases: Aliases | None = None) -> MeshStudy:
    """Apply ``key=value`` assignments to a design; all bad ones are reported together."""
    fields = {f.name: f for f in dataclasses.fields(design)}
    hints = typing.get_type_hints(type(design))  # resolves the postponed annotations
    changes, problems = {}, []
    for item in assignments:
        key, sep, text = item.partition("=")
        key = key.strip()
        if sep and "." in key:  # an FMU name, e.g. mesh.backlash
            translated, wrong = _field_names(type(design), {key: text}, aliases)
            problems += wrong
            if wrong:
                continue
            key = next(iter(translated))
        if not sep:
            problems.append(f"{item!r}: expected key=value")
        elif key not in fields:
            problems.append(
                f"{key!r}: no such parameter of {type(design).__name__} (known: {', '.join(fields)})"
            )
        else:
            try:
                changes[key] = _parse(text.strip(), hints[key])
            except (ValueError, StopIteration) as exc:
                problems.append(f"{key} = {text!r}: {exc}")
    if problems:
        raise ParameterError(problems, "overrides")
    return dataclasses.replace(design, **changes)
