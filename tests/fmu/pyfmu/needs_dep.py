"""pythonfmu test FMU: y = u. The fixture adds `import wmr_cosim_missing_dep` at the top
of the copy inside the FMU, as if it had been exported where that module exists."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class needs_dep(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.y = 0.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.y = self.u
        return True
