"""Piecewise-constant disturbance torques: steps at given times."""
from __future__ import annotations

from bisect import bisect_right

from cosim.block import CONTINUOUS, Block, Param, Port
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
        self._levels = [tuple(self.initial)] + [tuple(r) for r in self.values]
        self._times = list(self.times)
        self.output(0.0)

    def output(self, t: float) -> None:
        self.torque[0], self.torque[1] = self._levels[bisect_right(self._times, t + _EPS)]
