"""kalman_pose: eq 31-39 with the exponentially weighted covariances of eq 35."""
import math

import numpy as np
import pytest

from blocks.estimation.kalman_pose import KalmanPose
from cosim.errors import BlockError, ParameterError
from cosim.testing import harness

T = 0.01


def kf(**params):
    return harness(KalmanPose, params, inputs={"u": [0.0, 0.0], "z": [0.0, 0.0, 0.0]},
                   step=T, period=T)


def fm(**params):
    """Today's form: eq 35 as the literal scaling (fading memory)."""
    return kf(covariance="fading_memory", **params)


def step(b, u, z, t=0.0):
    b.u[:] = list(u)
    b.z[:] = list(z)
    b.update(t)
    b.output(t + T)
    return list(b.pose)


def b_matrix(phi, d):
    return T * np.array([[math.cos(phi), -d * math.sin(phi)],
                         [math.sin(phi), d * math.cos(phi)], [0.0, 1.0]])


def test_scaled_form_equals_the_literal_eq_35_form():
    """Literal: Q_k = Q xi^(-k-1), R_k = R xi^(-k-1), eq 36-39 as printed (A = C = I)."""
    Q, R, P0, xi, d = np.diag([1e-3, 2e-3, 5e-4]), np.diag([1.0, 0.5, 0.2]), np.eye(3), 3.0, 0.03
    b = fm(Q=np.diag(Q).tolist(), R=np.diag(R).tolist(), xi=xi, d=d)
    rng = np.random.default_rng(5)
    x, P = np.zeros(3), P0.copy()
    for k in range(200):
        u = rng.normal([0.5, 0.2], 0.1)
        z = rng.normal(x, 0.05)
        x_prior = x + b_matrix(x[2], d) @ u                      # eq 31-32
        P_prior = P + Q * xi ** (-k - 1)                         # eq 38 with eq 35
        K = P_prior @ np.linalg.inv(P_prior + R * xi ** (-k - 1))  # eq 36
        x = x_prior + K @ (z - x_prior)                          # eq 37
        P = (np.eye(3) - K) @ P_prior                            # eq 39
        est = step(b, u, z)
        np.testing.assert_allclose(b.kf.K, K, rtol=1e-9, atol=1e-13)
        np.testing.assert_allclose(est, x, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(b.kf.P * xi ** (-k - 1), P, rtol=1e-8, atol=1e-300)
    assert b.steps == 200


def test_literal_form_underflows_but_the_block_keeps_a_finite_gain():
    assert 1.0 * 3.0 ** (-700) == 0.0          # R xi^(-k-1) at k = 699: the literal R_k is 0
    b = fm()
    for k in range(800):
        step(b, [0.0, 0.0], [0.0, 0.0, 0.0])
    # steady state of the scaled recursion: P~^- = (xi - 1) R + ..., K ~ (xi - 1)/xi = 2/3
    assert np.diag(b.kf.K) == pytest.approx([2 / 3] * 3, abs=2e-3)
    assert all(math.isfinite(v) and v > 0.1 for v in b.variance)


def test_prediction_uses_b_at_the_current_heading_and_d():
    d, phi = 0.05, math.pi / 2
    b = kf(d=d, pose0=[1.0, 2.0, phi])
    prior = np.array([1.0, 2.0, phi]) + b_matrix(phi, d) @ np.array([2.0, 3.0])
    est = step(b, [2.0, 3.0], prior)          # z = prior: zero innovation, q = q^-
    assert est == pytest.approx(prior.tolist(), abs=1e-12)
    assert est[0] == pytest.approx(1.0 - T * d * 3.0)      # -d phi_dot sin(phi)
    assert est[1] == pytest.approx(2.0 + T * 2.0)          # V sin(phi)


def test_output_is_held_until_the_next_sample():
    b = fm()
    b.u[:] = [1.0, 0.0]
    b.z[:] = [5.0, 5.0, 0.0]
    b.update(0.0)
    assert b.pose == [0.0, 0.0, 0.0]           # update commits; output shows it at t + T
    b.output(T)
    assert b.pose[0] > 1.0 and b.pose[1] > 1.0
    assert [p.feedthrough for p in b.port_specs()[0]] == [False, False]


def straight_line_errors(xi, n=1500, seed=11):
    rng = np.random.default_rng(seed)
    b = fm(xi=xi, pose0=[0.0, 0.0, 0.3], d=0.03)
    V, phi = 0.5, 0.3
    sigma = np.array([0.05, 0.05, 0.02])
    est_err, meas_err = [], []
    for k in range(n):
        truth = np.array([V * k * T * math.cos(phi), V * k * T * math.sin(phi), phi])
        u = [V if k else 0.0, 0.0]
        z = truth + rng.normal(0.0, sigma)
        est = step(b, u, z)
        if k >= 100:
            est_err.append(np.array(est) - truth)
            meas_err.append(z - truth)
    rms = lambda e: np.sqrt(np.mean(np.square(e), axis=0))  # noqa: E731
    return rms(est_err), rms(meas_err)


def test_reduces_the_error_of_noisy_measurements_on_a_straight_line():
    est, meas = straight_line_errors(xi=3.0)
    # steady gain 2/3: error variance (4/9)/(1 - 1/9) = 1/2 of the noise's -> ratio 0.707
    assert np.all(est / meas < 0.8) and np.all(est / meas > 0.6)
    est, meas = straight_line_errors(xi=1.0)                  # constant Q, R: plain KF
    assert np.all(est / meas < 0.4)


def test_heading_innovation_is_wrapped():
    b = fm(pose0=[0.0, 0.0, math.pi - 0.01])
    est = step(b, [0.0, 0.0], [0.0, 0.0, -math.pi + 0.01])   # = pi + 0.01 wrapped
    assert math.pi - 0.01 < est[2] < math.pi + 0.01
    raw = fm(pose0=[0.0, 0.0, math.pi - 0.01], wrap_innovation=False)
    assert step(raw, [0.0, 0.0], [0.0, 0.0, -math.pi + 0.01])[2] < 0.5


def test_divergence_and_bad_input_raise_block_error():
    b = fm(R=[1e12, 1e12, 1e12])             # fading memory inflates P~ by xi each step
    with pytest.raises(BlockError, match="diverged .* max_variance"):
        for _ in range(100):
            step(b, [0.0, 0.0], [0.0, 0.0, 0.0])
    b = fm()
    with pytest.raises(BlockError, match="input z is not finite") as e:
        step(b, [0.0, 0.0], [0.0, float("nan"), 0.0])
    assert e.value.port == "z"


def test_bad_parameters():
    with pytest.raises(ParameterError, match="must be > 0"):
        kf(R=[1.0, 0.0, 1.0])
    with pytest.raises(ParameterError, match=">= 1"):
        kf(xi=0.5)


# --- adaptive form: eq 35 as an innovation EWMA estimate of R -------------------------------

SIGMA = np.array([0.05, 0.05, 0.02])          # true measurement noise std [m, m, rad]


def r_estimates(xi, n, sigma_of_k=lambda k: SIGMA, seed=3, **params):
    """A robot standing still (u = 0, no process noise) measured with white noise."""
    rng = np.random.default_rng(seed)
    b = kf(xi=xi, Q=[1e-8] * 3, **params)
    out = np.empty((n, 3))
    for k in range(n):
        step(b, [0.0, 0.0], rng.normal(0.0, sigma_of_k(k)))
        out[k] = b.r_estimate
    return out, b


def test_adaptive_r_estimate_converges_to_the_true_noise_variance():
    """Tolerance: 5 % at xi = 1 (running mean of 20000 innovations; the chi-square spread
    of the mean is sqrt(2/20000) = 1 %), 10 % for the time mean at xi = 1.01 (memory
    about 100 samples)."""
    est, b = r_estimates(1.0, 20000)
    np.testing.assert_allclose(est[-1], SIGMA ** 2, rtol=0.05)
    assert b.kf.R[0, 0] == est[-1][0]                     # the estimate is the R filterpy uses
    est, _ = r_estimates(1.01, 20000)
    np.testing.assert_allclose(est[5000:].mean(axis=0), SIGMA ** 2, rtol=0.10)


def test_larger_xi_forgets_faster():
    """eq 35's xi^(-k-1) with xi > 1: a larger xi weights old innovations less, so after a
    jump of the noise the estimate follows sooner, and in steady noise it scatters more."""
    jump = lambda k: SIGMA if k < 3000 else 4.0 * SIGMA    # noqa: E731  variance x16
    lag = {}
    for xi in (1.02, 1.1):
        est, _ = r_estimates(xi, 3030, jump)
        lag[xi] = abs(est[3029, 0] - 16 * SIGMA[0] ** 2)
    assert lag[1.1] < lag[1.02]
    spread = {xi: r_estimates(xi, 3000)[0][1000:, 0].std() for xi in (1.02, 1.1, 3.0)}
    assert spread[1.02] < spread[1.1] < spread[3.0]


def test_adaptive_form_has_no_power_of_xi_and_stays_finite():
    """Underflow: the EWMA weight w_k = w_(k-1)/xi + 1 saturates at xi/(xi-1); nothing
    depends on k. 10^6 steps would take 30 s, so: the state after 20000 noiseless steps (the
    worst case, R^ driven to its floor) equals the state the recursion keeps forever."""
    for xi in (1.0, 3.0, 5.0):
        b = kf(xi=xi)
        for _ in range(20000):
            step(b, [0.0, 0.0], [0.0, 0.0, 0.0])
        assert all(math.isfinite(v) for v in b.pose + b.variance + b.r_estimate)
        assert min(b.r_estimate) >= 1e-8 and np.all(np.isfinite(b.kf.K))
        if xi > 1.0:
            assert b._w == pytest.approx(xi / (xi - 1.0))
        w = 1.0
        for _ in range(10 ** 6):                          # the only k-dependent quantity
            w = w / xi + 1.0
        assert math.isfinite(w) and w >= 1.0


def adaptive_ratio(Q):
    rng = np.random.default_rng(11)
    b = kf(xi=1.01, pose0=[0.0, 0.0, 0.3], Q=Q)
    errs, meas = [], []
    for k in range(1500):
        truth = np.array([0.5 * k * T * math.cos(0.3), 0.5 * k * T * math.sin(0.3), 0.3])
        z = truth + rng.normal(0.0, SIGMA)
        est = step(b, [0.5 if k else 0.0, 0.0], z)
        if k >= 300:
            errs.append(np.array(est) - truth)
            meas.append(z - truth)
    return np.sqrt(np.mean(np.square(errs), axis=0) / np.mean(np.square(meas), axis=0))


def test_adaptive_filter_tracks_better_than_the_measurement():
    """With the paper's Q = 0.001 and the estimated R ~ 4e-4 rad^2 the heading gain is near
    1 (Q > R: trust the measurement); with a small Q all three errors fall well below."""
    assert np.all(adaptive_ratio([0.001] * 3) < 1.0)
    assert np.all(adaptive_ratio([1e-6] * 3) < 0.4)
