"""``cosim compare TRACE REFERENCE.csv``: the tube verdict, name matching, time alignment,
reports and bad input (issue 17 item 4)."""
from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from cosim.cli import main
from cosim.errors import DiagramError
from cosim.recording.compare_csv import compare_csv, read_reference, tube

DIAGRAM = """
name: cmp
simulation: {step: 0.01, stop_time: 2.0, solver: rk4}
blocks:
  src: {type: sine, params: {amplitude: [1.0, 2.0], frequency: 3.0}}
  st:  {type: step, params: {time: 1.0, before: 0.0, after: 1.0}}
  int: {type: integrator, params: {initial: [0.0, 0.0]}}
connections: [src.y -> int.u]
record: {every: 0.01, signals: [src.y, st.y, int.y]}
"""


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    d = tmp_path_factory.mktemp("cmp")
    (d / "cmp.yaml").write_text(DIAGRAM)
    assert main(["run", str(d / "cmp.yaml"), "-o", str(d / "cmp.mcap"), "-q"]) == 0
    assert main(["trace", "export", str(d / "cmp.mcap"), "-o", str(d / "export.csv")]) == 0
    return d / "cmp.mcap"


def _table(path):
    rows = list(csv.reader(open(path)))
    return rows[0], np.array(rows[1:], dtype=float)


def _write(path, header, data, quote=False):
    with open(path, "w") as f:
        f.write(",".join(f'"{h}"' if quote else h for h in header) + "\n")
        for row in data:
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    return path


def test_equal_data_passes_and_writes_report_and_plot(trace, tmp_path, capsys):
    report, plot = tmp_path / "r.csv", tmp_path / "w.png"
    assert main(["compare", str(trace), str(trace.parent / "export.csv"), "--report",
                 str(report), "--plot", str(plot), "--rtol", "0", "--atol", "0"]) == 0
    out = capsys.readouterr().out
    assert "5 of 5 signals pass" in out   # src.y[0..1], st.y, int.y[0..1]
    rows = list(csv.DictReader(open(report)))
    assert {r["signal"] for r in rows} == {"/src/y.value[0]", "/src/y.value[1]", "/st/y.value",
                                           "/int/y.value[0]", "/int/y.value[1]"}
    assert all(r["verdict"] == "pass" and r["points"] == "201" and r["outside"] == "0"
               and float(r["max_abs"]) == 0.0 for r in rows)
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _shifted(trace, tmp_path, dt=0.05, header=("time", "src.y[0]", "int.y[1]", "st.y")):
    head, data = _table(trace.parent / "export.csv")
    cols = [head.index(c) for c in ("/src/y.value[0]", "/int/y.value[1]", "/st/y.value")]
    shifted = np.column_stack([data[:, 0] + dt, data[:, cols]])
    return _write(tmp_path / "shifted.csv", header, shifted)


def test_a_shifted_copy_fails_with_a_located_message(trace, tmp_path, capsys):
    ref = _shifted(trace, tmp_path)
    assert main(["compare", str(trace), str(ref), "--report", str(tmp_path / "r.csv"),
                 "--plot", str(tmp_path / "w.png")]) == 1
    out = capsys.readouterr().out
    # the step at 1 s reaches the reference at 1.05 s: the trace is 1 at 1.0 ... 1.04
    assert ("FAIL st.y: 10 of 201 points outside the tube, the first at t = 1 s; farthest at "
            "t = 1 s (|trace - reference| 1, w 0.001); 5 reference times outside the trace's "
            "0 to 2 s") in out
    assert "FAIL src.y[0]:" in out and "0 of 3 signals pass" in out
    rows = {r["signal"]: r for r in csv.DictReader(open(tmp_path / "r.csv"))}
    assert rows["st.y"]["verdict"] == "FAIL" and float(rows["st.y"]["first_fail"]) == 1.0


def test_time_tolerance_widens_the_tube(trace, tmp_path):
    verdicts, _ = compare_csv(trace, _shifted(trace, tmp_path), time_tol=0.06, rtol=0.05)
    v = {x.signal: x for x in verdicts}
    # inside the trace's time range every point is within 0.06 s of the shifted reference
    assert v["st.y"].outside == 5 and "5 reference times outside" in v["st.y"].note
    assert all(x.outside == 5 for x in verdicts)


def test_rtol_is_relative_to_the_reference_range(trace, tmp_path):
    head, data = _table(trace.parent / "export.csv")
    j = head.index("/src/y.value[1]")              # amplitude 2: range 4
    scaled = np.column_stack([data[:, 0], data[:, j] + 3e-3])
    ref = _write(tmp_path / "off.csv", ["time", "src.y[1]"], scaled)
    assert compare_csv(trace, ref, rtol=1e-3)[0][0].passed          # w = 4e-3 > 3e-3
    failed = compare_csv(trace, ref, rtol=5e-4)[0][0]               # w = 2e-3 < 3e-3
    assert not failed.passed and failed.outside == 201
    assert failed.max_abs == pytest.approx(3e-3, rel=1e-6)
    span = data[:, j].max() - data[:, j].min()                     # 4, as sampled
    assert failed.tube == pytest.approx(5e-4 * span + 1e-9, rel=1e-12)


