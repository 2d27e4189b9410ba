"""Sine-wave source."""
from __future__ import annotations

from dataclasses import replace
from math import sin

from cosim.block import CONTINUOUS, Block, Param, Port

from blocks.math.specialise import (compile_function, negative_zero, per_element, plus,
                                     times)
from blocks.math.vectors import as_vector, common_length, fit

_NAMES = ("amplitude", "frequency", "phase", "bias")


class Sine(Block):
    """Sine waves, one per element (e.g. a harmonic disturbance torque per wheel).

    y_i = bias_i + amplitude_i * sin(frequency_i * t + phase_i); each parameter is a number
    (used for every element) or a list. [1e4 sin t, 1e4 cos t] is amplitude [1e4, 1e4],
    frequency 1, phase [0, pi/2].
    """

    type_name = "sine"
    outputs = (Port("y", size="amplitude",
                    doc="the sine waves (size: the longest parameter list)"),)
    params = (
        Param("amplitude", kind="any", default=1.0, doc="peak value: a number or a list"),
        Param("frequency", kind="any", default=1.0, unit="rad/s",
              doc="angular frequency: a number or a list"),
        Param("phase", kind="any", default=0.0, unit="rad",
              doc="phase at t = 0: a number or a list"),
        Param("bias", kind="any", default=0.0,
              doc="offset added to the wave: a number or a list"),
    )
    sample_time = CONTINUOUS

    def check(self) -> None:
        vecs = {name: as_vector(getattr(self, name), name) for name in _NAMES}
        n = common_length(vecs)
        a, w, p, b = (fit(vecs[name], n, name) for name in _NAMES)
        self._terms = tuple(zip(b, a, w, p))

    def port_specs(self):
        return (), (replace(self.outputs[0], size=len(self._terms)),)

    def initialize(self, ctx) -> None:
        self.output = self._specialised()
        self.output(0.0)

    def _specialised(self):
        terms = self._terms
        env = {"y": self.y, "sin": sin, "TERMS": terms}

        def element(i):
            if isinstance(i, str):
                return ["b, a, w, p = TERMS[i]", "y[i] = b + a * sin(w * t + p)"]
            b, a, w, p = terms[i]
            arg = times(w, "t", env)
            # a phase of +0.0 only turns an argument of -0.0 into 0.0; after sin, the
            # amplitude and the bias both give the same value, unless the bias is -0.0
            if p != 0.0 or negative_zero(b):
                arg = plus(p, arg, env, first=False)
            return [f"y[{i}] = {plus(b, times(a, f'sin({arg})', env), env)}"]
        return compile_function("sine_output", "t", per_element(len(terms), element), env,
                                owner=self)

    def output(self, t: float) -> None:
        """Reference behaviour (replaced per instance in initialize)."""
        y, i = self.y, 0
        for b, a, w, p in self._terms:
            y[i] = b + a * sin(w * t + p)
            i += 1
