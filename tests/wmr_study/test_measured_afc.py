"""The measured AFC (torque from K_t i, acceleration from encoder counts by eq 30 over a
20 ms span, both through the same filter) is stable for the whole 64 s path at the paper's
1 ms and at 10 ms in the disturbance cases it can reject; the 1e4 N m harmonic case is
beyond it (a 21 ms measurement delay leaves about 1e4 x 0.021 = 210 N m unrejected) and
fails with a RunError."""
import pytest

import cosim
from wmr_study.cases import Case, diagram_dir
from wmr_study.runner import Job, run_job


@pytest.mark.parametrize("step", [1e-3, 1e-2])
@pytest.mark.parametrize("d", ["none", "constant", "harmonic_paper_scale"])
def test_measured_afc_is_stable_for_64_s(tmp_path, d, step):
    case = Case("rac_afc_measured", d)
    r = run_job(Job(case.name, case, str(case.diagram()), str(tmp_path / "t.mcap"),
                    stop_time=64.0, step=step))
    assert r.status == "completed", r.status_text()
    assert max(r.stats.max_x, r.stats.max_y) < 0.01        # 10 mm; measured: <= 3.4 mm


def test_measured_afc_cannot_reject_the_1e4_case(tmp_path):
    model = cosim.check(cosim.load(diagram_dir() / "rac_afc_measured_harmonic.yaml",
                                   ["simulation.stop_time=1"]))
    with pytest.raises(cosim.RunError, match="output became (NaN|Inf)"):   # a divergence
        cosim.run(model, tmp_path / "t.mcap")