def test_trace_is_interpolated_at_the_reference_times_and_events_count_both_sides(trace,
                                                                                 tmp_path):
    """Reference at other times (every 0.025 s) and with the step as an event: two rows at
    t = 1 s, 0 then 1; the trace (1 at t = 1) lies in the tube spanning both."""
    t = np.round(np.arange(0.0, 2.0 + 1e-9, 0.025), 12)
    t = np.sort(np.concatenate([t, [1.0]]))
    step = np.where(t > 1.0, 1.0, 0.0)
    step[np.flatnonzero(t == 1.0)[1]] = 1.0
    ref = _write(tmp_path / "ev.csv", ["time", "st.y", "src.y[0]", "int.y[0]"],
                 np.column_stack([t, step, np.sin(3 * t), (1 - np.cos(3 * t)) / 3]))
    verdicts, _ = compare_csv(trace, ref, rtol=1e-3)
    v = {x.signal: x for x in verdicts}
    assert v["st.y"].passed and v["st.y"].points == len(t)
    # src.y: the trace interpolated linearly between samples 0.01 s apart, error <= h^2/8 * 9
    assert v["src.y[0]"].passed and 0 < v["src.y[0]"].max_abs < 9 * 0.01 ** 2 / 8 + 1e-12
    assert v["int.y[0]"].passed
    lower, upper, w = tube(t, step, 0.0, 0.0, 0.0)
    i = np.flatnonzero(t == 1.0)
    assert list(lower[i]) == [0.0, 0.0] and list(upper[i]) == [1.0, 1.0] and w == 0.0


def test_map_pairs_fmpy_style_quoted_columns(trace, tmp_path, capsys):
    ref = _shifted(trace, tmp_path, dt=0.0, header=("time", "y[1]", "x", "s"))
    text = ref.read_text().replace("time,y[1],x,s", '"time","y[1]","x","s"')
    ref.write_text(text)
    assert main(["compare", str(trace), str(ref), "--map", "src.y[0]=y[1]", "--map",
                 "/int/y.value[1]=x", "--map", "st.y=s", "--report", str(tmp_path / "r.csv"),
                 "--plot", str(tmp_path / "w.png")]) == 0
    assert "3 of 3 signals pass" in capsys.readouterr().out


@pytest.mark.parametrize("text, args, message", [
    ("t,y\n0,1\n", [], "bad.csv:1:1: error: no 'time' column (columns: t, y) (hint: the first "
                       "column of an fmpy CSV is time [s])"),
    ("time,st.y\n0,0\n0.02,0\n0.01,0\n", [],
     "bad.csv:4:1: error: time goes back from 0.02 to 0.01 s (hint: rows in time order"),
    ("time,st.y\n0,0\n0.01,x\n", [], "bad.csv:3:1: error: column 'st.y': 'x' is not a number"),
    ("time,st.y\n0,0\n", ["--map", "st.q=st.y"],
     "cmp.mcap: error: --map st.q=st.y: no recorded signal 'st.q' (hint: signals: "),
    ("time,st.y\n0,0\n", ["--map", "st.y=z"],
     "bad.csv:1:1: error: --map st.y=z: "),
    ("time,foo\n0,0\n", [], "no column of "),
])
def test_bad_input_is_one_line_exit_2(trace, tmp_path, capsys, text, args, message):
    bad = tmp_path / "bad.csv"
    bad.write_text(text)
    assert main(["compare", str(trace), str(bad), *args]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and message in err, err


def test_two_trace_options_are_refused_with_a_csv(trace, capsys):
    assert main(["compare", str(trace), str(trace.parent / "export.csv"), "--tolerance",
                 "1"]) == 2
    assert "--topics and --tolerance compare two traces" in capsys.readouterr().err


def test_a_column_without_values_and_nan_cells(trace, tmp_path):
    ref = tmp_path / "gaps.csv"
    ref.write_text("time,st.y,src.y[0]\n0,0,\n0.5,0,\n1.5,1,\n")
    v = {x.signal: x for x in compare_csv(trace, ref)[0]}
    assert v["st.y"].passed and v["st.y"].points == 3
    assert v["src.y[0]"].points == 0 and v["src.y[0]"].note == "the column has no values"
    assert math.isnan(v["src.y[0]"].first_fail)


def test_fmpy_array_cells_become_one_based_elements(tmp_path, capsys):
    """fmpy writes an FMI 3 array as one column of space-separated values: ``tau`` with
    cells "a b" is read as ``tau[1]``, ``tau[2]``, the names FMI 2 gives the elements."""
    ref = tmp_path / "arr.csv"
    ref.write_text('"time","tau","k"\n0.0,0 0,1\n0.5,1.5 -2.5,2\n')
    r = read_reference(ref)
    assert sorted(r.columns) == ["k", "tau[1]", "tau[2]"]
    assert list(r.columns["tau[2]"]) == [0.0, -2.5] and list(r.t) == [0.0, 0.5]
    ref.write_text('"time","tau"\n0.0,0 0\n0.5,1.5\n')
    with pytest.raises(DiagramError, match=r"arr.csv:3:1: error: column 'tau': 1 values in a "
                                           r"cell, 2 above"):
        read_reference(ref)
