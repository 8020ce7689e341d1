"""A resolved parameter set with every derived quantity, as plain JSON-ready data."""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np

from .assembly import assemble, kinematic_speeds
from .linear import modes
from .params_io import design_to_dict
from .presets import MeshStudy
from .scales import scales

PACKAGE_DIR = Path(__file__).resolve().parent


def model_hash(*extra: Path, exclude: tuple[str, ...] = ()) -> str:
    """SHA-256 over the model package's source files (sorted by path), and those of ``extra``
    package folders after them, less the ``exclude`` paths (relative to their folder):
    identifies the physics (and what is built on it)."""
    digest = hashlib.sha256()
    for folder in (PACKAGE_DIR, *extra):
        for path in sorted(folder.rglob("*.py")):
            if folder != PACKAGE_DIR and path.relative_to(folder).as_posix() in exclude:
                continue
            digest.update(path.relative_to(folder).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def describe(design: MeshStudy) -> dict[str, Any]:
    """Inputs plus derived quantities: M, G, k_m, c, backlash, TE, torques, w_d, b_d, the
    dimensionless natural frequencies and which modes in-phase excitation drives."""
    network = design.network()
    system = assemble(network)
    sc = scales(network)
    md = modes(system)
    rigid = system.rigid_modes.shape[1]
    derived: dict[str, Any] = {
        "coordinates": list(system.coordinates),
        "meshes": list(system.mesh_names),
        "fixed": list(network.fixed),
        "mass_matrix_kg_m2": system.mass.tolist(),
        "mesh_matrix_m_per_rad": system.mesh_matrix.tolist(),
        "mean_stiffness_N_per_m": system.mean_stiffness.tolist(),
        "damping_N_s_per_m": system.damping.tolist(),
        "backlash_m": (2 * system.half_backlash).tolist(),
        "te_mean_m": system.te_mean.tolist(),
        "te_first_harmonic_amplitude_m": np.hypot(system.te_cos[:, 0], system.te_sin[:, 0]).tolist(),
        "stiffness_first_harmonic_amplitude_N_per_m": np.hypot(
            system.stiffness_cos[:, 0], system.stiffness_sin[:, 0]
        ).tolist(),
        "torques_N_m": {t.member: t.mean for t in network.torques},
        "members": {
            m.name: {
                "inertia_kg_m2": m.inertia,
                "base_radius_m": m.base_radius,
                "teeth": m.teeth,
                "orbit_inertia_kg_m2": m.orbit_inertia,
            }
            for m in network.members
        },
        "b_d_m": sc.length,
        "w_d_rad_per_s": sc.frequency,
        "rigid_body_modes": rigid,
        "natural_frequencies_rad_per_s": md.frequencies.tolist(),
        "natural_frequencies_dimensionless": (md.frequencies / sc.frequency).tolist(),
        "in_phase_excited": md.in_phase().tolist(),
        "in_phase_participation": md.in_phase_participation.tolist(),
        "model_hash": model_hash(),
    }
    if rigid == 1:
        derived["kinematic_speed_ratios"] = kinematic_speeds(system, system.coordinates[0])
    return {**design_to_dict(design), "derived": derived}
