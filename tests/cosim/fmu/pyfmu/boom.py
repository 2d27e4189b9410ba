"""pythonfmu test FMU: y = integral of u; do_step raises from t >= 0.25 s."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class boom(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 1.0
        self.y = 0.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if current_time >= 0.25:
            raise RuntimeError(f"boom at t={current_time:g}")
        self.y += self.u * step_size
        return True
