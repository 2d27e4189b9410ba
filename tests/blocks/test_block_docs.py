"""Ports are documented once, in their ``Port`` declarations: `cosim blocks TYPE` prints
every declared port with its size, unit, doc and elements; docstrings keep the summary and
the equations and carry no second port table; every parameter has a one-line doc."""
from __future__ import annotations

import inspect
import re

import pytest

from cosim.block import INHERIT, unit_text
from cosim.describe import describe
from cosim.registry import default_registry

REG = default_registry()
NAMES = [n for n in REG.names() if n != "fmu"]  # fmu ports come from the model description
PORT_TABLE_LINE = re.compile(r"^\s+\w+ \[.*\] \(.*\):")


def _size(p):
    return f"like {p.like}" if p.like else "*" if p.size == INHERIT else str(p.size)


def _unit(u):
    return unit_text(u)


@pytest.mark.parametrize("name", NAMES)
def test_describe_prints_every_declared_port(name):
    cls = REG.get(name)
    lines = describe(name).splitlines()
    for p in tuple(cls.inputs) + tuple(cls.outputs):
        line = next((ln for ln in lines if re.match(rf"  {p.name} +\[", ln)), None)
        assert line is not None, f"{name}: port {p.name} missing from `cosim blocks {name}`"
        assert f"[{_size(p)}] ({_unit(p.unit)})  {p.doc}" in line, (name, p, line)
        assert p.doc.strip(), f"{name}.{p.name} has no doc"
        if p.elements:
            assert "elements " + " ".join(p.elements) in line, (name, p.name, line)
        if p in cls.inputs:
            assert ("no feedthrough" if not p.feedthrough else "feedthrough") in line


@pytest.mark.parametrize("name", NAMES)
def test_docstring_has_a_summary_and_no_port_table(name):
    doc = inspect.getdoc(REG.get(name)) or ""
    assert doc.splitlines()[0].strip(), f"{name}: no one-line summary"
    tables = [ln for ln in doc.splitlines() if PORT_TABLE_LINE.match(ln)
              or ln.strip() in ("Inputs:", "Outputs:")]
    assert not tables, f"{name}: the docstring repeats the ports: {tables}"


@pytest.mark.parametrize("name", NAMES)
def test_every_parameter_has_a_doc_and_describe_prints_it(name):
    cls = REG.get(name)
    text = describe(name)
    for p in cls.params:
        assert p.doc.strip(), f"{name}.{p.name} has no doc"
        assert f"{p.name} " in text and p.doc in text
