"""``cosim report`` on the quick set: the table matches the traces, diverged cases, errors."""
import csv
import math
import re

import numpy as np
import pytest

from wmr_study import cases
from wmr_study.cases import Case, select
from wmr_study.metrics import error_stats
from wmr_study.report import step_table
from wmr_study.results import result_from_trace
from wmr_study.step_study import from_table, spec as step_spec, study_from_rows
from cosim.sweep import run_sweep
from cosim.cli import main
from cosim.recording.tools import export_csv


def _table(md: str) -> dict[str, list[str]]:
    """Rows of the 'Tracking errors' table: case -> cells."""
    section = md.split("## Tracking errors", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        m = re.match(r"\| `(\w+)` \|(.*)\|\s*$", line)
        if m:
            rows[m.group(1)] = [c.strip() for c in m.group(2).split("|")]
    return rows


def _stats_from_csv(trace, tmp_path):
    """Errors computed independently of the study's reader: via `cosim trace export`."""
    out = tmp_path / (trace.stem + ".csv")
    export_csv(trace, out, topics=["/ref/pose", "/plant/pose"])
    with open(out) as f:
        rows = list(csv.DictReader(f))
    ref = np.array([[float(r["/ref/pose.x"]), float(r["/ref/pose.y"]), 0.0] for r in rows])
    plant = np.array([[float(r["/plant/pose.x"]), float(r["/plant/pose.y"]), 0.0] for r in rows])
    return error_stats(ref, plant), len(rows)


def test_quick_report_table_matches_the_traces(quick_report, tmp_path):
    code, out = quick_report
    assert code == 0
    md = (out / "report.md").read_text()
    rows = _table(md)
    assert set(rows) == set(cases.QUICK_NAMES)
    for name in cases.QUICK_NAMES:
        if name == "rac_harmonic":
            continue
        stats, n = _stats_from_csv(out / "traces" / f"{name}.mcap", tmp_path)
        assert n == 1001                                  # 10 s every 10 ms, both ends
        mm = stats.as_mm()
        cells = rows[name][2:6]
        for cell, key in zip(cells, ("max_x", "max_y", "rms_x", "rms_y")):
            assert float(cell) == pytest.approx(mm[key], rel=6e-3), (name, key)
        assert "10 s" in rows[name][6]
    # the ordering the paper claims, visible in the table already
    assert float(rows["rac_none"][2]) > 1.0                # mm
    assert float(rows["rac_afc_none"][2]) < 1e-3


def test_diverged_case_is_reported_not_fatal(quick_report):
    _, out = quick_report
    rows = _table((out / "report.md").read_text())
    cells = rows["rac_harmonic"]
    assert cells[2:6] == ["—"] * 4
    m = re.search(r"diverged at t=([0-9.e-]+) s", cells[6])
    assert m and 0.0 < float(m.group(1)) < 1.0
    assert (out / "traces" / "rac_harmonic.mcap").is_file()     # finished trace with /log


def test_figures_and_comparison_are_written(quick_report):
    _, out = quick_report
    md = (out / "report.md").read_text()
    for png in ("fig5_no_disturbance.png", "fig7_harmonic.png", "fig8_rac_afc.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"]({png})" in md
    assert "## Against the paper" in md
    line = next(l for l in md.splitlines() if l.startswith("| `rac_none` | about 30 / 35 mm"))
    assert re.search(r"\| \d[\d.]* / [\d.e-]+ \|", line)       # the ours/paper ratios


def test_from_traces_gives_the_same_table(quick_report, tmp_path, capsys):
    _, out = quick_report
    again = tmp_path / "again"
    assert main(["report", "--cases", "quick", "--from-traces", str(out), "-o", str(again)]) == 0
    assert _table((again / "report.md").read_text()) == _table((out / "report.md").read_text())


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_unknown_case_name_is_exit_2_one_line(tmp_path, capsys):
    assert main(["report", "--cases", "rac_none,bogus", "-o", str(tmp_path / "r")]) == 2
    line = _one_error_line(capsys)
    assert "unknown case 'bogus'" in line and "rac_afc_none" in line
    assert not (tmp_path / "r" / "traces").exists() or not any((tmp_path / "r" / "traces").iterdir())


def test_unknown_study_is_exit_2_before_any_run(tmp_path, capsys):
    assert main(["report", "--cases", "rac_none", "--studies", "table3,bogus",
                 "-o", str(tmp_path / "r")]) == 2
    assert "unknown study 'bogus'" in _one_error_line(capsys)
    assert not any((tmp_path / "r" / "traces").glob("*.mcap"))     # nothing was run


def test_unwritable_output_folder_is_exit_2_one_line(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    assert main(["report", "--cases", "rac_none", "-o", str(blocker / "sub")]) == 2
    assert "cannot write the report folder" in _one_error_line(capsys)


def test_missing_traces_are_exit_2(tmp_path, capsys):
    assert main(["report", "--cases", "rac_none", "--from-traces", str(tmp_path),
                 "-o", str(tmp_path / "r")]) == 2
    assert "no trace for rac_none" in _one_error_line(capsys)


def test_bad_numbers_are_exit_2(tmp_path):
    for args in (["--jobs", "0"], ["--stop-time", "-1"]):
        with pytest.raises(SystemExit) as exc:
            main(["report", "-o", str(tmp_path), *args])
        assert exc.value.code == 2


def test_selection():
    assert len(select("all").cases) == 25 and select("all").step_study   # 6 x 4 + harmonic2
    q = select("quick")
    assert q.stop_time == cases.QUICK_STOP_TIME and not q.step_study
    assert select("quick", 3.0).stop_time == 3.0
    assert [c.name for c in select("afc_none, rac_none,afc_none").cases] == ["afc_none", "rac_none"]
    for c in select("all").cases:
        assert c.diagram().is_file(), c.diagram()


def test_step_study_from_the_shipped_sweep(tmp_path):
    """The shipped afc_step sweep, cut to 1 s at 1 and 0.5 ms under the harmonic case: its
    metric equals the case error read from the same trace; the delayed AFC's error halves
    with h, the ideal stays tiny."""
    sweep = step_spec(1.0, ("rac_afc_harmonic", "rac_afc_delayed_harmonic"), (1e-3, 5e-4))
    res = run_sweep(sweep, tmp_path / "afc_step", workers=2, traces=True)
    assert [r["status"] for r in res.rows] == ["ok"] * 4
    for r in res.rows:
        case = cases.BY_NAME[r["diagram"].rsplit("/", 1)[-1][:-5]]
        c = result_from_trace(tmp_path / "afc_step" / "traces" / f"run{int(r['run']):05d}.mcap",
                              case)
        assert float(r["max_err_mm"]) == pytest.approx(
            1e3 * max(c.stats.max_x, c.stats.max_y), rel=1e-12)
    study = study_from_rows(res.rows, 1.0)
    assert from_table(tmp_path).series == study.series      # --from-traces reads the table
    err = {k: dict(v) for k, v in study.series.items()}
    ratio = err[("rac_afc_delayed", "harmonic")][1e-3] / err[("rac_afc_delayed", "harmonic")][5e-4]
    assert 1.6 < ratio < 2.5
    assert err[("rac_afc", "harmonic")][1e-3] < 1e-6 * err[("rac_afc_delayed", "harmonic")][1e-3]
    lines = step_table(study)
    delayed = next(l for l in lines if l.startswith("| delayed") and "| harmonic |" in l)
    assert "error ~ h" in delayed
    assert list(study.series) == [("rac_afc", "harmonic"), ("rac_afc_delayed", "harmonic")]


def test_shipped_step_sweep_covers_each_afc_form():
    """Every listed diagram is a case; the measured form's 1e4 N m case is left out."""
    s = step_spec()
    names = [k.rsplit("/", 1)[-1][:-5] for k in s.diagrams]
    assert all(n in cases.BY_NAME for n in names) and len(names) == 8
    assert "rac_afc_measured_harmonic" not in names
    assert {cases.BY_NAME[n].controller for n in names} == {
        "rac_afc", "rac_afc_delayed", "rac_afc_measured"}
    assert s.grid["simulation.step"] == [0.001, 0.0005, 0.00025]


