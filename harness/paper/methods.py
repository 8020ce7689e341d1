"""Each method's answer for one design, as the claims read it (``answers``), and as JSON files.

- ``describing_function``: the paper's method (mean + first harmonic through eqs. 10a-f),
  continued in arclength from both ends of the range, no stability (the paper has none);
- ``hbm``: the converged truth, from the seeded multi-harmonic reference (``hbm_reference``);
- ``fmu``: the FMU's stepped sweeps, read from their CSV files.

All from the one model: the harmonic balances assemble the design's GearSystem and evaluate
the mesh force with it; amplitudes and extremes of the compared mesh are in b_d.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from harness.comparison.types import HbmReference
from harness.paper.answers import Branch, BranchAnswer, SweepAnswer, SweepPointRow

MESH = "s2b[1]"


def half_gap(design) -> float:
    """b/2 of the design's meshes in b_d (the model's dead zone is |delta| <= b/2)."""
    return 0.5 * design.backlash / design.length_scale


def describing_function_response(design, omega_min: float, omega_max: float, max_points: int = 1000):
    """The paper's method on the design: describing-function continuation over the range, in
    arclength through every fold, without stability (the paper has none). Returns the
    assembled system and the solver's ``FrequencyResponse``."""
    import gearset
    from harness.hbm.gear_problem import GearHarmonicBalance
    from harness.hbm.options import ContinuationOptions, HarmonicOptions
    from harness.hbm.solve import ResponseOptions, frequency_response

    system = gearset.assemble(design.network())
    problem = GearHarmonicBalance(system, HarmonicOptions(method="df", harmonics=1))
    options = ResponseOptions(
        omega_min, omega_max, stability=False, continuation=ContinuationOptions(max_points=max_points)
    )
    return system, frequency_response(problem, options)


def describing_function(
    design, omega_min: float, omega_max: float, max_points: int = 1000, mesh: str = MESH
) -> BranchAnswer:
    """The describing function's branches as an answer (the compared mesh, in b_d)."""
    system, result = describing_function_response(design, omega_min, omega_max, max_points)
    k, b_d = system.mesh_index(mesh), design.length_scale
    branches = []
    for b in result.branches:
        recs = [result.points[i] for i in b.records if result.points[i].converged]
        if not recs:
            continue
        branches.append(
            Branch(
                np.array([r.omega for r in recs]),
                np.array([r.meshes.amplitude[k] / b_d for r in recs]),
                np.array([r.meshes.minimum[k] / b_d for r in recs]),
                np.array([r.meshes.maximum[k] / b_d for r in recs]),
                np.full(len(recs), np.nan),
                b.period,
            )
        )
    return BranchAnswer("describing_function", tuple(branches), half_gap(design))


def describing_function_guesses(
    design, omegas: tuple[float, ...], omega_min: float, omega_max: float, max_points: int = 1000
) -> tuple[tuple[float, np.ndarray], ...]:
    """Per Omega, the describing function's solution of the design there (the branch point
    nearest in Omega): its rotation coefficients q (rad), a start for the converged HBM."""
    _, result = describing_function_response(design, omega_min, omega_max, max_points)
    points = [r for r in result.points if r.converged]
    out = []
    for w in omegas:
        near = min(points, key=lambda r: abs(r.omega - w), default=None)
        if near is not None:
            out.append((float(near.omega), near.rotation))
    return tuple(out)


def hbm(reference: HbmReference, design) -> BranchAnswer:
    """The converged reference's branches (all periods; the claims read period 1)."""
    branches = []
    for b in reference.branches:
        pts = b.points
        if not pts:
            continue
        branches.append(
            Branch(
                np.array([p.omega for p in pts]),
                np.array([p.amplitude for p in pts]),
                np.array([p.minimum for p in pts]),
                np.array([p.maximum for p in pts]),
                np.array([np.nan if p.stable is None else float(p.stable) for p in pts]),
                b.period,
            )
        )
    return BranchAnswer("hbm", tuple(branches), half_gap(design))


def sweeps(columns: dict[str, dict[str, np.ndarray]], design, mesh: str = MESH) -> SweepAnswer:
    """The FMU's up and down sweeps (``load_sweep`` columns), each in its sweep order."""

    def rows(direction: str) -> tuple[SweepPointRow, ...]:
        c = columns.get(direction)
        if c is None:
            return ()
        return tuple(
            SweepPointRow(
                float(c["omega"][i]),
                int(c["status"][i]) == 1,
                int(c["order"][i]),
                float(c[f"{mesh}.amplitude"][i]),
                float(c[f"{mesh}.min"][i]),
                float(c[f"{mesh}.max"][i]),
            )
            for i in range(len(c["omega"]))
        )

    return SweepAnswer(rows("up"), rows("down"), half_gap(design))


