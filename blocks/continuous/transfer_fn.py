"""Continuous-time SISO transfer function in s."""
from __future__ import annotations

import math

from cosim.block import CONTINUOUS, Param, Port
from cosim.errors import ParameterError

from .linear import is_biproper, normalise_tf, realise
from .state_space import StateSpace


class TransferFn(StateSpace):
    """A continuous-time transfer function H(s) = num(s) / den(s), zero initial state.

    Y(s) = (b_0 s^q + ... + b_q) / (a_0 s^n + ... + a_n) U(s), coefficients in descending
    powers of s (num [1], den [1, 1] is 1 / (s + 1)); proper only (q <= n). Realised as
    controllable canonical state space (scipy.signal.tf2ss) with n engine-integrated
    states; the input is feedthrough only if the function is biproper (q = n).
    """

    type_name = "transfer_fn"
    inputs = (Port("u", size=1, doc="input signal"),)
    outputs = (Port("y", size=1, doc="filtered signal"),)
    params = (
        Param("num", kind="vector", doc="numerator coefficients, descending powers of s"),
        Param("den", kind="vector", doc="denominator coefficients, descending powers of s"),
    )
    sample_time = CONTINUOUS

    def check(self) -> None:
        self._num, self._den = normalise_tf(self.num, self.den)
        self._n = len(self._den) - 1
        self._m = self._p = 1
        self._feedthrough = is_biproper(self._num, self._den)
        # degenerate coefficients (e.g. 1e-300 leading 1e300): the normalised system
        # must be finite, or the run would integrate inf / NaN from t = 0
        a0 = self._den[0]
        scaled = [c / a0 for c in self._num + self._den]
        if not all(math.isfinite(c) for c in scaled):
            raise ParameterError("gives a degenerate system: coefficients divided by the "
                                 "leading den coefficient are not finite", "den",
                                 hint="rescale num and den")

    def initialize(self, ctx) -> None:
        self._set_system(*realise(self._num, self._den))
        self._x0 = [0.0] * self._n
        super().initialize(ctx)
