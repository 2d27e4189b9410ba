"""Resolved-acceleration control (RAC, eq 13): pose errors to wheel accelerations and torques."""
from __future__ import annotations

import math

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, kernel_slot
from cosim.errors import ParameterError

from blocks.control.afc import IN_HIGH, IN_LOW, clip_inertia, fixed_inertia, watch_clip
from blocks.robot.model import RobotModel
from blocks.robot.params import (
    ACCEL_UNITS, INERTIA_SOURCE, POSE, POSE_UNITS, ROBOT_PARAMS, VELOCITY_UNITS, WHEELS)

_TWO_PI = 2.0 * math.pi


class Rac(Block):
    """Resolved-acceleration controller: the error obeys e'' + K_d e' + K_p e = 0 (eq 13).

    Commanded acceleration a = acc_ref + K_d (vel_ref - velocity) + K_p (pose_ref - pose)
    per axis (e_phi wrapped to [-pi, pi]), resolved into wheel accelerations through the
    derivative of eq 6, J(phi) theta_ddot + J_dot theta_dot = a. In body axes (V, w):
    V_dot = a_fwd + d w^2 and
    mapping lookahead (default): w_dot = (a_lat - w V)/d, exact for the point (x, y) a
    distance d ahead of the axle (the 2x2 top of J is invertible for d > 0; phi is not
    controlled, it follows the path);
    mapping pseudo_inverse: least squares on [x, y, phi] with J^+ (3x2),
    w_dot = (d (a_lat - w V) + a_phi)/(1 + d^2); the lateral error is barely corrected.
    theta_ddot = [(V_dot + b w_dot)/r, (V_dot - b w_dot)/r].
    Torque: torque_map inertia (default, the paper's RAC: a kinematic controller times an
    inertia estimate, no Coriolis or disturbance terms): torque = IN theta_ddot with IN
    diagonal from inertia_source (model: diag of the reduced inertia M_red; constant: param
    inertia_value; input: the inertia port, e.g. the fuzzy IN). torque_map computed_torque:
    torque = M_red theta_ddot + c(eta) (exact model inverse).
    """

    type_name = "rac"
    inputs = (
        Port("pose_ref", size=3, unit=POSE_UNITS,
             doc="reference x [m], y [m], phi [rad]", elements=POSE),
        Port("vel_ref", size=3, unit=VELOCITY_UNITS,
             doc="reference velocity [m/s, m/s, rad/s]", elements=POSE),
        Port("acc_ref", size=3, unit=ACCEL_UNITS,
             doc="reference acceleration [m/s^2, m/s^2, rad/s^2]",
             elements=POSE),
        Port("pose", size=3, unit=POSE_UNITS, doc="measured or estimated pose", elements=POSE),
        Port("velocity", size=3, unit=VELOCITY_UNITS,
             doc="measured or estimated velocity", elements=POSE),
        Port("inertia", size=2, unit="kg m^2",
             doc="IN diagonal [right, left], used when inertia_source = input", optional=True,
             elements=WHEELS),
    )
    outputs = (
        Port("wheel_accel_cmd", size=2, unit="rad/s^2",
             doc="commanded wheel accelerations [right, left]", elements=WHEELS),
        Port("torque", size=2, unit="N m", doc="torque command [right, left]", elements=WHEELS),
        Port("error", size=3, unit=POSE_UNITS, doc="pose_ref - pose: e_x [m], e_y [m], e_phi [rad]",
             elements=("e_x", "e_y", "e_phi")),
    )
    params = (
        Param("kp", kind="vector", default=[2.0, 2.0, 2.0], unit="1/s^2",
              doc="K_p per axis [x, y, phi]", size=3),
        Param("kd", kind="vector", default=[1.0, 1.0, 1.0], unit="1/s",
              doc="K_d per axis [x, y, phi]", size=3),
        Param("mapping", kind="choice", default="lookahead",
              doc="how the errors become wheel accelerations",
              choices=("lookahead", "pseudo_inverse")),
        Param("torque_map", kind="choice", default="inertia",
              doc="inertia: IN theta_ddot (paper); computed_torque: M_red theta_ddot + c(eta)",
              choices=("inertia", "computed_torque")),
    ) + INERTIA_SOURCE + ROBOT_PARAMS
    sample_time = CONTINUOUS

    def check(self) -> None:
        self.model = RobotModel.of(self)
        if self.mapping == "lookahead" and not self.d > 0.0:
            raise ParameterError("must be > 0 for mapping lookahead (the point d ahead of "
                                 "the axle)", "d", hint="use mapping: pseudo_inverse for d = 0")
        if self.inertia_source == "constant":
            iv = self.inertia_value
            if len(iv) != 2 or min(iv) <= 0.0:
                raise ParameterError(f"needs two positive values with inertia_source "
                                     f"constant, got {iv}", "inertia_value")

    def initialize(self, ctx) -> None:
        md = self.model
        inertia = fixed_inertia(self)
        lo, hi = IN_LOW * md.m11, IN_HIGH * md.m11
        # z: the clip record of an input IN (flag, IN_r, IN_l)
        self.use_kernel([*self.kp, *self.kd, float(self.mapping == "lookahead"),
                         float(self.torque_map == "computed_torque"), md.r, md.b, md.d,
                         md.m11, md.m12, md.kc, *inertia,
                         float(self.inertia_source == "input"), lo, hi], [0.0] * 3)
        watch_clip(self, "RAC", lo, hi, ctx.warn, 0, ("output",))

    output = kernel_slot   # the kernel's, from initialize

    def kernel_check(self) -> None:
        self.clip_warning()


