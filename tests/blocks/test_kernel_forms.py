"""Kernel forms of the generic and paper blocks: the seeded streams, eq 15's one warning,
and the table-driven blocks against independent formulas (the interpreted mode runs the
same kernels; tests/cosim/accel/test_accel_blocks.py holds compiled equal to it)."""
from __future__ import annotations

import bisect

import numpy as np
import pytest

from blocks.control.afc import Afc
from blocks.control.rac import Rac
from blocks.disturbance.noise import TorqueNoise
from blocks.disturbance.steps import TorqueSteps
from blocks.math.lookup1d import Lookup1D
from blocks.sensors.torque_from_speed import TorqueFromSpeed
from blocks.sources.noise import WhiteNoise
from cosim.instance import block_rng
from cosim.testing import harness

N = 300   # samples (the run's table covers stop_time / h + 3)


def samples(b, port, n=N, h=1e-3):
    out = []
    for k in range(n):
        b.output(k * h)
        b.output(k * h)                  # output reads, never draws
        out.append(list(getattr(b, port)))
        b.update(k * h)
    return np.array(out)


@pytest.mark.parametrize("cls, params, port, mean, std", [
    (WhiteNoise, {"std": [0.5, 2.0], "mean": [1.0, -1.0]}, "y", [1.0, -1.0], [0.5, 2.0]),
    (TorqueNoise, {"std": [0.1, 0.3], "mean": [0.0, 0.2]}, "torque", [0.0, 0.2], [0.1, 0.3]),
    (TorqueFromSpeed, {"noise_std": [0.01, 0.02], "bias": [0.1, 0.0]}, "torque", [0.1, 0.0],
     [0.01, 0.02]),
])
def test_noise_tables_are_the_stream_drawn_sample_by_sample(cls, params, port, mean, std):
    """The table drawn at initialize equals one draw per sample from the block's seeded
    generator (the interpreted stream before the kernel form): mean + std * N(0, 1)."""
    b = harness(cls, params, seed=5, stop_time=N * 1e-3, name="nz")
    rng = block_rng(5, "nz")
    ref = np.array([[m + s * float(v) for m, s, v in zip(mean, std, rng.standard_normal(2))]
                    for _ in range(N)])
    np.testing.assert_array_equal(samples(b, port), ref)   # speed input 0: torque = noise


def test_torque_steps_take_the_last_time_reached():
    times, values = [0.05, 0.15, 0.2], [[0.1, 0.2], [-0.1, 0.3], [1.0, 1.0]]
    b = harness(TorqueSteps, {"times": times, "values": values, "initial": [0.5, 0.6]})
    levels = [[0.5, 0.6]] + values
    for t in np.linspace(0.0, 0.3, 301):
        b.output(t)
        assert b.torque == levels[bisect.bisect_right(times, t + 1e-9)]


@pytest.mark.parametrize("extrapolation", ["clip", "linear"])
def test_lookup_against_numpy_interp(extrapolation):
    bp, vals = [0.0, 1.0, 2.5, 3.0, 7.0], [0.0, 2.0, -1.0, 0.5, 4.0]
    u = np.linspace(-2.0, 9.0, 1101)
    b = harness(Lookup1D, {"breakpoints": bp, "values": vals, "extrapolation": extrapolation},
                inputs={"u": [0.0] * len(u)})
    b.u[:] = u.tolist()
    b.output(0.0)
    ref = np.interp(u, bp, vals)                      # clip: numpy holds the end values
    if extrapolation == "linear":
        lo, hi = u < bp[0], u > bp[-1]
        ref[lo] = vals[0] + (u[lo] - bp[0]) * (vals[1] - vals[0]) / (bp[1] - bp[0])
        ref[hi] = vals[-1] + (u[hi] - bp[-1]) * (vals[-1] - vals[-2]) / (bp[-1] - bp[-2])
    np.testing.assert_allclose(b.y, ref, rtol=1e-12, atol=1e-12)


def controller(cls, **inputs):
    ins = {name: [0.0] * 3 for name in ("pose_ref", "vel_ref", "acc_ref", "pose", "velocity")} \
        if cls is Rac else {n: [0.0, 0.0] for n in ("torque_cmd", "torque_meas", "wheel_accel")}
    ins.update(inputs)
    return harness(cls, {"inertia_source": "input"}, inputs=ins)


@pytest.mark.parametrize("cls, who, inputs", [
    (Rac, "RAC", {"pose_ref": [1.0, 0.5, 0.0]}),
    (Afc, "AFC", {"wheel_accel": [1.0, 1.0]}),
])
def test_eq_15_clip_warns_once_interpreted_and_from_kernel_check(cls, who, inputs):
    b = controller(cls, inertia=[0.3, 0.3], **inputs)
    b.output(0.0)
    assert b.kernel_data()[1][-3:] == [0.0, 0.0, 0.0] and not b._logged   # in bounds
    b.inertia[:] = [0.9, 0.05]
    for k in range(5):
        b.output(k * 1e-3)
    b.inertia[:] = [0.01, 0.3]                        # a second excursion: no new warning
    b.output(0.01)
    b.kernel_check()                                  # compiled mode's call: nothing new
    b.kernel_check()
    assert b._logged == [("warning", f"{who} inertia input [0.9, 0.05] outside eq 15's "
                          "bounds [0.1344, 0.4702] kg m^2: clipped (warned once)")]
    assert b.kernel_data()[1][-3:] == [1.0, 0.9, 0.05]


def test_clip_record_in_z_is_what_kernel_check_says():
    """Compiled: the kernel wrote z (copied back into the list); kernel_check says it once."""
    b = controller(Afc, wheel_accel=[1.0, 1.0], inertia=[0.3, 0.3])
    b.kernel_data()[1][2:5] = [1.0, 2.0, 0.2]
    assert b.kernel_check() is None and b.kernel_check() is None
    assert [m for _, m in b._logged] == [
        "AFC inertia input [2, 0.2] outside eq 15's bounds [0.1344, 0.4702] kg m^2: "
        "clipped (warned once)"]


@pytest.mark.parametrize("cls", [Rac, Afc])
def test_clipped_inertia_is_used(cls):
    b = controller(cls, inertia=[0.9, 0.05], pose_ref=[1.0, 0.5, 0.0]) if cls is Rac else \
        controller(cls, inertia=[0.9, 0.05], wheel_accel=[1.0, 2.0])
    b.output(0.0)
    if cls is Rac:
        assert b.torque == pytest.approx([1.4 * 0.335886 * b.wheel_accel_cmd[0],
                                          0.4 * 0.335886 * b.wheel_accel_cmd[1]], rel=1e-6)
    else:
        assert b.disturbance_est == pytest.approx([-1.4 * 0.335886, -2 * 0.4 * 0.335886], rel=1e-6)
