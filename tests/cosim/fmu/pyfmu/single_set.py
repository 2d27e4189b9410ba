"""pythonfmu test FMU: inputs a[0], a[1]; y = a[0] + 10 a[1]. Its set_real refuses a
call with more than one value reference (a whole vector in one fmi2SetReal)."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class single_set(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.a = [0.0, 0.0]
        self.y = 0.0
        for k in range(2):
            self.register_variable(Real(f"a[{k}]", causality=Fmi2Causality.input,
                                        getter=lambda k=k: self.a[k],
                                        setter=lambda v, k=k: self.a.__setitem__(k, v)))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def set_real(self, vrs, values):
        if len(vrs) > 1:
            raise ValueError(f"set_real takes one value reference per call, got {len(vrs)}")
        super().set_real(vrs, values)

    def do_step(self, current_time, step_size):
        self.y = self.a[0] + 10 * self.a[1]
        return True