def linear_mesh_amplitudes(
    design, omegas: tuple[float, ...], meshes: tuple[str, ...]
) -> dict[float, dict[str, float]]:
    """The analytic linear response (k = k_m, no backlash) of each mesh deflection at each
    Omega, first TE harmonic, in b_d."""
    import gearset
    from gearset.linear import forced_response

    system = gearset.assemble(design.network())
    sc = gearset.scales(system.network)
    out = {}
    for w in omegas:
        d = forced_response(system, w * sc.frequency).deflection
        out[w] = {m: float(abs(d[system.mesh_index(m)]) / sc.length) for m in meshes}
    return out


def in_phase_resonances(design, upto: float = 3.0) -> tuple[float, ...]:
    """The two dominant in-phase linear resonances and the next in-phase one above them (if
    below ``upto``), dimensionless."""
    import gearset
    from gearset.linear import modes
    from gearset.presets.reference import dominant_resonances

    first = [float(w) for w in dominant_resonances(design)]
    system = gearset.assemble(design.network())
    md = modes(system)
    w_d = gearset.scales(system.network).frequency
    above = [
        float(w / w_d)
        for w, ok in zip(md.frequencies, md.in_phase())
        if ok and first[-1] * 1.001 < w / w_d <= upto
    ]
    return tuple(first + above[:1])


# --- files ---------------------------------------------------------------------------------------
def answer_to_json(answer: BranchAnswer) -> dict[str, Any]:
    def clean(a: np.ndarray) -> list[float | None]:
        return [None if not math.isfinite(v) else float(v) for v in a]

    return {
        "method": answer.method,
        "half_gap": answer.half_gap,
        "branches": [
            {
                "period": b.period,
                "omega": clean(b.omega),
                "amplitude": clean(b.amplitude),
                "minimum": clean(b.minimum),
                "maximum": clean(b.maximum),
                "stable": clean(b.stable),
            }
            for b in answer.branches
        ],
    }


def answer_from_json(data: dict[str, Any]) -> BranchAnswer:
    def arr(v: list) -> np.ndarray:
        return np.array([np.nan if x is None else x for x in v], dtype=float)

    branches = tuple(
        Branch(
            arr(b["omega"]),
            arr(b["amplitude"]),
            arr(b["minimum"]),
            arr(b["maximum"]),
            arr(b["stable"]),
            b["period"],
        )
        for b in data["branches"]
    )
    return BranchAnswer(data["method"], branches, float(data["half_gap"]))


def save_answer(path: Path, answer: BranchAnswer) -> None:
    """Written whole, then renamed: a file that exists is complete (what resume relies on)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(answer_to_json(answer)) + "\n")
    tmp.replace(path)


def load_answer(path: Path) -> BranchAnswer:
    return answer_from_json(json.loads(path.read_text()))


def branch_table(answer: BranchAnswer) -> dict[str, np.ndarray]:
    """An answer's branches as CSV columns (branch, period, omega, amplitude, min, max, stable)."""
    cols: dict[str, list[float]] = {
        k: [] for k in ("branch", "period", "omega", "amplitude", "min", "max", "stable")
    }
    for i, b in enumerate(answer.branches):
        n = len(b.omega)
        cols["branch"] += [i] * n
        cols["period"] += [b.period] * n
        for name, a in (
            ("omega", b.omega),
            ("amplitude", b.amplitude),
            ("min", b.minimum),
            ("max", b.maximum),
            ("stable", b.stable),
        ):
            cols[name] += list(a)
    return {k: np.array(v, dtype=float) for k, v in cols.items()}


def harmonic_mesh_amplitudes(
    design, omegas: tuple[float, ...], meshes: tuple[str, ...], method: str, harmonics: int
) -> dict[float, dict[str, float]]:
    """One harmonic balance's own answer on a design at each Omega: ``method`` 'df' (H = 1, the
    paper's describing functions) or 'aft' (H harmonics, the converged HBM), solved by Newton
    from the static state; the half peak-to-peak of each mesh deflection, in b_d. An Omega
    where Newton does not converge is left out."""
    import gearset
    from harness.hbm.continuation import correct
    from harness.hbm.gear_problem import GearHarmonicBalance
    from harness.hbm.options import HarmonicOptions
    from harness.hbm.output import summarise

    system = gearset.assemble(design.network())
    problem = GearHarmonicBalance(system, HarmonicOptions(method=method, harmonics=harmonics))
    out = {}
    for w in omegas:
        point = correct(problem, problem.static_guess(), w)
        if point.converged:
            amp = summarise(problem, point.x, w).amplitude
            out[w] = {m: float(amp[system.mesh_index(m)] / design.length_scale) for m in meshes}
    return out
