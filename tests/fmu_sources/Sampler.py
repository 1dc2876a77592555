"""Test FMU: a sampled proportional controller, u = K (r - y) computed at the start of each
step from the inputs set before it, held over the step."""

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Sampler(Fmi2Slave):
    author = "redundant-pm-cosim tests"
    description = "sampled P controller"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.r = 0.0
        self.y = 0.0
        self.u = 0.0
        self.K = 1.0
        self.register_variable(Real("r", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.input))
        self.register_variable(Real("u", causality=Fmi2Causality.output))
        self.register_variable(Real("K", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.tunable))

    def do_step(self, current_time, step_size):
        self.u = self.K * (self.r - self.y)
        return True
