"""Parameters and element names shared by the robot, control, estimation and sensor blocks,
defined once; blocks splice the tuples into their ``params`` and ports.

Defaults are the paper's simulated robot (``presets.SIMULATION``). The geometry follows
docs/robot-model.md: wheels of radius r at -b (right) and +b (left) across the heading, the
mass centre P (the tracked point, eq 5-6) a distance d ahead of the wheel axle.
"""
from __future__ import annotations

from cosim.block import Param

from .presets import SIMULATION

WHEELS = ("right", "left")
"""Element names of every per-wheel signal (torques, speeds, inertias)."""
POSE = ("x", "y", "phi")
"""Element names of a pose q = [x, y, phi] and of its derivatives."""
BODY_VELOCITY = ("V", "phi_dot")
"""Element names of the body velocities (forward speed V, yaw rate w = phi_dot)."""

POSE_UNITS = ("m", "m", "rad")
"""Units of a pose's elements (REP-103: metres, radians), e.g. ``unit=POSE_UNITS``."""
VELOCITY_UNITS = ("m/s", "m/s", "rad/s")
"""Units of a pose's time derivative [x_dot, y_dot, phi_dot]."""
ACCEL_UNITS = ("m/s^2", "m/s^2", "rad/s^2")
"""Units of a pose's second derivative [x_ddot, y_ddot, phi_ddot]."""
BODY_VELOCITY_UNITS = ("m/s", "rad/s")
"""Units of the body velocities [V, phi_dot]."""
POSE_VARIANCE_UNITS = ("m^2", "m^2", "rad^2")
"""Units of a pose's variances (the diagonal of a covariance)."""

WHEEL_RADIUS = Param("r", default=SIMULATION["r"], unit="m", doc="wheel radius")
HALF_AXLE = Param("b", default=SIMULATION["b"], unit="m",
                  doc="half the distance between the wheels")
OFFSET = Param("d", default=SIMULATION["d"], unit="m",
               doc="offset of the mass centre P (the tracked point) ahead of the axle")
GEOMETRY: tuple[Param, ...] = (WHEEL_RADIUS, HALF_AXLE, OFFSET)
"""Wheel geometry: r, b, d."""

ROBOT_PARAMS: tuple[Param, ...] = GEOMETRY + (
    Param("m", default=SIMULATION["m"], unit="kg", doc="total mass (platform + 2 wheels/motors)"),
    Param("m_w", default=SIMULATION["m_w"], unit="kg", doc="mass of one wheel with its motor"),
    Param("I", default=SIMULATION["I"], unit="kg m^2", doc="total yaw inertia about P (eq 12)"),
    Param("I_w", default=SIMULATION["I_w"], unit="kg m^2",
          doc="inertia of one wheel about its axle"),
)
"""The seven geometry/inertia parameters of the dynamic model (eq 9-12)."""

POSE0 = Param("pose0", kind="vector", default=[0.0, 0.0, 0.0], size=3,
              doc="initial pose [x m, y m, phi rad]")
"""Initial pose of an integrating block (plant, kinematics, odometry, filter)."""

INERTIA_SOURCE: tuple[Param, ...] = (
    Param("inertia_source", kind="choice", default="model", choices=("model", "constant", "input"),
          doc="where IN comes from"),
    Param("inertia_value", kind="vector", default=[], unit="kg m^2",
          doc="IN diagonal [right, left] for inertia_source constant"),
)
"""Where a controller's estimated inertia matrix IN (diagonal, eq 14-15) comes from: the
model's M_red diagonal, a constant, or the ``inertia`` input (e.g. the fuzzy estimator)."""
