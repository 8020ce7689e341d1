"""Sweep directions on Dask, one task per point; the client writes every file.

Each stepped direction is a chain of point tasks (``harness.sweeps.point_tasks``): the client submits
point i+1 with the FMU state that point i returned, after writing point i's row and checkpoint.
So every finished point is on disk before the next is awaited, an interrupted run resumes from
the same files as a serial one, and a point lost with its worker is rerun by Dask from the
same state, giving the same row. Independent points are all submitted at once and written in
the order they finish (resume matches them by index). Chains of different directions and
parameter sets run side by side, two per worker at a time.

On a remote cluster (a client without a local cluster) the FMU is shipped to the workers first.
"""

from __future__ import annotations

import dataclasses
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from harness.sweeps.sweep import (
    INDEPENDENT,
    FmuModel,
    SweepOptions,
    column_names,
    direction_files,
    run_direction,
)

#: seconds between checks that the cluster still has workers while points are running
_POLL_S = 2.0
#: chains running at once per worker (more wait): enough to keep a worker busy while the client
#: writes a result, few enough that the worker keeps every running chain's instance
_CHAINS_PER_WORKER = 2


@dataclass(frozen=True)
class DirectionJob:
    """One sweep direction of one model, with the folder its files go to (None: no files)."""

    model: FmuModel
    options: SweepOptions
    direction: str
    out: str | None = None


def run_directions(
    jobs: list[DirectionJob],
    client=None,
    resume: bool = False,
    on_point: Callable[[list[float]], None] | None = None,
) -> list[dict[str, Any]]:
    """Run every job, in this process (client None) or as point tasks on ``client``. Results in
    job order, as ``run_direction`` returns them."""
    if client is None:
        return [run_direction(j.model, j.options, j.direction, j.out, resume, on_point) for j in jobs]
    return _Stream(client, jobs, resume, on_point).run()


def worker_models(client, models: list[FmuModel]) -> list[FmuModel]:
    """The models as the workers run them: a remote cluster gets each FMU file shipped once."""
    from harness.cluster.local import is_remote

    if not is_remote(client):  # a local cluster sees this filesystem
        return models
    from harness.cluster.fmu_shipping import ship_fmu

    shas: dict[str, str] = {}
    for m in models:
        if m.fmu not in shas:
            shas[m.fmu] = ship_fmu(client, m.fmu)
    return [dataclasses.replace(m, fmu="", unzip_dir="", fmu_sha256=shas[m.fmu]) for m in models]


class _Chain:
    """Client-side bookkeeping of one job: its files, rows, the next point to submit."""

    def __init__(self, job: DirectionJob, model: FmuModel, key: str, resume: bool) -> None:
        self.job, self.model, self.key = job, model, key
        self.count = len(job.options.omegas(job.direction))
        self.files = None
        self.rows: list[list[float]] = []
        self.state = None
        self.todo = list(range(self.count))
        if job.out is not None:
            self.files = direction_files(job.model, job.options, job.direction, job.out, resume)
            self.state, self.todo = self.files.state, list(self.files.missing)
        self.resumed = self.count - len(self.todo)
        self.model_hash: str | None = None
        self.in_flight = 0
        self.t0 = time.perf_counter()
        self.elapsed = 0.0

    @property
    def independent(self) -> bool:
        return self.job.direction == INDEPENDENT

    def record(self, index: int, result: dict[str, Any]) -> None:
        if self.files is not None:
            self.files.record(index, result["row"], result["state"])
        else:
            self.rows.append(result["row"])
        self.state, self.model_hash = result["state"], result["model_hash"]
        self.elapsed = time.perf_counter() - self.t0

    def result(self) -> dict[str, Any]:
        index = column_names(self.job.options).index("index")
        rows = self.files.sorted_rows() if self.files else sorted(self.rows, key=lambda r: r[index])
        return {
            "direction": self.job.direction,
            "rows": rows,
            "model_hash": self.model_hash,
            "elapsed_s": self.elapsed,
            "resumed_points": self.resumed,
        }


def _raise_if_package_missing(exc: Exception) -> None:
    from harness.cluster.check import ClusterError, cannot_run, lacks_package

    if lacks_package(exc):  # a worker without the package joined after the check
        raise ClusterError(cannot_run(exc)) from None


