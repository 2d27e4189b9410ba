"""Ramp source."""
from __future__ import annotations

from dataclasses import replace

from cosim.block import CONTINUOUS, Block, Param, Port

from blocks.math.specialise import compile_function, minus, per_element, plus, times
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
        self.output = self._specialised()
        self.output(0.0)

    def _specialised(self):
        env = {"y": self.y, "Y0": tuple(p[0] for p in self._pairs),
               "K": tuple(p[1] for p in self._pairs)}
        lines = [f"dt = {minus('t', self.start_time, env)}", "if dt < 0.0:", "    dt = 0.0"]

        def element(i):
            if isinstance(i, str):
                return ["y[i] = Y0[i] + K[i] * dt"]
            y0, k = self._pairs[i]
            return [f"y[{i}] = {plus(y0, times(k, 'dt', env), env)}"]
        return compile_function("ramp_output", "t", lines + per_element(len(self.y), element),
                                env, owner=self)

    def output(self, t: float) -> None:
        """Reference behaviour (replaced per instance in initialize)."""
        dt = t - self.start_time
        if dt < 0.0:
            dt = 0.0
        y, i = self.y, 0
        for y0, k in self._pairs:
            y[i] = y0 + k * dt
            i += 1
