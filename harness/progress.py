"""Progress output for long work: points done, rate and ETA on stderr (one line, rewritten in a
terminal; a line every few seconds otherwise so logs stay short)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Call ``update(done)`` as work finishes; ``close()`` prints the final line."""

    def __init__(self, total: int, label: str = "points", stream: TextIO | None = None,
                 interval_s: float = 5.0) -> None:  # fmt: skip
        self.total, self.label = total, label
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = 0.2 if self.tty else interval_s
        self.t0 = time.perf_counter()
        self.last = -1e9
        self.done = 0

    def line(self) -> str:
        elapsed = time.perf_counter() - self.t0
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("nan")
        width = 24
        filled = int(width * self.done / max(self.total, 1))
        bar = "#" * filled + "." * (width - filled)
        return (f"[{bar}] {self.done}/{self.total} {self.label}, {elapsed:.0f} s, "
                f"{rate:.2f}/s, ETA {eta:.0f} s")  # fmt: skip

    def update(self, done: int) -> None:
        finished = done >= self.total and self.done < self.total
        self.done = done
        now = time.perf_counter()
        if now - self.last >= self.interval and done < self.total or finished or self.last == -1e9:
            self.last = now
            self.stream.write(("\r" if self.tty else "") + self.line() + ("" if self.tty else "\n"))
            self.stream.flush()

    def advance(self, n: int = 1) -> None:
        self.update(self.done + n)

    def close(self) -> None:
        self.last = -1e9
        self.update(self.done)
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
