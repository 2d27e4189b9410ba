"""Hostile input (issue 9): every case gives exit 2 and one located line, never an internal
error, a hang or a lost file."""
from __future__ import annotations

import re
import time
from pathlib import Path

import pytest

from cosim.cli import main
from test_validate_like_run import VALIDATE_CASES

BASE = """name: h
simulation: {step: 0.01, stop_time: 0.1}
blocks:
  c: {type: constant, params: {value: 1.0}}
  g: {type: gain, params: {k: 2.0}}
connections: [c.y -> g.u]
"""
BOMB = "a: &a [1,1,1,1,1,1,1,1,1]\n" + "".join(
    f"{n}: &{n} [{', '.join(['*' + p] * 9)}]\n" for p, n in zip("abcdefg", "bcdefgh"))

# name -> (diagram text, regex the error line must match, expected line or None)
CASES = {
    "control character": ("name: a\x01b\n" + BASE[8:], r"U\+0001 is not allowed", 1),
    "NUL": ("name: a\x00b\n", r"U\+0000 is not allowed", 1),
    "U+FFFF": ("name: a\uffffb\n", r"U\+FFFF is not allowed", 1),
    "alias bomb": (BOMB, r"more than 200000 values", None),
    "20000-deep nesting": ("x: " + "[" * 20000 + "]" * 20000 + "\n", r"nesting deeper", None),
    "inf step": (BASE.replace("step: 0.01", "step: .inf"), r"step must be a finite number", 2),
    "NaN step": (BASE.replace("step: 0.01", "step: .nan"), r"step must be a finite number", 2),
    "1e400 stop_time": (BASE.replace("stop_time: 0.1", "stop_time: 1e400"),
                        r"stop_time must be a finite number", 2),
    "10**400 parameter": (BASE.replace("k: 2.0", "k: 1" + "0" * 400),
                          r"a number of 401 characters", 5),
    "5000-digit integer": (BASE.replace("k: 2.0", "k: " + "7" * 5000),
                           r"a number of 5000 characters", 5),
    "stop_time 1e300": (BASE.replace("stop_time: 0.1", "stop_time: 1e300"),
                        r"at most 1e\+09 steps", 2),
    "step > stop_time": (BASE.replace("stop_time: 0.1", "stop_time: 0.001"),
                         r"shorter than the step", 2),
    "stop_time not a multiple": (BASE.replace("stop_time: 0.1", "stop_time: 0.105"),
                                 r"not a whole number of steps.*use 0\.1 or 0\.11", 2),
    "$ref cycle": (BASE.replace("k: 2.0", "k: $a") + "parameters: {a: $b, b: $a}\n",
                   r"reference cycle: \$a -> \$b -> \$a", 5),
    "huge slice": (BASE.replace("[c.y -> g.u]", "['c.y[0:2000000000] -> g.u']"),
                   r"ports have at most 1000000 elements", 6),
    "huge mux": (BASE.replace("connections:", "  m: {type: mux, params: {sizes: [1, 1000000000]}}"
                                              "\nconnections:"),
                 r"port 'u2': port size 1000000000 is out of range", 6),
    "self reference in a list": (BASE.replace("k: 2.0", "k: $n") + "parameters: {n: [$n]}\n",
                                 r"reference cycle: \$n -> \$n", 5),
    **VALIDATE_CASES,
}


def _one_run(capsys, *argv) -> tuple[int, list[str], float]:
    t0 = time.perf_counter()
    code = main(list(argv))
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    return code, lines, time.perf_counter() - t0


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("command", ["validate", "run"])
def test_hostile_diagram_is_one_located_line(tmp_path, capsys, name, command):
    text, pattern, line = CASES[name]
    d = tmp_path / "d.yaml"
    d.write_text(text, encoding="utf-8")
    argv = [command, str(d)] + (["-o", str(tmp_path / "t.mcap")] if command == "run" else [])
    code, lines, _ = _one_run(capsys, *argv)
    assert code == 2, lines
    assert not any("internal error" in ln or "Traceback" in ln for ln in lines)
    assert any(re.search(pattern, ln) for ln in lines), lines
    first = next(ln for ln in lines if re.search(pattern, ln))
    assert first.startswith(str(d)), first
    if line is not None:
        assert re.match(rf"{re.escape(str(d))}:{line}:\d+: error: ", first), first
    assert not (tmp_path / "t.mcap").exists()


def test_non_utf8_bytes_name_their_line(tmp_path, capsys):
    d = tmp_path / "d.yaml"
    d.write_bytes(BASE.encode() + b"# caf\xe9\n")
    code, lines, _ = _one_run(capsys, "validate", str(d))
    assert code == 2 and lines == [f"{d}:7:6: error: byte 0xe9 is not UTF-8 "
                                   "(hint: save the file as UTF-8)"]


@pytest.mark.parametrize("target, pattern", [
    ("/dev/zero", r"extends '/dev/zero': larger than 8 MiB"),
    (".", r"extends '\.': is a folder"),
    ("sub/../d.yaml", r"extends cycle"),
])
def test_bad_extends_names_the_extends_line(tmp_path, capsys, target, pattern):
    (tmp_path / "sub").mkdir()
    d = tmp_path / "d.yaml"
    d.write_text(f"extends: {target}\n" + BASE)
    code, lines, elapsed = _one_run(capsys, "validate", str(d))
    assert code == 2 and len(lines) == 1, lines
    assert re.match(rf"{re.escape(str(d))}:1:10: error: {pattern}", lines[0]), lines
    assert elapsed < 10


def test_run_never_overwrites_its_diagram(tmp_path, capsys):
    d = tmp_path / "d.yaml"
    d.write_text(BASE)
    code, lines, _ = _one_run(capsys, "run", str(d), "-o", str(d))
    assert code == 2 and "is an input of this run" in lines[0]
    assert d.read_text() == BASE


def test_run_never_overwrites_a_file_it_extends(tmp_path, capsys):
    base = tmp_path / "base.yaml"
    base.write_text(BASE)
    child = tmp_path / "child.yaml"
    child.write_text("extends: base.yaml\nname: child\n")
    code, lines, _ = _one_run(capsys, "run", str(child), "-o", str(base))
    assert code == 2 and "is an input of this run" in lines[0]
    assert base.read_text() == BASE


def test_stop_time_inf_on_the_command_line_is_an_argument_error(tmp_path, capsys):
    d = tmp_path / "d.yaml"
    d.write_text(BASE)
    with pytest.raises(SystemExit) as exit_:
        main(["run", str(d), "--stop-time", "inf"])
    err = capsys.readouterr().err
    assert exit_.value.code == 2
    assert "--stop-time: must be a finite number" in err and "--set" not in err


def test_docs_state_every_limit_with_its_value():
    from cosim import diagram, yamlsrc
    text = (Path(__file__).resolve().parents[2] / "docs" / "diagram-format.md").read_text()
    section = text[text.index("## Limits"):]
    assert f"| {yamlsrc.MAX_FILE_BYTES >> 20} MiB |" in section
    assert f"| {yamlsrc.MAX_DEPTH} levels |" in section
    assert f"| {yamlsrc.MAX_VALUES} |" in section
    assert f"| {yamlsrc.MAX_NUMBER_CHARS} |" in section
    assert f"| at most 2^{diagram.MAX_INT.bit_length() - 1} |" in section
    assert f"| {diagram.MAX_STEPS:.0e} |".replace("e+0", "e") in section
    assert f"| {diagram.MAX_PORT_SIZE} |" in section
