"""The paper's qualitative result, on whole diagrams (10 s of the Figure 4(b) path).

RAC, AFC and RAC-AFC under no, constant and harmonic disturbance: RAC's tracking error is
far above the AFC-based controllers' (or RAC diverges), RAC-AFC is no worse than AFC, and
the AFC-based errors barely move under the disturbances while RAC's grow.
"""
import math

import pytest

from wmr_study.cases import Case
from wmr_study.runner import case_jobs, run_jobs

STOP = 10.0
DISTURBANCES = ("none", "constant", "harmonic")
MEASURED_DISTURBANCES = ("none", "constant", "harmonic_paper_scale")


@pytest.fixture(scope="module")
def errors(tmp_path_factory):
    cases = [Case(c, d) for c in ("rac", "afc", "rac_afc") for d in DISTURBANCES]
    cases += [Case(c, d) for c in ("rac", "rac_afc_measured") for d in MEASURED_DISTURBANCES
              if (c, d) != ("rac", "none") and (c, d) != ("rac", "constant")]
    done = run_jobs(case_jobs(cases, tmp_path_factory.mktemp("ordering"), STOP), workers=2)
    out = {}
    for name, r in done.items():
        assert r.status in ("completed", "diverged"), (name, r.status_text())
        out[name] = max(r.stats.max_x, r.stats.max_y) if r.ok else math.inf
    return out


@pytest.mark.parametrize("d", DISTURBANCES)
def test_rac_is_far_behind_the_afc_based_controllers(errors, d):
    best_afc = max(errors[f"afc_{d}"], errors[f"rac_afc_{d}"])
    assert math.isfinite(best_afc)
    assert errors[f"rac_{d}"] >= 100 * best_afc          # inf when RAC diverged


@pytest.mark.parametrize("d", DISTURBANCES)
def test_rac_afc_is_no_worse_than_afc(errors, d):
    assert errors[f"rac_afc_{d}"] <= errors[f"afc_{d}"]


@pytest.mark.parametrize("ctrl", ("afc", "rac_afc"))
@pytest.mark.parametrize("d", ("constant", "harmonic"))
def test_afc_based_errors_barely_change_under_disturbance(errors, ctrl, d):
    e, e0 = errors[f"{ctrl}_{d}"], errors[f"{ctrl}_none"]
    assert e < 1e-6                          # 1e-3 mm
    assert e <= 100 * e0


def test_rac_error_grows_with_the_disturbance(errors):
    assert errors["rac_constant"] > errors["rac_none"]
    assert errors["rac_harmonic"] > errors["rac_constant"]   # inf: it diverges


@pytest.mark.parametrize("d", MEASURED_DISTURBANCES)
def test_rac_is_far_behind_the_measured_afc(errors, d):
    """The realisable chain (K_t i and eq 30 from encoder counts, filtered) keeps the
    paper's ordering RAC >> RAC-AFC with no, constant and paper-scale harmonic disturbance
    (the 1e4 N m case is beyond any chain with a measurement delay: docs/study.md).
    With no disturbance the margin is smallest: the filter's delay (W + T) and the encoder
    quantisation through eq 30 set the measured form's floor (diagrams/sweeps/afc_measured.yaml)."""
    e = errors[f"rac_afc_measured_{d}"]
    assert math.isfinite(e)
    assert errors[f"rac_{d}"] >= 10 * e            # an order of magnitude at least
