"""FMI 2.0 co-simulation slave: an engine (or e-motor) driving a shaft (pythonfmu).

An inertia with a speed governor: the mean torque is a PI controller tracking a speed ramp,
limited to [0, torque_max]; a firing-order ripple (order ``ripple.order`` of the engine angle,
amplitude ``ripple.amplitude`` times the mean torque) rides on it. Flange causality (inertia):
torque in, motion out.

    J w' = T_engine - shaft_torque,   T_engine = T_mean (1 + A cos(order phi))

``shaft_torque`` is the torque the shaft applies to the driven side (connect the gear FMU's
``input_flange.shaft_torque``); the engine feels its reaction, hence the minus sign. Inputs are
held over a communication step; the slave integrates with RK4 substeps of at most
``solver.max_step`` (inertia_slave.py). Work and energy integrals are states, so power
balances are exact to the integrator.
"""

from __future__ import annotations

import math

from inertia_slave import InertiaSlave
from pythonfmu import Fmi2Causality, Fmi2Variability, Integer
from pythonfmu.enums import Fmi2Initial

#: unit of every Real variable (build.py writes them into the modelDescription)
UNITS = {
    "inertia": "kg.m2",
    "speed.start": "rad/s",
    "speed.end": "rad/s",
    "ramp.start_time": "s",
    "ramp.duration": "s",
    "governor.kp": "N.m.s/rad",
    "governor.ki": "N.m/rad",
    "torque.start": "N.m",
    "torque.max": "N.m",
    "ripple.order": "1",
    "ripple.amplitude": "1",
    "solver.max_step": "s",
    "shaft_torque": "N.m",
    "phi": "rad",
    "w": "rad/s",
    "a": "rad/s2",
    "torque": "N.m",
    "torque_mean": "N.m",
    "speed_reference": "rad/s",
    "work": "J",
    "shaft_work": "J",
    "kinetic_energy": "J",
}


class DrivetrainEngine(InertiaSlave):
    author = "ravigneaux-fmu examples"
    description = "Engine / e-motor: inertia, PI speed governor on a ramp, firing-order torque ripple"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.inertia = 0.05
        self.speed_start = 300.0
        self.speed_end = 950.0
        self.ramp_start_time = 0.0
        self.ramp_duration = 4.0
        self.kp = 20.0
        self.ki = 200.0
        self.torque_start = 150.0
        self.torque_max = 600.0
        self.ripple_order = 2.0
        self.ripple_amplitude = 0.25
        self.status = 0
        self._limited = 0
        f, t = Fmi2Variability.fixed, Fmi2Variability.tunable
        params = [
            ("inertia", "inertia", f, "rotor / crank + flywheel inertia"),
            ("speed.start", "speed_start", f, "speed at t = 0 and at the start of the ramp"),
            ("speed.end", "speed_end", t, "speed reference at the end of the ramp"),
            ("ramp.start_time", "ramp_start_time", t, "time the speed ramp starts"),
            ("ramp.duration", "ramp_duration", t, "duration of the linear speed ramp"),
            ("governor.kp", "kp", t, "proportional gain of the speed governor"),
            ("governor.ki", "ki", t, "integral gain of the speed governor"),
            ("torque.start", "torque_start", f, "mean torque at t = 0 (governor integrator start)"),
            ("torque.max", "torque_max", t, "full-load torque limit of the mean torque"),
            ("ripple.order", "ripple_order", t, "firing order of the ripple (2: 4-cylinder 4-stroke)"),
            ("ripple.amplitude", "ripple_amplitude", t, "ripple amplitude / mean torque"),
            ("solver.max_step", "max_step", f, "largest internal RK4 step"),
        ]
        outputs = [
            ("phi", lambda: self.y[0], "engine angle (drives the shaft's near end)"),
            ("w", lambda: self.y[1], "engine speed"),
            ("a", lambda: self.derivative(self.time_now, self.y)[1], "engine angular acceleration"),
            ("torque", lambda: self._torque(self.time_now, self.y)[0], "engine torque incl. ripple"),
            ("torque_mean", lambda: self._torque(self.time_now, self.y)[1], "governor (mean) torque"),
            ("speed_reference", lambda: self._reference(self.time_now), "governor speed reference"),
            ("work", lambda: self.y[3], "work done by the engine torque since t = 0"),
            ("shaft_work", lambda: self.y[4], "work delivered into the shaft since t = 0"),
            ("kinetic_energy", lambda: 0.5 * self.inertia * self.y[1] ** 2, "kinetic energy of the inertia"),
        ]
        shaft = "torque the shaft applies to the driven side; the engine feels -shaft_torque"
        self.declare(params, shaft, outputs)
        self.register_variable(
            Integer(
                "torque_limited",
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.discrete,
                initial=Fmi2Initial.calculated,
                getter=lambda: self.status,
                description="1 if the mean torque sat at a limit during the last step",
            )
        )

    # --- model ---------------------------------------------------------------------------------
    def start_state(self):
        return [0.0, self.speed_start, self.torque_start, 0.0, 0.0]  # phi, w, PI integral (N m), works

    def _reference(self, t):
        if self.ramp_duration <= 0:
            return self.speed_end if t >= self.ramp_start_time else self.speed_start
        x = min(max((t - self.ramp_start_time) / self.ramp_duration, 0.0), 1.0)
        return self.speed_start + (self.speed_end - self.speed_start) * x

    def _torque(self, t, y):
        """(engine torque with ripple, mean torque) at time t and state y."""
        error = self._reference(t) - y[1]
        mean = min(max(y[2] + self.kp * error, 0.0), self.torque_max)
        return mean * (1.0 + self.ripple_amplitude * math.cos(self.ripple_order * y[0])), mean

    def derivative(self, t, y):
        torque, mean = self._torque(t, y)
        error = self._reference(t) - y[1]
        unlimited = y[2] + self.kp * error
        # anti-windup: the integrator stops while the mean torque sits at a limit
        integrate = (
            0.0 if (unlimited > self.torque_max and error > 0) or (unlimited < 0 and error < 0) else 1.0
        )
        return [
            y[1],
            (torque - self.shaft_torque) / self.inertia,
            integrate * self.ki * error,
            torque * y[1],
            self.shaft_torque * y[1],
        ]

    def valid(self):
        return self.inertia > 0

    def after_substep(self, t, y):
        mean = self._torque(t, y)[1]
        self._limited |= int(mean <= 0.0 or mean >= self.torque_max)

    def do_step(self, current_time, step_size):
        self._limited = 0
        ok = super().do_step(current_time, step_size)
        if ok:
            self.status = self._limited
        return ok
