"""Benchmarks, reported as ratios against baselines measured in the same run.

Case: the reference set at Omega = 0.6 with the paper's base study
(b = 2, C_k = 0.25, e_m = 0.4, e_a = 2, dimensionless), integrated for ``periods`` mesh periods
from static equilibrium. Our fixed-step RK4 kernel is timed against scipy's solve_ivp (RK45,
rtol 1e-6) on the same right-hand side: once with the compiled RHS (the fair baseline: only the
integrator differs) and once with the interpreted RHS.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from gearset import Simulator, assemble, scales
from gearset.integrator import workspace
from gearset.kernel import HAVE_NUMBA, entry_point
from gearset.presets import preset, with_dimensionless
from gearset.presets.reference import PAPER_BASE_STUDY

OMEGA = 0.6
STUDY = PAPER_BASE_STUDY


def _amplitudes(sim: Simulator, states: np.ndarray, w: float) -> np.ndarray:
    delta = sim.mesh_history(states, w)[0]
    return 0.5 * (delta.max(axis=0) - delta.min(axis=0))


def _solve_ivp(sim: Simulator, y0: np.ndarray, w: float, t_end: float, t_eval, backend: str):
    rhs = entry_point("rhs", backend)
    work = workspace(sim.data)
    zeros = np.zeros(sim.system.n_dof)
    out = np.zeros_like(y0)

    def f(t: float, y: np.ndarray) -> np.ndarray:
        rhs(t, np.ascontiguousarray(y), w, zeros, zeros, 0.0, sim.args, work, out)
        return out.copy()

    start = time.perf_counter()
    sol = solve_ivp(f, (0.0, t_end), y0, method="RK45", rtol=1e-6, t_eval=t_eval)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return time.perf_counter() - start, sol


def _best_of(repeats: int, fn) -> float:
    return min(fn() for _ in range(repeats))


def _case(study: dict[str, float], periods: int) -> dict[str, Any]:
    design = with_dimensionless(preset("ravigneaux_reference"), **study)
    system = assemble(design.network())
    w = scales(system.network).frequency_from_dimensionless(OMEGA)
    period = 2 * math.pi / w
    t_end = periods * period
    sim = Simulator(system)
    y0 = sim.static_state()
    sim.run(period, w)  # compile / warm up outside the timing

    def ours() -> float:
        start = time.perf_counter()
        sim.run(t_end, w, y0=y0)
        return time.perf_counter() - start

    t_ours = _best_of(5, ours)
    traj = sim.run(t_end, w, y0=y0)
    n_steps = traj.states.shape[0] - 1
    last = traj.last_periods(10)
    amp_ours = _amplitudes(sim, traj.states[last], w)
    per_period = round(n_steps / periods)
    once = sim.mesh_history(traj.states[::per_period][-40:], w)[0]
    spread = float(np.max(np.ptp(once, axis=0)) / np.max(amp_ours))
    result: dict[str, Any] = {
        "study": {"Omega": OMEGA, **study, "periods": periods},
        "periodic": spread < 1e-4,
        "poincare_spread_relative_to_amplitude": spread,
        "kernel": {
            "backend": "numba" if HAVE_NUMBA else "python",
            "method": "RK4 fixed step",
            "steps": n_steps,
            "seconds": t_ours,
        },
    }
    for backend in ["numba", "python"] if HAVE_NUMBA else ["python"]:
        seconds, sol = _solve_ivp(sim, y0, w, t_end, traj.times[last], backend)
        amp_ref = _amplitudes(sim, np.ascontiguousarray(sol.y.T), w)
        result[f"solve_ivp_RK45_rtol1e-6_{backend}_rhs"] = {
            "seconds": seconds,
            "rhs_evaluations": int(sol.nfev),
            "speedup_of_kernel": seconds / t_ours,
            "max_amplitude_difference_relative": float(np.max(np.abs(amp_ours - amp_ref)) / np.max(amp_ref)),
        }
    return result


#: b_d of the reference set, m: the dimensionless study values in the FMU's SI parameters
B_D = 50e-6


def study_start_values() -> dict[str, float]:
    """The FMU parameters (SI, by FMU name) of the bench's study."""
    return {
        "mesh.backlash": STUDY["backlash"] * B_D,
        "mesh.stiffness_ratio": STUDY["stiffness_ratio"],
        "mesh.te_mean": STUDY["te_mean"] * B_D,
        "mesh.te_amplitude": STUDY["te_amplitude"] * B_D,
    }


