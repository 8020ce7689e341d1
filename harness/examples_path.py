"""Where the examples (the drivetrain slaves, the C master) are: a wheel installs them as the
package ``harness.examples``; a source checkout, editable installs included, keeps them in its
``examples/`` folder."""

from __future__ import annotations

import importlib.resources
from pathlib import Path


def example_path(*parts: str) -> Path:
    """The path of an example file or folder, e.g. ``example_path("c_host", "c_host.c")``."""
    try:
        root = Path(str(importlib.resources.files("harness.examples")))
    except ModuleNotFoundError:  # not installed as a package: the checkout's folder
        root = Path(__file__).resolve().parents[1] / "examples"
    return root.joinpath(*parts)
