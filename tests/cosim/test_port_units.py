"""Units per element (issue 10): a port's unit may be a tuple, one per element; connections
compare element by element (also through element selection); the trace carries the units
per field, and a port of any unit (None) records no unit."""
from __future__ import annotations

import json
import textwrap
from types import SimpleNamespace

import pytest

from blocks.robot.params import BODY_VELOCITY_UNITS, POSE_UNITS, VELOCITY_UNITS
from cosim.api import check, run
from cosim.block import Port, unit_text
from cosim.describe import describe, port_table
from cosim.errors import DiagramError
from cosim.fmu.ports import Group, _port_map
from cosim.recording import read_channels
from cosim.registry import default_registry


def test_port_unit_forms():
    p = Port("q", size=3, unit=["m", "m", "rad"])
    assert p.unit == POSE_UNITS and p.units(3) == ["m", "m", "rad"]
    assert Port("u", size=2, unit="N m").units(2) == ["N m", "N m"]
    assert Port("u", size=2).units(2) == [None, None]
    assert p.units(2) == [None, None]              # wrong length: any (elaboration refuses it)
    assert unit_text(POSE_UNITS) == "m, m, rad" and unit_text(None) == "any"
    assert unit_text("") == "-" and unit_text(("m", None, "")) == "m, any, -"
    with pytest.raises(TypeError, match="unit must be"):
        Port("bad", unit=3)


def test_robot_ports_declare_rep103_units():
    reg = default_registry()
    plant = {p.name: p for p in reg.get("diff_drive").outputs}
    assert plant["pose"].unit == ("m", "m", "rad")
    assert plant["velocity"].unit == VELOCITY_UNITS == ("m/s", "m/s", "rad/s")
    assert plant["body_velocity"].unit == BODY_VELOCITY_UNITS == ("m/s", "rad/s")
    for type_name, port in [("trajectory", "pose"), ("roundabout_reference", "pose"),
                            ("kalman_pose", "pose"), ("camera_pose", "pose_measured"),
                            ("odometry", "pose"), ("pose_measurement", "z"), ("rac", "error")]:
        ports = {p.name: p for p in reg.get(type_name).outputs}
        assert ports[port].unit == POSE_UNITS, (type_name, port)
    assert "(m, m, rad)" in describe("diff_drive")
    assert "| `pose` | out | 3 | m, m, rad |" in port_table("diff_drive")


def _diagram(tmp_path, blocks: str, connections: str, record: str = "") -> str:
    mod = tmp_path / "vecblock.py"
    mod.write_text(textwrap.dedent('''
        from cosim.block import CONTINUOUS, Block, Param, Port
        class Vec(Block):
            """A vector of n elements with the pose's units."""
            type_name = "test_units_vec"
            params = (Param("n", kind="int", default=3, doc="size"),)
            outputs = (Port("y", size="n", unit=("m", "m", "rad"), doc="output"),)
            sample_time = CONTINUOUS
            def output(self, t):
                pass
        '''))
    text = (f"name: units\nmodules: [vecblock.py]\nsimulation: {{step: 0.01, stop_time: 0.05}}\n"
            f"blocks:\n{blocks}connections:\n{connections}{record}")
    path = tmp_path / "d.yaml"
    path.write_text(text)
    return str(path)


def test_unit_tuple_length_is_checked_against_the_resolved_size(tmp_path):
    path = _diagram(tmp_path, "  v: {type: test_units_vec, params: {n: 2}}\n"
                              "  g: {type: gain, params: {k: 1.0}}\n", "  - v.y -> g.u\n")
    with pytest.raises(DiagramError) as e:
        check(path)
    text = str(e.value)
    assert "port 'y' declares 3 units ('m', 'm', 'rad') for 2 element(s)" in text
    assert "d.yaml:5:" in text                      # located at the block


