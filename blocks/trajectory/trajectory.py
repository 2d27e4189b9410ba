"""Reference trajectory: a C2 path travelled at speed V (waypoint spline, circle, Figure 4b)."""
from __future__ import annotations

import math

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, jitable, kernel_slot
from cosim.errors import ParameterError

from .figure4b import WAYPOINTS as FIGURE4B
from .path import ArcLengthSpline, SpeedProfile, profile_at, spline_at
from blocks.robot.params import ACCEL_UNITS, POSE, POSE_UNITS, VELOCITY_UNITS


class Trajectory(Block):
    """Time-parametrised reference q_d of eq 17 (RAC): pose (heading = path tangent), velocity,
    accel.

    path waypoints / figure4b: a natural cubic spline through the waypoints, re-fitted as a
    cubic spline in arc length s (knots every `spacing` m), so |dp/ds| = 1 and the path is
    C2; figure4b uses the preset of blocks/trajectory/figure4b.py. path circle: centre,
    radius, direction, starting at start_angle. Arc length s(t): speed V after a smooth
    ramp (ramp_time T > 0: s_dot = V (3 u^2 - 2 u^3), u = t/T, so the acceleration is
    finite and continuous at t = 0); an open path ramps down the same way and stops at
    its end (then holds). Derivatives are analytic:
    velocity = p'(s) s_dot, accel = p''(s) s_dot^2 + p'(s) s_ddot, phi = atan2(y', x')
    (unwrapped, continuous), phi_dot = kappa s_dot, phi_ddot = kappa' s_dot^2 + kappa s_ddot.
    """

    type_name = "trajectory"
    inputs = ()
    outputs = (
        Port("pose", size=3, unit=POSE_UNITS, doc="x [m], y [m], phi [rad]", elements=POSE),
        Port("velocity", size=3, unit=VELOCITY_UNITS,
             doc="x_dot [m/s], y_dot [m/s], phi_dot [rad/s]", elements=POSE),
        Port("accel", size=3, unit=ACCEL_UNITS,
             doc="x_ddot [m/s^2], y_ddot [m/s^2], phi_ddot [rad/s^2]",
             elements=POSE),
    )
    params = (
        Param("path", kind="choice", default="figure4b", doc="kind of path",
              choices=("waypoints", "circle", "figure4b")),
        Param("waypoints", kind="matrix", default=[], unit="m",
              doc="[[x, y], ...] for path waypoints (>= 2)"),
        Param("speed", kind="float", default=0.5, unit="m/s", doc="path speed V", low=0.0),
        Param("ramp_time", kind="float", default=1.0, unit="s",
              doc="duration of the smooth start/stop (0 = none)", low=0.0),
        Param("spacing", kind="float", default=0.02, unit="m",
              doc="knot spacing of the arc-length spline", low=1e-4),
        Param("center", kind="vector", default=[0.0, 0.0], unit="m", doc="circle centre", size=2),
        Param("radius", kind="float", default=2.0, unit="m", doc="circle radius"),
        Param("direction", kind="choice", default="ccw", doc="circle direction",
              choices=("ccw", "cw")),
        Param("start_angle", kind="float", default=-math.pi / 2, unit="rad",
              doc="polar angle of the circle's start point about the centre"),
    )
    sample_time = CONTINUOUS

    def check(self) -> None:
        if not self.speed > 0.0:
            raise ParameterError(f"must be > 0, got {self.speed:g}", "speed")
        self._spline = None
        length = math.inf
        if self.path == "circle":
            if not self.radius > 0.0:
                raise ParameterError(f"must be > 0, got {self.radius:g}", "radius")
        else:
            pts = FIGURE4B if self.path == "figure4b" else self.waypoints
            self._spline = ArcLengthSpline(pts, self.spacing)   # raises on bad waypoints
            length = self._spline.length
        if length < self.speed * self.ramp_time:
            raise ParameterError(
                f"the path ({length:.3g} m) is shorter than the start and stop ramps "
                f"(speed * ramp_time = {self.speed * self.ramp_time:.3g} m)", "ramp_time")
        self._profile = SpeedProfile(self.speed, self.ramp_time, length)

    @property
    def length(self) -> float:
        """Path length [m] (inf for the circle)."""
        return self._profile.length

    @property
    def duration(self) -> float:
        """Time to the end of the path [s] (inf for the circle)."""
        return self._profile.t_end

    def initialize(self, ctx) -> None:
        self.use_path_kernel()
        self.output(0.0)

    def use_path_kernel(self) -> None:
        """The kernel's p: circle?, sign, radius, start_angle, cx, cy, profile (4 numbers),
        then the spline's packed form (a spline path) (also for subclasses' planned paths)."""
        if self._spline is None:
            circle = [1.0, 1.0 if self.direction == "ccw" else -1.0, float(self.radius),
                      self.start_angle, *self.center]
            path = []
        else:
            circle, path = [0.0] * 6, self._spline.packed
        self.use_kernel(circle + self._profile.packed + path)

    output = kernel_slot   # the kernel's, from initialize


@jitable
def circle_at(p, s):
    """Circle point at arc length s: position, unit tangent, p'', heading, curvature."""
    sg, rad = p[1], p[2]
    a = p[3] + sg * s / rad
    c, sn = math.cos(a), math.sin(a)
    k = sg / rad
    return (p[4] + rad * c, p[5] + rad * sn, -sg * sn, sg * c, -c / rad, -sn / rad,
            a + sg * math.pi / 2, k, 0.0)


def trajectory_output(t, p, x, z, u, y):
    """Kernel: pose, velocity = p'(s) s_dot, accel = p''(s) s_dot^2 + p'(s) s_ddot."""
    s, sd, sdd = profile_at(p, 6, t)
    if p[0] == 1.0:
        px, py, dx, dy, ddx, ddy, phi, k, dk = circle_at(p, s)
    else:
        px, py, dx, dy, ddx, ddy, phi, k, dk = spline_at(p, 10, s)
    pose, vel, acc = y[0], y[1], y[2]
    pose[0] = px
    pose[1] = py
    pose[2] = phi
    vel[0] = dx * sd
    vel[1] = dy * sd
    vel[2] = k * sd
    sd2 = sd * sd
    acc[0] = ddx * sd2 + dx * sdd
    acc[1] = ddy * sd2 + dy * sdd
    acc[2] = dk * sd2 + k * sdd


Trajectory.kernel = Kernel(output=trajectory_output)
