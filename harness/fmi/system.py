"""A co-simulation system as data: FMU components with start values, and signal connections.

One FMU is a system with one component and no connections. An SSP archive is read into (and
written from) the same description, so every master runs the same thing whichever form it
came in. Variable names are ``component.variable`` outside a component.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: (start component, its output) -> (end component, its input)
Connection = tuple[tuple[str, str], tuple[str, str]]


@dataclass(frozen=True)
class Component:
    """name: the instance name. fmu: path of the FMU file. start_values: FMU variable name ->
    value (float, int, bool or str; SI units). outputs: extra outputs declared as connectors
    when written to an SSP (every master reads any variable; SSP tools show only connectors)."""

    name: str
    fmu: Path
    start_values: dict[str, Any] = field(default_factory=dict)
    outputs: tuple[str, ...] = ()


@dataclass(frozen=True)
class CoSimSystem:
    """components, in the order they are stepped. connections: applied after every step
    (Jacobi coupling, as libcosim's fixed-step algorithm). ssp: the archive this system was
    read from, if any (libcosim and Ecos then load it natively)."""

    components: tuple[Component, ...]
    connections: tuple[Connection, ...] = ()
    ssp: Path | None = None

    @classmethod
    def single(
        cls, fmu: str | Path, start_values: dict[str, Any] | None = None, name: str = "gear"
    ) -> CoSimSystem:
        return cls((Component(name, Path(fmu).resolve(), dict(start_values or {})),))

    def component(self, name: str) -> Component:
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(f"no component {name!r} (have {', '.join(c.name for c in self.components)})")

    def inputs(self, component: str) -> list[str]:
        return [var for _, (end, var) in self.connections if end == component]


def split_name(name: str, system: CoSimSystem) -> tuple[str, str]:
    """'component.variable' -> (component, variable); a bare name refers to a one-component
    system's only component. FMU names contain dots, so only the first one splits."""
    if len(system.components) == 1 and not name.startswith(f"{system.components[0].name}."):
        return system.components[0].name, name
    component, _, variable = name.partition(".")
    return component, variable
