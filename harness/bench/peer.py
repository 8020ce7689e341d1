"""Peer benchmark: the backlash oscillator's frequency response with pyHarm (harmonic balance + continuation).

Case. A 1-DOF oscillator with a symmetric dead zone, in dimensionless form (time tau, excitation
frequency Omega, displacement in the units of the contact deflection; every quantity is
dimensionless):

    x'' + 2 zeta x' + f(x) = f_m + f_a cos(Omega tau),

    f(x) = x - h  if x > h,    0  if |x| <= h,    x + h  if x < -h,

i.e. unit mass, unit contact stiffness, viscous damping 2 zeta, a gap of half width h (total
backlash 2 h), a constant force f_m and a harmonic force f_a. With the default values (``CASE``:
zeta = 0.05, h = 0.5, f_m = 0.1, f_a = 0.03) the mesh stays in contact (linear response about the
static deflection x = h + f_m) off resonance and loses contact near it: for
Omega in [0.2, 1.0] the curve is the classic softening backlash resonance, with a jump-up fold
(Omega ~ 0.85) and a jump-down fold (Omega ~ 0.64) bounding an interval of three coexisting
periodic solutions. Contact is one-sided only (x stays above -h) and the response is still
separated at Omega = 1.0, past the softened resonance.

pyHarm model (pyHarm-os 1.2.2, import name ``pyHarm``), built as an input dictionary for
``pyHarm.Maestro.Maestro``:

* a ``substructure`` with one DOF and M = 1, C = 2 zeta, K = 0;
* the dead zone is pyHarm's own ``PenaltyBilateralGap`` element to the ground with g = h and
  k = 1: in one direction its force k (|x| - g) x / |x| for |x| >= g (0 otherwise) is exactly
  f(x) above (pyHarm adds 1e-12 to |x| in the division), evaluated by AFT, with pyHarm's
  analytical Jacobian;
* f_a by ``CosinusForcing`` (harmonic 1) and f_m by ``GOForcing`` with ho = 0, dto = 0 (the
  constant term, harmonic 0 of the forcing).

pyHarm options: ``nh`` = H harmonics (0..H, 2 H + 1 coefficients), ``nti`` = N AFT time samples
per period (default 32 H, the sample count our own HBM solver uses for the dead zone's kink);
``frf`` analysis from omega_min to omega_max with the tangent predictor, the pseudo-arclength
corrector, the ``scipyroot`` solver (scipy.optimize.root, method "hybr", analytical Jacobian),
the ``acceptance`` step-size rule (halve on a rejected step, double after 5 accepted ones, within
[ds_min, ds_max]) and the ``bounds`` stopper (stops at the first accepted point outside the range);
see ``CONTINUATION``. Arclength steps are measured in the Euclidean norm of (harmonic
coefficients, Omega). pyHarm's FRF analysis computes no stability; its predictor's determinant
test (the sign of det dR/dx between consecutive points) is kept on, because it is what reverses
the direction of the tangent predictor at a fold (the predictor otherwise always steps towards
increasing Omega). The continuation starts from the in-contact linear solution at omega_min.

Timed (``seconds``): ``Maestro.operate`` (pyHarm's initial solve and the whole continuation) with
time.perf_counter, after the model is built and one residual and Jacobian evaluation has compiled
or loaded pyHarm's numba kernels; imports, model construction and post-processing are not timed.
The solve runs with one BLAS thread (``harness.hbm.threads.single_threaded_blas``, as our own
HBM solver does): with the default threading, on 2 cores, pyHarm's first ~30 Jacobians took
~23 ms each instead of ~0.13 ms (OpenBLAS thread contention), i.e. ~1 s extra in a fresh process.

Run: ``python -m harness.bench.peer`` prints the JSON of the default case.
"""

from __future__ import annotations

import contextlib
import json
import logging
import time
from collections.abc import Iterator
from typing import Any

import numpy as np

#: The default case (dimensionless): damping ratio, gap half width, mean and alternating force, range.
CASE: dict[str, float] = {
    "zeta": 0.05,
    "half_gap": 0.5,
    "force_mean": 0.1,
    "force_amplitude": 0.03,
    "omega_min": 0.2,
    "omega_max": 1.0,
}

