"""``validate`` checks everything ``run`` checks before the first step (issue 9): record:,
NaN/Inf in parameters, degenerate blocks, allow: names, sample times; and element selection
in record: records only the selected elements."""
from __future__ import annotations

from cosim.cli import main
from cosim.recording import read_signals

BASE = """name: v
simulation: {step: 0.01, stop_time: 0.1}
blocks:
  c: {type: constant, params: {value: [1.0, 2.0, 3.0]}}
  g: {type: gain, params: {k: 2.0}}
connections: [c.y -> g.u]
"""
ONE = BASE.replace("[1.0, 2.0, 3.0]", "1.0")


def rec(*signals, every=None) -> str:
    lines = ["record:"] + ([f"  every: {every}"] if every is not None else []) + ["  signals:"]
    return "".join(line + "\n" for line in lines + [f"    - {s}" for s in signals])


# name -> (diagram text, regex of the error line, its line number); run by
# test_hostile_input.test_hostile_diagram_is_one_located_line for validate and run
VALIDATE_CASES = {
    "unknown record signal": (BASE + rec("g.yy"), r"cannot record g\.yy: no such output.*did you mean 'y'", 9),
    "unknown record block": (BASE + rec("gg.y"), r"cannot record gg\.y: no such output", 9),
    "duplicate topic": (BASE + rec("g.y", "{signal: c.y, topic: /g/y}"), r"topic '/g/y' recorded twice", 10),
    "pose2d on size 1": (ONE + rec("{signal: g.y, as: pose2d}"), r"'as: pose2d' needs .* has 1", 9),
    "every not a multiple": (BASE + rec("g.y", every=0.015), r"not a whole multiple of the step", 8),
    "every inf": (BASE + rec("g.y", every=".inf"), r"record\.every must be a finite", 8),
    "every nan": (BASE + rec("g.y", every=".nan"), r"record\.every must be a finite", 8),
    "selection out of range": (BASE + rec("'g.y[3]'"), r"g\.y\[3\]: index 3 out of range, g\.y has 3", 9),
    "slice out of range": (BASE + rec("'g.y[1:5]'"), r"index 3 out of range", 9),
    "NaN parameter": (BASE.replace("k: 2.0", "k: .nan"), r"parameter 'k' expects a number, got NaN", 5),
    "Inf parameter": (BASE.replace("k: 2.0", "k: .inf"), r"parameter 'k' must be finite", 5),
    "NaN in a list parameter": (BASE.replace("1.0, 2.0", "1.0, .nan"), r"parameter 'value' .*NaN", 4),
    "NaN transfer function": (ONE.replace("connections: [c.y -> g.u]",
                                          "  tf: {type: transfer_fn, params: {num: [.nan], den: [1, 1]}}\n"
                                          "connections: [c.y -> g.u, c.y -> tf.u]"),
                              r"parameter 'num' expects a number, got NaN", 6),
    "Inf transfer function": (ONE.replace("connections: [c.y -> g.u]",
                                          "  tf: {type: transfer_fn, params: {num: [1], den: [.inf, 1]}}\n"
                                          "connections: [c.y -> g.u, c.y -> tf.u]"),
                              r"parameter 'den' must be finite", 6),
    "degenerate transfer function": (ONE.replace("connections: [c.y -> g.u]",
                                                 "  tf: {type: transfer_fn, params: {num: [1], den: [1e-300, 1e300]}}\n"
                                                 "connections: [c.y -> g.u, c.y -> tf.u]"),
                                     r"degenerate system", 6),
    "inf sample_time": (BASE.replace("k: 2.0}", "k: 2.0}, sample_time: .inf"),
                        r"sample_time must be a finite number", 5),
    "subnormal step (fuzz finding)": (BASE.replace("step: 0.01", "step: 5.0e-324") + rec("g.y", every=0.01),
                                      r"record\.every 0\.01 s is more than 1e\+09 steps", 8),
    "huge sample_time offset": (BASE.replace("k: 2.0}", "k: 2.0}, sample_time: [0.1, 1e300]"),
                                r"offset 1e\+300 s must be a whole multiple", 5),
    "allow names an unknown block": (
        BASE.replace("stop_time: 0.1}", "stop_time: 0.1, algebraic_loops: {allow: [[gg, c]]}}"),
        r"allow names no block 'gg' \(hint: did you mean 'g'\?\)", 2),
}


def test_saturation_limits_may_be_infinite(tmp_path, capsys):
    d = tmp_path / "d.yaml"
    d.write_text(BASE.replace("connections: [c.y -> g.u]",
                              "  s: {type: saturation, params: {lower: -.inf, upper: .inf}}\n"
                              "connections: [c.y -> g.u, g.y -> s.u]"), encoding="utf-8")
    assert main(["validate", str(d)]) == 0


def test_element_selection_records_only_those_elements(tmp_path, capsys):
    d = tmp_path / "d.yaml"
    d.write_text(BASE + rec("'g.y[2]'", "'g.y[0:2]'", "'c.y[0,2]'", "g.y"), encoding="utf-8")
    out = tmp_path / "t.mcap"
    assert main(["run", str(d), "-o", str(out), "-q"]) == 0
    sig = read_signals(out)
    assert set(sig) == {"/g/y/2", "/g/y/0_1", "/c/y/0_2", "/g/y"}
    assert list(sig["/g/y/2"].fields) == ["value[2]"] and set(sig["/g/y/2"]["value[2]"]) == {6.0}
    assert list(sig["/g/y/0_1"].fields) == ["value[0]", "value[1]"]
    assert set(sig["/g/y/0_1"]["value[1]"]) == {4.0}
    assert list(sig["/c/y/0_2"].fields) == ["value[0]", "value[2]"]
    assert set(sig["/c/y/0_2"]["value[2]"]) == {3.0}
    assert len(sig["/g/y"].fields) == 3
