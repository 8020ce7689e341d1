"""Frequency sweeps of the gear-set FMU through fmpy.

Stepped-sine sweeps change ``mesh_frequency`` between communication steps and keep stepping, so
every point starts from the state the previous one ended in (the mesh phase stays continuous):
the response follows a branch until it jumps, which is what makes hysteresis visible. The
independent-point mode resets the FMU for each point instead (the response from rest).

Each finished point is one CSV row (appended and flushed at once) per direction file
``sweep_<direction>.csv``; a stepped sweep also checkpoints the FMU state after every point, so
``resume=True`` continues an interrupted run without redoing or losing a point. Column units:
omega dimensionless (w / w_d), omega_rad_per_s rad/s, mesh statistics in b_d (delta_bar).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearset.cycles import CYCLE_HARMONICS
from gearset.errors import ParameterError
from harness.results import complete_rows
from harness.sweeps.files import DirectionFiles, ResumeError, csv_path
from harness.sweeps.postprocess import REGIME_CODES
from harness.sweeps.steady import (
    APERIODIC,
    NOT_SETTLED,
    SteadyOptions,
    cycle_stats,
    detect,
    detect_cycles,
    period_stats,
    window,
)

UP, DOWN, INDEPENDENT = "up", "down", "independent"
DIRECTIONS = (UP, DOWN, INDEPENDENT)
DIRECTION_CODES = {UP: 0, DOWN: 1, INDEPENDENT: 2}
MODES = ("stepped", "independent")
#: where a point's statistics come from: the FMU's per-mesh-cycle outputs (one doStep per mesh
#: period) or communication samples (samples_per_period doSteps per mesh period)
SOURCES = ("cycles", "samples")
MESH_KINDS = ("s1a", "s2b", "rb", "ab")
ALL_MESHES = tuple(f"{k}[{n}]" for n in (1, 2, 3) for k in MESH_KINDS)
#: One mesh of each kind, on planet 1: with in-phase mesh phasing the other planets' meshes
#: carry the same deflection, and each recorded output costs the FMU about half a doStep.
PLANET_1_MESHES = tuple(f"{k}[1]" for k in MESH_KINDS)
DIVERGED = "diverged"
#: status column: 1 period-n (steady), 0 a transient cut off at max_periods, -1 aperiodic,
#: -2 the FMU refused a doStep (the motion grew without bound: the point's statistics are NaN
#: and the sweep goes on from rest at that Omega)
STATUS_CODES = {"periodic": 1, NOT_SETTLED: 0, APERIODIC: -1, DIVERGED: -2}
STATS = ("mean", "min", "max", "amplitude", "rms", "rms_ac")


@dataclass(frozen=True)
class SweepOptions:
    """omega_min / omega_max: dimensionless range (w / w_d). step: Omega increment.
    mode: 'stepped' (warm-started up and down sweeps) or 'independent' (reset per point).
    meshes: FMU mesh names recorded, watched by the detector and summarised (default planet 1).
    harmonics: DFT harmonic amplitudes kept per mesh. steady: settling and detection options.
    poincare_samples: last once-per-mesh-period deflections kept per mesh (the Poincare section).
    state_size: entries of the model's state [q, q', phi] at each point's end kept in the row
    (0: none; 2 n + 1 for n coordinates, what harmonic balance needs to start from the point).
    source: "cycles" (the FMU's per-mesh-cycle statistics, one doStep per mesh period; the
    detector compares each period's Poincare sample, min, max, mean and harmonics) or "samples"
    (steady.samples_per_period communication samples per period, the detector compares them).
    refine / refine_step: Omega windows [lo, hi] swept at the finer refine_step as well (a
    stepped sweep still visits every point in order, so a hysteresis inside them is resolved
    to refine_step)."""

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

    def __post_init__(self) -> None:
        problems = []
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
        unknown = [m for m in self.meshes if m not in ALL_MESHES]
        if unknown or not self.meshes:
            problems.append(f"meshes {unknown or '(none)'}: choose from {', '.join(ALL_MESHES)}")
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
        if problems:
            raise ParameterError(problems, "sweep options")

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


# --- the model behind the FMU ------------------------------------------------------------------
@dataclass(frozen=True)
class FmuModel:
    """What a worker needs to run the FMU for one design: fmu / unzip_dir paths, FMU start
    values (SI, by FMU name), w_d (rad/s) and b/2 in b_d (for the impact regime).
    ``fmu_sha256`` names an FMU shipped to the workers (``harness.cluster.fmu_shipping``); its paths
    are then empty and each worker runs its own extracted copy."""

    fmu: str
    unzip_dir: str
    start_values: dict[str, Any]
    w_d: float
    half_backlash: float
    fmu_sha256: str = ""

    def signature(self, options: SweepOptions) -> str:
        """Hash of everything that determines the results (for resume consistency)."""
        text = json.dumps([self.start_values, asdict(options)], sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def fmu_start_values(design) -> dict[str, Any]:
    """FMU parameter values for a design, for those that differ from the FMU's defaults."""
    from gearset.presets import RavigneauxDesign
    from gearset_fmu.interface import REFERENCE, parameters

    if not isinstance(design, RavigneauxDesign):
        raise ParameterError(
            [f"the FMU models the Ravigneaux set only; this design is a {type(design).__name__}"], "design"
        )
    out = {}
    for var in parameters():
        obj, _, name = var.target.partition(".")
        if obj == "design" and getattr(design, name) != getattr(REFERENCE, name):
            out[var.name] = getattr(design, name)
    # the load acts through the flange torque inputs; the load.* parameters only set the
    # initial equilibrium, so a changed load must also be applied there
    static = {t.member: t.mean for t in design.network().torques}
    ref = {t.member: t.mean for t in REFERENCE.network().torques}
    for flange, member in (("input_flange", design.input_member), ("output_flange", design.output_member)):
        if static[member] != ref.get(member):
            out[f"{flange}.tau"] = static[member]
    return out


def fmu_model(design, fmu: str | Path | None = None, unzip_dir: str | Path | None = None) -> FmuModel:
    """Validate the design, build the FMU if needed and unpack it once (stable folder)."""
    from gearset import scales
    from harness.fmi.fmu_runner import ExtractedFmu, build_dir, ensure_fmu

    network = design.network()  # raises ParameterError listing every problem
    fmu = Path(fmu) if fmu else ensure_fmu()
    unzip = Path(unzip_dir) if unzip_dir else build_dir() / "sweep-unzip"
    ExtractedFmu(fmu, unzip)  # unpack here, once, so parallel workers never race to extract
    sc = scales(network)
    return FmuModel(
        str(fmu), str(unzip), fmu_start_values(design), sc.frequency, 0.5 * design.backlash / sc.length
    )


# --- one point ----------------------------------------------------------------------------------
#: the per-mesh-cycle outputs a cycle-mode point reads each period (FMU names after "<mesh>.cycle.")
CYCLE_READS = (
    "min",
    "max",
    "mean",
    "rms",
    *(f"{c}[{h}]" for c in "ab" for h in range(1, CYCLE_HARMONICS + 1)),
)


def _check_now(done: int, st: SteadyOptions) -> bool:
    """Whether the detector runs after ``done`` periods."""
    due = (done - st.min_periods) % st.check_every == 0 or done == st.max_periods
    return done >= st.min_periods and due


def _features(reads: np.ndarray, n_meshes: int, b_d: float) -> np.ndarray:
    """Per period and mesh, what the detector compares (b_d): the deflection at the period's end
    (the Poincare sample), the cycle's min, max, mean and harmonic coefficients."""
    n_r = len(CYCLE_READS)
    cycle = reads[:, n_meshes:].reshape(reads.shape[0], n_meshes, n_r) / b_d
    keep = [CYCLE_READS.index(s) for s in CYCLE_READS if s != "rms"]  # min, max, mean, a, b
    return np.concatenate([reads[:, None, :n_meshes], cycle[:, :, keep].transpose(0, 2, 1)], axis=1)


class PointDiverged(RuntimeError):
    """The FMU refused a doStep of a sweep point (its status and log are the message)."""


class _Runner:
    """An FMU instance with its output references; steps a point to steady state."""

    def __init__(self, model: FmuModel, options: SweepOptions) -> None:
        from harness.cluster.fmu_cache import local_fmu
        from harness.fmi.fmu_runner import ExtractedFmu

        self.model, self.options = model, options
        self.fmu = ExtractedFmu(*local_fmu(model))
        self.inst = self.fmu.instance("sweep", logging=False)
        self.refs = self.inst.real_references([f"{m}.delta_bar" for m in options.meshes])

    def start(self, omega: float) -> None:
        self.inst.initialize(self.model.start_values | {"mesh_frequency": omega * self.model.w_d})

    def restart(self, omega: float) -> None:
        self.inst.reset()
        self.start(omega)

    def model_hash(self) -> str:
        return str(self.inst.get(["model_hash"])[0])

    def point(self, omega: float, direction: str, index: int) -> list[float]:
        """Set the frequency and step whole periods until the detector settles or gives up.
        A refused doStep ends the point as ``diverged`` and restarts the FMU from rest there."""
        try:
            if self.options.source == "cycles":
                return self._point_from_cycles(omega, direction, index)
            return self._point_from_samples(omega, direction, index)
        except PointDiverged:
            self.restart(omega)
            return self.diverged_row(omega, direction, index)

    def _step(self, h: float, omega: float) -> None:
        status = self.inst.step(h)
        if status != 0:
            msgs = "; ".join(m.message for m in self.inst.messages[-3:])
            raise PointDiverged(f"doStep status {status} at Omega = {omega}: {msgs}")

    def diverged_row(self, omega: float, direction: str, index: int) -> list[float]:
        """The row of a point whose doStep the FMU refused: its place and status, NaN elsewhere."""
        names = column_names(self.options)
        row = [math.nan] * len(names)
        w, status = omega * self.model.w_d, STATUS_CODES[DIVERGED]
        row[:6] = [omega, w, DIRECTION_CODES[direction], index, status, 0]
        return row

    def _point_from_samples(self, omega: float, direction: str, index: int) -> list[float]:
        opt, st = self.options, self.options.steady
        spp = st.samples_per_period
        w = omega * self.model.w_d
        h = 2 * math.pi / w / spp
        self.inst.set({"mesh_frequency": w})
        buf = np.empty((st.max_periods * spp, len(self.refs)))
        hist = st.history_periods
        get = self.inst.slave.getReal
        t0 = time.perf_counter()
        verdict = None
        for p in range(st.max_periods):
            for i in range(p * spp, (p + 1) * spp):
                self._step(h, omega)
                buf[i] = get(self.refs)
            done = p + 1
            if _check_now(done, st):
                verdict = detect(buf[max(0, done - hist) * spp : done * spp], st)
                if verdict.settled:
                    break
        record = buf[: done * spp]
        if verdict is None:
            verdict = detect(record, st)
        win = window(record, spp, verdict.order, st.keep_periods)
        ends = record[spp - 1 :: spp]
        stats = [
            period_stats(win[:, k], spp, opt.harmonics, self.model.half_backlash)
            for k in range(len(self.refs))
        ]
        return self._row(omega, w, direction, index, verdict, done, ends, stats, t0)

    def _cycle_references(self) -> tuple[list[int], int, float]:
        """References of each period's reads: every mesh's deflection (at the period's end) and
        cycle statistics; of the cycle counter; and b_d (m) to scale the statistics."""
        if not hasattr(self, "_cycles"):
            names = [f"{m}.delta_bar" for m in self.options.meshes]
            names += [f"{m}.cycle.{s}" for m in self.options.meshes for s in CYCLE_READS]
            count = self.inst.fmu.variables["cycle.count"].valueReference
            b_d = float(self.inst.get(["mesh.length_scale"])[0])
            self._cycles = (self.inst.real_references(names), count, b_d)
        return self._cycles

    def _point_from_cycles(self, omega: float, direction: str, index: int) -> list[float]:
        opt, st = self.options, self.options.steady
        refs, count_ref, b_d = self._cycle_references()
        n_m, n_r = len(opt.meshes), len(CYCLE_READS)
        w = omega * self.model.w_d
        period = 2 * math.pi / w
        self.inst.set({"mesh_frequency": w})
        # per period and mesh: [deflection at the end (b_d), the cycle's statistics (b_d)]
        reads = np.empty((st.max_periods, n_m + n_m * n_r))
        hist = st.history_periods
        get, get_int = self.inst.slave.getReal, self.inst.slave.getInteger
        last = get_int([count_ref])[0]
        t0 = time.perf_counter()
        start = self.inst.time
        verdict = None
        for p in range(st.max_periods):
            # communication times computed, not accumulated: they stay on the FMU's grid
            self._step(start + (p + 1) * period - self.inst.time, omega)
            reads[p] = get(refs)
            done = p + 1
            count = get_int([count_ref])[0]
            if count != last + 1:
                raise RuntimeError(
                    f"Omega = {omega}: a doStep of one mesh period ended {count - last} mesh "
                    "cycles (the point did not start at a cycle boundary)"
                )
            last = count
            if _check_now(done, st):
                verdict = detect_cycles(_features(reads[max(0, done - hist) : done], n_m, b_d), st)
                if verdict.settled:
                    break
        record = reads[:done]
        if verdict is None:
            verdict = detect_cycles(_features(record, n_m, b_d), st)
        win = window(record, 1, verdict.order, st.keep_periods)
        stats = []
        for k in range(n_m):
            c = win[:, n_m + k * n_r : n_m + (k + 1) * n_r] / b_d
            col = {name: c[:, j] for j, name in enumerate(CYCLE_READS)}
            cos = np.stack([col[f"a[{h}]"] for h in range(1, opt.harmonics + 1)], axis=1)
            sin = np.stack([col[f"b[{h}]"] for h in range(1, opt.harmonics + 1)], axis=1)
            stats.append(
                cycle_stats(
                    col["mean"], col["min"], col["max"], col["rms"], cos, sin, self.model.half_backlash
                )
            )
        return self._row(omega, w, direction, index, verdict, done, record[:, :n_m], stats, t0)

    def _row(
        self,
        omega: float,
        w: float,
        direction: str,
        index: int,
        verdict,
        done: int,
        ends: np.ndarray,
        stats: list,
        t0: float,
    ) -> list[float]:
        """The CSV row of a point: ``ends`` holds each period's deflection at its end (periods x
        meshes), ``stats`` each mesh's window statistics."""
        status = STATUS_CODES["periodic"] if verdict.settled else STATUS_CODES[verdict.label]
        spread = max(float(np.ptp(ends[-min(done, 20) :, k])) for k in range(ends.shape[1]))
        row = [
            omega,
            w,
            DIRECTION_CODES[direction],
            index,
            status,
            verdict.order,
            done,
            verdict.residual,
            verdict.ratio,
            spread,
            time.perf_counter() - t0,
        ]
        for s in stats:
            row += [s.mean, s.minimum, s.maximum, s.amplitude, s.rms, s.rms_ac, *s.harmonics]
            row.append(REGIME_CODES[s.regime])
        n_p = self.options.poincare_samples
        for k in range(ends.shape[1]):
            section = ends[-n_p:, k] if n_p else ends[:0, k]
            row += [math.nan] * (n_p - len(section)) + section.tolist()
        return row + self.kernel_state()

    def kernel_state(self) -> list[float]:
        """The model's state at the current time (``state_size`` entries, NaN if it differs)."""
        from gearset_fmu.cosim import saved_kernel_state

        size = self.options.state_size
        if not size:
            return []
        state = saved_kernel_state(self.checkpoint()[0])
        return state if len(state) == size else [math.nan] * size

    def checkpoint(self) -> tuple[bytes, float]:
        state = self.inst.get_state()
        blob = self.inst.serialize(state)
        self.inst.slave.freeFMUstate(state)
        return blob, self.inst.time

    def restore(self, blob: bytes, t: float) -> None:
        state = self.inst.deserialize(blob)
        self.inst.set_state(state)
        self.inst.slave.freeFMUstate(state)
        self.inst.time = t

    def free(self) -> None:
        self.inst.free()


# --- one direction ------------------------------------------------------------------------------
def run_direction(
    model: FmuModel,
    options: SweepOptions,
    direction: str,
    out: str | Path | None = None,
    resume: bool = False,
    on_point: Callable[[list[float]], None] | None = None,
) -> dict[str, Any]:
    """Run one sweep direction (``up``/``down`` warm-started, or ``independent``).

    With ``out``, rows are appended to ``sweep_<direction>.csv`` as they finish (and the FMU
    state checkpointed for stepped sweeps); ``resume`` continues from those files. Returns
    {"direction", "rows", "model_hash", "elapsed_s", "resumed_points"}."""
    omegas = options.omegas(direction)
    stepped = options.mode == "stepped"
    files = None if out is None else direction_files(model, options, direction, out, resume)
    missing = files.missing if files else list(range(len(omegas)))
    state = files.state if files else None
    t0 = time.perf_counter()
    runner = _Runner(model, options)
    try:
        runner.start(float(omegas[missing[0] if missing else -1]))
        if state is not None:
            runner.restore(*state)
        rows = []
        for k, index in enumerate(missing):
            if direction == INDEPENDENT and k > 0:
                runner.restart(float(omegas[index]))
            row = runner.point(float(omegas[index]), direction, index)
            if files is not None:
                files.record(index, row, runner.checkpoint() if stepped else None)
            rows.append(row)
            if on_point is not None:
                on_point(row)
        model_hash = runner.model_hash()
    finally:
        runner.free()
    return {
        "direction": direction,
        "rows": files.sorted_rows() if files else rows,
        "model_hash": model_hash,
        "elapsed_s": time.perf_counter() - t0,
        "resumed_points": len(omegas) - len(missing),
    }


def direction_files(
    model: FmuModel, options: SweepOptions, direction: str, out: str | Path, resume: bool
) -> DirectionFiles:
    """The files of one direction in ``out``, new or resumed."""
    return DirectionFiles(
        out,
        direction,
        column_names(options),
        len(options.omegas(direction)),
        model.signature(options),
        options.mode == "stepped",
        resume,
    )


def rows_to_columns(rows: list[list[float]], options: SweepOptions) -> dict[str, np.ndarray]:
    names = column_names(options)
    data = np.array(rows, dtype=float).reshape(-1, len(names))
    return {n: data[:, i] for i, n in enumerate(names)}


def load_sweep(out: str | Path, options: SweepOptions) -> dict[str, dict[str, np.ndarray]]:
    """Per-direction columns from a sweep folder."""
    names = column_names(options)
    index = names.index("index")
    paths = {d: csv_path(out, d) for d in options.directions}
    rows = {d: complete_rows(p, len(names)) for d, p in paths.items() if p.exists()}
    return {d: rows_to_columns(sorted(r, key=lambda row: row[index]), options) for d, r in rows.items()}


# --- time histories -----------------------------------------------------------------------------
def time_history(
    model: FmuModel,
    omega: float,
    mesh: str = "s2b[1]",
    settle_periods: int = 300,
    keep_periods: int = 5,
    samples_per_period: int = 64,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Response from rest at one Omega through the FMU: (tau = w_d t, delta_bar, its rate
    d delta_bar / d tau) over the last ``keep_periods`` periods after ``settle_periods``."""
    from harness.cluster.fmu_cache import local_fmu
    from harness.fmi.fmu_runner import ExtractedFmu

    inst = ExtractedFmu(*local_fmu(model)).instance("history", logging=False)
    try:
        w = omega * model.w_d
        inst.initialize(model.start_values | {"mesh_frequency": w})
        h = 2 * math.pi / w / samples_per_period
        for _ in range(settle_periods * samples_per_period):
            inst.step(h)
        rows = inst.run(inst.time + keep_periods * 2 * math.pi / w, h, [f"{mesh}.delta_bar"])
    finally:
        inst.free()
    tau = rows[:, 0] * model.w_d
    delta = rows[:, 1]
    return tau, delta, np.gradient(delta, tau)


# --- a whole sweep, serial ----------------------------------------------------------------------
def run_sweep(
    model: FmuModel,
    options: SweepOptions,
    out: str | Path | None = None,
    resume: bool = False,
    on_point: Callable[[list[float]], None] | None = None,
) -> dict[str, Any]:
    """All directions of a sweep in this process. Each direction starts from rest at its first
    frequency, so a direction's result does not depend on which process or order runs it."""
    results = [run_direction(model, options, d, out, resume, on_point) for d in options.directions]
    return _combine(results)


def _combine(results: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        "directions": {r["direction"]: r["rows"] for r in results},
        "model_hash": results[0]["model_hash"],
        "elapsed_s": {r["direction"]: r["elapsed_s"] for r in results},
        "resumed_points": {r["direction"]: r["resumed_points"] for r in results},
    }


def sweep_metadata(options: SweepOptions, model: FmuModel, result: dict[str, Any]) -> dict[str, Any]:
    return {
        "sweep": asdict(options),
        "fmu": model.fmu,
        "fmu_model_hash": result["model_hash"],
        "fmu_start_values": model.start_values,
        "w_d_rad_per_s": model.w_d,
        "half_backlash_b_d": model.half_backlash,
        "timings_s": result["elapsed_s"],
        "resumed_points": result["resumed_points"],
        "units": {
            "omega": "w / w_d",
            "omega_rad_per_s": "rad/s",
            "mesh statistics": "delta / b_d",
            "h<k>": "amplitude of the k-th mesh harmonic, delta / b_d",
        },
        "codes": {
            "direction": DIRECTION_CODES,
            "status": STATUS_CODES,
            "regime": REGIME_CODES,
            "order": "n of a period-n motion, 0 when not steady",
        },
    }


__all__ = [
    "ALL_MESHES",
    "DIRECTIONS",
    "DOWN",
    "INDEPENDENT",
    "UP",
    "FmuModel",
    "ResumeError",
    "SweepOptions",
    "column_names",
    "fmu_model",
    "fmu_start_values",
    "load_sweep",
    "rows_to_columns",
    "run_direction",
    "run_sweep",
    "sweep_metadata",
    "time_history",
]
