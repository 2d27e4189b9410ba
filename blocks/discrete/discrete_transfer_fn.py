"""Discrete-time SISO transfer function in z."""
from __future__ import annotations

from cosim.block import BASE, Param, Port

from blocks.continuous.linear import is_biproper, normalise_tf, realise

from .discrete_state_space import DiscreteStateSpace


class DiscreteTransferFn(DiscreteStateSpace):
    """A discrete-time transfer function H(z) = num(z) / den(z), zero initial state.

    Y(z) = (b_0 z^q + ... + b_q) / (a_0 z^n + ... + a_n) U(z), coefficients in descending
    powers of z (num [1], den [1, -0.5] is 1 / (z - 0.5)); proper only (q <= n). Realised
    as controllable canonical state space (scipy.signal.tf2ss); the input is feedthrough
    only if the function is biproper (q = n).
    """

    type_name = "discrete_transfer_fn"
    inputs = (Port("u", size=1, doc="input signal"),)
    outputs = (Port("y", size=1, doc="filtered signal"),)
    params = (
        Param("num", kind="vector", doc="numerator coefficients, descending powers of z"),
        Param("den", kind="vector", doc="denominator coefficients, descending powers of z"),
    )
    sample_time = BASE

    def check(self) -> None:
        self._num, self._den = normalise_tf(self.num, self.den)
        self._m = self._p = 1
        self._feedthrough = is_biproper(self._num, self._den)

    def initialize(self, ctx) -> None:
        self._set_system(*realise(self._num, self._den))
        self._x0 = [0.0] * (len(self._den) - 1)
        super().initialize(ctx)
