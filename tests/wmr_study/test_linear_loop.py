"""The RAC-AFC loop of one wheel, linearised: poles against s^2 + K_d s + K_p (issue 17)."""
from __future__ import annotations

import numpy as np

from wmr_study.linear_loop import design_poles, loop_poles


def test_design_poles():
    np.testing.assert_allclose(design_poles(), [-0.5 + 1.3228757j, -0.5 - 1.3228757j])


def test_oscillatory_poles_sit_at_the_design_split_by_the_turn_rate():
    """At t = 20 s the heading turns at about 0.021 rad/s: the frozen-time poles are the
    design's -0.5 +/- 1.3229j with the imaginary parts moved by about half that rate."""
    r = loop_poles("rac_afc_none", 20.0)
    assert len(r.oscillatory) == 2
    target = design_poles()[0]
    for p in r.oscillatory:
        assert abs(p.real - target.real) < 0.01
        assert abs(abs(p.imag - target.imag) - 0.0105) < 0.002
    assert r.worst < 0.01


def test_afc_rejects_the_wheel_disturbance_and_rac_alone_does_not():
    afc = loop_poles("rac_afc_none", 20.0)
    rac = loop_poles("rac_none", 20.0)
    assert max(abs(g) for g in afc.dc_error) < 1e-9          # m per N m
    assert min(abs(g) for g in rac.dc_error) > 0.05
    assert afc.worst < rac.worst
