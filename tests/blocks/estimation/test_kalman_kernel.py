"""kalman_pose's compiled form (blocks/estimation/kalman_kernel.py) against filterpy."""
from __future__ import annotations

import numpy as np
import pytest

from cosim.testing import harness

from blocks.estimation.kalman_kernel import kalman_output, kalman_update
from blocks.estimation.kalman_pose import KalmanPose

T = 0.01


@pytest.mark.parametrize("params, n", [
    ({"d": 0.03}, 100_000),                                        # adaptive R (default)
    ({"d": 0.03, "adapt_q": True, "xi": 1.5}, 20_000),
    ({"d": 0.0, "covariance": "fading_memory", "xi": 1.01}, 20_000),
])
def test_kernel_equals_filterpy(params, n):
    """Relative to each signal's largest magnitude, as the trace comparisons measure."""
    blk = harness(KalmanPose, params, step=T, period=T, stop_time=1e3)
    p, z = (list(v) for v in blk.kernel_data())
    y = ([0.0] * 3, [0.0] * 3, [0.0] * 3)
    rng = np.random.default_rng(11)
    us = rng.normal([0.5, 0.3], [0.05, 0.2], (n, 2)).tolist()
    noise = rng.normal(0.0, [0.05, 0.05, 0.02], (n, 3)).tolist()
    truth = np.zeros(3)
    diff, scale = np.zeros((3, 3)), np.zeros((3, 3))
    for k in range(n):
        truth = truth + T * np.array([us[k][0] * np.cos(truth[2]), us[k][0] *
                                      np.sin(truth[2]), us[k][1]])
        blk.u[:] = us[k]
        blk.z[:] = (truth + noise[k]).tolist()
        uu = (list(blk.u), list(blk.z))
        blk.update(k * T)
        kalman_update(k * T, p, [], z, uu, y)
        if k % 97 == 0 or k == n - 1:
            blk.output(k * T)
            kalman_output(k * T, p, [], z, uu, y)
            a, b = np.array([blk.pose, blk.variance, blk.r_estimate]), np.array(y)
            diff = np.maximum(diff, np.abs(a - b))
            scale = np.maximum(scale, np.abs(a))
    assert np.all(diff <= 1e-12 * scale)
    assert np.allclose(blk.pose, truth, atol=0.1)     # and the filter tracks
