"""Ramp source."""
from __future__ import annotations

from dataclasses import replace

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, jitable

from blocks.math.specialise import TIME, ElementMath
from blocks.math.vectors import as_vector, common_length, fit


class Ramp(Block):
    """A ramp that starts at a given time.

    y = initial + slope * max(0, t - start_time) (elementwise; scalars broadcast).
    """

    type_name = "ramp"
    outputs = (Port("y", size="slope",
                    doc="the ramp signal (size: the longer of slope and initial)"),)
    params = (
        Param("slope", kind="any", default=1.0,
              doc="rate of change per second: a number or a list"),
        Param("start_time", kind="float", default=0.0, unit="s",
              doc="time the ramp starts rising"),
        Param("initial", kind="any", default=0.0,
              doc="value up to start_time: a number or a list"),
    )
    sample_time = CONTINUOUS

    def check(self) -> None:
        vecs = {"slope": as_vector(self.slope, "slope"),
                "initial": as_vector(self.initial, "initial")}
        n = common_length(vecs)
        self._pairs = tuple(zip(fit(vecs["initial"], n, "initial"),
                                fit(vecs["slope"], n, "slope")))

    def port_specs(self):
        return (), (replace(self.outputs[0], size=len(self._pairs)),)

    def initialize(self, ctx) -> None:
        rows = [[{"initial": y0, "slope": k, "t": TIME, "start_time": self.start_time}]
                for y0, k in self._pairs]
        self._math = ElementMath(ramp, self.y, rows)
        self.output = self._math.compile("ramp_output", owner=self)
        self.use_kernel([self.start_time] + [v for pair in self._pairs for v in pair],
                        interpreted=False)
        self.output(0.0)

    def output(self, t: float) -> None:
        """The definition, evaluated (replaced per instance in initialize by its compiled form)."""
        self._math.evaluate(t)


@jitable
def ramp(initial, slope, t, start_time):
    """The math of the ramp source, per element (t - start_time < 0 exactly when t <
    start_time; NaN passes)."""
    return initial + slope * (0.0 if t < start_time else t - start_time)


def ramp_output(t, p, x, z, u, y):
    """Kernel: p = [start_time, then initial, slope per element]."""
    out = y[0]
    for i in range(len(out)):
        out[i] = ramp(p[1 + 2 * i], p[2 + 2 * i], t, p[0])


Ramp.kernel = Kernel(output=ramp_output)
