"""Unions of intervals on the Omega axis (covered spans, refined windows, double-valued ranges)."""

from __future__ import annotations

from collections.abc import Iterable


def merge(ranges: Iterable[Iterable[float]], gap: float = 0.0) -> list[list[float]]:
    """The union of [lo, hi] intervals, ascending; intervals that overlap or lie within ``gap``
    of each other become one."""
    out: list[list[float]] = []
    for lo, hi in sorted([float(a), float(b)] for a, b in ranges):
        if out and lo <= out[-1][1] + gap:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return out
