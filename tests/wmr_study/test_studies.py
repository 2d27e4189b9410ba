"""Table 3 (sweeps), the error decomposition and the generated numbers of docs/study.md."""
import math
from pathlib import Path
from types import SimpleNamespace

import pytest

from cosim.sweep import load_sweep
from wmr_study import decomposition, numbers, table3

ROOT = Path(__file__).resolve().parents[2]


def _group(xi, value, **values):
    st = {k: {"mean": value, "std": 0.1, "min": value, "max": value}
          for k in ("sensor_ref_mm", "kf_ref_mm", "sensor_kf_mm", "kf_plant_mm",
                    "sensor_plant_mm", "tracking_rms_mm")}
    return {"values": {"kf.xi": str(xi), **values}, "n": 3, "ok": 3, "stats": st}


def test_table3_rows_carry_the_paper_and_the_spread():
    spec = SimpleNamespace(fixed={"simulation.stop_time": 20})
    main = SimpleNamespace(spec=spec, groups=[_group(x, 10.0 - abs(x - 3)) for x in range(1, 6)])
    lines = table3.table3_lines(main)
    rows = [line for line in lines if line.startswith("| 3 |")]
    assert rows and "26.7" in rows[0] and "10.00 ± 0.10" in rows[0]
    assert any("smallest at ξ = 1" in line or "smallest at ξ = 5" in line for line in lines)
    assert "3 seeds x 20 s" in lines[2]


def test_the_sweeps_measure_before_and_after_the_filter():
    main = load_sweep(ROOT / "diagrams/sweeps/kf_xi.yaml")
    names = {m.name for m in main.metrics}
    assert {"sensor_ref_mm", "kf_ref_mm", "sensor_kf_mm", "kf_plant_mm"} <= names
    assert main.grid["kf.xi"] == [1, 2, 3, 4, 5] and main.repeat >= 3
    why = load_sweep(ROOT / "diagrams/sweeps/kf_xi_noise.yaml")
    assert set(why.zipped) == {"lrf.noise_std", "cam.noise_std", "odo.r"}


def test_decomposition_rows_are_runs(tmp_path):
    rows = decomposition.decompose(stop_time=0.5, workers=1,
                                   rows=decomposition.ROWS[:2])
    assert [r["label"] for r in rows] == [label for label, _ in decomposition.ROWS[:2]]
    assert all(r["status"] == "ok" and math.isfinite(r["rms_mm"]) for r in rows)
    lines = decomposition.decomposition_lines(rows, 0.5)
    assert "| every source (the roundabout run) |" in lines[-2]
    assert "`enc.pulses_per_rev=0`" in lines[-1]


def test_numbers_splice_and_format():
    report = ["# title", "", "## Tracking errors", "", "| a |", "", "## Figures", "", "![x](y)",
              "", "## Table 3: the forgetting factor ξ (Monte Carlo)", "| 1 |"]
    md = numbers.numbers_markdown(report)
    assert md.startswith("### Tracking errors") and "Figures" not in md and "| 1 |" in md
    doc = f"head\n{numbers.BEGIN}\nold\n{numbers.END}\ntail\n"
    out = numbers.splice(doc, md, "HEADER")
    assert out.startswith("head\n") and out.endswith("tail\n") and "old" not in out
    with pytest.raises(ValueError, match="markers"):
        numbers.splice("no markers", md, "h")


def test_study_doc_holds_a_generated_numbers_section():
    """docs/study.md's numbers come from `python -m wmr_study.numbers` (header and format)."""
    doc = (ROOT / "docs/study.md").read_text(encoding="utf-8")
    assert numbers.BEGIN in doc and numbers.END in doc
    block = doc.split(numbers.BEGIN, 1)[1].split(numbers.END, 1)[0].strip()
    assert block.startswith("Generated from `") and "python -m wmr_study.numbers" in block
    headings = [line for line in block.splitlines() if line.startswith("#")]
    assert headings and all(h.startswith("### ") for h in headings)
    assert "### Tracking errors" in headings


def _generated_block() -> str:
    doc = (ROOT / "docs/study.md").read_text(encoding="utf-8")
    return doc.split(numbers.BEGIN, 1)[1].split(numbers.END, 1)[0]


def test_study_doc_numbers_match_fresh_runs(tmp_path):
    """The cheap cases (RAC, delayed and measured AFC without disturbance, 64 s each) run
    afresh give, through the report's own table code, exactly the rows docs/study.md holds:
    the generated section is not stale."""
    from wmr_study.cases import BY_NAME
    from wmr_study.report import error_table
    from wmr_study.runner import case_jobs, run_jobs
    names = ("rac_none", "rac_afc_delayed_none", "rac_afc_measured_none")
    done = run_jobs(case_jobs([BY_NAME[n] for n in names], tmp_path, None), workers=2)
    rows = error_table({n: done[n] for n in names})[2:]
    block = _generated_block().splitlines()
    assert len(rows) == 3 and all(row in block for row in rows), rows

