"""Step source."""
from __future__ import annotations

from dataclasses import replace

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, jitable

from blocks.math.specialise import TIME, ElementMath
from blocks.math.vectors import as_vector, common_length, fit


class Step(Block):
    """A step from one value to another at a given time.

    y = before for t < time, y = after for t >= time (elementwise; scalars broadcast).
    """

    type_name = "step"
    outputs = (Port("y", size="after",
                    doc="the step signal (size: the longer of before and after)"),)
    params = (
        Param("time", kind="float", default=1.0, unit="s", doc="time of the step"),
        Param("before", kind="any", default=0.0,
              doc="value before the step: a number or a list"),
        Param("after", kind="any", default=1.0,
              doc="value from the step on: a number or a list"),
    )
    sample_time = CONTINUOUS

    def check(self) -> None:
        vecs = {"before": as_vector(self.before, "before"),
                "after": as_vector(self.after, "after")}
        n = common_length(vecs)
        self._before = fit(vecs["before"], n, "before")
        self._after = fit(vecs["after"], n, "after")

    def port_specs(self):
        return (), (replace(self.outputs[0], size=len(self._after)),)

    def initialize(self, ctx) -> None:
        rows = [[{"before": b, "after": a, "t": TIME, "time": self.time}]
                for b, a in zip(self._before, self._after)]
        self._math = ElementMath(step, self.y, rows)
        self.output = self._math.compile("step_output", owner=self)
        self.use_kernel([self.time] + list(self._before) + list(self._after), interpreted=False)
        self.output(0.0)

    def output(self, t: float) -> None:
        """The definition, evaluated (replaced per instance in initialize by its compiled form)."""
        self._math.evaluate(t)


@jitable
def step(before, after, t, time):
    """The math of the step source, per element."""
    return after if t >= time else before


def step_output(t, p, x, z, u, y):
    """Kernel: p = [time, before_1..n, after_1..n]."""
    out = y[0]
    n = len(out)
    for i in range(n):
        out[i] = step(p[1 + i], p[1 + n + i], t, p[0])


Step.kernel = Kernel(output=step_output)
