"""Kalman filter of the pose with exponentially weighted covariances (eq 31-39)."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from filterpy.kalman import KalmanFilter

from cosim.block import BASE, Block, Param, Port
from cosim.errors import BlockError, ParameterError

from blocks.robot.params import BODY_VELOCITY, OFFSET, POSE, POSE0

_TWO_PI = 2.0 * math.pi


class KalmanPose(Block):
    """Kalman filter of the pose q = [x, y, phi] from u = [V, phi_dot] and z (eq 31-39).

    Predict (eq 31-32, 38): q^- = q + B(phi) u with A = I and
    B(phi) = T [[cos phi, -d sin phi], [sin phi, d cos phi], [0, 1]] evaluated at the current
    estimate of phi (eq 32 is nonlinear in phi; this is the usual EKF-style choice, the
    paper leaves it open); P^- = P + Q_k. Update (eq 33, 36, 37, 39) with C = I:
    K = P^- (P^- + R_k)^-1, q = q^- + K (z - q^-), P = (I - K) P^- (filterpy's Joseph
    form, equal for this optimal K).
    eq 35: Q_k = Q xi^(-k-1), R_k = R xi^(-k-1), k = 0 at the first update. Run in the
    exactly equivalent scaled form P~ = xi^(k+1) P (no underflow): P~^- = xi P~ + Q and
    R in place of R_k give the same K and q (filterpy's fading memory, alpha = sqrt(xi)).
    update(t) predicts with u(t) (the mean velocity over the last period) and corrects with
    z(t); output shows that estimate of the pose at t from t + T on (one sample late).
    The heading innovation is wrapped to (-pi, pi] (param wrap_innovation). A non-finite
    estimate or a variance above max_variance raises BlockError.
    """

    type_name = "kalman_pose"
    inputs = (
        Port("u", size=2, doc="V [m/s], phi_dot [rad/s] (odometry.body_velocity)",
             feedthrough=False, elements=BODY_VELOCITY),
        Port("z", size=3, doc="measured x [m], y [m], phi [rad] (pose_measurement.z)",
             feedthrough=False, elements=POSE),
    )
    outputs = (
        Port("pose", size=3, doc="estimated x [m], y [m], phi [rad]", elements=POSE),
        Port("variance", size=3, doc="diagonal of the scaled covariance P~ [m^2, m^2, rad^2]",
             elements=POSE),
    )
    params = (
        Param("Q", kind="vector", default=[0.001] * 3,
              doc="diagonal of the process covariance Q (eq 35)", low=0.0, size=3),
        Param("R", kind="vector", default=[1.0] * 3,
              doc="diagonal of the measurement covariance R (eq 35)", size=3),
        Param("xi", kind="float", default=3.0,
              doc="forgetting factor xi of eq 35 (1 = constant Q, R)", low=1.0),
        OFFSET,
        replace(POSE0, doc="initial estimate [x m, y m, phi rad]"),
        Param("P0", kind="vector", default=[1.0] * 3,
              doc="diagonal of the initial covariance", low=0.0, size=3),
        Param("wrap_innovation", kind="bool", default=True,
              doc="wrap the heading innovation to (-pi, pi]"),
        Param("max_variance", kind="float", default=1e6,
              doc="raise if a (scaled) variance exceeds this: the filter diverges"),
    )
    sample_time = BASE

    def check(self) -> None:
        if not all(r > 0.0 for r in self.R):
            raise ParameterError(f"must be > 0, got {self.R}", "R",
                                 hint="C P C^T + R must be invertible")
        if not self.max_variance > 0.0:
            raise ParameterError(f"must be > 0, got {self.max_variance:g}", "max_variance")

    def initialize(self, ctx) -> None:
        self._T = ctx.period
        kf = KalmanFilter(dim_x=3, dim_z=3, dim_u=2)
        kf.x = np.array(self.pose0, dtype=float).reshape(3, 1)
        kf.P = np.diag(np.array(self.P0, dtype=float))
        kf.Q = np.diag(np.array(self.Q, dtype=float))
        kf.R = np.diag(np.array(self.R, dtype=float))
        kf.F = np.eye(3)
        kf.H = np.eye(3)
        kf.B = np.zeros((3, 2))
        kf.B[2, 1] = self._T
        kf.alpha = math.sqrt(self.xi)
        self.kf = kf
        self.steps = 0
        self._u = np.zeros((2, 1))
        self._z = np.zeros((3, 1))
        self._est = list(self.pose0)
        self._var = list(self.P0)
        self.output(0.0)

    def update(self, t: float) -> None:
        kf, T, d = self.kf, self._T, self.d
        x = kf.x
        phi = x[2, 0]
        c, s = math.cos(phi), math.sin(phi)
        B = kf.B
        B[0, 0] = T * c
        B[0, 1] = -T * d * s
        B[1, 0] = T * s
        B[1, 1] = T * d * c
        self._u[0, 0], self._u[1, 0] = self.u
        kf.predict(u=self._u)
        zx, zy, zphi = self.z
        if self.wrap_innovation:
            prior = kf.x[2, 0]
            zphi = prior + math.pi - (math.pi - zphi + prior) % _TWO_PI
        zv = self._z
        zv[0, 0], zv[1, 0], zv[2, 0] = zx, zy, zphi
        kf.update(zv)
        self.steps += 1
        est = kf.x[:, 0].tolist()
        var = kf.P.diagonal().tolist()
        if not (math.isfinite(sum(est) + sum(var)) and max(var) <= self.max_variance):
            self._diverged(est, var)
        self._est[:] = est
        self._var[:] = var

    def output(self, t: float) -> None:
        self.pose[:] = self._est
        self.variance[:] = self._var

    def _diverged(self, est: list[float], var: list[float]) -> None:
        for name in ("u", "z"):
            if not all(math.isfinite(v) for v in getattr(self, name)):
                raise BlockError(f"input {name} is not finite: {list(getattr(self, name))}",
                                 port=name)
        if not all(math.isfinite(v) for v in est + var):
            raise BlockError(f"Kalman filter diverged after {self.steps} updates: estimate "
                             f"{est}, variances {var} are not finite", port="pose")
        raise BlockError(
            f"Kalman filter diverged after {self.steps} updates: variance "
            f"{max(var):.3g} > max_variance {self.max_variance:g} (check R, Q, xi, P0 "
            "and that z measures the pose)", port="variance")