#: pyHarm continuation options: initial, smallest and largest arclength step (norm of the change of
#: (harmonic coefficients, Omega)), predictor, corrector, nonlinear solver, step-size rule, stopper.
#: On the default case ds_max = 0.01 gives about 200 points and no rejected step, and the folds it
#: localises agree within 5e-5 in Omega with those of a run at ds_max = 0.002 (where pyHarm's
#: determinant test chatters at the jump-down fold: four extra turns within 5e-5 in Omega);
#: ds_min = 1e-6 is only reached after repeated rejected steps (pyHarm then stops).
CONTINUATION: dict[str, Any] = {
    "ds0": 0.01,
    "ds_min": 1e-6,
    "ds_max": 0.01,
    "predictor": "tangent",
    "corrector": "pseudo_arc_length",
    "solver": "scipyroot",
    "stepsizer": "acceptance",
    "stopper": "bounds",
}

#: Time samples per period for reconstructing x(tau) from the harmonics (amplitude, folds).
RECONSTRUCTION_SAMPLES = 4096

#: Default AFT samples per harmonic.
SAMPLES_PER_HARMONIC = 32


def pyharm_available() -> bool:
    """True if pyHarm (PyPI ``pyharm-os``) can be imported."""
    try:
        import pyHarm.Maestro  # noqa: F401
    except Exception:  # ImportError, or a broken optional dependency (numba, jax) failing at import
        return False
    return True


@contextlib.contextmanager
def _quiet_logging() -> Iterator[None]:
    """Silence pyHarm's console logging (banner, one line per step) and restore the previous state."""
    previous = logging.root.manager.disable
    logging.disable(logging.CRITICAL)
    try:
        yield
    finally:
        logging.disable(previous)


def _pyharm_input(
    zeta: float,
    half_gap: float,
    force_mean: float,
    force_amplitude: float,
    omega_min: float,
    omega_max: float,
    harmonics: int,
    samples: int,
) -> dict:
    """The pyHarm input dictionary of the case (see the module docstring)."""
    ground = {"sub": [0]}  # one node of "sub"; pyHarm connects a single-node connector to the ground
    frf = {
        "study": "frf",
        "puls_inf": omega_min,
        "puls_sup": omega_max,
        "sign_ds": 1,
        "verbose": False,
        "predictor_options": {"verbose": False, "bifurcation_detect": True},
    } | CONTINUATION
    return {
        "export": {"status": False},
        "analysis": {"frf": frf},
        "system": {"type": "Base", "nh": harmonics, "nti": samples},
        "substructures": {
            "sub": {
                "type": "substructure",
                "ndofs": 1,
                "matrix": {"M": np.array([[1.0]]), "C": np.array([[2.0 * zeta]]), "K": np.array([[0.0]])},
            }
        },
        "connectors": {
            "dead_zone": {
                "type": "PenaltyBilateralGap",
                "connect": ground,
                "dirs": [0],
                "g": half_gap,
                "k": 1.0,
            },
            "force_alternating": {
                "type": "CosinusForcing",
                "connect": ground,
                "dirs": [0],
                "amp": force_amplitude,
            },
            "force_mean": {
                "type": "GOForcing",
                "connect": ground,
                "dirs": [0],
                "dto": 0,
                "ho": 0,
                "amp": force_mean,
            },
        },
    }


def _synthesis(expl_dofs: Any, n: int) -> np.ndarray:
    """Matrix (coefficients x n samples) mapping pyHarm's harmonic coefficients to x at tau_j = 2 pi j / n."""
    theta = 2.0 * np.pi * np.arange(n) / n
    harm = np.asarray(expl_dofs["harm"], dtype=float)[:, None]
    cosine = (np.asarray(expl_dofs["cs"]) == "c")[:, None]
    return np.where(cosine, np.cos(harm * theta), np.sin(harm * theta))


def _initial_guess(
    expl_dofs: Any, zeta: float, half_gap: float, force_mean: float, force_amplitude: float, omega: float
) -> np.ndarray:
    """Harmonic coefficients of the in-contact linear response x = h + f_m + Re(X e^{i Omega tau})."""
    x = np.zeros(len(expl_dofs))
    harm = np.asarray(expl_dofs["harm"])
    cs = np.asarray(expl_dofs["cs"])
    response = force_amplitude / (1.0 - omega**2 + 2j * zeta * omega)
    x[harm == 0] = half_gap + force_mean
    x[(harm == 1) & (cs == "c")] = response.real
    x[(harm == 1) & (cs == "s")] = -response.imag
    return x


