"""Benchmark of the harmonic-balance reference solver against brute-force time integration.

Case (issue 4): the reference set ``ravigneaux_reference`` at b = 2, C_k = 0.25, e_m = 0.4,
e_a = 2 (dimensionless, the preset's own values) over Omega = 0.1 .. 2.0. Timed:

(a) the describing-function method (the paper's), pseudo-arclength continuation, no stability;
(b) H = 10 AFT (N = 320) with continuation and Hill stability at every point, under a point
    budget (``h10_max_points``): on this set the H = 10 curve has hundreds of folds below
    Omega ~ 0.5 (superharmonic resonances under rattling), so the whole range may not be reached
    within the budget; the returned data say how far it got and the time per point;
(c) a brute-force up-sweep with the model's kernel (``gearset.Simulator``, RK4): a uniform grid
    of ``sweep_frequencies`` Omega values, each run warm-started from the previous end state
    for ``settle_periods`` mesh periods and then ``record_periods`` recorded, with
    max(64, the Simulator's natural-frequency bound) steps per mesh period.

Everything returned is JSON-able. Runtime with the defaults: about 1 to 2 minutes.
"""

from __future__ import annotations

import math
import time

import numpy as np

#: The issue's benchmark case: dimensionless study values and range.
CASE = {"preset": "ravigneaux_reference", "backlash": 2.0, "stiffness_ratio": 0.25, "te_mean": 0.4,
        "te_amplitude": 2.0, "omega_min": 0.1, "omega_max": 2.0}  # fmt: skip


def _system():
    import gearset
    from gearset.presets import preset, with_dimensionless

    design = with_dimensionless(
        preset(CASE["preset"]), backlash=CASE["backlash"], stiffness_ratio=CASE["stiffness_ratio"],
        te_mean=CASE["te_mean"], te_amplitude=CASE["te_amplitude"],
    )  # fmt: skip
    return gearset.assemble(design.network())


def _summary(result, seconds: float) -> dict:
    """Counts of a FrequencyResponse: points, folds, other bifurcations, stability, coverage."""
    conv = result.converged()
    omegas = [p.omega for p in conv]
    labelled = [p for p in conv if p.stability is not None]
    kinds: dict[str, int] = {}
    for b in result.bifurcations:
        kinds[b.kind] = kinds.get(b.kind, 0) + 1
    return {
        "seconds": round(seconds, 3),
        "points": len(result.points),
        "converged_points": len(conv),
        "seconds_per_point": round(seconds / max(len(result.points), 1), 5),
        "folds": kinds.get("fold", 0),
        "bifurcations": kinds,
        "stable_fraction": (sum(p.stability.stable for p in labelled) / len(labelled)) if labelled else None,
        "omega_reached": [min(omegas), max(omegas)] if omegas else None,
        "status": result.status,
        "message": result.message,
    }


def time_describing_function() -> dict:
    """(a) The paper's method over the whole range (continuation, no stability)."""
    from .hbm.gear_problem import GearHarmonicBalance
    from .hbm.options import HarmonicOptions
    from .hbm.solve import ResponseOptions, frequency_response

    problem = GearHarmonicBalance(_system(), HarmonicOptions(method="df", harmonics=1))
    options = ResponseOptions(omega_min=CASE["omega_min"], omega_max=CASE["omega_max"], stability=False)
    t0 = time.perf_counter()
    result = frequency_response(problem, options)
    return {"method": "df (H = 1), pseudo-arclength, no stability"} | _summary(
        result, time.perf_counter() - t0
    )


