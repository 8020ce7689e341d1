"""Small helpers that collect parameter problems instead of raising on the first one."""

from __future__ import annotations

import math
from collections.abc import Iterable


class Problems:
    """Accumulates problem strings; ``raise_if_any`` raises one ParameterError with all."""

    def __init__(self) -> None:
        self.items: list[str] = []

    def add(self, message: str) -> None:
        self.items.append(message)

    def extend(self, messages: Iterable[str]) -> None:
        self.items.extend(messages)

    def finite(self, name: str, value: float) -> bool:
        try:
            ok = math.isfinite(float(value))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            self.add(f"{name} = {value!r}: must be a finite number")
        return ok

    def positive(self, name: str, value: float) -> None:
        if self.finite(name, value) and not value > 0:
            self.add(f"{name} = {value!r}: must be > 0")

    def nonnegative(self, name: str, value: float) -> None:
        if self.finite(name, value) and value < 0:
            self.add(f"{name} = {value!r}: must be >= 0")

    def integer_at_least(self, name: str, value: int, minimum: int) -> None:
        if not isinstance(value, int) or isinstance(value, bool):
            self.add(f"{name} = {value!r}: must be an integer")
        elif value < minimum:
            self.add(f"{name} = {value!r}: must be >= {minimum}")

    def one_of(self, name: str, value: object, allowed: Iterable[object]) -> None:
        allowed = tuple(allowed)
        if value not in allowed:
            self.add(f"{name} = {value!r}: must be one of {', '.join(map(repr, allowed))}")

    def raise_if_any(self, context: str = "parameters") -> None:
        from .errors import ParameterError

        if self.items:
            raise ParameterError(self.items, context)
