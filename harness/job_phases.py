"""The main job's phases on stderr: FMU build and kernel compile, the FMU sweeps (points done),
then the HBM reference (continuations done, refreshed while they run)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .progress import Phases, Progress, Ticker


class JobPhases:
    """Labels each phase of a compare run and shows its progress. ``task_done`` is the
    run_tasks callback: the sweep tasks come first in the task list, then the HBM runs."""

    def __init__(self, sweep_options, spec, out: Path, enabled: bool = True) -> None:
        self.enabled = enabled
        self.n_sweeps = len(sweep_options.directions)
        self.n_hbm = len(spec.ends)
        self.points = len(sweep_options.grid()) * self.n_sweeps
        self.paths = [Path(out) / f"sweep_{d}.csv" for d in sweep_options.directions]
        self.budget_s = spec.budget_s
        self.phases = Phases(["FMU build and kernel compile", "FMU sweeps", "HBM reference"])
        self.sweeps_left, self.hbm_done = self.n_sweeps, 0
        self.watcher = self.hbm_bar = self.ticker = None

    def start_fmu(self) -> None:
        if self.enabled:
            self.phases.start("building the FMU if its sources changed, compiling its kernel if not cached")

    def start_sweeps(self) -> None:
        if not self.enabled:
            return
        from .compare import _FileProgress

        self.phases.finish()
        self.phases.start(f"{self.points} points, up and down")
        self.watcher = _FileProgress(self.paths, self.points)

    def task_done(self, index: int, result: Any) -> None:
        if not self.enabled:
            return
        if index < self.n_sweeps:
            self.sweeps_left -= 1
            if self.sweeps_left == 0:
                self._start_hbm()
        else:
            self.hbm_done += 1
            if self.hbm_bar is not None:
                self.hbm_bar.update(self.hbm_done)

    def _start_hbm(self) -> None:
        self.watcher.stop()
        self.watcher = None
        self.phases.finish()
        self.phases.start(f"{self.n_hbm} continuations, at most {self.budget_s:g} s each")
        self.hbm_bar = Progress(self.n_hbm, "HBM continuations")
        self.hbm_bar.update(self.hbm_done)
        self.ticker = Ticker(self.hbm_bar)

    def stop(self) -> None:
        """End of the run (or an interruption): stop the progress threads."""
        if self.watcher is not None:
            self.watcher.stop()
        if self.ticker is not None:
            self.ticker.stop()
            self.hbm_bar.close()
            self.phases.finish()
