"""roundabout_reference: outputs like the trajectory block along the plan, published scenes."""
import json
import math
from pathlib import Path

import jsonschema
import numpy as np
import orjson
import pytest

from blocks.roundabout import scene
from wmr_study.figure15 import distance_to_path
from blocks.roundabout.reference_block import RoundaboutReference
from blocks.trajectory.trajectory import Trajectory
from cosim import foxglove as fg
from cosim.errors import ParameterError
from cosim.instance import bind, create, make_context
from cosim.testing import harness

REFERENCE = Path("/work/shared/reference/foxglove-jsonschema")
V = 0.5


@pytest.fixture(scope="module")
def ref():
    return harness(RoundaboutReference, {"cell_size": 0.1, "speed": V}, stop_time=200.0)


def _sample(block, times):
    out = []
    for t in times:
        block.output(float(t))
        out.append(list(block.pose) + list(block.velocity) + list(block.accel))
    return np.array(out)


def test_starts_at_the_start_and_stops_at_the_goal(ref):
    a = _sample(ref, [0.0, ref.duration, ref.duration + 5.0])
    assert a[0, :2] == pytest.approx([13.0, -1.0], abs=1e-9)
    assert a[0, 3:] == pytest.approx([0.0] * 6, abs=1e-12)
    goal = ref.road_map.spec.arm_point(ref.mission.exit_arm, "exit")[:2]
    assert a[1, :2] == pytest.approx(goal, abs=1e-6)
    assert a[2, :6] == pytest.approx(a[1, :6], abs=1e-12)
    assert ref.plan.stats["winding_rad"] < -2 * math.pi       # clockwise, a full turn and more
    assert ref.duration == pytest.approx(ref.plan.stats["length_m"] / V + 1.0, rel=1e-4)


def test_path_is_continuous_at_speed_v_and_on_the_plan(ref):
    t = np.arange(0.0, ref.duration, 0.02)
    a = _sample(ref, t)
    step = np.hypot(*np.diff(a[:, :2], axis=0).T)
    assert step.max() <= V * 0.02 * (1 + 1e-4)
    assert np.abs(np.diff(a[:, 2])).max() < 0.02            # heading unwrapped, no jumps
    cruise = (t > 1.0) & (t < ref.duration - 1.0)
    speed = np.hypot(a[cruise, 3], a[cruise, 4])
    assert speed == pytest.approx(V, abs=1e-4)
    dist = distance_to_path(a[:, :2], np.asarray(ref.plan.path))
    assert dist.max() < 0.005                               # spline through the plan's points
    # velocity and acceleration are the derivatives of pose and velocity
    h = 0.02
    assert np.gradient(a[:, 0], h)[cruise] == pytest.approx(a[cruise, 3], abs=2e-3)
    assert np.gradient(a[:, 4], h)[cruise] == pytest.approx(a[cruise, 7], abs=2e-2)


def test_outputs_are_the_trajectory_blocks_on_the_planned_path(ref):
    traj = harness(Trajectory, {"path": "waypoints", "waypoints": ref.plan.path, "speed": V,
                                "spacing": ref.knot_spacing})
    t = [0.3, 17.0, 55.5, ref.duration - 0.4]
    assert _sample(ref, t) == pytest.approx(_sample(traj, t), abs=1e-12)


def test_right_hand_traffic_and_a_goal_point():
    b = harness(RoundaboutReference, {"cell_size": 0.1, "traffic": "right",
                                      "start": [13.0, 1.0, math.pi], "goal": [1.0, 13.0],
                                      "turns": 0, "planner": "astar"})
    assert b.mission.exit_arm is None
    assert 0 < b.plan.stats["winding_rad"] < math.pi         # counter-clockwise, a quarter
    b.output(b.duration)
    assert b.pose[:2] == pytest.approx([1.0, 13.0], abs=1e-6)


