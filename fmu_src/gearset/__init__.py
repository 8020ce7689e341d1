"""gearset: one lumped torsional gear-network model (pure numpy/scipy, optional numba).

The FMU, the harness and the HBM reference solver all build on this package; none of them
re-implements a mesh force or an equation of motion.
"""

from .assembly import GearSystem, assemble, kinematic_speeds
from .errors import ParameterError, SimulationError
from .harmonics import Harmonic
from .linear import LinearResponse, Modes, forced_response, modes
from .network import ExternalTorque, GearNetwork, Member, Mesh
from .scales import Scales, characteristic_frequency, scales
from .simulate import Simulator, StepPolicy, Trajectory
from .statics import static_equilibrium

__all__ = [
    "ExternalTorque",
    "GearNetwork",
    "GearSystem",
    "Harmonic",
    "LinearResponse",
    "Member",
    "Mesh",
    "Modes",
    "ParameterError",
    "Scales",
    "SimulationError",
    "Simulator",
    "StepPolicy",
    "Trajectory",
    "assemble",
    "characteristic_frequency",
    "forced_response",
    "kinematic_speeds",
    "modes",
    "scales",
    "static_equilibrium",
]