def fmu_case(periods: int, per_period: int = 32) -> dict[str, Any]:
    """The paper's base case through the FMU with fmpy (one output read per step, as a sweep
    does), against the in-process co-simulation model and the plain kernel, same run: with the
    FMU's defaults, and with its per-mesh-cycle statistics off (cycle.statistics = off, for a
    master that reads none of them; the in-process model keeps the defaults).
    ``per_period``: communication steps per mesh period (32: a sampled sweep; 1: a sweep
    through the per-mesh-cycle outputs)."""
    from gearset_fmu.cosim import CoSimModel
    from gearset_fmu.interface import build_model_inputs
    from harness.fmi.fmu_runner import ExtractedFmu, build_dir, ensure_fmu

    start = study_start_values()
    design, config = build_model_inputs(start)
    system = assemble(design.network())
    w = scales(system.network).frequency_from_dimensionless(OMEGA)
    period = 2 * math.pi / w
    start["mesh_frequency"] = w
    fmu = ExtractedFmu(ensure_fmu(), build_dir() / "bench-unzip")
    #: the FMU's default, and the configuration of a master that reads no per-mesh-cycle output
    configurations = {"default": start, "cycle_statistics_off": {**start, "cycle.statistics": "off"}}

    def through_fmu(values: dict[str, Any]) -> float:
        inst = fmu.instance()
        inst.initialize(values)
        t0 = time.perf_counter()
        inst.run(periods * period, period / per_period, ["s2b[1].delta"])
        elapsed = time.perf_counter() - t0
        inst.free()
        return elapsed

    def in_process() -> float:
        model = CoSimModel(design, config)
        model.mesh_frequency = w
        model.initialize(0.0)
        read = model.readers()["s2b[1].delta"]
        h = period / per_period
        t0 = time.perf_counter()
        for i in range(periods * per_period):
            model.step(i * h, h)
            read()
        return time.perf_counter() - t0

    sim = Simulator(system)
    y0 = sim.static_state()
    sim.run(period, w)

    def kernel() -> float:
        t0 = time.perf_counter()
        sim.run(periods * period, w, y0=y0)
        return time.perf_counter() - t0

    through_fmu(start)  # warm-up: JIT compile (or cache load) inside the FMU
    # timed in turns, best of 5 each: a load that drifts over the run weighs on all alike
    timings = {"kernel": kernel, "in_process": in_process}
    timings.update({name: (lambda v=values: through_fmu(v)) for name, values in configurations.items()})
    best = dict.fromkeys(timings, math.inf)
    for _ in range(5):
        for name, fn in timings.items():
            best[name] = min(best[name], fn())
    # solve_ivp is timed once between the FMU runs' turns and follows the load as they do
    t_ivp, _ = _solve_ivp(sim, y0, w, periods * period, None, "numba" if HAVE_NUMBA else "python")
    t_kernel, t_cosim = best["kernel"], best["in_process"]
    steps = periods * per_period
    from harness.bench.dostep import BATCH, breakdown

    span = BATCH * period / per_period

    def kernel_span() -> None:
        sim.run(span, w, y0=y0)

    def against_baselines(name: str) -> dict[str, Any]:
        t_fmu = best[name]
        layers = breakdown(fmu, configurations[name], period, per_period, steps, kernel_span)
        return {
            "fmu_fmpy_seconds": t_fmu,
            "fmu_speedup_over_solve_ivp": t_ivp / t_fmu,
            "fmu_time_over_kernel_time": t_fmu / t_kernel,
            "per_doStep_seconds": t_fmu / steps,
            "per_doStep_overhead_over_kernel_seconds": (t_fmu - t_kernel) / steps,
            # where one doStep's time goes (harness.bench.dostep), same run, and the floor: the
            # ratio an FMU through pythonfmu would reach if its step cost the kernel's alone
            "doStep_breakdown": layers,
            "lowest_fmu_over_kernel_with_pythonfmu": layers["lowest_fmu_over_kernel_with_pythonfmu"],
        }

    default = against_baselines("default")
    return {
        "periods": periods,
        "communication_steps_per_period": per_period,
        "doSteps": steps,
        "cycle_statistics": "on (the FMU's default; the cycle_statistics_off entry: cycle.statistics = off)",
        "in_process_cosim_seconds": t_cosim,
        "kernel_seconds": t_kernel,
        "solve_ivp_seconds": t_ivp,
        **default,
        "per_doStep_fmi_overhead_over_in_process_seconds": (best["default"] - t_cosim) / steps,
        "cycle_statistics_off": against_baselines("cycle_statistics_off"),
    }


def run_benchmarks(periods: int = 100, fmu: bool = True) -> dict[str, Any]:
    """The paper's base study at Omega = 0.6, and the same set with a
    small TE (e_a = 0.2), whose response is periodic so that amplitudes can be compared; and
    the base case through the FMU."""
    from harness.numerics import numerics
    from harness.results import versions

    return {
        "preset": "ravigneaux_reference",
        "paper_base_case": _case(STUDY, periods),
        "periodic_case": _case({**STUDY, "te_amplitude": 0.2}, periods),
        "fmu_fmpy": fmu_case(periods) if fmu else "skipped",
        # what a sweep through the per-mesh-cycle outputs does: one doStep per mesh period
        "fmu_fmpy_one_doStep_per_period": fmu_case(periods, per_period=1) if fmu else "skipped",
        "versions": versions(),
        "numerics": numerics(),
        "note": "A non-periodic (chaotic) response diverges between any two integrators, so its "
        "amplitude difference measures sensitivity, not accuracy; accuracy is read off the periodic case.",
    }
