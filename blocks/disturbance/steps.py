"""Piecewise-constant disturbance torques: steps at given times."""
from __future__ import annotations

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, kernel_slot
from cosim.errors import ParameterError
from blocks.robot.params import WHEELS

_EPS = 1e-9
"""Tolerance [s] so that a step at t = k h is taken at that step despite float rounding."""


class TorqueSteps(Block):
    """Torque steps (a piecewise-constant e_tau, eq 17): torque = initial for t < times[0],
    then values[k] for t >= times[k]."""

    type_name = "torque_steps"
    outputs = (Port("torque", size=2, unit="N m", doc="disturbance torques [right, left]",
                    elements=WHEELS),)
    params = (
        Param("times", kind="vector", default=[1.0], unit="s", doc="step times, increasing"),
        Param("values", kind="matrix", default=[[0.1, 0.1]], unit="N m",
              doc="torque [right, left] from each step time on, one row per time"),
        Param("initial", kind="vector", default=[0.0, 0.0], unit="N m",
              doc="torque before the first step", size=2),
    )
    sample_time = CONTINUOUS

    def check(self) -> None:
        if any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise ParameterError(f"must be strictly increasing, got {self.times}", "times")
        if len(self.values) != len(self.times) or any(len(r) != 2 for r in self.values):
            raise ParameterError(f"needs one row [right, left] per step time "
                                 f"({len(self.times)}), got {self.values}", "values")

    def initialize(self, ctx) -> None:
        # p: [n step times, times, then [right, left] of initial and of each step]
        levels = [*self.initial, *(v for row in self.values for v in row)]
        self.use_kernel([float(len(self.times)), *self.times, *levels])
        self.output(0.0)

    output = kernel_slot   # the kernel's, from initialize


def torque_steps_output(t, p, x, z, u, y):
    """Kernel: the level of the last step time <= t (+ _EPS), initial before the first."""
    n = int(p[0])
    k = 0
    while k < n and p[1 + k] <= t + _EPS:
        k += 1
    o = 1 + n + 2 * k
    y[0][0] = p[o]
    y[0][1] = p[o + 1]


TorqueSteps.kernel = Kernel(output=torque_steps_output)
