"""cosim.graph: the port-level dependency graph, loops and evaluation order."""
from __future__ import annotations

from cosim.block import Port
from cosim.diagram import LoopPolicy
from cosim.graph import (describe_loop, evaluation_order, find_loops, loop_allowed,
                         output_dependencies, strongly_connected)
from cosim.model import Node, Wire


def _node(name, ins=(), outs=("y",), feed=True, depends=None):
    return Node(name, None, "t", {p: Port(p, feedthrough=feed) for p in ins},
                {p: Port(p, depends=depends) for p in outs})


def _wire(src, dst, dport="u", sport="y"):
    return Wire(src, sport, [0], dst, dport, [0], None, True)


def test_outputs_depend_on_feedthrough_inputs_narrowed_by_depends():
    n = _node("p", ins=("u", "v"), outs=("pose",), depends=("v",))
    assert output_dependencies(n) == {"pose": {"v"}}
    assert output_dependencies(_node("q", ins=("u",), feed=False)) == {"y": set()}
    assert output_dependencies(_node("sink", ins=("u",), outs=())) == {None: {"u"}}


def test_tarjan_finds_components_in_reverse_topological_order():
    succ = {1: [(2, None)], 2: [(3, None), (1, None)], 3: [(4, None)], 4: [(3, None)]}
    assert [sorted(c) for c in strongly_connected([1, 2, 3, 4], succ)] == [[3, 4], [1, 2]]


def test_a_feedthrough_cycle_is_a_loop_and_a_state_cut_is_not():
    nodes = {"a": _node("a", ins=("u",)), "b": _node("b", ins=("u",))}
    wires = [_wire("a", "b"), _wire("b", "a")]
    (loop,) = find_loops(nodes, wires)
    assert loop.blocks == ["a", "b"]
    assert describe_loop(loop) == "a.y -> b.u; b.y -> a.u (back to a; all inputs feedthrough)"
    nodes["b"] = _node("b", ins=("u",), feed=False)
    assert find_loops(nodes, wires) == []


def test_per_port_dependencies_break_block_level_cycles():
    """A plant whose pose reads no input and a controller fed by the pose: no loop; the plant
    runs twice (pose first, acceleration after the controller)."""
    nodes = {"plant": _node("plant", ins=("tau",), outs=("pose", "acc")),
             "ctl": _node("ctl", ins=("u",))}
    nodes["plant"].outputs["pose"] = Port("pose", depends=())
    wires = [_wire("plant", "ctl", sport="pose"), _wire("ctl", "plant", dport="tau")]
    assert find_loops(nodes, wires) == []
    assert evaluation_order(nodes, wires, []) == ["plant", "ctl", "plant"]


def test_order_is_topological_then_declaration_order():
    nodes = {n: _node(n, ins=("u",)) for n in ("sink", "mid", "src")}
    nodes["src"] = _node("src")
    wires = [_wire("src", "mid"), _wire("mid", "sink")]
    assert evaluation_order(nodes, wires, []) == ["src", "mid", "sink"]


def test_loop_policy_allows_by_mode_or_by_named_members():
    assert loop_allowed(["a", "b"], LoopPolicy(mode="solve"))
    assert loop_allowed(["a", "b", "c"], LoopPolicy(mode="error", allow=[["a", "c"]]))
    assert not loop_allowed(["a", "b"], LoopPolicy(mode="error", allow=[["a", "z"]]))
