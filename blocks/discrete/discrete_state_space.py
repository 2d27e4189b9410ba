"""Discrete-time linear state-space system."""
from __future__ import annotations

from cosim.block import BASE, Block, Kernel, kernel_slot

from blocks.continuous.linear import (STATE_SPACE_PORTS_AND_PARAMS, LinearSystem,
                                      check_state_space, check_vector_length,
                                      discrete_output, discrete_update)


class DiscreteStateSpace(LinearSystem, Block):
    """A discrete-time linear system x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k].

    x[0] = x0. The input is feedthrough only if D has a non-zero entry.
    """

    type_name = "discrete_state_space"
    inputs, outputs, params = STATE_SPACE_PORTS_AND_PARAMS
    sample_time = BASE

    def check(self) -> None:
        n, D = check_state_space(self.A, self.B, self.C, self.D)
        self._x0 = check_vector_length(self.x0, n, "x0")
        self._set_system(self.A, self.B, self.C, D)

    def initialize(self, ctx) -> None:
        self.use_kernel(self._dense, [*self._x0, *self._x0])   # z: x[k], the next x
        self.output(0.0)

    output = update = kernel_slot   # the kernel's, from initialize


DiscreteStateSpace.kernel = Kernel(output=discrete_output, update=discrete_update)
