"""Differential-drive WMR plant: eq 1-12 reduced to the two wheel coordinates."""
from __future__ import annotations

import dataclasses
import math

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, jitable, kernel_slot

from .model import RobotModel
from .params import (
    BODY_VELOCITY, BODY_VELOCITY_UNITS, POSE, POSE0, POSE_UNITS, ROBOT_PARAMS, VELOCITY_UNITS,
    WHEELS)


class DiffDrive(Block):
    """Dynamic differential-drive robot driven by wheel torques plus disturbance torques.

    Kinematics eq 2-6: V = r (wr + wl)/2, phi_dot = r (wr - wl)/(2b),
    x_dot = V cos(phi) - d phi_dot sin(phi), y_dot = V sin(phi) + d phi_dot cos(phi);
    (x, y) is the mass centre, d ahead of the axle, so the lateral constraint of eq 1
    (-sin(phi) x_dot + cos(phi) y_dot = d phi_dot) holds by construction.
    Dynamics eq 8-12 projected on the constraints (q_dot = S(q) eta, eta = [wr, wl]):
    M_red eta_dot + c(eta) = torque + disturbance, with the constant reduced inertia M_red
    and centrifugal/Coriolis torques c (blocks/robot/model.py, docs/robot-model.md).
    States: x, y, phi, theta_r, theta_l, wr, wl, integrated by the engine's solver.
    wheel_accel is computed in output(t) from the torques at t, so torque and disturbance
    are feedthrough (this closes the ideal AFC loop); accel_output=false removes wheel_accel
    and the feedthrough, so torque -> pose loops are not algebraic.
    """

    type_name = "diff_drive"
    inputs = (
        Port("torque", size=2, unit="N m", doc="wheel torques [right, left]", elements=WHEELS),
        Port("disturbance", size=2, unit="N m",
             doc="disturbance torques at the wheels [right, left]", optional=True,
             elements=WHEELS),
    )
    outputs = (
        Port("pose", size=3, unit=POSE_UNITS,
             doc="x [m], y [m], phi [rad] of the mass centre", elements=POSE,
             depends=()),
        Port("velocity", size=3, unit=VELOCITY_UNITS,
             doc="x_dot [m/s], y_dot [m/s], phi_dot [rad/s]", elements=POSE,
             depends=()),
        Port("body_velocity", size=2, unit=BODY_VELOCITY_UNITS,
             doc="V [m/s], phi_dot [rad/s] (eq 3, 4)",
             elements=BODY_VELOCITY, depends=()),
        Port("wheel_angle", size=2, unit="rad", doc="theta [right, left]", elements=WHEELS,
             depends=()),
        Port("wheel_speed", size=2, unit="rad/s", doc="theta_dot [right, left]", elements=WHEELS,
             depends=()),
        Port("wheel_accel", size=2, unit="rad/s^2",
             doc="theta_ddot [right, left] at t (feedthrough of the torques)", elements=WHEELS),
    )
    params = ROBOT_PARAMS + (
        POSE0,
        Param("wheel_speed0", kind="vector", default=[0.0, 0.0], unit="rad/s",
              doc="initial wheel speeds", size=2),
        Param("accel_output", kind="bool", default=True,
              doc="provide wheel_accel (makes torque and disturbance feedthrough)"),
    )
    sample_time = CONTINUOUS
    n_states = 7

    def check(self) -> None:
        self.model = RobotModel.of(self)

    def port_specs(self):
        if self.accel_output:
            return self.inputs, self.outputs
        ins = tuple(dataclasses.replace(p, feedthrough=False) for p in self.inputs)
        return ins, self.outputs[:-1]

    def initialize(self, ctx) -> None:
        md = self.model
        self.x[:] = list(self.pose0) + [0.0, 0.0] + list(self.wheel_speed0)
        self.use_kernel([md.r, md.b, md.d, md.inv11, md.inv12, md.kc, float(self.accel_output)])
        self.output(0.0)

    output = kernel_slot   # the kernel's, from initialize


@jitable
def wheel_accel(p, tau, dist, wr, wl):
    """eta_dot = M_red^-1 (torque + disturbance - c(eta)) (eq 12 reduced); p as the kernel's."""
    b = p[1]
    v = 0.5 * p[0] * (wr + wl)
    w = 0.5 * p[0] * (wr - wl) / b
    k = p[5] * w
    fr = tau[0] + dist[0] - k * (v / b - w)
    fl = tau[1] + dist[1] + k * (v / b + w)
    return p[3] * fr + p[4] * fl, p[4] * fr + p[3] * fl


@jitable
def body_motion(p, x):
    """(V, phi_dot, x_dot, y_dot) from the state (eq 2-6); p as the kernel's."""
    phi, wr, wl = x[2], x[5], x[6]
    d = p[2]
    v = 0.5 * p[0] * (wr + wl)
    w = 0.5 * p[0] * (wr - wl) / p[1]
    c, s = math.cos(phi), math.sin(phi)
    return v, w, v * c - d * w * s, v * s + d * w * c


@jitable
def motion_outputs(x, xd, yd, w, v, pose, vel, body, angle):
    """The outputs both plants share: pose and wheel angles from the state x = [x, y, phi,
    theta_R, theta_L, ...], the world velocity (eq 3-5) and the body velocity (eq 6)."""
    pose[0] = x[0]
    pose[1] = x[1]
    pose[2] = x[2]
    vel[0] = xd
    vel[1] = yd
    vel[2] = w
    body[0] = v
    body[1] = w
    angle[0] = x[3]
    angle[1] = x[4]


def plant_output(t, p, x, z, u, y):
    """Kernel: p = [r, b, d, inv11, inv12, kc, accel_output]; eq 2-6 outputs."""
    v, w, xd, yd = body_motion(p, x)
    speed = y[4]
    motion_outputs(x, xd, yd, w, v, y[0], y[1], y[2], y[3])
    speed[0] = x[5]
    speed[1] = x[6]
    if p[6] == 1.0:
        ar, al = wheel_accel(p, u[0], u[1], x[5], x[6])
        y[5][0] = ar
        y[5][1] = al


def plant_derivatives(t, p, x, z, u, dx):
    """Kernel: q_dot = S(q) eta (eq 6) and eta_dot (eq 12 reduced)."""
    v, w, xd, yd = body_motion(p, x)
    ar, al = wheel_accel(p, u[0], u[1], x[5], x[6])
    dx[0] = xd
    dx[1] = yd
    dx[2] = w
    dx[3] = x[5]
    dx[4] = x[6]
    dx[5] = ar
    dx[6] = al


DiffDrive.kernel = Kernel(output=plant_output, derivatives=plant_derivatives)
