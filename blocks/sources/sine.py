"""Sine-wave source."""
from __future__ import annotations

from dataclasses import replace
from math import sin

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, jitable

from blocks.math.specialise import TIME, ElementMath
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
        rows = [[{"bias": b, "amplitude": a, "frequency": w, "phase": p, "t": TIME}]
                for b, a, w, p in self._terms]
        self._math = ElementMath(wave, self.y, rows)
        self.output = self._math.compile("sine_output", owner=self)
        self.use_kernel([v for term in self._terms for v in term], interpreted=False)
        self.output(0.0)

    def output(self, t: float) -> None:
        """The definition, evaluated (replaced per instance in initialize by its compiled form)."""
        self._math.evaluate(t)


@jitable
def wave(bias, amplitude, frequency, phase, t):
    """The math of the sine source, per element."""
    return bias + amplitude * sin(frequency * t + phase)


def sine_output(t, p, x, z, u, y):
    """Kernel: p = [bias, amplitude, frequency, phase] per element."""
    out = y[0]
    for i in range(len(out)):
        o = 4 * i
        out[i] = wave(p[o], p[o + 1], p[o + 2], p[o + 3], t)


Sine.kernel = Kernel(output=sine_output)
