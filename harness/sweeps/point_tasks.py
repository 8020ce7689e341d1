"""One sweep point as a Dask task, run on a worker.

A stepped sweep is a chain: point i starts from the FMU state point i-1 ended in. The task gets
that state as bytes and returns its row with the state after it, so any worker can run the next
point, and a point lost with its worker is simply run again from the same state (restoring a
serialized FMU state continues bit for bit). The worker keeps the instance of a chain's last
point: when the next point of that chain lands on the same worker, it continues in that instance
instead of restoring (the same state, without the instantiation cost).
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from typing import Any

from harness.sweeps.files import State
from harness.sweeps.model import FmuModel
from harness.sweeps.options import INDEPENDENT, SweepOptions
from harness.sweeps.point import PointRunner

#: chain key -> (runner, index of the point it ran last); a few per worker process
_RUNNERS: OrderedDict[str, tuple[PointRunner, int]] = OrderedDict()
_MAX_RUNNERS = 8
_LOCK = threading.Lock()
#: how this worker process started its points: in the chain's kept instance, or a new one
STARTS = {"continued": 0, "new_instance": 0}


def _take(chain: str, index: int, independent: bool) -> PointRunner | None:
    with _LOCK:
        entry = _RUNNERS.pop(chain, None)
    if entry is None:
        return None
    runner, last = entry
    if independent or last == index - 1:
        return runner
    runner.close()  # the chain went on elsewhere: this instance's state is stale
    return None


def _keep(chain: str, runner: PointRunner, index: int) -> None:
    with _LOCK:
        _RUNNERS[chain] = (runner, index)
        evicted = _RUNNERS.popitem(last=False)[1][0] if len(_RUNNERS) > _MAX_RUNNERS else None
    if evicted is not None:
        evicted.close()


def _worker_address() -> str | None:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return None


def run_point(
    model: FmuModel, options: SweepOptions, direction: str, index: int, state: State | None, chain: str
) -> dict[str, Any]:
    """Point ``index`` of ``direction``, from ``state`` (None: from rest). ``chain`` names the
    sequence this point belongs to (unique per run and direction). Returns {"row", "state"
    (after the point, stepped sweeps), "model_hash", "setup_s", "worker"}."""
    independent = direction == INDEPENDENT
    omega = float(options.omegas(direction)[index])
    t0 = time.perf_counter()
    runner = _take(chain, index, independent)
    STARTS["new_instance" if runner is None else "continued"] += 1
    if runner is None:
        runner = PointRunner.open(model, options, omega)
        if state is not None:
            runner.restore(*state)
    elif independent:
        runner.restart(omega)
    setup = time.perf_counter() - t0
    try:
        row = runner.point(omega, direction, index)
        after = None if independent else runner.checkpoint()
        model_hash = runner.model_hash()
    except BaseException:
        runner.close()
        raise
    if independent or index < len(options.omegas(direction)) - 1:
        _keep(chain, runner, index)
    else:
        runner.close()  # the chain's last point
    return {
        "row": row,
        "state": after,
        "model_hash": model_hash,
        "setup_s": setup,
        "worker": _worker_address(),
    }


def fmu_model_hash(model: FmuModel, options: SweepOptions) -> str:
    """The model hash the FMU reports on a worker (for a direction that had nothing left to run)."""
    runner = PointRunner.open(model, options, options.omega_min)
    try:
        return runner.model_hash()
    finally:
        runner.close()


__all__ = ["fmu_model_hash", "run_point"]
