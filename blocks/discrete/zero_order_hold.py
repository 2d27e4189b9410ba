"""Zero-order hold: sample a signal and hold it."""
from __future__ import annotations

from cosim.block import BASE, INHERIT, Block, Kernel, Port, kernel_slot

from blocks.math.vectors import copy_values


class ZeroOrderHold(Block):
    """Sample a signal at the block's hits and hold it in between.

    y(t) = u(t_k) for t_k <= t < t_k + period (the engine holds a discrete block's outputs
    between its hits; give the diagram block a sample time to sample slower than the base
    step).
    """

    type_name = "zero_order_hold"
    inputs = (Port("u", size=INHERIT, doc="signal to sample"),)
    outputs = (Port("y", size=INHERIT, doc="the sampled and held signal", like="u"),)
    sample_time = BASE

    def initialize(self, ctx) -> None:
        self.use_kernel()

    output = kernel_slot   # the kernel's, from initialize


def hold_output(t, p, x, z, u, y):
    """Kernel: y = u at the block's hits (held between them by the engine)."""
    copy_values(y[0], u[0])


ZeroOrderHold.kernel = Kernel(output=hold_output)
