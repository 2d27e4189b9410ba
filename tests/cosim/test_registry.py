"""Block types: the explicit built-in table arrives through the entry-point group, and a
third-party table or class registers the same way."""
from __future__ import annotations

from importlib.metadata import entry_points

import pytest

import blocks
from cosim.block import Block, Port
from cosim.registry import ENTRY_POINT_GROUP, Registry, default_registry


class Doubler(Block):
    """Doubles its input.

    Inputs:
        u [1] (any): input
    Outputs:
        y [1] (any): 2 u
    """

    type_name = "doubler"
    inputs = (Port("u", size=1),)
    outputs = (Port("y", size=1),)

    def output(self, t):
        self.y[0] = 2.0 * self.u[0]


def test_builtin_table_is_registered_through_the_entry_point():
    names = {ep.name for ep in entry_points(group=ENTRY_POINT_GROUP)}
    assert "builtin" in names
    reg = default_registry()
    assert set(blocks.BLOCK_TABLE) <= set(reg.names())
    assert "fmu" in reg.names()  # the engine's own table
    assert reg.get("gain").__name__ == "Gain"


def test_third_party_class_and_table():
    reg = Registry()
    reg.add_entry("mine", Doubler)
    reg.add_entry("more", {"amp": "blocks.math.gain:Gain"})
    assert reg.get("doubler") is Doubler and reg.get("amp").__name__ == "Gain"
    with pytest.raises(ValueError, match="registered twice"):
        reg.add("doubler", "x:Y")
    with pytest.raises(TypeError):
        reg.add_entry("bad", 42)
    assert reg.suggest("dobler") == "doubler"


def test_table_entries_are_imported_lazily():
    reg = Registry({"lazy": "no_such_module_anywhere:Thing"})
    assert "lazy" in reg.names()
    with pytest.raises(ModuleNotFoundError):
        reg.get("lazy")
