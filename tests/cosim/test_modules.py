"""``modules:``: user blocks next to a diagram (issue 10)."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from cosim.cli import main

DOC = Path(__file__).resolve().parents[2] / "docs" / "writing-blocks.md"
PENDULUM = re.search(r"```python\n(.*?)```", DOC.read_text(), re.S).group(1)
DIAGRAM = """name: pend
modules: [{module}]
simulation: {{step: 0.01, stop_time: 0.5}}
blocks:
  tq: {{type: constant, params: {{value: 0.0}}}}
  p: {{type: pendulum, params: {{theta0: 0.3}}}}
connections: [tq.y -> p.u]
record: {{signals: [p.theta]}}
"""


def _diagram(folder: Path, module="pendulum.py", source=PENDULUM, name="d.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    if source is not None:
        (folder / "pendulum.py").write_text(source)
    d = folder / name
    d.write_text(DIAGRAM.format(module=module))
    return d


def test_a_module_beside_the_diagram_runs_from_anywhere(tmp_path, monkeypatch, capsys):
    d = _diagram(tmp_path / "study")
    monkeypatch.chdir(tmp_path)
    assert main(["validate", str(d)]) == 0
    out = capsys.readouterr().out
    assert "module pendulum.py" in out and out.rstrip().endswith("): pendulum")
    assert main(["run", str(d), "-o", str(tmp_path / "t.mcap"), "-q"]) == 0


@pytest.mark.parametrize("case, source, expect", [
    ("syntax", "class Broken(:\n", r"pendulum\.py:1:\d+: .*SyntaxError"),
    ("no block", "X = 1\n", "defines no Block subclass"),
    ("raises", "import math\nraise RuntimeError('boom')\n", r"pendulum\.py:2:1: .*boom"),
])
def test_bad_modules_give_one_line_and_exit_2(tmp_path, capsys, case, source, expect):
    d = _diagram(tmp_path, source=source)
    assert main(["validate", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(expect, err[0]), err


def test_two_modules_defining_one_type(tmp_path, capsys):
    _diagram(tmp_path)
    (tmp_path / "other.py").write_text(PENDULUM)
    d = tmp_path / "two.yaml"
    d.write_text(DIAGRAM.format(module="pendulum.py, other.py"))
    assert main(["validate", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "defined by both modules" in err[0]


def test_no_modules_refuses(tmp_path, capsys):
    d = _diagram(tmp_path)
    assert main(["run", str(d), "--no-modules", "--no-record"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "refused by --no-modules" in err[0] and "d.yaml:2:" in err[0]


def test_missing_module_names_both_paths(tmp_path, capsys):
    d = _diagram(tmp_path, module="nope.py", source=None)
    assert main(["validate", str(d)]) == 2
    err = capsys.readouterr().err
    assert "'nope.py' not found (resolved to" in err and str(tmp_path / "nope.py") in err


def test_an_importable_module_name(tmp_path, monkeypatch, capsys):
    (tmp_path / "mypend.py").write_text(PENDULUM)
    monkeypatch.syspath_prepend(str(tmp_path))
    d = _diagram(tmp_path / "d", module="mypend", source=None)
    assert main(["validate", str(d)]) == 0


def test_a_missing_extra_is_one_line(monkeypatch, capsys):
    import cosim.cli as cli

    def boom(args):
        raise ModuleNotFoundError("No module named 'matplotlib'", name="matplotlib")
    monkeypatch.setattr(cli, "cmd_schema", boom)
    assert main(["schema"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "wmr-cosim[report]" in err[0]