def _folds(states: np.ndarray) -> list[float]:
    """Omega at the turning points of Omega along a branch of states (rows: coefficients..., Omega).

    A turn is an interior point where the step in Omega changes sign; its Omega is the vertex of the
    parabola Omega(s) through that point and its two neighbours, s the cumulative chord length.
    """
    omega = states[:, -1]
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(states, axis=0), axis=1))])
    step = np.diff(omega)
    folds = []
    for i in range(1, len(step)):
        if step[i - 1] * step[i] >= 0.0:
            continue
        a, b, c = np.polyfit(s[i - 1 : i + 2] - s[i], omega[i - 1 : i + 2], 2)
        vertex = -b / (2.0 * a) if a != 0.0 else 0.0
        inside = s[i - 1] - s[i] <= vertex <= s[i + 1] - s[i]
        folds.append(float(c - b * b / (4.0 * a)) if inside else float(omega[i]))
    return folds


def pyharm_backlash_curve(
    case: dict[str, float] = CASE, harmonics: int = 20, samples: int | None = None
) -> dict:
    """Frequency response of the backlash oscillator ``case`` (keys as ``CASE``) by pyHarm over
    [omega_min, omega_max].

    harmonics: H (harmonics 0..H). samples: AFT time samples per period (default 32 H).
    Continuation options: ``CONTINUATION`` (arclength steps ds0 = 0.01, ds_max = 0.01,
    ds_min = 1e-6 in the norm of (coefficients, Omega), tangent predictor, pseudo-arclength
    corrector), which covers the default case's whole range through both folds.

    Returns JSON-able data: ``seconds`` (pyHarm's solve, see the module docstring), ``omega`` and
    ``amplitude`` (half peak-to-peak of x, from the harmonics at 4096 samples) of every accepted
    point in continuation order (the last one is pyHarm's first point past omega_max), ``folds``
    (Omega of the turning points of Omega along the branch), ``points`` (accepted),
    ``seconds_per_point``, ``rejected`` (steps pyHarm rejected), ``harmonics``, ``samples``,
    ``omega_reached``, ``status`` ("ok" if the branch reached omega_max from a converged start,
    else "incomplete") and ``options``.
    """
    zeta, half_gap, force_mean, force_amplitude, omega_min, omega_max = (case[k] for k in CASE)
    from pyHarm.Maestro import Maestro

    from harness.hbm.threads import single_threaded_blas

    n_samples = SAMPLES_PER_HARMONIC * harmonics if samples is None else samples
    with _quiet_logging(), single_threaded_blas():
        maestro = Maestro(
            _pyharm_input(
                zeta, half_gap, force_mean, force_amplitude, omega_min, omega_max, harmonics, n_samples
            )
        )
        system = maestro.system
        edf = system.expl_dofs
        x0 = _initial_guess(edf, zeta, half_gap, force_mean, force_amplitude, omega_min)
        q0 = np.concatenate([x0, [omega_min]])
        system.Residual(q0)  # compiles or loads pyHarm's numba kernels (not timed)
        system.Jacobian(q0)
        t0 = time.perf_counter()
        maestro.operate(x0=x0)
        seconds = time.perf_counter() - t0

    solutions = maestro.nls["frf"].SolList
    accepted = [sol for sol in solutions if sol.flag_accepted]
    states = np.array([sol.x for sol in accepted])
    x_tau = states[:, :-1] @ _synthesis(edf, RECONSTRUCTION_SAMPLES)
    omega = states[:, -1]
    start_converged = bool(np.linalg.norm(accepted[0].R_solver) < 1e-8)
    complete = start_converged and omega[-1] >= omega_max
    return {
        "seconds": round(seconds, 4),
        "omega": omega.tolist(),
        "amplitude": (0.5 * (x_tau.max(axis=1) - x_tau.min(axis=1))).tolist(),
        "folds": _folds(states),
        "points": len(accepted),
        "seconds_per_point": round(seconds / len(accepted), 6),
        "rejected": len(solutions) - len(accepted),
        "harmonics": harmonics,
        "samples": n_samples,
        "omega_reached": [float(omega.min()), float(omega.max())],
        "status": "ok" if complete else "incomplete",
        "options": {"pyharm_element": "PenaltyBilateralGap", **CONTINUATION},
    }