def test_connections_compare_units_per_element(tmp_path):
    blocks = "  plant: {type: diff_drive}\n  fz: {type: fuzzy_inertia}\n" \
             "  rac: {type: rac}\n  tq: {type: constant, params: {value: [0.0, 0.0]}}\n"
    base = "  - tq.y -> plant.torque\n  - fz.inertia -> rac.inertia\n"
    ok = _diagram(tmp_path, blocks, base + "  - plant.pose[2] -> fz.phi\n")
    with pytest.raises(DiagramError) as e:
        check(ok)
    assert "unit mismatch" not in str(e.value)      # rac's other inputs are left open here
    bad = _diagram(tmp_path, blocks, base + "  - plant.pose[0] -> fz.phi\n")
    with pytest.raises(DiagramError, match=r"unit mismatch: plant\.pose\[0\] element 0 \(x\) "
                                           r"is in m, fz\.phi expects rad"):
        check(bad)
    bad = _diagram(tmp_path, blocks, base + "  - plant.pose -> rac.velocity\n")
    with pytest.raises(DiagramError, match=r"unit mismatch: plant\.pose element 0 \(x\) is in m, "
                                           r"rac\.velocity element 0 \(x\) expects m/s"):
        check(bad)
    bad = _diagram(tmp_path, blocks, base + "  - plant.velocity[1:3] -> plant.disturbance\n")
    with pytest.raises(DiagramError, match=r"plant\.velocity\[1:3\] element 1 \(y\) is in m/s, "
                                           r"plant\.disturbance expects N m"):
        check(bad)


def test_trace_schemas_and_metadata_carry_units_per_field(tmp_path):
    path = _diagram(tmp_path, "  plant: {type: diff_drive}\n"
                              "  tq: {type: constant, params: {value: [0.1, 0.2]}}\n"
                              "  g: {type: gain, params: {k: 2.0}}\n",
                    "  - tq.y -> plant.torque\n  - plant.pose -> g.u\n",
                    "record:\n  signals: [plant.pose, g.y, plant.wheel_speed,\n"
                    "            {signal: plant.pose, as: pose2d}]\n")
    trace = tmp_path / "t.mcap"
    run(path, trace)
    chans = {c.topic: c for c in read_channels(trace)}
    pose = chans["/plant/pose"]
    props = pose.schema["properties"]
    assert [props[f].get("description") for f in ("x", "y", "phi")] == \
        ["unit: m", "unit: m", "unit: rad"]
    assert pose.metadata["units"] == "m,m,rad"
    assert "x [m], y [m], phi [rad]" in pose.schema["description"]
    gain = chans["/g/y"].schema["properties"]                  # any: no unit, not dimensionless
    assert all("description" not in v for k, v in gain.items() if k != "timestamp")
    assert chans["/g/y"].metadata["units"] == ",,"
    assert "dimensionless" not in json.dumps(gain)
    speed = chans["/plant/wheel_speed"].schema["properties"]
    assert speed["right"]["description"] == "unit: rad/s"


def _var(name, unit):
    return SimpleNamespace(name=name, unit=unit, declaredType=None, variability="continuous",
                           start="0", shape=None, description="")


def test_fmu_vector_port_with_differing_element_units_maps_to_a_tuple():
    vs = [_var("q[1]", "m"), _var("q[2]", "m"), _var("q[3]", "rad")]
    m = _port_map("q", [Group("q", "output", "Real", vs, [1, 1, 1], vector=True)])
    assert m.unit == ("m", "m", "rad") and m.port().unit == ("m", "m", "rad")
    same = [_var("w[1]", "rad/s"), _var("w[2]", "rad/s")]
    assert _port_map("w", [Group("w", "output", "Real", same, [1, 1], vector=True)]).unit \
        == "rad/s"
    nounit = [_var("u[1]", None), _var("u[2]", None)]
    assert _port_map("u", [Group("u", "input", "Real", nounit, [1, 1], vector=True)]).unit is None
