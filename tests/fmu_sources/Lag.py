"""Test FMU: first-order lag y' = (u - y) / T, exact discretisation over each step.

It fails (raises in doStep) once y exceeds ``fail_above``, to test fault handling.
"""

import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Lag(Fmi2Slave):
    author = "redundant-pm-cosim tests"
    description = "first-order lag, exact discretisation"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.y = 0.0
        self.T = 0.1
        self.y0 = 0.0
        self.fail_above = 1e300
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        for name in ("T", "y0", "fail_above"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))

    def exit_initialization_mode(self):
        self.y = self.y0

    def do_step(self, current_time, step_size):
        a = math.exp(-step_size / self.T)
        self.y = a * self.y + (1.0 - a) * self.u
        if self.y > self.fail_above:
            raise RuntimeError(f"y = {self.y} exceeds fail_above = {self.fail_above}")
        return True
