"""The public API: every name in cosim.__all__ imports, and docs/api.md's example runs."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

import cosim

ROOT = Path(__file__).resolve().parents[2]


def test_every_public_name_imports():
    assert len(cosim.__all__) == len(set(cosim.__all__))
    for name in cosim.__all__:
        assert getattr(cosim, name) is not None, name
    ns: dict = {}
    exec("from cosim import *", ns)
    assert set(cosim.__all__) <= set(ns)


def test_input_errors_are_the_only_exit_2_family():
    for cls in (cosim.DiagramError, cosim.ParameterError, cosim.TraceError, cosim.BuildError):
        assert issubclass(cls, cosim.InputError)
    for cls in (cosim.RunError, cosim.BlockError, cosim.FmiCallError):
        assert not issubclass(cls, cosim.InputError)
    assert not issubclass(cosim.InputError, ValueError)


def test_load_change_run(tmp_path):
    spec = cosim.load(ROOT / "diagrams" / "demo.yaml", overrides=["parameters.kp=60"])
    spec.simulation.stop_time = 0.3
    model = cosim.check(spec)
    summary = cosim.run(model, trace=tmp_path / "t.mcap")
    assert summary.result.completed
    assert summary.result.steps == 301
    assert summary.result.t_end == pytest.approx(0.3)
    assert (tmp_path / "t.mcap").stat().st_size > 0


def test_bad_diagram_raises_located_diagram_error(tmp_path):
    d = tmp_path / "bad.yaml"
    d.write_text("name: x\nblocks:\n  g: {type: gainz}\n")
    with pytest.raises(cosim.DiagramError) as err:
        cosim.check(d)
    p = err.value.problems[0]
    assert p.where.line == 3 and p.block == "g"


def test_docs_api_example_runs(tmp_path, monkeypatch):
    text = (ROOT / "docs" / "api.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(ROOT)
    code = code.replace('"traces/api-demo.mcap"', repr(str(tmp_path / "api.mcap")))
    code = code.replace('"diagrams/demo.yaml"', repr(str(ROOT / "diagrams" / "demo.yaml")))
    exec(compile(code, "docs/api.md", "exec"), {"print": lambda *a: None})
    assert (tmp_path / "api.mcap").is_file()
