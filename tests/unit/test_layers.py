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


#: The harness, bottom up: a module may import from its own unit or a lower layer only (at module
#: level or inside a function), so no two units depend on each other. A unit is a subpackage or
#: a top-level module of ``harness``.
HARNESS_LAYERS = (
    {"harness", "numerics", "intervals", "examples_path"},
    {"results", "progress"},
    {"fmi", "hbm"},
    {"cluster", "drivetrain"},
    {"sweeps"},
    {"comparison", "params_report"},
    {"paper", "docs_findings"},
    {"maps"},
    {"bench", "docs_pages", "doc_pictures"},
    {"cli_checks"},
    {"cli"},
    {"__main__"},
)
HARNESS = ROOT / "harness"


def _unit(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "harness":
        return None
    return parts[1] if len(parts) > 1 else "harness"


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _absolute(name: str, path: Path) -> str:
    """An import's module name, relative ones resolved against ``path``'s package."""
    level = len(name) - len(name.lstrip("."))
    if not level:
        return name
    package = _module_name(path).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    base = package[: len(package) - level + 1]
    return ".".join(base + ([name.lstrip(".")] if name.lstrip(".") else []))


def _harness_imports() -> dict[str, list[tuple[str, bool]]]:
    return {
        _module_name(path): [(_absolute(n, path), top) for n, top in _imports(path)]
        for path in HARNESS.rglob("*.py")
    }


def test_every_harness_unit_has_a_layer_and_imports_only_from_below():
    layer = {unit: k for k, units in enumerate(HARNESS_LAYERS) for unit in units}
    units = {
        p.name if p.is_dir() else p.stem
        for p in HARNESS.iterdir()
        if p.suffix == ".py" or (p / "__init__.py").exists()
    }
    units = {u if u != "__init__" else "harness" for u in units}
    assert units <= set(layer), f"units without a layer: {sorted(units - set(layer))}"
    upward = []
    for module, imports in _harness_imports().items():
        own = _unit(module)
        for name, _ in imports:
            target = _unit(name)
            if target is not None and target != own and layer[target] >= layer[own]:
                upward.append(f"{module} imports {name}")
    assert not upward, upward


def test_the_harness_modules_import_no_cycle_at_import_time():
    imports = _harness_imports()
    graph = {m: {n for n, top in names if top and n in imports} for m, names in imports.items()}
    state: dict[str, int] = {}

    def visit(module: str, path: list[str]) -> None:
        state[module] = 1
        for nxt in graph[module]:
            assert state.get(nxt) != 1, " -> ".join([*path, module, nxt])
            if nxt not in state:
                visit(nxt, [*path, module])
        state[module] = 2

    for module in graph:
        if module not in state:
            visit(module, [])
