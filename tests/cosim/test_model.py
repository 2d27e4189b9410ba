"""cosim.model: the checked diagram that elaborate produces (nodes, wires, rates, steps)."""
from __future__ import annotations

import pytest

import cosim
from cosim.errors import DiagramError
from cosim.model import Model, Node, Wire

TEXT = """
name: m
simulation: {step: 0.01, stop_time: 0.5}
blocks:
  c: {type: const, params: {value: 2.0}}
  a: {type: add}
  h: {type: hold, sample_time: [0.05, 0.02]}
  d: {type: decay}
connections: [c.y -> a.a, c.y -> a.b, "c.y -> a.c[0]", "c.y -> a.c[1]", a.y -> h.u]
"""


def test_nodes_hold_resolved_ports_rates_and_states(build):
    model = build(TEXT)
    assert isinstance(model, Model) and cosim.Model is Model
    assert list(model.nodes) == ["c", "a", "h", "d"]
    a, h, d = model.nodes["a"], model.nodes["h"], model.nodes["d"]
    assert isinstance(a, Node) and a.type_name == "add"
    assert (a.in_sizes, a.out_sizes) == ({"a": 1, "b": 1, "c": 2}, {"y": 1, "z": 2})
    assert (h.continuous, h.period, h.offset) == (False, 5, 2)
    assert (d.continuous, d.n_states) == (True, 1)
    assert model.n_steps == 50 and model.loops == []


def test_wires_resolve_element_indices_and_mark_whole_connections(build):
    wires = build(TEXT).wires
    assert all(isinstance(w, Wire) for w in wires)
    whole = [(w.src, w.dst, w.dst_port) for w in wires if w.whole]
    assert whole == [("c", "a", "a"), ("c", "a", "b"), ("a", "h", "u")]
    sel = [(w.src_idx, w.dst_idx) for w in wires if w.dst_port == "c"]
    assert sel == [([0], [0]), ([0], [1])]
    assert wires[0].where.line == 9


def test_has_output_and_has_update_follow_the_block(build):
    nodes = build(TEXT).nodes
    assert nodes["h"].has_update and not nodes["a"].has_update
    assert nodes["c"].has_output
    blk = nodes["a"].block
    blk.update = lambda t: None  # set on the instance (as initialize may)
    assert nodes["a"].has_update


def test_stop_time_must_be_a_whole_number_of_steps(build):
    with pytest.raises(DiagramError, match=r"not a whole number of steps.*use 0\.5 or 0\.51"):
        build(TEXT.replace("stop_time: 0.5", "stop_time: 0.505"))
    assert build(TEXT.replace("stop_time: 0.5", "stop_time: 0.3")).n_steps == 30


def test_model_is_data_only():
    with pytest.raises(TypeError):
        Model()  # spec, nodes, wires and loops are required
