"""The part the drivetrain's engine and vehicle slaves share: an inertia on a shaft, torque in
(``shaft_torque``), motion out, integrated with fixed RK4 substeps over each communication step.

A subclass sets its parameter attributes, then calls ``declare`` with its parameter and output
tables, and implements ``derivative(t, y)`` (y[0] the angle, y[1] the speed) and ``start_state``.
It is bundled into each FMU beside the slave script.
"""

from __future__ import annotations

import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Initial


class InertiaSlave(Fmi2Slave):
    max_step = 5e-5

    def declare(self, parameters, shaft_text: str, outputs) -> None:
        """parameters: (FMU name, attribute, variability, description); outputs: (FMU name,
        getter, description). The shaft torque input comes between them."""
        self.shaft_torque = 0.0
        self.started = False
        self.time_now = 0.0
        self.y = self.start_state()
        for name, attr, variability, text in parameters:
            self.register_variable(
                Real(
                    name,
                    causality=Fmi2Causality.parameter,
                    variability=variability,
                    start=getattr(self, attr),
                    description=text,
                    getter=lambda a=attr: getattr(self, a),
                    setter=lambda v, a=attr: self._set_parameter(a, v),
                )
            )
        self.register_variable(
            Real(
                "shaft_torque",
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
                start=0.0,
                description=shaft_text,
                getter=lambda: self.shaft_torque,
                setter=lambda v: setattr(self, "shaft_torque", float(v)),
            )
        )
        for name, getter, text in outputs:
            self.register_variable(
                Real(
                    name,
                    causality=Fmi2Causality.output,
                    variability=Fmi2Variability.continuous,
                    initial=Fmi2Initial.calculated,
                    description=text,
                    getter=getter,
                )
            )

    def start_state(self) -> list[float]:
        raise NotImplementedError

    def derivative(self, t: float, y: list[float]) -> list[float]:
        raise NotImplementedError

    def valid(self) -> bool:
        """Whether the parameters allow a step (a False step is reported to the master)."""
        return True

    def after_substep(self, t: float, y: list[float]) -> None:
        """Called after every RK4 substep (for per-step indicators)."""

    def _set_parameter(self, attr: str, value: float) -> None:
        setattr(self, attr, float(value))
        if not self.started:  # outputs read before the first step show the start state
            self.y = self.start_state()

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.time_now = float(start_time)

    def do_step(self, current_time, step_size):
        if not (self.valid() and step_size > 0 and math.isfinite(self.shaft_torque)):
            return False
        n = max(1, math.ceil(step_size / self.max_step - 1e-9))
        h = step_size / n
        t, y = float(current_time), list(self.y)
        for _ in range(n):
            k1 = self.derivative(t, y)
            k2 = self.derivative(t + h / 2, [a + h / 2 * b for a, b in zip(y, k1)])
            k3 = self.derivative(t + h / 2, [a + h / 2 * b for a, b in zip(y, k2)])
            k4 = self.derivative(t + h, [a + h * b for a, b in zip(y, k3)])
            y = [a + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4) for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)]
            t += h
            self.after_substep(t, y)
        if not all(math.isfinite(v) for v in y):
            return False
        self.y, self.time_now, self.started = y, current_time + step_size, True
        return True
