"""Foxglove schemas and builders (cosim.foxglove)."""
from __future__ import annotations

import base64
import json
import math
from pathlib import Path

import jsonschema
import numpy as np
import orjson
import pytest

from cosim import foxglove as fg

REFERENCE = Path("/work/shared/reference/foxglove-jsonschema")
needs_reference = pytest.mark.skipif(not REFERENCE.is_dir(), reason="Foxglove reference schemas absent")


def _structure(schema):
    """A schema without its prose (descriptions, comments): what must match Foxglove's."""
    if isinstance(schema, dict):
        return {k: _structure(v) for k, v in schema.items() if k not in ("description", "$comment")}
    if isinstance(schema, list):
        return [_structure(v) for v in schema]
    return schema


def _reference(name: str) -> dict:
    return json.loads((REFERENCE / f"{name}.json").read_text())


TOP_LEVEL = ["foxglove.PoseInFrame", "foxglove.PosesInFrame", "foxglove.FrameTransform",
             "foxglove.Grid", "foxglove.LaserScan", "foxglove.Log", "foxglove.SceneUpdate"]


@needs_reference
@pytest.mark.parametrize("name", sorted(p.stem for p in REFERENCE.glob("foxglove.*.json"))
                         if REFERENCE.is_dir() else [])
def test_schema_structure_matches_foxglove(name):
    ref = _reference(name)
    mine = fg.SCHEMAS.get(ref["title"])
    if mine is None:
        pytest.skip(f"{ref['title']} is not provided (only used nested)")
    assert _structure(mine) == _structure(ref)


@pytest.mark.parametrize("name", TOP_LEVEL)
def test_schemas_are_accepted_by_foxglove_parser_rules(name):
    assert fg.parser_problems(fg.SCHEMAS[name]) == []


def test_parser_rules_refuse_what_foxglove_cannot_read():
    """Foxglove's parseJsonSchema throws on these; the channel then cannot be read at all."""
    bad = {"type": "object", "properties": {
        "x": {"type": ["number", "null"]},
        "v": {"type": "array", "items": {"type": ["number", "null"]}},
        "e": {"oneOf": [{"const": "a"}]},
        "s": {"type": "string", "contentEncoding": "base16"},
        "o": {"type": "object", "properties": {"n": {"type": "null"}}}}}
    assert fg.parser_problems(bad) == [
        "x: unsupported type ['number', 'null']", "v[]: unsupported item type ['number', 'null']",
        "e: oneOf alternatives must be numeric consts", "s: unsupported contentEncoding 'base16'",
        "o.n: unsupported type 'null'"]
    assert fg.parser_problems({"type": "array"}) == ["schema: must be an object with properties"]


def _messages():
    t = 1_234_567_890_123
    entity = fg.scene_entity(
        t, "map", "road",
        lines=[fg.line_primitive([(0, 0), (1, 0), (1, 1, 0.5)], 0.1, (1, 0, 0, 1), fg.LINE_LOOP)],
        cubes=[fg.cube_primitive(1.0, 2.0, (0.5, 0.5, 0.2), (0, 1, 0, 0.5), yaw=0.3)],
        spheres=[fg.sphere_primitive(3.0, 4.0, 0.4)], metadata={"kind": "obstacle"})
    return {
        "foxglove.PoseInFrame": fg.pose_in_frame(t, "map", 1.0, 2.0, 0.5),
        "foxglove.PosesInFrame": fg.poses_in_frame(t, "map", [(0, 0), (1, 2, 0.3), fg.pose(3, 4)]),
        "foxglove.FrameTransform": fg.frame_transform(t, "map", "base_link", 1.0, -2.0, math.pi),
        "foxglove.Grid": fg.grid(t, "map", np.arange(12, dtype=np.uint8).reshape(3, 4), (0.5, 0.25),
                                 origin=(-1.0, -1.0, 0.0)),
        "foxglove.LaserScan": fg.laser_scan(t, "base_link", [1.0, 2.0, 3.0], -0.5, 0.5),
        "foxglove.Log": fg.log(t, "warning", "wheel slip", "plant"),
        "foxglove.SceneUpdate": fg.scene_update([entity], [fg.scene_deletion(t, "old")]),
    }


@pytest.mark.parametrize("name", TOP_LEVEL)
def test_builders_validate_against_own_schemas(name):
    message = orjson.loads(orjson.dumps(_messages()[name], option=orjson.OPT_SERIALIZE_NUMPY))
    jsonschema.validate(message, fg.SCHEMAS[name])


@needs_reference
@pytest.mark.parametrize("name", TOP_LEVEL)
def test_builders_validate_against_foxglove_reference(name):
    message = orjson.loads(orjson.dumps(_messages()[name], option=orjson.OPT_SERIALIZE_NUMPY))
    jsonschema.validate(message, _reference(name))


def test_timestamp_splits_nanoseconds():
    assert fg.timestamp(0) == {"sec": 0, "nsec": 0}
    assert fg.timestamp(61_000_000_001) == {"sec": 61, "nsec": 1}
    assert fg.timestamp(999_999_999) == {"sec": 0, "nsec": 999_999_999}


def test_yaw_quaternion_rotates_about_z():
    q = fg.quaternion_yaw(math.pi / 2)
    assert q["x"] == q["y"] == 0.0
    assert q["z"] == pytest.approx(math.sqrt(0.5)) and q["w"] == pytest.approx(math.sqrt(0.5))
    # rotating (1, 0, 0) by the quaternion gives (0, 1, 0): yaw = 2 atan2(z, w)
    assert 2 * math.atan2(q["z"], q["w"]) == pytest.approx(math.pi / 2)


def test_grid_packs_rows_and_cells():
    values = np.array([[0.5, 1.5, 2.5], [3.5, 4.5, 5.5]])
    g = fg.grid(0, "map", values, (0.1, 0.2))
    assert g["column_count"] == 3 and g["cell_stride"] == 4 and g["row_stride"] == 12
    assert g["fields"] == [{"name": "value", "offset": 0, "type": fg.FLOAT32}]
    decoded = np.frombuffer(base64.b64decode(g["data"]), "<f4").reshape(2, 3)
    np.testing.assert_array_equal(decoded, values)
    assert fg.grid(0, "map", np.ones((2, 2), bool), (1, 1))["fields"][0]["type"] == fg.UINT8
    with pytest.raises(ValueError, match="2-D"):
        fg.grid(0, "map", np.zeros(3), (1, 1))


def test_log_levels_by_name_and_number():
    assert [fg.log_level(x) for x in ("debug", "INFO", "warn", "error", "fatal", "nonsense")] == [1, 2, 3, 4, 5, 0]
    assert fg.log_level(4) == 4 and fg.log_level(9) == 0


def test_scene_entity_has_every_required_list():
    e = fg.scene_entity(5, "map", "x")
    for key in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models", "metadata"):
        assert e[key] == []
    assert fg.scene_deletion(1)["type"] == 1 and fg.scene_deletion(1, "a")["type"] == 0
