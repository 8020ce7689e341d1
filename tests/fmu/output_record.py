"""Every output of the FMU after every doStep, in cases that reach each path of the step: on the
internal grid, between grid points, torque inputs changed at every step with a mesh-frequency
change, a motion-driven flange, the statistics on and off, and reads after only some steps.

Two builds of the FMU step the same way give the same records bit for bit when their outputs
are the same values; ``python -m tests.fmu.output_record FMU OUT.npz`` writes one build's
records, ``--compare A.npz B.npz`` lists the first difference of each case.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from harness.fmi.fmu_runner import FMI_OK, ExtractedFmu

from ..support import RATTLING

STEPS = 300


def _outputs(extracted) -> tuple[list[str], list[str]]:
    """(Real outputs, Integer outputs) by name, in the model description's order."""
    variables = [v for v in extracted.description.modelVariables if v.causality == "output"]
    return [v.name for v in variables if v.type == "Real"], [v.name for v in variables if v.type == "Integer"]


def _torques(inst, i: int, frequency: float) -> None:
    """Torque inputs that change at every step; the mesh frequency drops by 7 % half way."""
    inst.set({"input_flange.tau": 100.0 * (1.0 + 0.3 * math.sin(0.05 * i))})
    inst.set({"output_flange.tau": -300.0 * (1.0 + 0.2 * math.cos(0.031 * i))})
    if i == STEPS // 2:
        inst.set({"mesh_frequency": 0.93 * frequency})


def _motion(inst, i: int, frequency: float) -> None:
    """A motion-driven input flange: base angle and speed set at every step."""
    w = 0.05 * frequency * (1.0 + 0.1 * math.sin(0.02 * i))
    inst.set({"input_flange.phi": 0.001 * i, "input_flange.w": w})


#: case -> (start values besides RATTLING, communication steps per mesh period, per-step inputs,
#: read every k-th step)
CASES: dict[str, tuple[dict, float, Callable | None, int]] = {
    "grid": ({}, 32, None, 1),
    "partial": ({}, 27.7, None, 1),
    "coarse": ({}, 3, None, 1),
    "torques": ({}, 32, _torques, 1),
    "torques_partial": ({}, 19.3, _torques, 1),
    "motion": ({"input_flange.mode": "motion"}, 32, _motion, 1),
    "motion_partial": ({"input_flange.mode": "motion"}, 23.9, _motion, 1),
    "grid_off": ({"cycle.statistics": "off"}, 32, None, 1),
    "torques_partial_off": ({"cycle.statistics": "off"}, 19.3, _torques, 1),
    "sparse_reads": ({}, 32, _torques, 7),
    "sparse_reads_partial": ({}, 27.7, None, 5),
}


def record(extracted: ExtractedFmu, case: str) -> np.ndarray:
    """Rows [step, Real outputs..., Integer outputs...] after initialisation and after each
    read step of ``case``."""
    start, per_period, inputs, every = CASES[case]
    reals, ints = _outputs(extracted)
    inst = extracted.instance(case)
    try:
        inst.initialize({**RATTLING, **start})
        frequency = inst.get(["mesh_frequency"])[0]
        h = 2 * math.pi / frequency / per_period
        rows = [[0.0, *inst.get(reals), *inst.get(ints)]]
        for i in range(STEPS):
            if inputs is not None:
                inputs(inst, i, frequency)
            inst.time = i * h
            if inst.step(h) != FMI_OK:
                raise RuntimeError(f"{case}: doStep {i} failed: {inst.messages[-3:]}")
            if (i + 1) % every == 0:
                rows.append([i + 1.0, *inst.get(reals), *inst.get(ints)])
    finally:
        inst.free()
    return np.array(rows)


def record_all(fmu: Path) -> dict[str, np.ndarray]:
    extracted = ExtractedFmu(fmu)
    try:
        return {case: record(extracted, case) for case in CASES}
    finally:
        extracted.cleanup()


def differences(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> list[str]:
    """One line per case whose records are not bit-identical (NaN equal to NaN)."""
    out = []
    for case in sorted(set(a) | set(b)):
        if case not in a or case not in b:
            out.append(f"{case}: only in one record")
            continue
        x, y = a[case], b[case]
        if x.shape != y.shape:
            out.append(f"{case}: shapes {x.shape} and {y.shape}")
            continue
        same = (x.view(np.int64) == y.view(np.int64)) | (np.isnan(x) & np.isnan(y))
        if not same.all():
            r, c = np.argwhere(~same)[0]
            first = f"first at row {r} column {c}: {x[r, c]!r} {y[r, c]!r}"
            out.append(f"{case}: {int((~same).sum())} cells differ, {first}")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs=2, type=Path, help="FMU OUT.npz, or with --compare A.npz B.npz")
    parser.add_argument("--compare", action="store_true")
    args = parser.parse_args(argv)
    if args.compare:
        a, b = (dict(np.load(p)) for p in args.paths)
        problems = differences(a, b)
        cells = sum(v.size for v in a.values())
        print("\n".join(problems) or f"bit-identical: {len(a)} cases, {cells} cells")
        return 1 if problems else 0
    records = record_all(args.paths[0])
    np.savez(args.paths[1], **records)
    print({case: rows.shape for case, rows in records.items()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
