"""Integrator: continuous state integrated by the engine's solver."""
from __future__ import annotations

from cosim.block import CONTINUOUS, INHERIT, Block, Kernel, Param, Port, kernel_slot

from blocks.math.vectors import as_vector, copy_values, fit


class Integrator(Block):
    """Integrate a signal elementwise (1/s); the engine's solver advances the state.

    dx/dt = u, y = x, x(0) = initial. One state per input element; the output depends on
    the state only, so the input is not feedthrough (an integrator breaks algebraic loops).
    """

    type_name = "integrator"
    inputs = (Port("u", size=INHERIT, doc="signal to integrate", feedthrough=False),)
    outputs = (Port("y", size=INHERIT, doc="the integral of u plus initial", like="u"),)
    params = (Param("initial", kind="any", default=0.0,
                    doc="initial state: a number (every element) or a list"),)
    sample_time = CONTINUOUS

    def check(self) -> None:
        self._initial = as_vector(self.initial, "initial")
        self._n = len(self._initial)

    def resolve_sizes(self, in_sizes: dict[str, int]) -> dict[str, int]:
        self._n = in_sizes["u"]
        self._x_init = fit(self._initial, self._n, "initial")
        return {"y": self._n}

    def state_count(self) -> int:
        return self._n

    def initialize(self, ctx) -> None:
        self.x[:] = self._x_init
        self.y[:] = self._x_init
        self.use_kernel()

    output = kernel_slot   # the kernel's, from initialize


def integrator_output(t, p, x, z, u, y):
    """Kernel: y = x."""
    copy_values(y[0], x)


def integrator_derivatives(t, p, x, z, u, dx):
    """Kernel: dx/dt = u."""
    copy_values(dx, u[0])


Integrator.kernel = Kernel(output=integrator_output, derivatives=integrator_derivatives)