def oscillator_system(zeta: float, half_gap: float, force_mean: float, force_amplitude: float):
    """The same oscillator in our model: the spur pair preset (one elastic coordinate, the mesh
    deflection delta) with backlash 2 h b_d, damping ratio zeta, and torques whose mesh force is
    k b_d (f_m + f_a cos phi), the ripple balanced on both gears so the rigid-body mode is not
    driven. Then x = delta / b_d, tau = w_d t and Omega = w / w_d as in the case above."""
    import dataclasses

    import gearset
    from gearset.harmonics import Harmonic
    from gearset.network import ExternalTorque
    from gearset.presets import preset

    design = dataclasses.replace(preset("spur_pair"), damping_ratio=zeta)
    design = dataclasses.replace(design, backlash=2 * half_gap * design.length_scale)
    net = design.network()
    g1, g2 = net.member("g1"), net.member("g2")
    force = design.stiffness * design.length_scale  # N per unit of x
    t1_mean, t1_amp = force_mean * force * g1.base_radius, force_amplitude * force * g1.base_radius
    ratio = g2.base_radius / g1.base_radius  # T2 / T1 doing no work on the rigid-body mode
    torques = (
        ExternalTorque("g1", t1_mean, (Harmonic(1, t1_amp),)),
        ExternalTorque("g2", ratio * t1_mean, (Harmonic(1, ratio * t1_amp),)),
    )
    return gearset.assemble(dataclasses.replace(net, torques=torques))


def project_backlash_curve(case: dict[str, float] = CASE, harmonics: int = 20) -> dict:
    """The same curve by our solver (AFT, N = 32 H, pseudo-arclength continuation from both
    ends) with Floquet stability at every point; timed after a warm-up evaluation."""
    zeta, half_gap, force_mean, force_amplitude, omega_min, omega_max = (case[k] for k in CASE)
    from harness.hbm.gear_problem import GearHarmonicBalance
    from harness.hbm.options import HarmonicOptions
    from harness.hbm.solve import ResponseOptions, frequency_response
    from harness.hbm.stability import FOLD

    problem = GearHarmonicBalance(
        oscillator_system(zeta, half_gap, force_mean, force_amplitude), HarmonicOptions(harmonics=harmonics)
    )
    x = problem.static_guess()
    problem.linearise(x, omega_min)  # compile / load the kernels outside the timing
    problem.monodromy(x, omega_min)
    t0 = time.perf_counter()
    result = frequency_response(problem, ResponseOptions(omega_min, omega_max))
    seconds = time.perf_counter() - t0
    conv = result.converged()
    return {
        "seconds": round(seconds, 4),
        "points": len(result.points),
        "seconds_per_point": round(seconds / max(len(result.points), 1), 6),
        "folds": sorted(b.lam for b in result.bifurcations if b.kind == FOLD),
        "stable_points": sum(p.stability.stable for p in conv),
        "status": result.status,
    }


def run_peer_benchmark(case: dict[str, float] = CASE, harmonics: int = 20) -> dict:
    """Ours (with stability) against pyHarm (without) on the same curve, in the same run. Goal:
    speedup >= 2 with the folds agreeing to 1e-3."""
    if not pyharm_available():
        return {"skipped": "pyHarm is not installed: pip install -e '.[bench]'"}
    ours = project_backlash_curve(case, harmonics=harmonics)
    peer = pyharm_backlash_curve(case, harmonics=harmonics)
    diff = (
        max(abs(a - b) for a, b in zip(sorted(ours["folds"]), sorted(peer["folds"])))
        if len(ours["folds"]) == len(peer["folds"]) and ours["folds"]
        else None
    )
    return {
        "case": case | {"harmonics": harmonics},
        "project_seconds": ours["seconds"],
        "pyharm_seconds": peer["seconds"],
        "speedup": round(peer["seconds"] / ours["seconds"], 3),
        "max_fold_difference": diff,
        "project_folds": ours["folds"],
        "pyharm_folds": peer["folds"],
        "project": {k: v for k, v in ours.items() if k != "folds"},
        "pyharm": {k: peer[k] for k in ("points", "seconds_per_point", "rejected", "status", "options")},
        "goals": {"speedup": 2.0, "max_fold_difference": 1e-3},
    }


if __name__ == "__main__":
    print(json.dumps(run_peer_benchmark(), indent=2))
