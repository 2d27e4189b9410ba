"""Unit delay: the input one sample period later."""
from __future__ import annotations

from cosim.block import BASE, INHERIT, Block, Kernel, Param, Port, kernel_slot

from blocks.math.vectors import as_vector, copy_values, fit


class UnitDelay(Block):
    """Delay a signal by one sample period (z^-1); breaks algebraic loops.

    y[k] = x[k], x[k+1] = u[k], x[0] = initial. The output does not depend on the input
    at the same step, so the input is not feedthrough.
    """

    type_name = "unit_delay"
    inputs = (Port("u", size=INHERIT, doc="signal to delay", feedthrough=False),)
    outputs = (Port("y", size=INHERIT,
                    doc="the input of the previous sample (initial at the first one)", like="u"),)
    params = (Param("initial", kind="any", default=0.0,
                    doc="output at the first sample: a number (every element) or a list"),)
    sample_time = BASE

    def check(self) -> None:
        self._initial = as_vector(self.initial, "initial")

    def resolve_sizes(self, in_sizes: dict[str, int]) -> dict[str, int]:
        n = in_sizes["u"]
        fit(self._initial, n, "initial")
        return {"y": n}

    def initialize(self, ctx) -> None:
        self.y[:] = fit(self._initial, len(self.y), "initial")
        self.use_kernel((), self.y[:])   # z: the delayed sample

    output = update = kernel_slot   # the kernel's, from initialize


def delay_output(t, p, x, z, u, y):
    """Kernel: y[k] = x[k] (the state is z)."""
    copy_values(y[0], z)


def delay_update(t, p, x, z, u, y):
    """Kernel: x[k+1] = u[k]."""
    copy_values(z, u[0])


UnitDelay.kernel = Kernel(output=delay_output, update=delay_update)
