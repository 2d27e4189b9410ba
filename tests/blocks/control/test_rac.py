"""RAC (eq 13): error dynamics on a perfect double-integrator plant, mappings, torque maps."""
import math

import pytest

from blocks.control.rac import Rac
from blocks.robot.diff_drive import DiffDrive
from blocks.robot.model import RobotModel
from blocks.robot.presets import SIMULATION
from blocks.trajectory.trajectory import Trajectory
from cosim.errors import ParameterError
from cosim.testing import harness

R, B = SIMULATION["r"], SIMULATION["b"]


def pd_error(e0, de0, t, kp=2.0, kd=1.0):
    """Solution of e'' + kd e' + kp e = 0 (underdamped)."""
    a, wd = kd / 2, math.sqrt(kp - kd * kd / 4)
    return math.exp(-a * t) * (e0 * math.cos(wd * t) + (de0 + a * e0) / wd * math.sin(wd * t))


def run_perfect_plant(rac_params, pose0, T=6.0, h=2e-3):
    """Wheels that realise wheel_accel_cmd exactly (a double integrator in wheel space),
    kinematics of eq 6 with rac's d; RK4 with the controller at every stage."""
    d = rac_params.get("d", SIMULATION["d"])
    ref = harness(Trajectory, {"path": "circle", "radius": 2.0, "speed": 0.5, "ramp_time": 0.0})
    pose, vel = [0.0] * 3, [0.0] * 3
    rac = harness(Rac, rac_params, inputs={"pose_ref": ref.pose, "vel_ref": ref.velocity,
                                           "acc_ref": ref.accel, "pose": pose, "velocity": vel})

    def f(t, s):
        x, y, phi, wr, wl = s
        v, w = R * (wr + wl) / 2, R * (wr - wl) / (2 * B)
        c, sn = math.cos(phi), math.sin(phi)
        pose[:] = [x, y, phi]
        vel[:] = [v * c - d * w * sn, v * sn + d * w * c, w]
        ref.output(t)
        rac.output(t)
        return vel + list(rac.wheel_accel_cmd)

    s = list(pose0) + [0.0, 0.0]
    out = []
    for k in range(round(T / h)):
        t = k * h
        k1 = f(t, s)
        out.append((t, list(rac.error)))
        k2 = f(t + h / 2, [a + h / 2 * b for a, b in zip(s, k1)])
        k3 = f(t + h / 2, [a + h / 2 * b for a, b in zip(s, k2)])
        k4 = f(t + h, [a + h * b for a, b in zip(s, k3)])
        s = [a + h / 6 * (p + 2 * q + 2 * r + w) for a, p, q, r, w in zip(s, k1, k2, k3, k4)]
    return out


def test_lookahead_error_obeys_the_pd_dynamics_of_eq_13():
    out = run_perfect_plant({}, [0.1, -2.2, 0.2])
    # reference starts at (0, -2) moving at (0.5, 0); the robot at rest: e0, e0_dot
    for t, (ex, ey, _) in out[::100]:
        assert ex == pytest.approx(pd_error(-0.1, 0.5, t), abs=1e-8)
        assert ey == pytest.approx(pd_error(0.2, 0.0, t), abs=1e-8)


def test_pseudo_inverse_controls_the_heading_with_the_pd_dynamics():
    out = run_perfect_plant({"mapping": "pseudo_inverse", "d": 0.0}, [0.0, -2.0, 0.3])
    # d = 0: w_dot = a_phi exactly; e_phi(0) = -0.3, e_phi_dot(0) = V/R = 0.25
    for t, (_, _, ep) in out[::100]:
        assert ep == pytest.approx(pd_error(-0.3, 0.25, t), abs=1e-8)


def rac_at(params, pose, velocity, pose_ref=(1.0, 2.0, 0.5), vel_ref=(0.4, 0.1, 0.2),
           acc_ref=(0.05, -0.02, 0.01), inertia=(0.3, 0.3)):
    b = harness(Rac, params, inputs={"pose_ref": list(pose_ref), "vel_ref": list(vel_ref),
                                     "acc_ref": list(acc_ref), "pose": list(pose),
                                     "velocity": list(velocity), "inertia": list(inertia)})
    b.output(0.0)
    return b


def test_torque_maps():
    pose, vel = (0.9, 2.1, 0.4), (0.3, 0.15, 0.1)
    md = RobotModel(**SIMULATION)
    b = rac_at({}, pose, vel)
    acc = b.wheel_accel_cmd
    assert b.torque == pytest.approx([md.m11 * acc[0], md.m11 * acc[1]], rel=1e-14)
    b = rac_at({"inertia_source": "constant", "inertia_value": [0.2, 0.25]}, pose, vel)
    assert b.torque == pytest.approx([0.2 * acc[0], 0.25 * acc[1]], rel=1e-14)
    b = rac_at({"inertia_source": "input"}, pose, vel, inertia=(0.31, 0.29))
    assert b.torque == pytest.approx([0.31 * acc[0], 0.29 * acc[1]], rel=1e-14)


def test_computed_torque_makes_the_plant_realise_the_command():
    # plant state consistent with the RAC's velocity input: feed the plant's own outputs
    plant = harness(DiffDrive, {"pose0": [0.9, 2.1, 0.4], "wheel_speed0": [3.0, 1.0]})
    b = harness(Rac, {"torque_map": "computed_torque"},
                inputs={"pose_ref": [1.0, 2.0, 0.5], "vel_ref": [0.4, 0.1, 0.2],
                        "acc_ref": [0.05, -0.02, 0.01], "pose": plant.pose,
                        "velocity": plant.velocity})
    b.output(0.0)
    plant.torque[:] = b.torque
    plant.output(0.0)
    assert plant.wheel_accel == pytest.approx(b.wheel_accel_cmd, rel=1e-12)


def test_heading_error_is_wrapped():
    b = rac_at({}, (0.0, 0.0, -math.pi + 0.1), (0, 0, 0), pose_ref=(0.0, 0.0, math.pi - 0.1))
    assert b.error[2] == pytest.approx(-0.2, abs=1e-12)


def test_check():
    with pytest.raises(ParameterError, match="lookahead") as e:
        harness(Rac, {"d": 0.0})
    assert e.value.param == "d"
    with pytest.raises(ParameterError) as e:
        harness(Rac, {"inertia_source": "constant"})
    assert e.value.param == "inertia_value"
    with pytest.raises(ParameterError) as e:
        harness(Rac, {"b": 0.0})
    assert e.value.param == "b"


def test_input_inertia_is_clipped_to_eq_15_like_afc():
    """RAC clips the IN port to 0.4 M .. 1.4 M with one warning, as the AFC block does."""
    pose, vel = (0.9, 2.1, 0.4), (0.3, 0.15, 0.1)
    m = RobotModel(**SIMULATION).m11
    b = rac_at({"inertia_source": "input"}, pose, vel, inertia=(0.9, 0.3))
    b.output(0.001)
    acc = b.wheel_accel_cmd
    assert b.torque == pytest.approx([1.4 * m * acc[0], 0.3 * acc[1]], rel=1e-12)
    warnings = [msg for lvl, msg in b._logged if lvl == "warning"]
    assert len(warnings) == 1 and "clipped" in warnings[0]
