"""The diagram format: shared parameters, extends, overrides, element selection, positions."""
from __future__ import annotations

import numpy as np
import pytest

from cosim.diagram import load, loads, parse_endpoint
from cosim.elaborate import elaborate
from cosim.errors import DiagramError
from cosim.master import Simulation
from cosim.probe import Probe
from cosim.yamlsrc import load_text

BASE = """
name: base
simulation: {step: 0.1, stop_time: 0.3}
parameters:
  robot: {k: 2.0, vec: [1.0, 2.0, 3.0]}
blocks:
  c: {type: constant, params: {value: $robot.vec}}
  g: {type: gain, params: {k: $robot.k}}
  s: {type: sum, params: {signs: "++"}}
connections:
  - c.y -> g.u
  - g.y -> s.u1
  - c.y -> s.u2
"""


def _run(spec, signals):
    sim = Simulation(elaborate(spec))
    p = Probe(sim, signals)
    sim.add_recorder(p)
    sim.run()
    return p


def test_shared_parameters_and_references():
    p = _run(loads(BASE, "b.yaml"), ["g.y", "s.y"])
    np.testing.assert_allclose(p["g.y"][-1], [2, 4, 6])
    np.testing.assert_allclose(p["s.y"][-1], [3, 6, 9])


def test_extends_merges_and_replaces_connections_by_destination(tmp_path):
    (tmp_path / "base.yaml").write_text(BASE)
    (tmp_path / "case.yaml").write_text("""
extends: base.yaml
name: case
parameters: {robot: {k: -1.0}}
blocks:
  d: {type: constant, params: {value: [10.0, 20.0, 30.0]}}
connections:
  - d.y -> s.u2
""")
    spec = load(tmp_path / "case.yaml")
    assert spec.name == "case" and spec.parameters["robot"]["vec"] == [1.0, 2.0, 3.0]
    p = _run(spec, ["s.y"])
    np.testing.assert_allclose(p["s.y"][-1], [9, 18, 27])  # -1*c + d
    assert len(spec.texts) == 2  # both files go into the trace


def test_extends_can_remove_a_block(tmp_path):
    (tmp_path / "base.yaml").write_text(BASE + "  - s.y -> h.u\n" + "")
    (tmp_path / "base.yaml").write_text(BASE.replace("blocks:\n", "blocks:\n  extra: {type: clock}\n"))
    (tmp_path / "case.yaml").write_text("extends: base.yaml\nblocks: {extra: null}\n")
    assert "extra" not in load(tmp_path / "case.yaml").blocks


def test_extends_errors_point_at_the_child(tmp_path):
    (tmp_path / "case.yaml").write_text("extends: nothere.yaml\nblocks: {}\n")
    with pytest.raises(DiagramError, match=r"case.yaml:1:10: error: base diagram 'nothere.yaml' not found"):
        load(tmp_path / "case.yaml")
    (tmp_path / "a.yaml").write_text("extends: b.yaml\n")
    (tmp_path / "b.yaml").write_text("extends: a.yaml\n")
    with pytest.raises(DiagramError, match="extends cycle"):
        load(tmp_path / "a.yaml")


def test_overrides_set_params_simulation_and_shared_values():
    spec = loads(BASE, "b.yaml", ["g.k=5", "simulation.stop_time=0.5", "parameters.robot.vec=[0, 0, 1]"])
    assert spec.blocks["g"].params["k"] == 5 and spec.simulation.stop_time == 0.5
    p = _run(spec, ["s.y"])
    np.testing.assert_allclose(p["s.y"][-1], [0, 0, 6])


