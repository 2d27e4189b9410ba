"""Bad input: every malformed diagram or CLI call gets one clear line and exit code 2."""
from __future__ import annotations

import re
import textwrap

import pytest

from cosim.cli import main

GOOD = """\
name: ok
simulation: {step: 0.01, stop_time: 0.1, solver: rk4, seed: 1}
parameters:
  gains: {k: 2.0}
blocks:
  src: {type: sine, params: {amplitude: 1.0}}
  g: {type: gain, params: {k: $gains.k}}
  int: {type: integrator}
connections:
  - src.y -> g.u
  - g.y -> int.u
"""

# (name, diagram text, expected pattern in stderr (regex), expected line:col or None)
CASES = [
    ("not yaml", "name: [unclosed\n", r"not valid YAML", "2:1"),
    ("tab indentation", "name: x\nblocks:\n\tsrc: {type: sine}\n", r"not valid YAML", None),
    ("not a mapping", "- just\n- a list\n", r"must be a mapping", None),
    ("python tag", "name: !!python/object:os.system x\nblocks: {}\n", r"tag .* not allowed", "1:7"),
    ("custom tag", GOOD.replace("amplitude: 1.0", "amplitude: !Ref a"), r"tag '!Ref' is not allowed", "6:41"),
    ("duplicate key", GOOD.replace("  int: {type: integrator}\n",
                                   "  int: {type: integrator}\n  int: {type: gain}\n"),
     r"key 'int' given twice", "9:3"),
    ("unknown top key", GOOD + "recrod: {}\n", r"unknown top-level key 'recrod'.*did you mean 'record'", "12:1"),
    ("unknown sim key", GOOD.replace("seed: 1", "sede: 1"), r"unknown simulation key 'sede'.*did you mean 'seed'", "2:55"),
    ("negative step", GOOD.replace("step: 0.01", "step: -0.01"), r"step must be > 0", "2:20"),
    ("step not number", GOOD.replace("step: 0.01", "step: fast"), r"step must be a number", "2:20"),
    ("step sub-ns", GOOD.replace("step: 0.01", "step: 1.5e-10"), r"whole number of nanoseconds", None),
    ("unknown solver", GOOD.replace("solver: rk4", "solver: rk45"), r"unknown solver 'rk45'.*did you mean 'rk4'", "2:50"),
    ("bad seed", GOOD.replace("seed: 1", "seed: 1.5"), r"seed must be an integer", None),
    ("no blocks", "name: x\nsimulation: {step: 0.01}\n", r"has no blocks", None),
    ("unknown type", GOOD.replace("type: gain", "type: gian"), r"unknown block type 'gian'.*did you mean 'gain'", "7:13"),
    ("missing type", GOOD.replace("int: {type: integrator}", "int: {params: {}}"), r"missing type", "8:3"),
    ("bad block name", GOOD.replace("  int:", "  in-t:").replace("int.u", "in-t.u"), r"must be an identifier", None),
    ("unknown param", GOOD.replace("amplitude: 1.0", "amplitud: 1.0"), r"unknown parameter 'amplitud'.*did you mean 'amplitude'", "6:30"),
    ("bad param type", "name: x\nsimulation: {step: 0.01, stop_time: 0.1}\nblocks:\n  s: {type: step, params: {time: soon}}\n", r"parameter 'time' expects a number", "4:34"),
    ("param out of range", "name: x\nsimulation: {step: 0.01, stop_time: 0.1}\nblocks:\n  l: {type: lookup1d, params: {breakpoints: [0, 0], values: [1, 2]}}\n  c: {type: constant}\nconnections: [c.y -> l.u]\n", r"block 'l'.*breakpoints", None),
    ("saturation bounds", "name: x\nsimulation: {step: 0.01, stop_time: 0.1}\nblocks:\n  c: {type: constant}\n  s: {type: saturation, params: {lower: 2, upper: 1}}\nconnections: [c.y -> s.u]\n", r"block 's'", None),
    ("unknown ref", GOOD.replace("$gains.k", "$gains.kk"), r"no shared parameter 'gains.kk'.*did you mean 'k'", "7:31"),
    ("unknown block in conn", GOOD.replace("g.y -> int.u", "gg.y -> int.u"), r"no block named 'gg'.*did you mean 'g'", "11:5"),
    ("unknown port", GOOD.replace("g.y -> int.u", "g.out -> int.u"), r"block 'g', port 'out': gain has no output 'out'", "11:5"),
    ("input used as output", GOOD.replace("g.y -> int.u", "g.u -> int.u"), r"'u' is an input of gain; connections go output -> input", "11:5"),
    ("bad arrow", GOOD.replace("g.y -> int.u", "g.y => int.u"), r"must read 'src.port -> dst.port'", "11:5"),
    ("bad endpoint", GOOD.replace("g.y -> int.u", "g -> int.u"), r"not block.port", "11:5"),
    ("bad selection", GOOD.replace("g.y -> int.u", "g.y[a] -> int.u"), r"selection \[a\] must be integers", "11:5"),
    ("selection out of range", GOOD.replace("g.y -> int.u", "g.y[3] -> int.u"), r"element 3 selected from g.y\[3\] but the port has 1 element", "11:5"),
    ("unconnected input", GOOD.replace("  - g.y -> int.u\n", ""), r"block 'int', port 'u': input 'u' is not connected", "8:3"),
    ("driven twice", GOOD + "  - src.y -> int.u\n", r"input 'u' is driven twice", "12:5"),
    ("size mismatch", "name: x\nsimulation: {step: 0.01, stop_time: 0.1}\nblocks:\n  c: {type: constant, params: {value: [1, 2, 3]}}\n  m: {type: demux, params: {sizes: [1, 1]}}\nconnections: [c.y -> m.u]\n", r"size mismatch: c.y has 3 element\(s\), m.u expects 2", None),
    ("unit mismatch", "name: x\nsimulation: {step: 0.01, stop_time: 0.1}\nblocks:\n  m: {type: dc_motor}\n  c: {type: constant, params: {value: [1, 1]}}\n  e: {type: encoder}\nconnections: [c.y -> m.command, m.tau -> e.wheel_angle]\n",
     r"unit mismatch: m.tau is in N m, e.wheel_angle expects rad.*convert with a gain", "7:33"),
    ("physical parameter", "name: x\nsimulation: {step: 0.01, stop_time: 0.1}\nblocks:\n  p: {type: diff_drive, params: {m: -3.0}}\n  c: {type: constant, params: {value: [0, 0]}}\nconnections: [c.y -> p.torque]\n",
     r"block 'p'.*'m'", None),
    ("sample time not multiple", GOOD.replace("g: {type: gain,", "g: {type: gain, sample_time: 0.015,"), r"sample_time 0.015 s is not a whole multiple of the step 0.01 s", "7:32"),
    ("sample time text", GOOD.replace("g: {type: gain,", "g: {type: gain, sample_time: fast,"), r"sample_time must be a number of seconds", None),
    ("states with discrete rate", GOOD.replace("int: {type: integrator}", "int: {type: integrator, sample_time: 0.02}"), r"continuous states cannot have a discrete sample time", None),
    ("algebraic loop", "name: x\nsimulation: {step: 0.01, stop_time: 0.1}\nblocks:\n  c: {type: constant}\n  s: {type: sum, params: {signs: '+-'}}\n  g: {type: gain, params: {k: 0.5}}\nconnections:\n  - c.y -> s.u1\n  - g.y -> s.u2\n  - s.y -> g.u\n",
     r"algebraic loop: .*(g.y -> s.u2|s.y -> g.u).*unit_delay.*algebraic_loops", None),
    ("bad loop mode", GOOD.replace("seed: 1", "seed: 1, algebraic_loops: maybe"), r"mode must be 'error' or 'solve'", None),
    ("record unknown port", GOOD + "record: {signals: [g.z]}\n", r"cannot record g.z: no such output", None),
    ("record bad kind", GOOD + "record: {signals: [{signal: g.y, as: pose3d}]}\n", r"unknown record kind 'pose3d'", "12:38"),
    ("record every not multiple", GOOD + "record: {every: 0.015}\n", r"record.every 0.015 s is not a whole multiple", None),
]


