"""One sweep point: set the frequency, step whole mesh periods through a master session until
the steady-state detector settles or gives up, and summarise the window into one CSV row.

The session is any ``harness.fmi.masters.Session``. A point from rest needs only stepping and
reading; a stepped sweep also needs checkpoints (``CheckpointSession``: fmpy), since each point
starts from the state the previous one ended in.
"""

from __future__ import annotations

import math
import time

import numpy as np

from gearset.cycles import CYCLE_HARMONICS
from gearset.errors import ParameterError
from harness.fmi.masters import CheckpointSession, Session, StepRefused
from harness.sweeps.model import FmuModel, open_session
from harness.sweeps.options import (
    DIRECTION_CODES,
    DIVERGED,
    STATUS_CODES,
    SweepOptions,
    column_names,
    missing_meshes,
)
from harness.sweeps.postprocess import REGIME_CODES
from harness.sweeps.steady import (
    SteadyOptions,
    cycle_stats,
    detect,
    detect_cycles,
    period_stats,
    window,
)

#: the per-mesh-cycle outputs a cycle-mode point reads each period (FMU names after "<mesh>.cycle.")
CYCLE_READS = (
    "min",
    "max",
    "mean",
    "rms",
    *(f"{c}[{h}]" for c in "ab" for h in range(1, CYCLE_HARMONICS + 1)),
)


def check_now(done: int, st: SteadyOptions) -> bool:
    """Whether the detector runs after ``done`` periods."""
    due = (done - st.min_periods) % st.check_every == 0 or done == st.max_periods
    return done >= st.min_periods and due


def cycle_features(reads: np.ndarray, n_meshes: int, b_d: float, samples: int) -> np.ndarray:
    """Per period and mesh, what the detector compares (b_d): the deflection at the period's end
    (the Poincare sample), the cycle's min and max, and its waveform rebuilt from the mean and
    harmonics at ``samples`` phases of the period. So the block differences are, as on
    communication samples, the largest change of the deflection over a period (of its first
    harmonics): the detector settles a slow transient when the sampled one does."""
    n_r = len(CYCLE_READS)
    cycle = reads[:, n_meshes:].reshape(reads.shape[0], n_meshes, n_r) / b_d
    col = {name: cycle[:, :, j] for j, name in enumerate(CYCLE_READS)}
    wave = np.repeat(col["mean"][:, None, :], samples, axis=1)
    for h in range(1, CYCLE_HARMONICS + 1):
        # math.cos / math.sin: the phases' basis must not depend on numpy's CPU dispatch
        phases = [2 * math.pi * h * (j + 1) / samples for j in range(samples)]
        cos = np.array([math.cos(a) for a in phases])[None, :, None]
        sin = np.array([math.sin(a) for a in phases])[None, :, None]
        wave = wave + col[f"a[{h}]"][:, None, :] * cos + col[f"b[{h}]"][:, None, :] * sin
    ends = reads[:, None, :n_meshes]
    return np.concatenate([ends, col["min"][:, None, :], col["max"][:, None, :], wave], axis=1)


class PointDiverged(RuntimeError):
    """The FMU refused a doStep of a sweep point (its status and log are the message)."""