class _Stream:
    def __init__(
        self, client, jobs: list[DirectionJob], resume: bool, on_point: Callable[[list[float]], None] | None
    ) -> None:
        self.client, self.on_point = client, on_point
        models = worker_models(client, [j.model for j in jobs])
        token = uuid.uuid4().hex[:12]  # a worker never continues an instance of another run
        self.chains = [_Chain(j, m, f"{token}-{i}", resume) for i, (j, m) in enumerate(zip(jobs, models))]
        self.pending: dict[str, tuple[_Chain, int, Any]] = {}  # key -> (chain, index, future)

    def _submit(self, chain: _Chain, index: int, state, worker: str | None = None) -> Any:
        from harness.sweeps.point_tasks import run_point

        # prefer the worker that ran the chain's last point (it keeps that instance); another
        # worker may still take or steal the task, e.g. when that one is gone
        where = {} if worker is None else {"workers": [worker], "allow_other_workers": True}
        job = chain.job
        fut = self.client.submit(
            run_point,
            chain.model,
            job.options,
            job.direction,
            index,
            state,
            chain.key,
            pure=False,
            key=f"point-{chain.key}-{index}",
            **where,
        )
        self.pending[fut.key] = (chain, index, fut)
        chain.in_flight += 1
        return fut

    def _start_chains(self) -> None:
        """Start waiting chains while fewer than _CHAINS_PER_WORKER per worker are running: each
        worker then keeps the instances of its few chains, and a grid's combinations finish
        one after another rather than all at the end."""
        limit = _CHAINS_PER_WORKER * max(1, len(self.client.scheduler_info()["workers"]))
        while self.waiting and self.running < limit:
            chain = self.waiting.pop(0)
            self.running += 1
            if chain.independent:
                for index in chain.todo:
                    self._submit(chain, index, None)
            else:
                self._submit(chain, chain.todo.pop(0), chain.state)

    def run(self) -> list[dict[str, Any]]:
        self.waiting = [c for c in self.chains if c.todo]
        self.running = 0
        self._start_chains()
        try:
            while self.pending:
                for fut in self._next_done():
                    chain, index, _ = self.pending.pop(fut.key)
                    chain.in_flight -= 1
                    try:
                        result = fut.result()
                    except Exception as exc:
                        _raise_if_package_missing(exc)
                        raise
                    fut.release()  # the result is here: a lost worker must not make Dask recompute it
                    chain.record(index, result)  # on disk before the next point is awaited
                    if self.on_point is not None:
                        self.on_point(result["row"])
                    if not chain.independent and chain.todo:
                        self._submit(chain, chain.todo.pop(0), result["state"], result["worker"])
                    elif chain.in_flight == 0:  # the chain is done
                        self.running -= 1
                        self._start_chains()
        finally:
            if self.pending:  # an error: stop what is still queued or running
                self.client.cancel([f for _, _, f in self.pending.values()])
        self._fill_model_hashes()
        return [c.result() for c in self.chains]

    def _next_done(self) -> set:
        """Finished futures; ClusterError when the cluster has had no worker for a while (a lost
        worker that is not replaced would otherwise leave the run waiting for ever)."""
        from dask.distributed import wait

        from harness.cluster.check import WORKER_TIMEOUT_S, ClusterError

        without_workers = 0.0
        while True:
            try:
                done, _ = wait(
                    [f for _, _, f in self.pending.values()], timeout=_POLL_S, return_when="FIRST_COMPLETED"
                )
                return done
            except TimeoutError:
                pass
            without_workers = 0.0 if self.client.scheduler_info()["workers"] else without_workers + _POLL_S
            if without_workers >= WORKER_TIMEOUT_S:
                raise ClusterError(
                    f"every worker of the Dask cluster at {self.client.scheduler.address} is "
                    "gone; finished points are on disk (--resume continues)"
                )

    def _fill_model_hashes(self) -> None:
        """A direction resumed with nothing left to run still reports the FMU's model hash."""
        from harness.sweeps.point_tasks import fmu_model_hash

        for chain in self.chains:
            if chain.model_hash is None:
                chain.model_hash = self.client.submit(
                    fmu_model_hash, chain.model, chain.job.options, pure=False
                ).result()


__all__ = ["DirectionJob", "run_directions", "worker_models"]