@pytest.mark.parametrize("name,text,pattern,where", CASES, ids=[c[0] for c in CASES])
def test_bad_diagram(tmp_path, capsys, name, text, pattern, where):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    code = main(["run", str(f), "-o", str(tmp_path / "t.mcap"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    assert re.search(pattern, err), err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert all(ln.startswith((str(f), "--set", "cosim:")) for ln in lines), err
    if where:
        assert f"{f}:{where}:" in err, err


def test_validate_reports_every_problem_at_once(tmp_path, capsys):
    text = GOOD.replace("type: gain", "type: gian").replace("amplitude: 1.0", "amplitud: 1.0")
    text = text.replace("solver: rk4", "solver: rk5")
    f = tmp_path / "many.yaml"
    f.write_text(text)
    assert main(["validate", str(f)]) == 2
    err = capsys.readouterr().err
    assert "unknown solver" in err and "unknown parameter 'amplitud'" in err
    assert "unknown block type 'gian'" in err


def test_validate_several_files_exit_2_if_any_bad(tmp_path, capsys):
    good, bad = tmp_path / "good.yaml", tmp_path / "bad.yaml"
    good.write_text(GOOD)
    bad.write_text(GOOD.replace("type: gain", "type: nope"))
    assert main(["validate", str(good), str(bad)]) == 2
    out = capsys.readouterr()
    assert "good.yaml: ok" in out.out and "nope" in out.err


CLI_CASES = [
    (["run"], r"the following arguments are required: diagram"),
    (["run", "missing.yaml", "--quiet"], r"missing.yaml: error: file not found"),
    (["run", "{good}", "--stop-time", "soon"], r"--stop-time: expected a number of seconds"),
    (["run", "{good}", "--stop-time", "-1"], r"--stop-time: must be a finite number >= 0"),
    (["run", "{good}", "--set", "nokey"], r"expected KEY=VALUE"),
    (["run", "{good}", "--set", "gg.k=3", "--quiet"], r"no block named 'gg'.*did you mean 'g'"),
    (["run", "{good}", "--set", "g.kk=3", "--quiet"], r"--set g.kk=3: error: block 'g': unknown parameter 'kk'.*did you mean 'k'"),
    (["run", "{good}", "--set", "simulation.solver=magic", "--quiet"], r"--set simulation.solver=magic: error: unknown solver"),
    (["run", "{good}", "--set", "src.amplitude=[1, 2", "--quiet"], r"not valid YAML"),
    (["frobnicate"], r"invalid choice: 'frobnicate'"),
    (["blocks", "gian"], r"unknown block type 'gian'.*did you mean 'gain'"),
    (["trace", "info", "nothere.mcap"], r"nothere.mcap"),
    (["run", "{good}", "--unknown-flag"], r"unrecognized arguments: --unknown-flag"),
    (["run", "{good}", "-o", "/proc/no/t.mcap", "--quiet"],
     r"^cosim: error: cannot write the trace /proc/no/t.mcap"),
    (["report", "--cases", "rac_none", "--roundabout", "missing.mcap", "-o", "{tmp}/rep"],
     r"--roundabout missing.mcap: no such trace file"),
]


@pytest.mark.parametrize("argv,pattern", CLI_CASES, ids=[" ".join(c[0]) for c in CLI_CASES])
def test_bad_cli(tmp_path, capsys, argv, pattern):
    good = tmp_path / "good.yaml"
    good.write_text(GOOD)
    argv = [a.replace("{good}", str(good)).replace("{tmp}", str(tmp_path)) for a in argv]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse exits
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    assert re.search(pattern, err), err
    assert len([ln for ln in err.splitlines() if ln.strip()]) <= 2, err


def test_good_diagram_runs(tmp_path, capsys):
    good = tmp_path / "good.yaml"
    good.write_text(GOOD)
    assert main(["run", str(good), "--no-record", "--quiet"]) == 0


def test_debug_shows_traceback(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text(GOOD.replace("type: gain", "type: gian"))
    with pytest.raises(Exception):
        main(["--debug", "run", str(good), "--no-record"])


def test_dedent_helper_cases_are_distinct():
    assert len({c[0] for c in CASES}) == len(CASES) >= 30
    textwrap.dedent("")  # keep import used
