"""cosim.state: the run's state as one object; declared attributes of every kind restored
exactly and in place; the file round trip keeps every value."""
from __future__ import annotations

import numpy as np
import pytest

from cosim.block import BASE, Block, Port
from cosim.checkpoint import read, write
from cosim.master import Simulation
from cosim.state import capture, restore


class Holder(Block):
    """Counts updates in state of every supported kind; y = the count."""

    outputs = (Port("y", size=1),)
    sample_time = BASE
    state_attrs = ("n", "hist", "arr", "pair", "table", "blob", "inner.v", "label", "nothing")

    def initialize(self, ctx):
        class Inner:
            v = 0.0
        self.n, self.hist, self.arr = 0, [], np.zeros(3)
        self.pair, self.table, self.blob = (0, 0.0), {}, b""
        self.inner, self.label, self.nothing = Inner(), "", None
        self.captured = self.hist          # a task holding the list

    def output(self, t):
        self.y[0] = float(self.n) + self.inner.v

    def update(self, t):
        self.n += 1
        self.hist.append(t / 3.0)
        self.arr += 0.1
        self.pair = (self.n, t / 7.0)
        self.table[f"k{self.n}"] = [t, 1e-300]
        self.blob += bytes([self.n % 256])
        self.inner.v = t * np.pi
        self.label = f"at {t}"


@pytest.fixture
def holder(registry, build):
    registry.add("holder", Holder)

    def sim():
        m = build("""
simulation: {step: 0.1, stop_time: 1.0}
blocks: {h: {type: holder}}
""")
        s = Simulation(m)
        s.start()
        return s
    return sim


def test_declared_attributes_round_trip_through_a_file(holder, tmp_path):
    a = holder()
    a.steps(0, 5, a.n_steps)                     # steps 0..4 done: the state before 5
    st = capture(a, 5)
    write(tmp_path / "s.ckpt", a.model, st)
    _, back = read(tmp_path / "s.ckpt")
    b = holder()
    captured = b.model.nodes["h"].block.captured
    assert restore(b, back) == 5
    ha, hb = a.model.nodes["h"].block, b.model.nodes["h"].block
    assert hb.n == ha.n == 5
    assert hb.hist == ha.hist and hb.captured is captured and captured == ha.hist
    assert hb.arr.tolist() == ha.arr.tolist() and hb.pair == ha.pair
    assert hb.table == ha.table and hb.blob == ha.blob == bytes(range(1, 6))
    assert hb.inner.v == ha.inner.v and hb.label == ha.label and hb.nothing is None
    a.steps(5, 11, a.n_steps)
    b.steps(5, 11, b.n_steps)
    assert b.buffer("h", "y") == a.buffer("h", "y") and hb.hist == ha.hist


def test_unsupported_value_is_named(holder):
    s = holder()
    s.model.nodes["h"].block.label = object()
    with pytest.raises(TypeError, match=r"cannot save a object \(attr/h.label\)"):
        capture(s, 0)


class KernelHolder(Holder):
    """A block converted to a kernel that still declares attributes it no longer sets."""

    state_attrs = ("n", "gone")

    def initialize(self, ctx):
        super().initialize(ctx)
        self.kernel_args = ([], [0.0])     # what use_kernel(p, z) keeps


def test_a_kernel_block_skips_declared_attributes_it_lost(registry, build):
    registry.add("kholder", KernelHolder)
    sims = []
    for _ in range(2):
        s = Simulation(build("simulation: {step: 0.1, stop_time: 1.0}\n"
                             "blocks: {h: {type: kholder}}\n"))
        s.start()
        sims.append(s)
    a, b = sims
    a.steps(0, 3, a.n_steps)
    a.model.nodes["h"].block.kernel_args[1][0] = 7.5
    st = capture(a, 3)
    assert sorted(st.data["blocks"]["h"]) == ["n"] and st.arrays["z/h"].tolist() == [7.5]
    restore(b, st)
    assert b.model.nodes["h"].block.kernel_args[1] == [7.5] and b.model.nodes["h"].block.n == 3
