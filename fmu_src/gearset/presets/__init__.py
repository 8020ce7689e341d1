"""Named parameter sets. Each preset is a frozen design dataclass whose ``network()`` builds
the generic GearNetwork."""

from __future__ import annotations

from collections.abc import Callable

from .common import MeshStudy, with_dimensionless
from .ravigneaux import RavigneauxDesign
from .reference import ravigneaux_reference
from .simple_planetary import SimplePlanetaryDesign
from .spur_pair import SpurPairDesign

PRESETS: dict[str, Callable[[], MeshStudy]] = {
    "ravigneaux_reference": ravigneaux_reference,
    "ravigneaux": RavigneauxDesign,
    "simple_planetary": SimplePlanetaryDesign,
    "spur_pair": SpurPairDesign,
}

DESIGN_CLASSES = {cls.__name__: cls for cls in (RavigneauxDesign, SimplePlanetaryDesign, SpurPairDesign)}


def preset(name: str) -> MeshStudy:
    """The design of preset ``name``."""
    if name not in PRESETS:
        raise KeyError(f"unknown preset {name!r}; choose from {', '.join(PRESETS)}")
    return PRESETS[name]()


__all__ = [
    "DESIGN_CLASSES",
    "PRESETS",
    "MeshStudy",
    "RavigneauxDesign",
    "SimplePlanetaryDesign",
    "SpurPairDesign",
    "preset",
    "ravigneaux_reference",
    "with_dimensionless",
]
