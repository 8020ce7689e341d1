"""Can this Dask cluster serve? Connect with a deadline, wait a little for workers, and check that
every worker runs the same package and numerical libraries as the client: a difference there can
change results, so it is an error, not a warning. Each problem is one ``ClusterError`` line.
A worker that joins later is checked by the FMU plugin when it arrives (``harness.cluster.fmu_shipping``).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from gearset.errors import SimulationError

#: seconds to reach the scheduler, and to wait for its first worker
CONNECT_TIMEOUT_S = 5.0
WORKER_TIMEOUT_S = 10.0
#: libraries whose version can change a result, besides the package itself
_LIBRARIES = ("numpy", "scipy", "numba", "fmpy", "pythonfmu")


class ClusterError(SimulationError):
    """The Dask cluster cannot run the work (unreachable, no workers, or workers that differ)."""


def fingerprint() -> dict[str, str]:
    """What must agree between client and workers: the package version, hashes of the harness
    and model sources that run on the workers, the Python minor version and the numerical
    libraries."""
    import importlib.metadata
    import platform

    import harness
    from gearset_fmu import fmu_hash

    root = Path(harness.__file__).parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    out = {
        "ravigneaux-fmu": importlib.metadata.version("ravigneaux-fmu"),
        "harness sources": h.hexdigest()[:12],
        "model sources": fmu_hash()[:12],
        "python": ".".join(platform.python_version_tuple()[:2]),
    }
    for name in _LIBRARIES:
        out[name] = importlib.metadata.version(name)
    return out


def connect(
    scheduler: str, connect_timeout: float = CONNECT_TIMEOUT_S, worker_timeout: float = WORKER_TIMEOUT_S
):
    """A checked client of the cluster at ``scheduler``; ClusterError when it cannot serve."""
    from dask.distributed import Client

    try:
        client = Client(scheduler, timeout=connect_timeout)
    except (OSError, ValueError, TypeError) as exc:
        raise ClusterError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    try:
        try:
            client.wait_for_workers(1, timeout=worker_timeout)
        except TimeoutError:
            raise ClusterError(
                f"the Dask scheduler at {scheduler} has no workers (waited {worker_timeout:g} s)"
            ) from None
        check_workers(client)
    except BaseException:
        client.close()
        raise
    return client


def check_workers(client) -> None:
    """Raise ClusterError naming the first worker that lacks the package or differs."""
    mine = fingerprint()
    theirs = client.run(fingerprint, on_error="return")
    problems = []
    for address, fp in sorted(theirs.items()):
        problem = cannot_run(fp, address) if isinstance(fp, Exception) else differences(address, fp, mine)
        if problem:
            problems.append(problem)
    if problems:
        more = f" (and {len(problems) - 1} more worker(s))" if len(problems) > 1 else ""
        raise ClusterError(problems[0] + more)


def lacks_package(exc: BaseException) -> bool:
    """An error from a worker without the package (Dask may pass it on as a plain Exception)."""
    text = str(exc)
    return isinstance(exc, ImportError) or any(
        f"No module named '{m}" in text for m in ("harness", "gearset", "gearset_fmu")
    )


def cannot_run(exc: BaseException, worker: str | None = None) -> str:
    who = f"Dask worker {worker}" if worker else "a Dask worker"
    return (
        f"{who} cannot run the harness ({exc}); install the package there "
        "(pip install ravigneaux-fmu, the same version as the client)"
    )


def differences(worker: str, theirs: dict[str, str], mine: dict[str, str]) -> str | None:
    """What differs between a worker's fingerprint and the client's, as one sentence (or None)."""
    diff = [f"{k} {theirs.get(k)} (client {v})" for k, v in mine.items() if theirs.get(k) != v]
    return f"Dask worker {worker} differs from the client: {', '.join(diff)}" if diff else None


__all__ = [
    "ClusterError",
    "cannot_run",
    "check_workers",
    "connect",
    "differences",
    "fingerprint",
    "lacks_package",
]
