"""cosim.yamlsrc: plain YAML with the position of every value and key."""
from __future__ import annotations

import pytest

from cosim.errors import DiagramError, Location
from cosim.yamlsrc import KEY, load_file, load_text

TEXT = """\
name: demo
blocks:
  g: {type: gain, params: {k: 2.5}}
list: [1, two, 3.0]
"""


def test_values_keep_their_line_and_column():
    data, marks = load_text(TEXT, "d.yaml")
    assert data == {"name": "demo", "blocks": {"g": {"type": "gain", "params": {"k": 2.5}}},
                    "list": [1, "two", 3.0]}
    assert marks[("blocks", "g", "params", "k")] == Location("d.yaml", 3, 31)
    assert marks[("list", 1)] == Location("d.yaml", 4, 11)
    assert marks[("blocks", "g", KEY)] == Location("d.yaml", 3, 3)


def test_bad_yaml_is_a_located_diagram_error():
    with pytest.raises(DiagramError, match=r"d.yaml:2:\d+: error: not valid YAML") as e:
        load_text("a: [1, 2\nb: 3\n", "d.yaml")
    assert "indentation" in e.value.problems[0].hint


@pytest.mark.parametrize("text", ["a: !!python/object:os.system {}\n", "a: !custom 3\n",
                                  "a: !!python/tuple [1]\n", "a: !!set {x: null}\n"])
def test_tags_other_than_plain_data_are_refused(text):
    with pytest.raises(DiagramError, match=r"d.yaml:1:4: error: YAML tag .* is not allowed"):
        load_text(text, "d.yaml")


def test_explicit_plain_tags_are_plain_data():
    assert load_text("a: !!map {b: !!seq [1]}\n", "d.yaml")[0] == {"a": {"b": [1]}}


def test_empty_text_is_none():
    assert load_text("", "e.yaml") == (None, {})


def test_missing_file_says_so(tmp_path):
    with pytest.raises(DiagramError, match="file not found"):
        load_file(tmp_path / "nope.yaml")
    p = tmp_path / "ok.yaml"
    p.write_text("x: 1\n")
    data, marks, text = load_file(p)
    assert data == {"x": 1} and text == "x: 1\n" and marks[("x",)].line == 1


def test_a_text_parsed_again_is_a_fresh_copy(tmp_path):
    """Parsed texts are kept (a sweep reads the same files per run): a caller that changes
    what it got does not change what the next caller gets; a changed file is parsed anew."""
    from cosim import yamlsrc
    path = tmp_path / "d.yaml"
    path.write_text("blocks:\n  g: {type: gain, params: {k: [1, 2]}}\n")
    data, marks, _ = yamlsrc.load_file(path)
    data["blocks"]["g"]["params"]["k"].append(3)
    marks.clear()
    again, marks2, _ = yamlsrc.load_file(path)
    assert again == {"blocks": {"g": {"type": "gain", "params": {"k": [1, 2]}}}}
    assert marks2[("blocks", "g", "params", "k")].line == 2
    path.write_text("blocks:\n  g: {type: gain, params: {k: [1, 5]}}\n")
    assert yamlsrc.load_file(path)[0]["blocks"]["g"]["params"]["k"] == [1, 5]
