"""What a sweep is asked to do, and the columns of its result files.

Column units: omega dimensionless (w / w_d), omega_rad_per_s rad/s, mesh statistics in b_d
(delta_bar); the status, direction and regime columns hold the integer codes defined here.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from gearset.cycles import CYCLE_HARMONICS
from gearset.errors import ParameterError
from harness.sweeps.steady import APERIODIC, NOT_SETTLED, SteadyOptions

UP, DOWN, INDEPENDENT = "up", "down", "independent"
DIRECTIONS = (UP, DOWN, INDEPENDENT)
DIRECTION_CODES = {UP: 0, DOWN: 1, INDEPENDENT: 2}
MODES = ("stepped", "independent")
#: where a point's statistics come from: the FMU's per-mesh-cycle outputs (one doStep per mesh
#: period) or communication samples (samples_per_period doSteps per mesh period)
SOURCES = ("cycles", "samples")
MESH_KINDS = ("s1a", "s2b", "rb", "ab")
#: a mesh's FMU name: its kind and the planet it belongs to, e.g. "s2b[1]"
MESH_NAME = re.compile("^(?:" + "|".join(MESH_KINDS) + r")\[[1-9][0-9]*\]$")
#: One mesh of each kind, on planet 1: with in-phase mesh phasing the other planets' meshes
#: carry the same deflection, and each recorded output costs the FMU about half a doStep.
PLANET_1_MESHES = tuple(f"{k}[1]" for k in MESH_KINDS)
DIVERGED = "diverged"
#: status column: 1 period-n (steady), 0 a transient cut off at max_periods, -1 aperiodic,
#: -2 the FMU refused a doStep (the motion grew without bound: the point's statistics are NaN
#: and the sweep goes on from rest at that Omega)
STATUS_CODES = {"periodic": 1, NOT_SETTLED: 0, APERIODIC: -1, DIVERGED: -2}
STATS = ("mean", "min", "max", "amplitude", "rms", "rms_ac")
#: sweep points per direction beyond which a run must be asked for with --force
MAX_POINTS = 5000
#: the FMU packaging a sweep runs: the pythonfmu FMU, or the native one (the same compiled model,
#: built for each design's parameters: gearset_native)
FMU_KINDS = ("python", "native")


def add_fmu_argument(group) -> None:
    """--fmu (an argparse group or parser): which packaging of the FMU runs the sweeps."""
    group.add_argument(
        "--fmu",
        choices=FMU_KINDS,
        default="python",
        help="the FMU that runs the sweeps: python (pythonfmu) or native (compiled, no Python; built "
        "for each design's parameters into build/native/); the results are the same bit for bit",
    )


@dataclass(frozen=True)
class SweepOptions:
    """omega_min / omega_max: dimensionless range (w / w_d). step: Omega increment.
    mode: 'stepped' (warm-started up and down sweeps) or 'independent' (reset per point).
    meshes: FMU mesh names recorded, watched by the detector and summarised (default planet 1;
    the FMU that runs the sweep must have them).
    harmonics: DFT harmonic amplitudes kept per mesh. steady: settling and detection options.
    poincare_samples: last once-per-mesh-period deflections kept per mesh (the Poincare section).
    state_size: entries of the model's state [q, q', phi] at each point's end kept in the row
    (0: none; 2 n + 1 for n coordinates, what harmonic balance needs to start from the point).
    source: "cycles" (the FMU's per-mesh-cycle statistics, one doStep per mesh period; the
    detector compares each period's Poincare sample, min, max, mean and harmonics) or "samples"
    (steady.samples_per_period communication samples per period, the detector compares them).
    refine / refine_step: Omega windows [lo, hi] swept at the finer refine_step as well (a
    stepped sweep still visits every point in order, so a hysteresis inside them is resolved
    to refine_step). fmu: the FMU packaging that runs it (FMU_KINDS): the results are the same bit
    for bit, so this chooses what a machine without Python can run, and the speed."""

    omega_min: float = 0.1
    omega_max: float = 2.0
    step: float = 0.02
    mode: str = "stepped"
    meshes: tuple[str, ...] = PLANET_1_MESHES
    harmonics: int = 4
    steady: SteadyOptions = field(default_factory=SteadyOptions)
    poincare_samples: int = 8
    state_size: int = 0
    source: str = "cycles"
    refine: tuple[tuple[float, float], ...] = ()
    refine_step: float = 0.005
    fmu: str = "python"

    def __post_init__(self) -> None:
        if problems := self.problems():
            raise ParameterError(problems, "sweep options")

    def problems(self) -> list[str]:
        """Every problem of these options, with names and values (empty: valid)."""
        problems = []
        if self.fmu not in FMU_KINDS:
            problems.append(f"fmu = {self.fmu!r}: choose from {', '.join(FMU_KINDS)}")
        if not (self.refine_step > 0 and math.isfinite(self.refine_step)):
            problems.append(f"refine_step = {self.refine_step}: must be positive")
        for lo, hi in self.refine:
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                problems.append(f"refine window [{lo}, {hi}]: need finite lo < hi")
        if not (math.isfinite(self.omega_min) and math.isfinite(self.omega_max)):
            problems.append(f"Omega range [{self.omega_min}, {self.omega_max}] must be finite")
        elif not 0 < self.omega_min < self.omega_max:
            problems.append(
                f"Omega range [{self.omega_min}, {self.omega_max}]: need 0 < omega_min < omega_max"
                + (" (inverted range)" if self.omega_min > self.omega_max else "")
            )
        if not (self.step > 0 and math.isfinite(self.step)):
            problems.append(f"Omega step = {self.step}: must be positive")
        if self.mode not in MODES:
            problems.append(f"mode = {self.mode!r}: choose from {', '.join(MODES)}")
        unknown = [m for m in self.meshes if not MESH_NAME.match(m)]
        if unknown or not self.meshes:
            problems.append(
                f"meshes {unknown or '(none)'}: a mesh is <kind>[<planet>] with kind one of "
                f"{', '.join(MESH_KINDS)} (e.g. s2b[1])"
            )
        if self.harmonics < 1:
            problems.append(f"harmonics = {self.harmonics}: must be >= 1")
        if self.source not in SOURCES:
            problems.append(f"source = {self.source!r}: choose from {', '.join(SOURCES)}")
        elif self.source == "cycles" and self.harmonics > CYCLE_HARMONICS:
            problems.append(
                f"harmonics = {self.harmonics}: the FMU publishes {CYCLE_HARMONICS} per cycle "
                "(use source 'samples' for more)"
            )
        if self.poincare_samples < 0 or self.state_size < 0:
            problems.append(
                f"poincare_samples = {self.poincare_samples}, state_size = {self.state_size}: must be >= 0"
            )
        return problems

    def grid(self) -> np.ndarray:
        n = max(2, int(math.floor((self.omega_max - self.omega_min) / self.step + 1e-9)) + 1)
        coarse = np.round(self.omega_min + self.step * np.arange(n), 12)
        if not self.refine:
            return coarse
        top = coarse[-1]
        fine = []
        for lo, hi in self.refine:
            # on the lattice omega_min + k refine_step, so that windows and reruns share points
            k0 = math.ceil((max(lo, self.omega_min) - self.omega_min) / self.refine_step - 1e-9)
            k1 = math.floor((min(hi, top) - self.omega_min) / self.refine_step + 1e-9)
            fine.append(self.omega_min + self.refine_step * np.arange(k0, k1 + 1))
        return np.unique(np.round(np.concatenate([coarse, *fine]), 9))

    @property
    def directions(self) -> tuple[str, ...]:
        return (UP, DOWN) if self.mode == "stepped" else (INDEPENDENT,)

    def omegas(self, direction: str) -> np.ndarray:
        return self.grid()[::-1] if direction == DOWN else self.grid()


def points_per_direction(omega_min: float, omega_max: float, step: float) -> int:
    """How many Omega points a sweep grid holds (without building it)."""
    return max(2, int(math.floor((omega_max - omega_min) / step + 1e-9)) + 1)


def check_point_count(omega_min: float, omega_max: float, step: float, force: bool) -> None:
    """Refuse more than ``MAX_POINTS`` per direction unless ``force``."""
    if not (math.isfinite(omega_min) and math.isfinite(omega_max) and step > 0 and math.isfinite(step)):
        return  # the sweep options report these themselves
    n = points_per_direction(omega_min, omega_max, step)
    if n > MAX_POINTS and not force:
        problem = (
            f"--omega-step {step:g} plans {n} points per direction (more than {MAX_POINTS}); "
            "choose a larger step, or pass --force to run them"
        )
        raise ParameterError([problem], "sweep options")


def missing_meshes(options: SweepOptions, fmu_meshes: tuple[str, ...]) -> list[str]:
    """The problem of recording meshes an FMU does not have (empty list: it has them all)."""
    missing = [m for m in options.meshes if m not in fmu_meshes]
    if not missing:
        return []
    return [f"meshes {missing}: this FMU has {', '.join(fmu_meshes)}"]


def column_names(options: SweepOptions) -> list[str]:
    names = [
        "omega",
        "omega_rad_per_s",
        "direction",
        "index",
        "status",
        "order",
        "periods",
        "residual",
        "decay_ratio",
        "poincare_spread",
        "elapsed_s",
    ]
    for m in options.meshes:
        names += [f"{m}.{s}" for s in STATS]
        names += [f"{m}.h{h}" for h in range(1, options.harmonics + 1)]
        names.append(f"{m}.regime")
    for m in options.meshes:
        names += poincare_names(m, options)
    return names + [f"state.{i}" for i in range(options.state_size)]


def poincare_names(mesh: str, options: SweepOptions) -> list[str]:
    """Columns of a mesh's once-per-period deflections, oldest first."""
    return [f"{mesh}.poincare.{j}" for j in range(1, options.poincare_samples + 1)]


def state_names(columns: dict[str, np.ndarray]) -> list[str]:
    """The state columns of a loaded sweep, in order."""
    return sorted((c for c in columns if c.startswith("state.")), key=lambda c: int(c.split(".")[1]))


def rows_to_columns(rows: list[list[float]], options: SweepOptions) -> dict[str, np.ndarray]:
    names = column_names(options)
    data = np.array(rows, dtype=float).reshape(-1, len(names))
    return {n: data[:, i] for i, n in enumerate(names)}
