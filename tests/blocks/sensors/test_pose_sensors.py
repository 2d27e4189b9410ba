"""laser_range_finder, camera_pose, pose_measurement, torque_from_speed."""
import math

import numpy as np
import pytest

from blocks.estimation.kalman_pose import KalmanPose
from blocks.sensors.camera import CameraPose
from blocks.sensors.laser_range_finder import LaserRangeFinder
from blocks.sensors.pose_measurement import PoseMeasurement
from blocks.sensors.torque_from_speed import TorqueFromSpeed
from cosim.errors import ParameterError
from cosim.testing import harness

T = 0.01


def make(cls, seed=0, **params):
    return harness(cls, params, step=T, period=T, seed=seed, stop_time=30000 * T)  # noise table


def samples(b, out, n, feed=None):
    """n samples of output port ``out`` (output then update each hit)."""
    rows = []
    for k in range(n):
        if feed:
            feed(b, k)
        b.output(k * T)
        rows.append(list(getattr(b, out)))
        b.update(k * T)
    return np.array(rows)


def test_lrf_measures_x_with_seeded_noise_and_bias():
    b = make(LaserRangeFinder, seed=3, noise_std=0.02, bias=0.005)
    b.pose[:] = [2.0, 5.0, 1.0]
    x = samples(b, "x_measured", 20000)[:, 0]
    assert x.mean() == pytest.approx(2.005, abs=4 * 0.02 / math.sqrt(x.size))
    assert x.std() == pytest.approx(0.02, rel=0.03)
    again = make(LaserRangeFinder, seed=3, noise_std=0.02, bias=0.005)
    again.pose[:] = [2.0, 5.0, 1.0]
    assert np.array_equal(samples(again, "x_measured", 20000)[:, 0], x)
    other = make(LaserRangeFinder, seed=4, noise_std=0.02, bias=0.005)
    other.pose[:] = [2.0, 5.0, 1.0]
    assert not np.array_equal(samples(other, "x_measured", 100)[:, 0], x[:100])


def test_lrf_ideal_when_noise_is_zero():
    b = make(LaserRangeFinder, noise_std=0.0)
    b.pose[:] = [1.25, 0.0, 0.0]
    assert samples(b, "x_measured", 3)[:, 0].tolist() == [1.25] * 3


def test_camera_noise_per_element_and_heading_wrap():
    std, bias = [0.01, 0.03, 0.005], [0.0, 0.01, -0.002]
    b = make(CameraPose, seed=9, noise_std=std, bias=bias)
    b.pose[:] = [1.0, 2.0, 0.5]
    z = samples(b, "pose_measured", 20000) - [1.0, 2.0, 0.5]
    np.testing.assert_allclose(z.mean(axis=0), bias, atol=4 * 0.03 / math.sqrt(len(z)))
    np.testing.assert_allclose(z.std(axis=0), std, rtol=0.03)
    w = make(CameraPose, noise_std=0.0, wrap_heading=True)
    w.pose[:] = [0.0, 0.0, 2 * math.pi + 0.3]
    assert samples(w, "pose_measured", 1)[0, 2] == pytest.approx(0.3)
    w.pose[:] = [0.0, 0.0, -math.pi]
    assert samples(w, "pose_measured", 1)[0, 2] == pytest.approx(math.pi)


def test_pose_measurement_assembles_z_with_a_circular_heading_mean():
    b = make(PoseMeasurement, heading_weights=[1.0, 3.0])
    b.lrf_x[0] = 4.0
    b.odometry_pose[:] = [9.0, 2.0, 0.2]
    b.camera_pose[:] = [8.0, 7.0, 0.6]
    b.output(0.0)
    assert b.z == pytest.approx([4.0, 2.0, 0.25 * 0.2 + 0.75 * 0.6])
    b.odometry_pose[2] = math.pi - 0.1                   # camera reports pi + 0.1 wrapped
    b.camera_pose[2] = -math.pi + 0.1
    b.output(0.0)
    assert b.z[2] == pytest.approx(math.pi - 0.1 + 0.75 * 0.2)
    odo_only = make(PoseMeasurement, heading_weights=[1.0, 0.0])   # camera unconnected
    odo_only.odometry_pose[:] = [0.0, 0.0, 7.0]
    odo_only.output(0.0)
    assert odo_only.z[2] == 7.0
    with pytest.raises(ParameterError, match="at least one weight"):
        make(PoseMeasurement, heading_weights=[0.0, 0.0])


def test_torque_from_speed_eq_28():
    b = make(TorqueFromSpeed)
    b.speed[:] = [2 * math.pi, -math.pi]                 # 60 and -30 r/min
    b.output(0.0)
    assert b.torque == pytest.approx([0.00108 * 30 * 60, -0.00108 * 30 * 30])
    noisy = make(TorqueFromSpeed, seed=1, noise_std=[0.05, 0.1], bias=[0.0, 0.2])
    noisy.speed[:] = [0.0, 0.0]
    tau = samples(noisy, "torque", 20000)
    np.testing.assert_allclose(tau.mean(axis=0), [0.0, 0.2], atol=4 * 0.1 / math.sqrt(20000))
    np.testing.assert_allclose(tau.std(axis=0), [0.05, 0.1], rtol=0.03)
    with pytest.raises(ParameterError, match="must be > 0"):
        make(TorqueFromSpeed, mu=0.0)


def test_chain_lrf_camera_fusion_kalman_reduces_x_and_heading_errors():
    """Straight line: LRF x and camera phi are noisy, odometry (exact here) gives y."""
    lrf = make(LaserRangeFinder, seed=1, noise_std=0.05)
    cam = make(CameraPose, seed=2, noise_std=[0.05, 0.05, 0.03])
    fuse = make(PoseMeasurement, heading_weights=[0.0, 1.0])
    kf = make(KalmanPose, d=0.0)
    V = 0.4
    err_meas, err_kf = [], []
    for k in range(2000):
        t = k * T
        truth = [V * t, 0.0, 0.0]
        lrf.pose[:] = cam.pose[:] = fuse.odometry_pose[:] = truth
        kf.u[:] = [V if k else 0.0, 0.0]
        lrf.output(t)
        cam.output(t)
        fuse.lrf_x[:], fuse.camera_pose[:] = lrf.x_measured, cam.pose_measured   # the wires
        fuse.output(t)
        kf.z[:] = fuse.z
        kf.output(t)
        if k > 100:
            err_meas.append([fuse.z[0] - truth[0], fuse.z[2]])
            err_kf.append([kf.pose[0] - (truth[0] - V * T), kf.pose[2]])  # one sample late
        for blk in (lrf, cam, fuse, kf):
            blk.update(t)
    ratio = np.std(err_kf, axis=0) / np.std(err_meas, axis=0)
    assert np.all(ratio < 0.8)