@pytest.mark.parametrize("params, name, match", [
    ({"start": [-4.5, 0.0, 1.6]}, "start", "inside an obstacle"),
    ({"goal": [9.0, 9.0]}, "goal", "off the road"),
    ({"obstacles": ["rect:0,-5.5,1,5"]}, "exit_arm", "unreachable"),
    ({"outer_radius": 7.5, "lane_width": 2.5}, "lane_width", "exceed the ring"),
    ({"planner_options": {"clearnce": 1.0}}, "planner_options", "unknown planner option"),
    ({"arm_angles": [0.0, 10.0]}, "arm_angles", "overlap"),
    ({"speed": 0.0}, "speed", "> 0"),
])
def test_bad_parameters_name_the_parameter(params, name, match):
    with pytest.raises(ParameterError, match=match) as err:
        create(RoundaboutReference, "ref", {"cell_size": 0.1, **params})
    assert err.value.param == name


# -- published messages ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def published(ref):
    got, logged = {}, []
    block = create(RoundaboutReference, "ref", {"cell_size": 0.1})
    bind(block, {}, {p.name: [0.0] * 3 for p in block.outputs})
    block.initialize(make_context(1e-3, 1e-3, 5.0, 0, "ref",
                                  log=lambda level, m: logged.append((level, m)),
                                  publish=lambda topic, name, msg, schema=None:
                                  got.setdefault(topic, (name, msg))))
    return block, got, logged


def test_publishes_map_plan_and_beams_once_at_start(published):
    block, got, logged = published
    assert {t: n for t, (n, _) in got.items()} == {
        "/map": "foxglove.Grid", "/map/obstacles": "foxglove.SceneUpdate",
        "/map/directions": "foxglove.SceneUpdate", "/plan/path": "foxglove.SceneUpdate",
        "/plan/beams": "foxglove.SceneUpdate", "/plan/poses": "foxglove.PosesInFrame"}
    assert any("LS plan" in m and "grid" in m for _, m in logged)
    assert not any("planned in" in m for _, m in logged)   # no wall-clock times in messages
    assert set(block.timings()) == {"map_time_s", "search_time_s", "smooth_time_s", "plan_time_s"}
    assert "plan_time_s" not in str(got["/plan/path"][1])
    assert any("before the reference reaches the goal" in m for _, m in logged)
    beams = got["/plan/beams"][1]["entities"][0]["lines"][0]
    assert beams["type"] == fg.LINE_LIST and len(beams["points"]) == 2 * len(block.plan.beams)
    (cyl,) = got["/map/obstacles"][1]["entities"][0]["cylinders"]
    assert cyl["size"]["x"] == pytest.approx(1.0)           # the paper's 0.5 m radius circle


@pytest.mark.parametrize("topic", ["/map", "/map/obstacles", "/map/directions", "/plan/path",
                                   "/plan/beams", "/plan/poses"])
def test_messages_validate_against_foxglove_schemas(published, topic):
    name, msg = published[1][topic]
    msg = orjson.loads(orjson.dumps(msg))
    jsonschema.validate(msg, fg.SCHEMAS[name])
    if not REFERENCE.is_dir():
        pytest.skip("Foxglove reference schemas absent")
    jsonschema.validate(msg, json.loads((REFERENCE / f"{name}.json").read_text()))


def test_grid_and_scenes_read_back(published):
    block, got, _ = published
    grid = got["/map"][1]
    assert {f["name"] for f in grid["fields"]} >= {"red", "green", "blue", "alpha", "occupancy"}
    rm = scene.road_map_from_grid(grid)
    src = block.road_map
    assert rm.origin == pytest.approx(src.origin) and rm.cell_size == src.cell_size
    assert np.array_equal(rm.occupancy, src.occupancy)
    assert np.array_equal(rm.lane_id, src.lane_id)
    assert np.allclose(rm.direction, src.direction, atol=1e-6, equal_nan=True)
    res = scene.plan_from_scenes(got["/plan/path"][1], got["/plan/beams"][1])
    assert np.allclose(res.path, block.plan.path, atol=1e-9)
    assert np.allclose(res.waypoints, block.plan.waypoints, atol=1e-9)
    assert len(res.beams) == len(block.plan.beams)
    assert res.stats["length_m"] == pytest.approx(block.plan.stats["length_m"], rel=1e-5)
