"""The FMU's per-mesh-cycle statistics equal the same statistics computed here, with numpy, from
the densely sampled deflections of the same run (every internal grid point a communication
point), in prescribed mode, in rolling mode and across a change of mesh_frequency."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearset_fmu.cosim import CoSimModel
from gearset_fmu.interface import build_model_inputs

B_D = 50e-6
#: the paper's base study (b = 2, C_k = 0.25, e_m = 0.4, e_a = 2): contact loss and impacts
STUDY = {
    "mesh.backlash": 2 * B_D,
    "mesh.stiffness_ratio": 0.25,
    "mesh.te_mean": 0.4 * B_D,
    "mesh.te_amplitude": 2 * B_D,
}
STATS = ("min", "max", "mean", "rms", "poincare", "separated")
HARMONICS = 4


def _gap_fraction(x0: np.ndarray, x1: np.ndarray, half_gap: float) -> np.ndarray:
    """Share of each straight segment x0 -> x1 inside (-g, g): overlap of the segment's range
    with the gap over its length (a flat segment: inside or not)."""
    lo, hi = np.minimum(x0, x1), np.maximum(x0, x1)
    overlap = np.clip(np.minimum(hi, half_gap) - np.maximum(lo, -half_gap), 0.0, None)
    flat = hi - lo <= 0
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(flat, (np.abs(x0) < half_gap).astype(float), overlap / np.where(flat, 1.0, hi - lo))
    return share


def reference_cycles(phase: np.ndarray, x: np.ndarray, half_gap: np.ndarray) -> list[dict[str, np.ndarray]]:
    """Statistics of every whole mesh cycle in a sampled record (phase: samples, x: samples x
    meshes), by the documented definition: the ends at phase 2 pi k on the straight line between
    the samples around them, min/max over samples and ends, trapezoid rule in phase."""
    turns = phase / (2 * math.pi)
    out = []
    k = math.floor(turns[0] + 1e-6) + 1
    starts = None
    while True:
        j = np.flatnonzero(turns >= k - 1e-6 * np.append(1.0, np.diff(turns)))  # first sample at/after
        if j.size == 0 or j[0] == 0:
            break
        j = j[0]
        s = min(1.0, (2 * math.pi * k - phase[j - 1]) / (phase[j] - phase[j - 1]))
        end_phase = phase[j - 1] + s * (phase[j] - phase[j - 1]) if s < 1 else phase[j]
        end_x = x[j - 1] + s * (x[j] - x[j - 1])
        if starts is not None:
            i0, p0, x0 = starts
            inner = slice(i0, j)  # samples strictly after the start, before the end
            p = np.concatenate([[p0], phase[inner], [end_phase]])
            xs = np.vstack([x0, x[inner], end_x])
            span = p[-1] - p[0]
            row = {
                "min": xs.min(axis=0),
                "max": xs.max(axis=0),
                "mean": np.trapezoid(xs, p, axis=0) / span,
                "rms": np.sqrt(np.trapezoid(xs**2, p, axis=0) / span),
                "poincare": x0,
                "separated": np.sum(np.diff(p)[:, None] * _gap_fraction(xs[:-1], xs[1:], half_gap), axis=0)
                / span,
            }
            for h in range(1, HARMONICS + 1):
                a = 2 * np.trapezoid(xs * np.cos(h * p)[:, None], p, axis=0) / span
                b = 2 * np.trapezoid(xs * np.sin(h * p)[:, None], p, axis=0) / span
                row[f"a[{h}]"], row[f"b[{h}]"], row[f"h[{h}]"] = a, b, np.hypot(a, b)
            out.append(row)
        starts = (j if s < 1 else j + 1, end_phase, end_x)
        k += 1
    return out


def _run_dense(model: CoSimModel, frequencies: list[tuple[float, int]]):
    """Step every internal grid point (a communication step of the grid step) for ``cycles``
    mesh periods at each mesh frequency; record phase, deflections and every published cycle."""
    readers = model.readers()
    names = model.system.mesh_names
    phase, delta, published = [model._y_out[-1]], [model.delta.copy()], []
    count = 0
    for w, periods in frequencies:
        model.mesh_frequency = w
        h = model._grid_step()  # the grid the next step anchors at the current (grid) point
        steps = int(periods * 2 * math.pi / readers["mesh_rate"]() / h)
        for _ in range(steps):
            model.step(model.time, h)
            assert np.array_equal(model._y_out, model.y)  # the communication point is a grid point
            phase.append(model.y[-1])
            delta.append(model.delta.copy())
            if readers["cycle.count"]() != count:
                count = readers["cycle.count"]()
                stats = [*STATS, *(f"{s}[{h}]" for s in "abh" for h in range(1, HARMONICS + 1))]
                published.append({s: np.array([readers[f"{m}.cycle.{s}"]() for m in names]) for s in stats})
    return np.array(phase), np.array(delta), published


def _compare(model: CoSimModel, phase, delta, published) -> int:
    ref = reference_cycles(phase, delta, model.system.half_backlash)
    # the model's first cycle starts at initialisation; the reference's first whole one after it
    assert len(published) >= 5 and len(ref) == len(published) - 1
    scale = np.max(np.abs(delta), axis=0)
    for got, want in zip(published[1:], ref):
        for stat, value in want.items():
            unit = 1.0 if stat == "separated" else scale
            np.testing.assert_allclose(got[stat] / unit, value / unit, rtol=0, atol=1e-9, err_msg=stat)
    return len(ref)


def _model(extra: dict, backend: str | None = None) -> CoSimModel:
    design, config = build_model_inputs({**STUDY, **extra})
    return CoSimModel(design, config, backend)


def test_prescribed_cycles_equal_dense_sampling():
    model = _model({})
    w = 0.6 * 1.0e4  # near the reference set's primary resonance region (w_d ~ 1e4 rad/s)
    model.mesh_frequency = w
    model.initialize(0.0)
    phase, delta, published = _run_dense(model, [(w, 30)])
    assert _compare(model, phase, delta, published) >= 25
    separated = np.array([p["separated"] for p in published[1:]])
    assert separated.max() > 0.01  # the case leaves the contact: the gap measure is exercised


def test_cycles_across_a_change_of_mesh_frequency_equal_dense_sampling():
    model = _model({})
    model.mesh_frequency = 5000.0
    model.initialize(0.0)
    # the change falls mid-cycle (17.3 periods), the grid re-anchors there
    phase, delta, published = _run_dense(model, [(5000.0, 17.3), (7300.0, 15.0)])
    assert _compare(model, phase, delta, published) >= 28


def test_rolling_cycles_equal_dense_sampling():
    speed = 600.0
    model = _model(
        {"excitation.mode": "rolling", "initial.input_speed": speed, "solver.max_mesh_frequency": 40 * speed}
    )
    model.initialize(0.0)
    phase, delta, published = _run_dense(model, [(0.0, 40)])
    rate = np.diff(phase)
    assert rate.std() > 0  # the phase follows the motion, so the cycle ends fall between grid points
    assert _compare(model, phase, delta, published) >= 10


def test_a_bad_reference_is_caught():
    """The comparison fails when one sample of the dense record is off by 1e-6 of the scale."""
    model = _model({})
    model.mesh_frequency = 6000.0
    model.initialize(0.0)
    phase, delta, published = _run_dense(model, [(6000.0, 8)])
    _compare(model, phase, delta, published)
    bad = delta.copy()
    bad[len(bad) // 2] += 1e-6 * np.max(np.abs(delta), axis=0)
    with pytest.raises(AssertionError):
        _compare(model, phase, bad, published)


def test_fmu_publishes_the_cycle_of_a_whole_period_step(extracted):
    """Through fmpy, one doStep of a mesh period ends one cycle; its outputs equal the
    in-process model's, stepped the same way."""
    w = 6000.0
    period = 2 * math.pi / w
    names = ["cycle.count", "s2b[1].cycle.max", "s2b[1].cycle.poincare", "s2b[1].cycle.h[1]"]
    inst = extracted.instance()
    inst.initialize({**STUDY, "mesh_frequency": w})
    model = _model({})
    model.mesh_frequency = w
    model.initialize(0.0)
    readers = model.readers()
    try:
        for k in range(1, 6):
            inst.step(period)
            model.step(model.time, period)
            got = inst.get(names)
            assert got[0] == k
            assert got[1:] == pytest.approx([readers[n]() for n in names[1:]], rel=1e-12)
    finally:
        inst.free()
