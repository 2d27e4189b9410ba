"""Small engine-only blocks for the engine's unit tests (no robot, no block library)."""
from __future__ import annotations

import pytest

from cosim.block import BASE, Block, Param, Port
from cosim.diagram import loads
from cosim.elaborate import elaborate
from cosim.registry import Registry


class Const(Block):
    """y = value."""

    params = (Param("value", kind="float", default=1.0, doc="the output"),)
    outputs = (Port("y", size=1),)

    def output(self, t):
        self.y[0] = self.value


class Scale(Block):
    """y = k * u (feedthrough)."""

    params = (Param("k", kind="float", default=2.0, doc="the gain", low=-10.0, high=10.0),
              Param("label", kind="str", default="", doc="a name"))
    inputs = (Port("u", size=1),)
    outputs = (Port("y", size=1),)

    def output(self, t):
        self.y[0] = self.k * self.u[0]


class Add(Block):
    """y = a + b (feedthrough), two-element vector input c passed through to z."""

    inputs = (Port("a", size=1), Port("b", size=1), Port("c", size=2, optional=True))
    outputs = (Port("y", size=1), Port("z", size=2))

    def output(self, t):
        self.y[0] = self.a[0] + self.b[0]
        self.z[:] = self.c


class Hold(Block):
    """A discrete sample-and-hold: y is the input sampled at the last update (no feedthrough)."""

    sample_time = BASE
    inputs = (Port("u", size=1, feedthrough=False),)
    outputs = (Port("y", size=1),)
    held = 0.0

    def output(self, t):
        self.y[0] = self.held

    def update(self, t):
        self.held = self.u[0]


class Decay(Block):
    """x' = -rate * x + u, y = x (continuous, one state)."""

    params = (Param("rate", kind="float", default=1.0, doc="decay rate"),
              Param("x0", kind="float", default=1.0, doc="initial state"))
    inputs = (Port("u", size=1, optional=True),)
    outputs = (Port("y", size=1),)
    n_states = 1

    def initialize(self, ctx):
        self.x[:] = [self.x0]

    def output(self, t):
        self.y[0] = self.x[0]

    def derivatives(self, t):
        return [-self.rate * self.x[0] + self.u[0]]


TABLE = {"const": Const, "scale": Scale, "add": Add, "hold": Hold, "decay": Decay}


@pytest.fixture
def registry() -> Registry:
    return Registry(dict(TABLE))


@pytest.fixture
def build(registry):
    """build(yaml_text, overrides=()) -> the checked Model, with the blocks above."""
    def make(text: str, overrides=()):
        return elaborate(loads(text, "t.yaml", list(overrides)), registry)
    return make
