"""The JSON Schema of the diagram format: current, and it accepts/refuses what it should."""
from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
import yaml

from cosim.schema import diagram_schema

ROOT = Path(__file__).resolve().parents[2]
SCHEMA_FILE = ROOT / "docs" / "diagram.schema.json"


def test_committed_schema_is_current():
    assert json.loads(SCHEMA_FILE.read_text()) == json.loads(json.dumps(diagram_schema())), \
        "regenerate with: cosim schema -o docs/diagram.schema.json"


@pytest.mark.parametrize("path", sorted((ROOT / "diagrams").rglob("*.yaml")),
                         ids=lambda p: p.name)
def test_shipped_diagrams_match_schema(path):
    data = yaml.safe_load(path.read_text())
    if "blocks" not in data:  # a shared parameter file, not a diagram
        pytest.skip("not a diagram")
    jsonschema.validate(data, diagram_schema())


@pytest.mark.parametrize("bad", [
    {"blocks": {"g": {"type": "gian"}}},
    {"blocks": {"g": {"type": "gain", "params": {"kk": 1}}}},
    {"blocks": {"s": {"type": "step", "params": {"time": "soon"}}}},
    {"simulation": {"solver": "rk45"}, "blocks": {}},
    {"blocks": {}, "connections": ["a.y => b.u"]},
    {"blocks": {}, "nmae": "x"},
])
def test_schema_refuses_what_the_validator_refuses(bad):
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, diagram_schema())
