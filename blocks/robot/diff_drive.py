"""Differential-drive WMR plant: eq 1-12 reduced to the two wheel coordinates."""
from __future__ import annotations

import dataclasses
import math

from cosim.block import CONTINUOUS, Block, Param, Port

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
        self._r, self._b, self._d = md.r, md.b, md.d
        self._inv11, self._inv12, self._kc = md.inv11, md.inv12, md.kc
        self.x[:] = list(self.pose0) + [0.0, 0.0] + list(self.wheel_speed0)
        self.output(0.0)

    def _accel(self, wr: float, wl: float) -> tuple[float, float]:
        """eta_dot = M_red^-1 (torque + disturbance - c(eta))."""
        b = self._b
        v = 0.5 * self._r * (wr + wl)
        w = 0.5 * self._r * (wr - wl) / b
        k = self._kc * w
        tau, dist = self.torque, self.disturbance
        fr = tau[0] + dist[0] - k * (v / b - w)
        fl = tau[1] + dist[1] + k * (v / b + w)
        return self._inv11 * fr + self._inv12 * fl, self._inv12 * fr + self._inv11 * fl

    def output(self, t: float) -> None:
        x, y, phi, thr, thl, wr, wl = self.x
        r, d = self._r, self._d
        v = 0.5 * r * (wr + wl)
        w = 0.5 * r * (wr - wl) / self._b
        c, s = math.cos(phi), math.sin(phi)
        self.pose[0] = x
        self.pose[1] = y
        self.pose[2] = phi
        vel = self.velocity
        vel[0] = v * c - d * w * s
        vel[1] = v * s + d * w * c
        vel[2] = w
        self.body_velocity[0] = v
        self.body_velocity[1] = w
        self.wheel_angle[0] = thr
        self.wheel_angle[1] = thl
        self.wheel_speed[0] = wr
        self.wheel_speed[1] = wl
        if self.accel_output:
            self.wheel_accel[0], self.wheel_accel[1] = self._accel(wr, wl)

    def derivatives(self, t: float):
        phi, wr, wl = self.x[2], self.x[5], self.x[6]
        r, d = self._r, self._d
        v = 0.5 * r * (wr + wl)
        w = 0.5 * r * (wr - wl) / self._b
        c, s = math.cos(phi), math.sin(phi)
        ar, al = self._accel(wr, wl)
        return (v * c - d * w * s, v * s + d * w * c, w, wr, wl, ar, al)