def time_aft(harmonics: int = 10, max_points: int = 800, stability: bool = True) -> dict:
    """(b) H-harmonic AFT with continuation and (by default) Hill stability at every point."""
    from .hbm.continuation import MAX_POINTS
    from .hbm.gear_problem import GearHarmonicBalance
    from .hbm.options import ContinuationOptions, HarmonicOptions
    from .hbm.solve import ResponseOptions, frequency_response

    problem = GearHarmonicBalance(_system(), HarmonicOptions(harmonics=harmonics))
    options = ResponseOptions(
        omega_min=CASE["omega_min"], omega_max=CASE["omega_max"], stability=stability,
        continuation=ContinuationOptions(max_points=max_points),
    )  # fmt: skip
    t0 = time.perf_counter()
    result = frequency_response(problem, options)
    out = {"method": f"aft H = {harmonics}, N = {problem.basis.samples}, pseudo-arclength"
           + (", Hill stability per point" if stability else ""), "max_points": max_points}  # fmt: skip
    out |= _summary(result, time.perf_counter() - t0)
    out["whole_range"] = result.status != MAX_POINTS
    return out


def time_brute_force(frequencies: int = 100, settle_periods: int = 150, record_periods: int = 10) -> dict:
    """(c) Up-sweep by time integration with the kernel, warm-started, to steady state."""
    import gearset

    system = _system()
    sim = gearset.Simulator(system)
    sc = gearset.scales(system.network)
    grid = np.linspace(CASE["omega_min"], CASE["omega_max"], frequencies)
    y = sim.static_state()
    w0 = sc.frequency_from_dimensionless(1.0)
    sim.advance(y, 0.0, 8, 2 * math.pi / w0 / 64, w0)  # compile / load the kernel outside the timing
    steps = 0
    amplitude = []
    t0 = time.perf_counter()
    for omega in grid:
        w = sc.frequency_from_dimensionless(float(omega))
        per_period = max(64, math.ceil(2 * math.pi / w / sim.max_step(w)))
        dt = 2 * math.pi / w / per_period
        y[-1] = 0.0  # whole periods elapsed: restart the phase at 0 (same excitation)
        y, _ = sim.advance(y, 0.0, settle_periods * per_period, dt, w)
        y, rec = sim.advance(y, 0.0, record_periods * per_period, dt, w, record_every=1)
        delta = sim.mesh_history(rec, w)[0] / sc.length
        amplitude.append(float(0.5 * np.ptp(delta[:, 0])))
        steps += (settle_periods + record_periods) * per_period
    seconds = time.perf_counter() - t0
    return {
        "method": "RK4 kernel up-sweep, warm-started",
        "seconds": round(seconds, 3),
        "frequencies": frequencies,
        "settle_periods": settle_periods,
        "record_periods": record_periods,
        "steps_per_period": "max(64, Simulator.max_step bound)",
        "total_steps": steps,
        "us_per_step": round(seconds / steps * 1e6, 3),
    }


def run_hbm_benchmark(
    h10_max_points: int = 800, sweep_frequencies: int = 100, settle_periods: int = 150
) -> dict:
    """All three timings and the issue's ratios (goal: H = 1 < 1 s, H = 10 < 10 s, brute / H10 >= 20).

    ``h10_seconds`` is the time of the H = 10 run as made (within its point budget); when it did
    not reach Omega_max (``h10.whole_range`` false) the ratio understates nothing about the
    method's speed per point but the curve is incomplete: read it together with
    ``h10.omega_reached``.
    """
    df = time_describing_function()
    h10 = time_aft(10, h10_max_points)
    brute = time_brute_force(sweep_frequencies, settle_periods)
    return {
        "case": CASE,
        "df": df,
        "h10": h10,
        "brute_force": brute,
        "ratios": {
            "h1_seconds": df["seconds"],
            "h10_seconds": h10["seconds"],
            "brute_force_seconds": brute["seconds"],
            "brute_force_over_h10": round(brute["seconds"] / h10["seconds"], 3),
            "h10_whole_range": h10["whole_range"],
        },
        "goals": {"h1_seconds": 1.0, "h10_seconds": 10.0, "brute_force_over_h10": 20.0},
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run_hbm_benchmark(), indent=2))
