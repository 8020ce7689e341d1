"""A pythonfmu slave that does nothing: one Real output, a doStep that returns at once. Timing
it gives pythonfmu's fixed cost of a doStep and of a one-value fmi2GetReal (the floor any
pythonfmu FMU pays per communication step, whatever its model costs)."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class EmptySlave(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.y = 0.0
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        return True
