"""Continuous-time linear state-space system."""
from __future__ import annotations

from cosim.block import CONTINUOUS, Block, Kernel, kernel_slot

from .linear import (STATE_SPACE_PORTS_AND_PARAMS, LinearSystem, check_state_space,
                     check_vector_length, linear_derivatives, linear_output)


class StateSpace(LinearSystem, Block):
    """A continuous-time linear system dx/dt = A x + B u, y = C x + D u.

    x(0) = x0; the engine's solver integrates x. The input is feedthrough only if D has a
    non-zero entry.
    """

    type_name = "state_space"
    inputs, outputs, params = STATE_SPACE_PORTS_AND_PARAMS
    sample_time = CONTINUOUS

    def check(self) -> None:
        n, D = check_state_space(self.A, self.B, self.C, self.D)
        self._x0 = check_vector_length(self.x0, n, "x0")
        self._set_system(self.A, self.B, self.C, D)

    def state_count(self) -> int:
        return self._n

    def initialize(self, ctx) -> None:
        self.x[:] = self._x0
        self.use_kernel(self._dense)
        self.output(0.0)

    output = kernel_slot   # the kernel's, from initialize


StateSpace.kernel = Kernel(output=linear_output, derivatives=linear_derivatives)
