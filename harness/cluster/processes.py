"""A Dask cluster started as a user starts one: a ``dask scheduler`` process and ``dask worker``
processes, each worker in its own working directory with its own HOME (so its own FMU cache).
For the cluster benchmark and the tests only; users start clusters with Dask's own tools.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path


def dask_command(*args: str) -> list[str]:
    """``dask ...`` from this interpreter's environment."""
    script = Path(sys.executable).parent / "dask"
    return [str(script), *args] if script.exists() else [sys.executable, "-m", "dask", *args]


def hiding_command(hidden: tuple[str, ...], cmd: list[str]) -> list[str]:
    """``cmd`` in a private mount namespace in which each ``hidden`` folder is an empty tmpfs."""
    mounts = " && ".join(f'mount -t tmpfs tmpfs "${{{i + 1}}}"' for i in range(len(hidden)))
    return [
        "unshare",
        "--mount",
        "--propagation",
        "private",
        "sh",
        "-c",
        f'{mounts} && shift {len(hidden)} && exec "$@"',
        "sh",
        *hidden,
        *cmd,
    ]


def can_hide_folders() -> bool:
    """Whether this machine can start a process with a folder hidden (see hiding_command)."""
    import shutil
    import tempfile

    if shutil.which("unshare") is None:
        return False
    with tempfile.TemporaryDirectory() as folder:
        probe = hiding_command((folder,), ["true"])
        return subprocess.run(probe, capture_output=True).returncode == 0


class DaskProcesses:
    """Context manager: scheduler on 127.0.0.1 plus ``workers`` worker processes under ``root``.

    ``python`` runs the workers (default: this interpreter); ``worker_env`` adds variables;
    ``nanny=False`` starts workers that are not restarted when they die; ``hidden`` folders are
    empty for the workers (each runs in its own mount namespace with an empty tmpfs over them:
    Linux, as root or with user namespaces), as on machines that do not share the client's."""

    def __init__(
        self,
        root: str | Path,
        workers: int = 2,
        python: str | None = None,
        worker_env: dict[str, str] | None = None,
        timeout_s: float = 60.0,
        nanny: bool = True,
        hidden: tuple[str | Path, ...] = (),
    ) -> None:
        self.root, self.nanny = Path(root), nanny
        self.hidden = tuple(str(Path(h).resolve()) for h in hidden)
        self.python, self.worker_env, self.timeout = python, worker_env or {}, timeout_s
        self.n_workers = workers
        self.scheduler: subprocess.Popen | None = None
        self.workers: list[subprocess.Popen] = []
        self.address = ""

    def __enter__(self) -> DaskProcesses:
        self.root.mkdir(parents=True, exist_ok=True)
        info = self.root / "scheduler.json"
        info.unlink(missing_ok=True)
        log = (self.root / "scheduler.log").open("w")
        self.scheduler = subprocess.Popen(
            dask_command(
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(info),
            ),
            cwd=self.root,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        deadline = time.monotonic() + self.timeout
        while not info.exists() or not info.read_text().strip():
            if time.monotonic() > deadline or self.scheduler.poll() is not None:
                self.__exit__()
                raise RuntimeError(f"dask scheduler did not start; see {self.root / 'scheduler.log'}")
            time.sleep(0.1)
        time.sleep(0.1)  # the file is written in one go, but give the writer a moment
        self.address = json.loads(info.read_text())["address"]
        for _ in range(self.n_workers):
            self.add_worker()
        return self

    def add_worker(self) -> subprocess.Popen:
        """One more ``dask worker`` process with its own folder and HOME."""
        i = len(self.workers)
        folder = self.root / f"worker{i}"
        home = folder / "home"
        home.mkdir(parents=True, exist_ok=True)
        env = {
            k: v
            for k, v in os.environ.items()
            if k not in ("PYTHONPATH", "XDG_CACHE_HOME", "RAVIGNEAUX_FMU_CACHE")
        }
        env |= {"HOME": str(home), **self.worker_env}
        if self.python:
            cmd = [self.python, "-m", "distributed.cli.dask_worker"]
        else:
            cmd = dask_command("worker")
        cmd += [
            self.address,
            "--nworkers",
            "1",
            "--nthreads",
            "1",
            "--no-dashboard",
            "--local-directory",
            str(folder / "scratch"),
            *([] if self.nanny else ["--no-nanny"]),
        ]
        if self.hidden:
            cmd = hiding_command(self.hidden, cmd)
        log = (folder / "worker.log").open("w")
        proc = subprocess.Popen(cmd, cwd=folder, env=env, stdout=log, stderr=subprocess.STDOUT)
        self.workers.append(proc)
        return proc

    def homes(self) -> list[Path]:
        return [self.root / f"worker{i}" / "home" for i in range(len(self.workers))]

    def wait_for_workers(self, n: int) -> None:
        from dask.distributed import Client

        with Client(self.address, timeout=self.timeout) as client:
            client.wait_for_workers(n, timeout=self.timeout)

    def __exit__(self, *exc) -> None:
        # workers first: a worker whose scheduler is gone waits to reconnect before it stops
        for group in (self.workers, [self.scheduler]):
            for proc in group:
                if proc is not None and proc.poll() is None:
                    proc.send_signal(signal.SIGTERM)
            for proc in group:
                if proc is None:
                    continue
                try:
                    proc.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()


__all__ = ["DaskProcesses", "can_hide_folders", "dask_command", "hiding_command"]
