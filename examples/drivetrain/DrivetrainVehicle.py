"""FMI 2.0 co-simulation slave: a vehicle / driveline load on a shaft (pythonfmu).

The shaft end (output-shaft inertia) drives the wheels through a final drive of ratio
``final_drive.ratio`` = shaft speed / wheel speed (signed: a negative ratio makes a shaft that
turns backwards drive the vehicle forwards). Wheel inertia and vehicle mass are reflected to the
shaft; the road load is rolling resistance plus aerodynamic drag. Flange causality (inertia):
torque in, motion out.

    J_eq w' = -shaft_torque - F_road(v) r_w / i,   v = r_w w / i,
    J_eq = J_shaft + (J_wheels + m r_w^2) / i^2,   F_road = sgn(v) (c_rr m g + rho c_d A v^2 / 2)

``shaft_torque`` is the torque the driveline shaft applies to the driving member (connect the
gear FMU's ``output_flange.shaft_torque``); the vehicle feels its reaction, hence the minus sign.
sgn is smoothed over ``road.speed_epsilon`` so that the load is continuous at standstill.
"""

from __future__ import annotations

import math

from inertia_slave import InertiaSlave
from pythonfmu import Fmi2Variability

GRAVITY = 9.80665  # m/s^2

#: unit of every Real variable (build.py writes them into the modelDescription)
UNITS = {
    "shaft_inertia": "kg.m2",
    "final_drive.ratio": "1",
    "wheel.inertia": "kg.m2",
    "wheel.radius": "m",
    "mass": "kg",
    "road.rolling_coefficient": "1",
    "road.air_density": "kg/m3",
    "road.drag_area": "m2",
    "road.speed_epsilon": "m/s",
    "speed.start": "rad/s",
    "solver.max_step": "s",
    "shaft_torque": "N.m",
    "phi": "rad",
    "w": "rad/s",
    "a": "rad/s2",
    "vehicle_speed": "m/s",
    "road_torque": "N.m",
    "road_work": "J",
    "shaft_work": "J",
    "kinetic_energy": "J",
    "equivalent_inertia": "kg.m2",
}


class DrivetrainVehicle(InertiaSlave):
    author = "ravigneaux-fmu examples"
    description = (
        "Vehicle load: output-shaft inertia, final drive, reflected wheel inertia and mass, road load"
    )

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.shaft_inertia = 0.02
        self.ratio = -8.0
        self.wheel_inertia = 4.0
        self.wheel_radius = 0.3
        self.mass = 1500.0
        self.rolling_coefficient = 0.01
        self.air_density = 1.2
        self.drag_area = 0.7
        self.speed_epsilon = 0.1
        self.speed_start = 0.0
        f, t = Fmi2Variability.fixed, Fmi2Variability.tunable
        params = [
            (
                "shaft_inertia",
                "shaft_inertia",
                f,
                "output shaft, final-drive pinion and everything on the shaft",
            ),
            ("final_drive.ratio", "ratio", f, "shaft speed / wheel speed, signed"),
            ("wheel.inertia", "wheel_inertia", f, "inertia of all driven and rolling wheels"),
            ("wheel.radius", "wheel_radius", f, "dynamic rolling radius"),
            ("mass", "mass", f, "vehicle mass"),
            ("road.rolling_coefficient", "rolling_coefficient", t, "rolling resistance coefficient"),
            ("road.air_density", "air_density", t, "air density"),
            ("road.drag_area", "drag_area", t, "drag coefficient times frontal area"),
            ("road.speed_epsilon", "speed_epsilon", t, "speed over which the load's sign is smoothed"),
            ("speed.start", "speed_start", f, "shaft speed at t = 0"),
            ("solver.max_step", "max_step", f, "largest internal RK4 step"),
        ]
        outputs = [
            ("phi", lambda: self.y[0], "shaft angle (drives the shaft's far end)"),
            ("w", lambda: self.y[1], "shaft speed"),
            ("a", lambda: self.derivative(self.time_now, self.y)[1], "shaft angular acceleration"),
            ("vehicle_speed", lambda: self.wheel_radius * self.y[1] / self.ratio, "vehicle speed"),
            ("road_torque", lambda: self._road_torque(self.y[1]), "road load reflected to the shaft"),
            ("road_work", lambda: self.y[2], "work done against the road load since t = 0"),
            ("shaft_work", lambda: self.y[3], "work received from the shaft since t = 0"),
            ("kinetic_energy", lambda: 0.5 * self.equivalent_inertia() * self.y[1] ** 2, "kinetic energy"),
            ("equivalent_inertia", self.equivalent_inertia, "all inertia and mass reflected to the shaft"),
        ]
        shaft = "torque the shaft applies to the driving member; the vehicle feels -shaft_torque"
        self.declare(params, shaft, outputs)

    # --- model ---------------------------------------------------------------------------------
    def start_state(self):
        return [0.0, self.speed_start, 0.0, 0.0]  # phi, w, road work, shaft work

    def equivalent_inertia(self):
        return self.shaft_inertia + (self.wheel_inertia + self.mass * self.wheel_radius**2) / self.ratio**2

    def _road_torque(self, w):
        """Road load torque at the shaft, acting against the motion (N m)."""
        v = self.wheel_radius * w / self.ratio
        force = math.tanh(v / self.speed_epsilon) * (
            self.rolling_coefficient * self.mass * GRAVITY + 0.5 * self.air_density * self.drag_area * v * v
        )
        return force * self.wheel_radius / self.ratio

    def derivative(self, t, y):
        road = self._road_torque(y[1])
        return [
            y[1],
            (-self.shaft_torque - road) / self.equivalent_inertia(),
            road * y[1],
            -self.shaft_torque * y[1],
        ]

    def valid(self):
        return self.ratio != 0 and self.equivalent_inertia() > 0
