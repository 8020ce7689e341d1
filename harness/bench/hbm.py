"""Benchmark of the harmonic-balance reference solver against brute-force time integration.

Case: the reference set ``ravigneaux_reference`` at b = 2, C_k = 0.25, e_m = 0.4, e_a = 2
(dimensionless, the paper's base study) over Omega = 0.1 .. 2.0. Timed:

(a) the describing-function method (the paper's), pseudo-arclength continuation, no stability;
(b) H = 10 AFT (N = 320) with continuation from both ends and Floquet stability at every point,
    under a point budget per branch (``h10_max_points``): on this set the H = 10 curve is a
    dense cascade of superharmonic folds at low Omega (rattling), so the whole range may not be
    covered; the returned data say what was covered and the time per point;
(b') the measured reason: the branch from Omega_min traced alone until it ends by rule (it
    closes on itself), with its folds per 0.01 of Omega;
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

from gearset.presets.reference import PAPER_BASE_STUDY

#: The benchmark case: dimensionless study values and range.
CASE = {"preset": "ravigneaux_reference", **PAPER_BASE_STUDY, "omega_min": 0.1, "omega_max": 2.0}


def _system():
    import gearset
    from gearset.presets import preset, with_dimensionless

    design = with_dimensionless(preset(CASE["preset"]), **PAPER_BASE_STUDY)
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
    from harness.hbm.gear_problem import GearHarmonicBalance
    from harness.hbm.options import HarmonicOptions
    from harness.hbm.solve import ResponseOptions, frequency_response

    problem = GearHarmonicBalance(_system(), HarmonicOptions(method="df", harmonics=1))
    options = ResponseOptions(omega_min=CASE["omega_min"], omega_max=CASE["omega_max"], stability=False)
    t0 = time.perf_counter()
    result = frequency_response(problem, options)
    return {"method": "df (H = 1), pseudo-arclength, no stability"} | _summary(
        result, time.perf_counter() - t0
    )


def _traced(harmonics: int, max_points: int, stability: bool, branches: int):
    """(problem, response, seconds) of an AFT continuation over the case's range."""
    from harness.hbm.gear_problem import GearHarmonicBalance
    from harness.hbm.options import ContinuationOptions, HarmonicOptions
    from harness.hbm.solve import ResponseOptions, frequency_response

    problem = GearHarmonicBalance(_system(), HarmonicOptions(harmonics=harmonics))
    options = ResponseOptions(
        omega_min=CASE["omega_min"],
        omega_max=CASE["omega_max"],
        stability=stability,
        continuation=ContinuationOptions(max_points=max_points),
        max_branches=branches,
    )
    t0 = time.perf_counter()
    result = frequency_response(problem, options)
    return problem, result, time.perf_counter() - t0


def time_aft(harmonics: int = 10, max_points: int = 800, stability: bool = True) -> dict:
    """(b) H-harmonic AFT with continuation from both ends of the range and (by default) Floquet
    stability at every point, within a budget of ``max_points`` per branch."""
    from harness.hbm.job import covered

    problem, result, seconds = _traced(harmonics, max_points, stability, branches=2)
    out = {
        "method": f"aft H = {harmonics}, N = {problem.basis.samples}, pseudo-arclength from both ends"
        + (", Floquet stability per point" if stability else ""),
        "max_points": max_points,
    }
    out |= _summary(result, seconds)
    spans = covered(result, 1)
    out["covered"] = spans
    out["whole_range"] = len(spans) == 1 and spans[0] == [CASE["omega_min"], CASE["omega_max"]]
    out["branches"] = [{"origin": b.origin, "status": b.status, "points": b.points} for b in result.branches]
    return out


def fold_cascade(harmonics: int = 10, max_points: int = 6000) -> dict:
    """Why the H = 10 branch from Omega_min does not reach far: trace it alone (no stability)
    until it ends by rule, and count its folds per 0.01 of Omega."""
    from harness.hbm.stability import FOLD

    _, result, seconds = _traced(harmonics, max_points, stability=False, branches=1)
    omegas = [p.omega for p in result.converged()]
    folds = [b.lam for b in result.bifurcations if b.kind == FOLD]
    span = max(omegas) - min(omegas) if omegas else 0.0
    return {
        "seconds": round(seconds, 3),
        "points": len(result.points),
        "status": result.status,
        "message": result.message,
        "omega_reached": [min(omegas), max(omegas)] if omegas else None,
        "folds": len(folds),
        "folds_per_0.01_omega": round(len(folds) / max(span / 0.01, 1e-12), 2),
    }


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
    """All timings, keyed as reported: ``df``, ``h10`` (with ``whole_range`` and ``seconds``),
    ``fold_cascade`` (the measured reason when the H = 10 curve cannot be covered) and
    ``brute_force``. Goal for ``h10``: the whole range with stability in 60 s."""
    df = time_describing_function()
    h10 = time_aft(10, h10_max_points)
    cascade = fold_cascade(10)
    brute = time_brute_force(sweep_frequencies, settle_periods)
    return {
        "case": CASE,
        "df": df,
        "h10": h10,
        "fold_cascade": cascade,
        "brute_force": brute,
        "ratios": {
            "brute_force_over_h10": round(brute["seconds"] / h10["seconds"], 3),
            "h10_seconds_per_point": h10["seconds_per_point"],
        },
        "goals": {"h10_seconds_whole_range": 60.0},
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run_hbm_benchmark(), indent=2))
