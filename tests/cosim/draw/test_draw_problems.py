"""A diagram that fails validation is still drawn, its problems in red; bad CLI input is one
line and exit code 2."""
from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from cosim.cli import main
from cosim.draw import render

from svgdoc import groups, texts

LOOP = """
simulation: {step: 0.01, stop_time: 0.1}
blocks:
  a: {type: gain, params: {k: 0.5}}
  b: {type: sum, params: {signs: "+-"}}
  c: {type: constant, params: {value: 1.0}}
connections:
  - c.y -> b.u1
  - b.y -> a.u
  - a.y -> b.u2
"""


def test_refused_algebraic_loop_is_drawn_in_red_and_listed(tmp_path, capsys):
    d = tmp_path / "loop.yaml"
    d.write_text(LOOP)
    out = tmp_path / "loop.svg"
    assert main(["draw", str(d), "-o", str(out), "--layout", "grandalf"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"{d}:10:") and "algebraic loop" in err[0]
    root = ET.parse(out).getroot()
    refused = {g.get("data-name") for g in groups(root, "block") if g.get("data-loop") == "refused"}
    assert refused == {"a", "b"}
    loop_edges = {g.get("data-src") for g in groups(root, "edge") if g.get("data-loop") == "refused"}
    assert loop_edges == {"a.y", "b.y"}
    probs = groups(root, "problems")
    assert len(probs) == 1 and any(t.startswith(f"{d}:10:") for t in texts(probs[0]))
    assert root.find(".//{http://www.w3.org/2000/svg}g[@class='diagram']").get("data-valid") == "false"


def test_allowing_the_loop_makes_it_allowed_and_valid(tmp_path):
    d = tmp_path / "loop.yaml"
    d.write_text(LOOP.replace("stop_time: 0.1}", "stop_time: 0.1, algebraic_loops: {mode: solve}}"))
    svg, scene = render(d, engine="grandalf")
    assert scene.valid and [lp.allowed for lp in scene.loops] == [True]
    assert not groups(ET.fromstring(svg), "problems")


def test_unknown_port_and_block_type_are_marked_on_what_they_name(tmp_path, capsys):
    d = tmp_path / "bad.yaml"
    d.write_text("""
simulation: {step: 0.01, stop_time: 0.1}
blocks:
  c: {type: constant, params: {value: 1.0}}
  g: {type: gain, params: {k: 2.0}}
  w: {type: no_such_type}
connections:
  - c.y -> g.input
  - g.y -> w.u
""")
    out = tmp_path / "bad.svg"
    assert main(["draw", str(d), "-o", str(out), "--layout", "grandalf"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines and all(l.startswith(f"{d}:") for l in lines)
    root = ET.parse(out).getroot()
    bad = {g.get("data-name") for g in groups(root, "block") if g.get("data-problem")}
    assert bad == {"g", "w"}   # the unknown type, and the gain without an input 'input'
    g = next(b for b in groups(root, "block") if b.get("data-name") == "g")
    red = [t.text for t in g.iter("{http://www.w3.org/2000/svg}text") if t.get("fill") == "#d00000"]
    assert sorted(red) == ["input", "u"]   # no such input; and u left unconnected
    bad_edges = {g.get("data-dst") for g in groups(root, "edge") if g.get("data-problem")}
    assert "g.input" in bad_edges
    assert sorted(g.get("data-name") for g in groups(root, "block")) == ["c", "g", "w"]


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


@pytest.mark.parametrize("target, words", [
    ("out.pdf", "unknown extension '.pdf'"),
    ("out", "unknown extension '(none)'"),
    ("missing/out.svg", "does not exist"),
    (".", "unknown extension"),
])
def test_bad_output_is_one_line_and_exit_2(tmp_path, target, words):
    d = tmp_path / "loop.yaml"
    d.write_text(LOOP)
    r = _cli("draw", str(d), "-o", str(tmp_path / target))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0] and "Traceback" not in r.stderr


def test_output_that_is_a_folder_is_refused(tmp_path):
    d = tmp_path / "loop.yaml"
    d.write_text(LOOP)
    (tmp_path / "x.svg").mkdir()
    r = _cli("draw", str(d), "-o", str(tmp_path / "x.svg"))
    assert r.returncode == 2 and "not writable" in r.stderr and len(r.stderr.splitlines()) == 1


def test_unreadable_yaml_is_located_and_nothing_is_written(tmp_path):
    d = tmp_path / "broken.yaml"
    d.write_text("blocks: {a: [1, 2\n")
    r = _cli("draw", str(d), "-o", str(tmp_path / "b.svg"))
    assert r.returncode == 2 and r.stderr.startswith(f"{d}:") and "Traceback" not in r.stderr
    assert not (tmp_path / "b.svg").exists()


def test_relative_extends_resolve_from_the_diagram_not_the_cwd(tmp_path):
    from pathlib import Path
    root = Path(__file__).resolve().parents[3]
    r = _cli("draw", str(root / "diagrams" / "paper" / "rac_none.yaml"), "-o", "x.svg",
             cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "x.svg").read_text().count('class="block"') >= 5


def test_png_is_rendered_without_a_display(tmp_path):
    from pathlib import Path
    root = Path(__file__).resolve().parents[3]
    out = tmp_path / "d.png"
    assert main(["draw", str(root / "diagrams" / "demo.yaml"), "-o", str(out)]) == 0
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    import struct
    w, h = struct.unpack(">II", data[16:24])
    pic_w = render(root / "diagrams" / "demo.yaml", ".png")[0].width
    assert abs(w - 1.5 * pic_w) <= 2 and h > 100


def test_an_fmu_that_cannot_be_read_is_drawn_with_its_kind_as_written(tmp_path):
    d = tmp_path / "fmu.yaml"
    d.write_text("simulation: {step: 0.01, stop_time: 0.1}\n"
                 "blocks:\n  m: {type: fmu, params: {path: nowhere.fmu, kind: cs, "
                 "fmi_version: 3}}\n")
    svg, scene = render(d, engine="grandalf")
    root = ET.fromstring(svg)
    (m,) = groups(root, "block")
    assert m.get("data-fmu") == "FMU cs, FMI 3" and m.get("data-problem") == "true"
    assert "nowhere.fmu" in scene.problems[0] and scene.problems[0].startswith(f"{d}:3:")
