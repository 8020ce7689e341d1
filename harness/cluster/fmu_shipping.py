"""The FMU travels with the work to the workers of a remote Dask cluster.

The client reads the FMU file and registers a worker plugin that carries its bytes. The scheduler
keeps the plugin and hands it to every worker, also to one that joins or restarts later (after a
lost worker), which installs it in its own cache folder (``harness.cluster.fmu_cache``). A worker never
reads the client's files; it needs only the installed package.
"""

from __future__ import annotations

import time
from pathlib import Path

from distributed.diagnostics.plugin import WorkerPlugin

from harness.cluster import fmu_cache


class FmuPlugin(WorkerPlugin):
    """Carries one FMU's bytes to every worker and installs it there at worker start. It also
    carries the client's fingerprint: a worker that differs (one that joined after the check
    at connection) refuses the FMU, and its tasks fail with that reason."""

    idempotent = True  # registered once per FMU content: a second run does not send it again

    def __init__(self, data: bytes, sha256: str, client_fingerprint: dict[str, str]) -> None:
        self.data, self.sha256, self.client_fingerprint = data, sha256, client_fingerprint
        self.name = plugin_name(sha256)

    def setup(self, worker=None) -> None:
        from harness.cluster.check import differences, fingerprint

        address = getattr(worker, "address", "here")
        problem = differences(address, fingerprint(), self.client_fingerprint)
        if problem:
            fmu_cache.REFUSED[self.sha256] = problem
            return
        t0 = time.perf_counter()
        fmu_cache.SHIPPED[self.sha256] = fmu_cache.install_fmu(self.data, self.sha256)
        fmu_cache.EXTRACT_SECONDS[self.sha256] = time.perf_counter() - t0


def plugin_name(sha256: str) -> str:
    return f"ravigneaux-fmu-{sha256[:16]}"


def ship_fmu(client, fmu: str | Path) -> str:
    """Register the FMU file with the cluster (once per content) and return its sha256, by which
    workers find their own copy."""
    from harness.cluster.check import ClusterError, cannot_run, fingerprint, lacks_package

    data = Path(fmu).read_bytes()
    sha = fmu_cache.sha256_of(data)
    try:
        client.register_plugin(FmuPlugin(data, sha, fingerprint()), name=plugin_name(sha))
    except Exception as exc:  # a worker without the package cannot even load the plugin
        if lacks_package(exc):
            raise ClusterError(cannot_run(exc)) from None
        raise
    return sha


__all__ = ["FmuPlugin", "plugin_name", "ship_fmu"]