def test_element_selection_and_several_destinations():
    text = """
name: sel
simulation: {step: 0.1, stop_time: 0.1}
blocks:
  c: {type: constant, params: {value: [1.0, 2.0, 3.0, 4.0]}}
  a: {type: gain, params: {k: 1.0}}
  b: {type: gain, params: {k: 1.0}}
  m: {type: mux, params: {sizes: [2, 1]}}
connections:
  - c.y[1:3] -> a.u
  - c.y[3,0] -> b.u, m.u1
  - c.y[2] -> m.u2
"""
    p = _run(loads(text, "s.yaml"), ["a.y", "b.y", "m.y"])
    np.testing.assert_allclose(p["a.y"][-1], [2, 3])
    np.testing.assert_allclose(p["b.y"][-1], [4, 1])
    np.testing.assert_allclose(p["m.y"][-1], [4, 1, 3])


def test_destination_selection_builds_a_vector():
    text = """
name: dst
simulation: {step: 0.1, stop_time: 0.1}
blocks:
  one: {type: constant, params: {value: 1.0}}
  two: {type: constant, params: {value: [2.0, 3.0]}}
  g: {type: gain, params: {k: 10.0}}
connections:
  - one.y -> g.u[2]
  - two.y -> g.u[0:2]
"""
    p = _run(loads(text, "d.yaml"), ["g.y"])
    np.testing.assert_allclose(p["g.y"][-1], [20, 30, 10])


@pytest.mark.parametrize("text,block,port,idx", [
    ("a.y", "a", "y", None), ("blk_1.out[0:2]", "blk_1", "out", [0, 1]),
    ("a.y[3, 1]", "a", "y", [3, 1]), (" a.y[2:] ", "a", "y", [2, 3, 4]),
])
def test_endpoint_syntax(text, block, port, idx):
    ep = parse_endpoint(text)
    assert (ep.block, ep.port) == (block, port)
    assert (ep.select.resolve(5) if ep.select else None) == idx


def test_positions_are_kept_for_every_value():
    data, marks = load_text("a:\n  b: [1, 2]\n  c: {d: 1e-3}\n", "f.yaml")
    assert data["a"]["c"]["d"] == 0.001  # YAML 1.1 would read 1e-3 as a string
    assert str(marks[("a", "b", 1)]) == "f.yaml:2:10"
    assert str(marks[("a", "c", "d")]) == "f.yaml:3:10"


def test_stop_time_auto_follows_the_longest_block_duration():
    text = """
name: auto
simulation: {step: 0.01, stop_time: auto}
blocks:
  ref: {type: trajectory, params: {path: waypoints, waypoints: [[0, 0], [2, 0], [3, 1]], speed: 0.5}}
  turn: {type: trajectory, params: {path: circle, radius: 1.0}}   # endless: no duration
"""
    model = elaborate(loads(text, "a.yaml"))
    duration = model.nodes["ref"].block.duration
    stop = model.spec.simulation.stop_time  # duration + 1 s, rounded up to whole steps
    assert duration + 1.0 <= stop < duration + 1.0 + 0.01
    assert 5.0 < duration < 10.0 and model.n_steps == round(stop / 0.01)
    assert model.n_steps * 0.01 == pytest.approx(stop, abs=1e-12)
    assert elaborate(loads(text, "a.yaml", ["simulation.stop_time=2"])).n_steps == 200


def test_stop_time_auto_without_a_duration_is_an_error():
    text = "name: x\nsimulation: {step: 0.01, stop_time: auto}\nblocks: {c: {type: clock}}\n"
    with pytest.raises(DiagramError, match=r"a.yaml:2:37: error: stop_time: auto needs a block"):
        elaborate(loads(text, "a.yaml"))


def test_override_replaces_a_whole_block():
    spec = loads(BASE, "b.yaml", ["g={type: gain, params: {k: -3.0}}"])
    p = _run(spec, ["g.y"])
    np.testing.assert_allclose(p["g.y"][-1], [-3, -6, -9])
    spec = loads(BASE, "b.yaml", ["g={type: saturation, params: {lower: 0.0, upper: 1.5}}"])
    assert spec.blocks["g"].type == "saturation" and "k" not in spec.blocks["g"].params
    with pytest.raises(DiagramError, match=r"--set g=3: error: expected BLOCK=\{type"):
        loads(BASE, "b.yaml", ["g=3"])