class PointRunner:
    """Runs sweep points of one model through one session (its FMU, started at some Omega)."""

    def __init__(
        self, session: Session, model: FmuModel, options: SweepOptions, meshes: tuple[str, ...]
    ) -> None:
        """``meshes``: the FMU's meshes (``model_meshes``); the options' must be among them."""
        if problems := missing_meshes(options, meshes):
            raise ParameterError(problems, "sweep options")
        self.session, self.model, self.options = session, model, options
        names = [f"{m}.delta_bar" for m in options.meshes]
        if options.source == "cycles":
            names += [f"{m}.cycle.{s}" for m in options.meshes for s in CYCLE_READS]
            self._count = session.reader(["cycle.count"])
            self._b_d = 0.0  # read after a step: a master may publish outputs only from then on
        self._read = session.reader(names)

    @classmethod
    def open(cls, model: FmuModel, options: SweepOptions, omega: float) -> PointRunner:
        """A runner on a new fmpy session of the model, started from rest at ``omega``."""
        from harness.sweeps.model import model_meshes

        session = open_session(model, omega)
        try:
            return cls(session, model, options, model_meshes(model))
        except BaseException:
            session.close()
            raise

    @property
    def checkpoints(self) -> CheckpointSession:
        return self.session  # type: ignore[return-value]  # fmpy's session has them

    def restart(self, omega: float) -> None:
        """Reset the FMU and start it from rest at ``omega``."""
        self.checkpoints.restart(self.model.start_values | {"mesh_frequency": omega * self.model.w_d})

    def model_hash(self) -> str:
        return self.session.read_string("model_hash")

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
        try:
            self.session.step(h)
        except StepRefused as exc:
            raise PointDiverged(f"Omega = {omega}: {exc}") from exc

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
        self.session.set({"mesh_frequency": w})
        buf = np.empty((st.max_periods * spp, len(opt.meshes)))
        hist = st.history_periods
        t0 = time.perf_counter()
        verdict = None
        for p in range(st.max_periods):
            for i in range(p * spp, (p + 1) * spp):
                self._step(h, omega)
                buf[i] = self._read()
            done = p + 1
            if check_now(done, st):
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
            for k in range(len(opt.meshes))
        ]
        return self._row(omega, w, direction, index, verdict, done, ends, stats, t0)

    def _point_from_cycles(self, omega: float, direction: str, index: int) -> list[float]:
        opt, st = self.options, self.options.steady
        n_m, n_r = len(opt.meshes), len(CYCLE_READS)
        spp = st.samples_per_period  # phases of the rebuilt waveform the detector compares
        w = omega * self.model.w_d
        period = 2 * math.pi / w
        self.session.set({"mesh_frequency": w})
        # per period and mesh: [deflection at the end (b_d), the cycle's statistics (b_d)]
        reads = np.empty((st.max_periods, n_m + n_m * n_r))
        hist = st.history_periods
        last = self._count()[0]
        t0 = time.perf_counter()
        start = self.session.time
        verdict = None
        for p in range(st.max_periods):
            # communication times computed, not accumulated: they stay on the FMU's grid
            self._step(start + (p + 1) * period - self.session.time, omega)
            reads[p] = self._read()
            if not self._b_d:
                self._b_d = float(self.session.read(["mesh.length_scale"])[0])
            b_d = self._b_d
            done = p + 1
            count = self._count()[0]
            if count != last + 1:
                raise RuntimeError(
                    f"Omega = {omega}: a doStep of one mesh period ended {count - last} mesh "
                    "cycles (the point did not start at a cycle boundary)"
                )
            last = count
            if check_now(done, st):
                verdict = detect_cycles(cycle_features(reads[max(0, done - hist) : done], n_m, b_d, spp), st)
                if verdict.settled:
                    break
        record = reads[:done]
        if verdict is None:
            verdict = detect_cycles(cycle_features(record, n_m, b_d, spp), st)
        win = window(record, 1, verdict.order, st.keep_periods)
        stats = []
        for k in range(n_m):
            c = win[:, n_m + k * n_r : n_m + (k + 1) * n_r] / b_d
            col = {name: c[:, j] for j, name in enumerate(CYCLE_READS)}
            cos = np.stack([col[f"a[{h}]"] for h in range(1, opt.harmonics + 1)], axis=1)
            sin = np.stack([col[f"b[{h}]"] for h in range(1, opt.harmonics + 1)], axis=1)
            stats.append(
                cycle_stats(
                    col["mean"],
                    col["min"],
                    col["max"],
                    col["rms"],
                    cos,
                    sin,
                    self.model.half_backlash,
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
        from harness.fmi.states import kernel_state

        size = self.options.state_size
        if not size:
            return []
        state = kernel_state(self.checkpoints.save())
        return state if len(state) == size else [math.nan] * size

    def checkpoint(self) -> tuple[bytes, float]:
        """The FMU's state now, serialized, and the communication time (s)."""
        return self.checkpoints.save(), self.session.time

    def restore(self, blob: bytes, t: float) -> None:
        self.checkpoints.restore(blob, t)

    def close(self) -> None:
        self.session.close()
