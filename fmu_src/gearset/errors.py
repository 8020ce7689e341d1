"""Exceptions raised by the model package."""

from __future__ import annotations


class ParameterError(ValueError):
    """Invalid parameters. ``problems`` lists every problem found, each naming the value."""

    def __init__(self, problems: list[str], context: str = "parameters") -> None:
        self.problems = list(problems)
        self.context = context
        lines = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"invalid {context} ({len(self.problems)} problem(s)):\n{lines}")


class SimulationError(RuntimeError):
    """A kernel run that failed (for example a state that became non-finite)."""

    def __init__(self, message: str, time: float | None = None, where: str | None = None) -> None:
        self.time = time
        self.where = where
        super().__init__(message)
