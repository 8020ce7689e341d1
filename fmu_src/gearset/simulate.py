"""Running the kernel: step choice, initial states, trajectories and their derived outputs."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .assembly import GearSystem
from .element import contact_state
from .errors import SimulationError
from .kernel import entry_point
from .layout import STATUS_OK, KernelData, kernel_data
from .linear import highest_natural_frequency
from .statics import static_equilibrium


@dataclass(frozen=True)
class StepPolicy:
    """How the fixed internal step is bounded.

    steps_per_mesh_period: internal steps per mesh period 2*pi/w.
    steps_per_natural_period: internal steps per period of the highest natural frequency.
    """

    steps_per_mesh_period: int = 64
    steps_per_natural_period: int = 16


class Simulator:
    """Integrates one assembled system with the kernel (numba or interpreted backend)."""

    def __init__(self, system: GearSystem, backend: str | None = None) -> None:
        self.system = system
        self.backend = backend
        self.data: KernelData = kernel_data(system)
        self.args = tuple(self.data)  # what the compiled entry points take (see layout.D_MINV)
        self._run = entry_point("run_rk4", backend)
        self._history = entry_point("mesh_history", backend)
        self._variations = entry_point("propagate_variations", backend)

    @cached_property
    def highest_natural_frequency(self) -> float:
        return highest_natural_frequency(self.system)

    def natural_step_bound(self, policy: StepPolicy = StepPolicy()) -> float:
        """Largest internal step (s) the highest natural period allows."""
        return 2 * math.pi / (policy.steps_per_natural_period * self.highest_natural_frequency)

    def max_step(self, mesh_frequency: float, policy: StepPolicy = StepPolicy()) -> float:
        """Largest internal step (s) allowed by both the mesh period and the natural periods."""
        bound = self.natural_step_bound(policy)
        if mesh_frequency > 0:
            bound = min(bound, 2 * math.pi / (policy.steps_per_mesh_period * abs(mesh_frequency)))
        return bound

    def static_state(self, speed: np.ndarray | None = None, phase: float = 0.0) -> np.ndarray:
        """State at static equilibrium; ``speed`` (rad/s per coordinate) sets the rigid-body speed."""
        n = self.system.n_dof
        y = np.zeros(2 * n + 1)
        y[:n] = static_equilibrium(self.system)
        if speed is not None:
            y[n : 2 * n] = speed
        y[2 * n] = phase
        return y

    def advance(
        self,
        y: np.ndarray,
        t: float,
        n_steps: int,
        dt: float,
        mesh_frequency: float = 0.0,
        base_angle: np.ndarray | None = None,
        base_speed: np.ndarray | None = None,
        record_every: int = 0,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``y`` (a copy is made) by ``n_steps`` steps of ``dt`` seconds.

        base_angle / base_speed: position (rad) at time t and speed (rad/s) of the support
        bases (motion-driven flanges); zero when omitted.
        Returns (final state, records) with records every ``record_every`` steps (none if 0).
        Raises SimulationError, saying when and where, if the state becomes non-finite.
        """
        n = self.system.n_dof
        y = np.array(y, dtype=np.float64, copy=True)
        qb = np.zeros(n) if base_angle is None else np.asarray(base_angle, dtype=np.float64)
        vb = np.zeros(n) if base_speed is None else np.asarray(base_speed, dtype=np.float64)
        n_rec = n_steps // record_every + 1 if record_every > 0 else 0
        records = np.zeros((n_rec, y.size))
        for name, value in (("state", y), ("base_angle", qb), ("base_speed", vb)):
            if not np.all(np.isfinite(value)):
                raise SimulationError(f"non-finite {name} given at t = {t:.9g} s", t, name)
        if not (math.isfinite(mesh_frequency) and math.isfinite(dt) and dt > 0):
            raise SimulationError(
                f"invalid step: dt = {dt!r} s, mesh_frequency = {mesh_frequency!r} rad/s", t
            )
        status, step = self._run(
            y,
            float(t),
            float(dt),
            int(n_steps),
            float(mesh_frequency),
            qb,
            vb,
            self.args,
            max(1, int(record_every)),
            records,
        )
        if status != STATUS_OK:
            raise SimulationError(self._blow_up_message(y, t + step * dt), t + step * dt, "state")
        return y, records

    def _blow_up_message(self, last_good: np.ndarray, when: float) -> str:
        n = self.system.n_dof
        names = [f"phi[{c}]" for c in self.system.coordinates]
        names += [f"w[{c}]" for c in self.system.coordinates] + ["mesh_phase"]
        worst = int(np.argmax(np.abs(last_good)))
        return (
            f"the state became non-finite at t = {when:.9g} s; the largest component before "
            f"that was {names[worst]} = {last_good[worst]:.6g} (n_dof = {n}). Reduce the step "
            "or check the parameters for an unstable configuration."
        )

    def run(
        self,
        duration: float,
        mesh_frequency: float,
        y0: np.ndarray | None = None,
        t0: float = 0.0,
        policy: StepPolicy = StepPolicy(),
        dt: float | None = None,
        record_every: int = 1,
    ) -> Trajectory:
        """Integrate for ``duration`` seconds; the step divides the duration exactly."""
        bound = self.max_step(mesh_frequency, policy) if dt is None else dt
        n_steps = max(1, math.ceil(duration / bound - 1e-9))
        step = duration / n_steps
        y0 = self.static_state() if y0 is None else y0
        _, records = self.advance(y0, t0, n_steps, step, mesh_frequency, record_every=record_every)
        times = t0 + step * record_every * np.arange(records.shape[0])
        return Trajectory(self, times, records, mesh_frequency)

    def mesh_history(
        self, states: np.ndarray, mesh_frequency: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(delta m, delta' m/s, k N/m, force N), each samples x n_mesh, for states (samples x ny)."""
        states = np.ascontiguousarray(np.atleast_2d(states), dtype=np.float64)
        shape = (states.shape[0], self.system.n_mesh)
        out = np.zeros((4, *shape))
        self._history(states, float(mesh_frequency), self.args, out)
        return tuple(out)

    def propagate_variations(
        self,
        perturbations: np.ndarray,
        times: np.ndarray,
        deflection: np.ndarray,
        deflection_rate: np.ndarray,
        mesh_frequency: float,
    ) -> np.ndarray:
        """Perturbations (2n x k columns of [dq rad, dq' rad/s]) carried along a trajectory with
        prescribed mesh phase phi = w t by the variational equation of the model: one RK4 step per
        interval of ``times`` (s). The trajectory's mesh deflections (m) and rates (m/s) inside
        each interval (intervals x n_mesh each) choose the mesh element's branch there. Returns
        the propagated copy."""
        p = np.array(perturbations, dtype=np.float64, order="C", copy=True)
        times = np.ascontiguousarray(times, dtype=np.float64)
        orbit = [np.ascontiguousarray(a, dtype=np.float64) for a in (deflection, deflection_rate)]
        shape = (times.size - 1, self.system.n_mesh)
        for name, a in zip(("deflection", "deflection_rate"), orbit):
            if a.shape != shape:
                raise ValueError(f"{name} must be {shape}, got {a.shape}")
        self._variations(p, times, *orbit, float(mesh_frequency), self.args)
        return p


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Recorded states of one run. ``states`` rows are [q, q', phi] at ``times`` (s)."""

    simulator: Simulator
    times: np.ndarray
    states: np.ndarray
    mesh_frequency: float

    @property
    def rotation(self) -> np.ndarray:
        return self.states[:, : self.simulator.system.n_dof]

    @property
    def speed(self) -> np.ndarray:
        n = self.simulator.system.n_dof
        return self.states[:, n : 2 * n]

    @property
    def mesh_phase(self) -> np.ndarray:
        return self.states[:, -1]

    @cached_property
    def _mesh(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        return self.simulator.mesh_history(self.states, self.mesh_frequency)

    #: samples x n_mesh each: deflection G q - e (m), its rate (m/s), stiffness k (N/m) and the
    #: dynamic mesh force of element.mesh_element (N; viscous: k f(delta) + c delta')
    deflection = property(lambda self: self._mesh[0])
    deflection_rate = property(lambda self: self._mesh[1])
    stiffness = property(lambda self: self._mesh[2])
    force = property(lambda self: self._mesh[3])

    @property
    def contact_state(self) -> np.ndarray:
        """+1 contact on the positive flank, 0 separated, -1 contact on the negative flank."""
        return contact_state(self.deflection, self.simulator.system.half_backlash)

    def last_periods(self, periods: float) -> slice:
        """Slice of the samples covering the last ``periods`` mesh periods."""
        span = periods * 2 * math.pi / abs(self.mesh_frequency)
        start = int(np.searchsorted(self.times, self.times[-1] - span - 1e-12 * span))
        return slice(start, None)
