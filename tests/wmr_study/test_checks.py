"""The check sweeps behind docs/study.md's prose (wmr_study.checks), on short runs."""
import math

import pytest

from cosim.sweep import load_sweep, run_sweep
from wmr_study import checks
from wmr_study.cases import diagram_dir


def _spec(name, stop, keep_rows=None, diagrams=None):
    s = load_sweep(diagram_dir().parent / "sweeps" / f"{name}.yaml")
    s.fixed["simulation.stop_time"] = stop
    if keep_rows is not None:
        s.zipped = {k: [v[i] for i in keep_rows] for k, v in s.zipped.items()}
    if diagrams is not None:
        s.diagrams = {k: v for k, v in s.diagrams.items() if any(d in k for d in diagrams)}
        s.diagram = next(iter(s.diagrams.values()))
    return s


def test_measured_afc_error_is_set_by_the_filter_delay_and_quantization(tmp_path):
    """3 s (the start-up transient at about 0.9 s): W = 50 ms is well above W = 20 ms, and
    exact encoder angles lower the 20 ms error further; the table names each row."""
    rows = run_sweep(_spec("afc_measured", 3.0, [0, 3, 4]), tmp_path, workers=2).rows
    e = [float(r["max_err_mm"]) for r in rows]
    assert all(r["status"] == "ok" for r in rows)
    assert e[0] > 2 * e[1] and e[2] < 0.8 * e[1]
    lines = checks.measured_lines(rows)
    assert [l.split("|")[1:4] for l in lines[-3:]] == [
        [" 50 ", " 2000 ", " 1 "], [" 20 ", " 2000 ", " 1 "], [" 20 ", " 0 ", " 1 "]]
    assert f"| {e[1]:.3g} |" in lines[-2]


def test_rac_error_grows_with_the_amplitude(tmp_path):
    rows = run_sweep(_spec("rac_amplitude", 5.0, [0, 3]), tmp_path, workers=2).rows
    small, big = (max(float(r["max_ex_mm"]), float(r["max_ey_mm"])) for r in rows)
    assert 4 < big / small < 11                               # A x 10
    text = "\n".join(checks.amplitude_lines(rows))
    assert "m of error per N m" in text and "| 0.1 |" in text and "| 1 |" in text


def test_loop_tolerance_sets_the_ideal_afc_residual_under_1e4(tmp_path):
    rows = run_sweep(_spec("afc_floor", 2.0, [0, 3], ["rac_none", "rac_afc_harmonic"]),
                     tmp_path, workers=2).rows
    rac, rac_tight, loose, tight = (float(r["max_ex_mm"]) for r in rows)
    assert tight < 0.5 * loose and math.isfinite(tight)
    assert rac_tight == rac                   # no algebraic loop: the tolerance is unused
    lines = checks.floor_lines(rows)
    assert lines[4].startswith("| case | as shipped: solver bs3, step 0.001, tolerance 1e-10 "
                               "| tolerance 1e-13 |")
    assert [l.split(" | ")[0] for l in lines[-2:]] == ["| `rac_none`", "| `rac_afc_harmonic`"]
