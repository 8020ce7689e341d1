"""One FMU instance's parameter and input values and its co-simulation model: what a master's
calls do to them, independent of the FMI library that delivers the calls.

Rules: a fixed parameter cannot change after initialisation; an input goes to the running
model at once; a tunable parameter rebuilds the model (keeping its state) before the next
step; outputs read in Initialization Mode come from a model built with the values set so far.
Problems are reported through ``log(message, severity)`` (severity "error", "discard" or
"warning"), never raised.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from . import cosim, interface

#: what restoring a saved state replaces (and puts back if the state does not fit)
_RESTORED = (
    "values",
    "explicit",
    "model",
    "readers",
    "arena",
    "slots",
    "read_plans",
    "_run",
    "dirty",
    "initialised",
    "problems",
)
#: what every saved state holds
_STATE_KEYS = ("model_hash", "values", "model", "dirty", "explicit", "initialised")


class GearsetInstance:
    """Values (FMI name -> value) of the parameters and inputs, the names the master has set,
    and the model built from them (None before initialisation or while they are invalid).
    ``readers``, ``arena`` and ``slots`` (FMI name -> arena index) read the current model's
    outputs; ``read_plans`` is the reader's cache for them, emptied whenever the model changes."""

    def __init__(self, model_hash: str, log: Callable[[str, str], None]) -> None:
        self.model_hash = model_hash
        self.log = log
        settable = [v for v in interface.all_variables() if v.causality in ("parameter", "input")]
        self.values: dict[str, Any] = {v.name: v.start for v in settable}
        self.fixed = {v.name for v in interface.parameters() if v.variability == "fixed"}
        self.explicit: set[str] = set()
        self.model: cosim.CoSimModel | None = None
        self.problems: list[str] = []
        self.dirty = False
        self.initialised = False
        self.start_time = 0.0
        self._bind_outputs()

    # --- values ---------------------------------------------------------------------------------
    def set(self, name: str, value: Any) -> None:
        if self.initialised and name in self.fixed:
            self.log(
                f"set {name} = {value!r} rejected: a fixed parameter cannot change after initialisation "
                f"(it stays {self.values[name]!r}; reset the instance to change it)",
                "error",
            )
            return
        self.values[name] = value
        self.explicit.add(name)
        if self.model is None:
            return
        if not self.initialised:  # outputs read in Initialization Mode: computed afresh
            self.model = None
            self._bind_outputs()
            return
        if name in interface.INPUT_ATTRIBUTES:
            self.model.set_input(name, value)
        else:
            self.dirty = True  # a tunable parameter: rebuild the model before the next step
            self._run = None

    def calculated_output_torque(self) -> float:
        if self.model is not None:
            return self.model.output_torque_static
        return interface.variable("load.output_torque").start

    def output(self, name: str, default: Any) -> Any:
        if not self.readers and not self.initialised:
            self._initial_outputs()
        return self.readers[name]() if self.readers else default

    # --- lifecycle ------------------------------------------------------------------------------
    def exit_initialization(self) -> None:
        """Build and initialise the model; bad parameters are logged as errors here, and every
        step then is refused."""
        self.initialised = True
        self.model = self._new_model()
        if self.model is None:
            return
        try:
            self._push_inputs()
            self.model.initialize(self.start_time)
            self._bind_outputs()
        except Exception as exc:  # noqa: BLE001 - reported like a parameter problem
            self._fail([f"initialisation failed: {exc}"])

    def terminate(self) -> None:
        self.model = None
        self._bind_outputs()

    def step(self, current_time: float, step_size: float) -> bool:
        """One communication step; False (and a logged reason) if it is refused or discarded."""
        run = self._run
        if run is not None:  # a model without a pending rebuild: the compiled step at once
            status = run(current_time, step_size)
            return status == cosim.STATUS_OK or self._discarded(status, current_time, step_size)
        if self.model is None:
            reason = "; ".join(self.problems) or "not initialised"
            self.log(f"doStep refused: invalid parameters: {reason}", "discard")
            return False
        if self.dirty and not self._rebuild():
            return False
        try:
            self.model.step(current_time, step_size)
        except Exception as exc:  # noqa: BLE001 - SimulationError, or anything unexpected
            self._log_discard(exc, current_time, step_size)
            return False
        return True

    def _discarded(self, status: int, current_time: float, step_size: float) -> bool:
        """False, and the reason the compiled step gave ``status`` logged."""
        try:
            self.model.refused(status, current_time, step_size)
        except Exception as exc:  # noqa: BLE001 - SimulationError, or anything unexpected
            self._log_discard(exc, current_time, step_size)
        return False

    def _log_discard(self, exc: Exception, current_time: float, step_size: float) -> None:
        self.log(f"step from t = {current_time!r} s by {step_size!r} s discarded: {exc}", "discard")

    def _rebuild(self) -> bool:
        """The model rebuilt from the changed tunable parameters, in the old model's state; the
        last valid model is kept (and the problems logged) if they are invalid."""
        previous = self.model
        rebuilt = self._new_model()
        if rebuilt is None:
            self.model = previous
            self._bind_outputs()
            return False
        rebuilt.carry_state_from(previous)
        self.model, self.dirty = rebuilt, False
        self._bind_outputs()
        return True

    def _initial_outputs(self) -> None:
        """Outputs read in Initialization Mode (FMI 2.0 allows it, and a master may pass them on
        before the first step): from a model initialised with the values set so far. Problems
        are reported at exitInitializationMode, as always."""
        try:
            self.model = cosim.CoSimModel(*interface.build_model_inputs(self.values))
            self._push_inputs()
            self.model.initialize(self.start_time)
        except Exception:  # noqa: BLE001 - outputs stay at their defaults until then
            self.model = None
        self._bind_outputs()

    def _new_model(self) -> cosim.CoSimModel | None:
        try:
            model = cosim.CoSimModel(*interface.build_model_inputs(self.values))
        except Exception as exc:  # noqa: BLE001 - parameter problems, reported one by one
            self._fail(getattr(exc, "problems", [f"{type(exc).__name__}: {exc}"]))
            return None
        self.problems = []
        return model

    def _push_inputs(self) -> None:
        self.values.update(self.model.apply_start_inputs(self.values, self.explicit))

    def _fail(self, problems: list[str]) -> None:
        self.problems = list(problems)
        self.model = None
        self._bind_outputs()
        for problem in self.problems:
            self.log(problem, "error")

    def _bind_outputs(self) -> None:
        self.read_plans: dict = {}
        self._run = None if self.model is None or self.dirty or not self.initialised else self.model.stepper()
        if self.model is None:
            self.readers, self.arena, self.slots = {}, None, {}
            return
        self.readers = self.model.readers()
        self.arena = self.model.arena
        self.slots = self.model.real_slots()

    # --- saved state: parameters, inputs and the complete integrator state ----------------------
    def saved_state(self) -> dict[str, Any]:
        return {
            "model_hash": self.model_hash,
            "values": dict(self.values),
            "model": None if self.model is None else self.model.get_state(),
            "dirty": self.dirty,
            "explicit": sorted(self.explicit),
            "initialised": self.initialised,
        }

    def restore(self, state: Any) -> None:
        """Continue from a saved state; one that does not fit is logged and leaves the instance
        as it was."""
        problem = state_problem(state, set(self.values), self.model_hash)
        if problem:
            self.log(
                f"fmi2SetFMUstate: saved state rejected, {problem}; the instance keeps its state",
                "error",
            )
            return
        kept = {name: getattr(self, name) for name in _RESTORED}
        try:
            self._restore(state)
        except Exception as exc:  # noqa: BLE001 - a state that does not fit this model
            for name, value in kept.items():
                setattr(self, name, value)
            self.log(
                f"fmi2SetFMUstate: saved state rejected ({type(exc).__name__}: {exc}); the "
                "instance keeps its state",
                "error",
            )

    def _restore(self, state: dict[str, Any]) -> None:
        self.values = dict(state["values"])
        self.explicit = set(state["explicit"])
        self.initialised = bool(state["initialised"])
        if state["model"] is None:
            self.model = None
            self._bind_outputs()
            return
        model = self._new_model()
        if model is None:
            raise ValueError("its parameters are invalid: " + "; ".join(self.problems))
        model.set_state(state["model"])
        self.model, self.dirty = model, bool(state["dirty"])
        self._bind_outputs()


def state_problem(state: Any, names: set, model_hash: str) -> str:
    """Why ``state`` cannot be a saved state of this FMU ('' if it can be)."""
    if not isinstance(state, dict):
        return "not a saved state of this FMU"
    if "unusable" in state:
        return str(state["unusable"])
    missing = [k for k in _STATE_KEYS if k not in state]
    if missing:
        return f"not a saved state of this FMU (no {', '.join(missing)})"
    if state["model_hash"] != model_hash:
        return (
            f"it was saved by another model (model hash {str(state['model_hash'])[:16]}..., this FMU's "
            f"is {model_hash[:16]}...): restore it in the FMU that saved it"
        )
    if not isinstance(state["values"], dict) or set(state["values"]) != names:
        return "its variable values do not belong to this FMU"
    return ""
