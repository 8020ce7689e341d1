"""Shipped FMUs on a worker: each is written into this user's cache folder, one per model hash,
and extracted there once: ``$RAVIGNEAUX_FMU_CACHE``, else ``$XDG_CACHE_HOME/ravigneaux-fmu``,
else ``~/.cache/ravigneaux-fmu``. numba's compiled-kernel cache lives next to the extracted
sources, so a restarted worker does not compile again.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

FMU_NAME = "RavigneauxGearset.fmu"

#: sha256 -> (FMU file, extraction folder) on this worker, filled by the plugin
SHIPPED: dict[str, tuple[str, str]] = {}
#: sha256 -> seconds the plugin took on this worker to write and extract the FMU
EXTRACT_SECONDS: dict[str, float] = {}
#: sha256 -> why this worker refused the FMU (it differs from the client)
REFUSED: dict[str, str] = {}


def worker_cache_dir() -> Path:
    """Where this machine's user keeps shipped FMUs."""
    if os.environ.get("RAVIGNEAUX_FMU_CACHE"):
        return Path(os.environ["RAVIGNEAUX_FMU_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "ravigneaux-fmu"


def sha256_of(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def install_fmu(data: bytes, sha256: str, cache: Path | None = None) -> tuple[str, str]:
    """Write the FMU bytes into ``<cache>/<sha256>/`` and extract them there (each step once:
    what another worker of this user already did is reused). Returns (FMU file, unzip folder)."""
    from harness.fmi.fmu_runner import ExtractedFmu

    if sha256_of(data) != sha256:
        raise ValueError(f"the shipped FMU does not match its sha256 {sha256}")
    folder = (cache or worker_cache_dir()) / sha256
    folder.mkdir(parents=True, exist_ok=True)
    fmu = folder / FMU_NAME
    if not fmu.exists():
        fd, tmp = tempfile.mkstemp(prefix=".fmu-", dir=folder)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, fmu)  # atomic: a concurrent worker sees the whole file or none
    unzip = folder / "unzip"
    ExtractedFmu(fmu, unzip)  # extracts once (atomic rename), reused afterwards
    return str(fmu), str(unzip)


def local_fmu(model) -> tuple[str, str]:
    """(FMU file, unzip folder) to run ``model`` here: its own paths, or this worker's copy of a
    shipped FMU."""
    if not model.fmu_sha256:
        return model.fmu, model.unzip_dir
    if model.fmu_sha256 in REFUSED:
        from harness.cluster.check import ClusterError

        raise ClusterError(REFUSED[model.fmu_sha256])
    if model.fmu_sha256 in SHIPPED:
        return SHIPPED[model.fmu_sha256]
    folder = worker_cache_dir() / model.fmu_sha256
    if (folder / FMU_NAME).exists():  # installed by an earlier worker process of this user
        return str(folder / FMU_NAME), str(folder / "unzip")
    raise RuntimeError(f"FMU {model.fmu_sha256[:16]} was not shipped to this worker (plugin missing)")


__all__ = ["EXTRACT_SECONDS", "install_fmu", "local_fmu", "sha256_of", "worker_cache_dir"]
