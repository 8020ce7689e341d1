"""Time histories of an FMU through any master session: settle, then record whole periods."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from harness.fmi.masters import Session


def time_history(
    session: Session,
    frequency: float,
    outputs: Sequence[str],
    settle_periods: int,
    keep_periods: int,
    samples_per_period: int,
) -> np.ndarray:
    """Rows [t (s), outputs...] over the last ``keep_periods`` periods of ``2 pi / frequency``
    (rad/s) after ``settle_periods``, ``samples_per_period`` communication steps per period;
    the first row is the start of the recorded span."""
    h = 2 * math.pi / frequency / samples_per_period
    for _ in range(settle_periods * samples_per_period):
        session.step(h)
    read = session.reader(outputs)
    n = keep_periods * samples_per_period
    rows = np.empty((n + 1, len(outputs) + 1))
    start = session.time
    rows[0, 0], rows[0, 1:] = start, read()
    for i in range(1, n + 1):
        # communication times computed, not accumulated: the recorded grid stays exact
        session.step(start + i * h - session.time)
        rows[i, 0], rows[i, 1:] = session.time, read()
    return rows
