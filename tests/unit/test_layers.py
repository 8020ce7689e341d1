"""The layers keep to their lanes, read from the sources: what each package may import."""

from __future__ import annotations

import ast
from pathlib import Path

from ..support import ROOT

PHYSICS = ROOT / "fmu_src" / "gearset"
ADAPTER = ROOT / "fmu_src" / "gearset_fmu"
FMI_AND_PLOTS = ("pythonfmu", "fmpy", "matplotlib", "libcosimpy", "ecospy")


def _imports(path: Path) -> list[tuple[str, bool]]:
    """(imported module, at module level) for every import in ``path``; relative ones as '.'."""
    tree = ast.parse(path.read_text())
    top = {id(node) for node in tree.body}
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(alias.name, id(node) in top) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            out.append(("." * node.level + (node.module or ""), id(node) in top))
    return out


def test_the_physics_imports_nothing_of_fmi_plots_the_adapter_or_the_harness():
    for path in PHYSICS.rglob("*.py"):
        for name, _ in _imports(path):
            root = name.split(".")[0]
            assert root not in (*FMI_AND_PLOTS, "gearset_fmu", "harness"), (path.name, name)


def test_the_adapter_binds_to_the_physics_at_import_time_only():
    """Inside an FMU the slave points ``gearset`` at the FMU's own copy only while the adapter is
    imported; a gearset import inside a function would find the host's."""
    for path in ADAPTER.glob("*.py"):
        if path.name == "build.py":  # build time, never loaded inside an FMU
            continue
        for name, at_top in _imports(path):
            if name.split(".")[0] == "gearset":
                assert at_top, (path.name, name)
            assert name.split(".")[0] not in ("harness", *FMI_AND_PLOTS), (path.name, name)


def test_no_package_code_edits_sys_path():
    for folder in (PHYSICS, ADAPTER, ROOT / "harness"):
        for path in folder.rglob("*.py"):
            assert "sys.path.insert" not in path.read_text() and "sys.path.append" not in path.read_text(), (
                path
            )