def rac_output(t, p, x, z, u, y):
    """Kernel of eq 13: p = [kp(3), kd(3), lookahead, computed_torque, r, b, d, m11, m12,
    kc, IN_r, IN_l, input IN, lo, hi]; z = the clip record of an input IN."""
    xr, yr, pr = u[0][0], u[0][1], u[0][2]
    vxr, vyr, wr_ = u[1][0], u[1][1], u[1][2]
    axr, ayr, apr = u[2][0], u[2][1], u[2][2]
    px, py, pp = u[3][0], u[3][1], u[3][2]
    vx, vy, w = u[4][0], u[4][1], u[4][2]
    ex, ey = xr - px, yr - py
    ep = math.remainder(pr - pp, _TWO_PI)
    ax = axr + p[3] * (vxr - vx) + p[0] * ex
    ay = ayr + p[4] * (vyr - vy) + p[1] * ey
    r, b, d = p[8], p[9], p[10]
    c, s = math.cos(pp), math.sin(pp)
    v = c * vx + s * vy
    a_lat = c * ay - s * ax - w * v
    v_dot = c * ax + s * ay + d * w * w
    if p[6] == 1.0:
        w_dot = a_lat / d
    else:
        w_dot = (d * a_lat + apr + p[5] * (wr_ - w) + p[2] * ep) / (1.0 + d * d)
    acc_r = (v_dot + b * w_dot) / r
    acc_l = (v_dot - b * w_dot) / r
    y[0][0] = acc_r
    y[0][1] = acc_l
    if p[7] == 1.0:
        er, el = (v + b * w) / r, (v - b * w) / r
        vv = 0.5 * r * (er + el)
        ww = 0.5 * r * (er - el) / b
        k = p[13] * ww
        cr, cl = k * (vv / b - ww), k * (-vv / b - ww)
        y[1][0] = p[11] * acc_r + p[12] * acc_l + cr
        y[1][1] = p[12] * acc_r + p[11] * acc_l + cl
    else:
        if p[16] == 1.0:
            inr, inl = clip_inertia(z, 0, p[17], p[18], u[5][0], u[5][1])
        else:
            inr, inl = p[14], p[15]
        y[1][0] = inr * acc_r
        y[1][1] = inl * acc_l
    y[2][0] = ex
    y[2][1] = ey
    y[2][2] = ep


Rac.kernel = Kernel(output=rac_output)
