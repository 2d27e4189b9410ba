"""pythonfmu test FMU: 0-based vector input u[0..2] (start 3, 0, 0) and outputs
y[0..2] = integral of u, n_set = how many times an element of u was written."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real


class vec0(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = [3.0, 0.0, 0.0]
        self.y = [0.0, 0.0, 0.0]
        self.n_set = 0
        for k in range(3):
            self.register_variable(Real(f"u[{k}]", causality=Fmi2Causality.input,
                                        getter=lambda k=k: self.u[k],
                                        setter=lambda v, k=k: self._set(k, v)))
        for k in range(3):
            self.register_variable(Real(f"y[{k}]", causality=Fmi2Causality.output,
                                        getter=lambda k=k: self.y[k]))
        self.register_variable(Integer("n_set", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete))

    def _set(self, k, v):
        self.u[k] = v
        self.n_set += 1

    def do_step(self, current_time, step_size):
        for k in range(3):
            self.y[k] += self.u[k] * step_size
        return True
