"""Progress output for long work: points done, rate and ETA on stderr (one line, rewritten in a
terminal; a line every few seconds otherwise so logs stay short)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Call ``update(done)`` as work finishes; ``close()`` prints the final line."""

    def __init__(
        self, total: int, label: str = "points", stream: TextIO | None = None, interval_s: float = 5.0
    ) -> None:
        self.total, self.label = total, label
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = 0.2 if self.tty else interval_s
        self.t0 = time.perf_counter()
        self.last = -1e9
        self.done = 0
        self.shown = -1

    def line(self) -> str:
        elapsed = time.perf_counter() - self.t0
        width = 24
        filled = int(width * self.done / max(self.total, 1))
        bar = "#" * filled + "." * (width - filled)
        head = f"[{bar}] {self.done}/{self.total} {self.label}, {elapsed:.0f} s"
        if self.done == 0:  # no rate yet, so no ETA to tell
            return head
        rate = self.done / elapsed
        return f"{head}, {rate:.2f}/s, ETA {(self.total - self.done) / rate:.0f} s"

    def update(self, done: int) -> None:
        finished = done >= self.total and self.done < self.total
        self.done = done
        now = time.perf_counter()
        if now - self.last >= self.interval and done < self.total or finished or self.last == -1e9:
            self.last, self.shown = now, done
            self.stream.write(("\r" if self.tty else "") + self.line() + ("" if self.tty else "\n"))
            self.stream.flush()

    def advance(self, n: int = 1) -> None:
        self.update(self.done + n)

    def close(self) -> None:
        if self.shown != self.done:  # the last line already shows the final count otherwise
            self.last = -1e9
            self.update(self.done)
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


class Phases:
    """Numbered phase lines on stderr: ``[1/3] FMU build and kernel compile ...`` when a phase
    starts and ``... done in 6.1 s`` when it ends."""

    def __init__(self, names: list[str], stream: TextIO | None = None) -> None:
        self.names = names
        self.stream = stream if stream is not None else sys.stderr
        self.index, self.t0 = -1, 0.0

    def _say(self, text: str) -> None:
        self.stream.write(f"[{self.index + 1}/{len(self.names)}] {self.names[self.index]}: {text}\n")
        self.stream.flush()

    def start(self, detail: str = "") -> None:
        self.index += 1
        self.t0 = time.perf_counter()
        self._say(detail or "started")

    def finish(self, detail: str = "") -> None:
        self._say(f"done in {time.perf_counter() - self.t0:.1f} s" + (f" ({detail})" if detail else ""))


class FileProgress:
    """Progress from the rows that tasks append to CSV files (a header line each), polled in a
    thread: the same whether the tasks run here or in worker processes."""

    def __init__(self, paths: list, total: int, label: str = "points") -> None:
        import threading

        self.paths, self.bar = paths, Progress(total, label)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _count(self) -> int:
        n = 0
        for p in self.paths:
            try:
                n += max(0, p.read_text().count("\n") - 1)
            except FileNotFoundError:
                pass
        return n

    def _run(self) -> None:
        while not self._stop.wait(0.5):
            self.bar.update(self._count())

    def stop(self) -> None:
        self._stop.set()
        self.thread.join()
        self.bar.done = self._count()
        self.bar.close()
