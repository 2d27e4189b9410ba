"""Kalman filter of the pose with exponentially weighted covariances (eq 31-39, eq 35)."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from filterpy.kalman import KalmanFilter

from cosim.block import BASE, Block, Kernel, Param, Port
from cosim.errors import BlockError, ParameterError

from .kalman_kernel import kalman_output, kalman_state, kalman_update
from blocks.robot.params import (
    BODY_VELOCITY, BODY_VELOCITY_UNITS, OFFSET, POSE, POSE0, POSE_UNITS, POSE_VARIANCE_UNITS)

_TWO_PI = 2.0 * math.pi


class KalmanPose(Block):
    """Kalman filter of the pose q = [x, y, phi] from u = [V, phi_dot] and z (eq 31-39).

    Predict (eq 31-32, 38): q^- = q + B(phi) u with A = I and
    B(phi) = T [[cos phi, -d sin phi], [sin phi, d cos phi], [0, 1]] evaluated at the current
    estimate of phi (eq 32 is nonlinear in phi; this is the usual EKF-style choice, the
    paper leaves it open); P^- = P + Q_k. Update (eq 33, 36, 37, 39) with C = I:
    K = P^- (P^- + R_k)^-1, q = q^- + K (z - q^-), P = (I - K) P^- (filterpy's Joseph
    form, equal for this optimal K).
    eq 35 has two readings (param covariance, docs/estimation-and-sensors.md):
    - "adaptive" (default): the paper's text, "exponentially weighted moving averages were
      used to estimate the ... covariance from the noisy measurements" (ref 33). Before each
      update the measurement covariance is estimated from the innovation nu = z - q^- as an
      EWMA whose weights fall as xi^(-j) with the age j of the sample (eq 35's xi^(-k-1)):
      R^_k = (1 - d_k) R^_(k-1) + d_k (nu_k^2 - P^-_k) per element (E[nu nu^T] = P^- + R
      with C = I), d_k = 1 / w_k, w_k = w_(k-1) / xi + 1, w_(-1) = prior_weight (R as a
      prior worth that many samples). xi = 1 is the running mean; a larger xi forgets
      faster. w saturates at xi / (xi - 1): no power of xi is formed, nothing underflows.
      R^ is floored at r_floor. With adapt_q, Q^ is estimated the same way from the
      correction (K nu)^2 (Mohamed-Schwarz residual form) for the next predict.
    - "fading_memory": Q_k = Q xi^(-k-1), R_k = R xi^(-k-1) taken literally, run in the
      exactly equivalent scaled form P~ = xi^(k+1) P (no underflow): P~^- = xi P~ + Q and
      R in place of R_k give the same K and q (filterpy's fading memory, alpha = sqrt(xi)).
    update(t) predicts with u(t) (the mean velocity over the last period) and corrects with
    z(t); output shows that estimate of the pose at t from t + T on (one sample late).
    The heading innovation is wrapped to (-pi, pi] (param wrap_innovation). A non-finite
    estimate or a variance above max_variance raises BlockError.
    """

    type_name = "kalman_pose"
    inputs = (
        Port("u", size=2, unit=BODY_VELOCITY_UNITS,
             doc="V [m/s], phi_dot [rad/s] (odometry.body_velocity)",
             feedthrough=False, elements=BODY_VELOCITY),
        Port("z", size=3, unit=POSE_UNITS,
             doc="measured x [m], y [m], phi [rad] (pose_measurement.z)",
             feedthrough=False, elements=POSE),
    )
    outputs = (
        Port("pose", size=3, unit=POSE_UNITS,
             doc="estimated x [m], y [m], phi [rad]", elements=POSE),
        Port("variance", size=3, unit=POSE_VARIANCE_UNITS,
             doc="diagonal of P (fading_memory: of the scaled P~) "
             "[m^2, m^2, rad^2]", elements=POSE),
        Port("r_estimate", size=3, unit=POSE_VARIANCE_UNITS,
             doc="diagonal of the R used in the last update (adaptive: "
             "the EWMA estimate) [m^2, m^2, rad^2]", elements=POSE),
    )
    params = (
        Param("Q", kind="vector", default=[0.001] * 3,
              doc="diagonal of the process covariance Q (eq 35)", low=0.0, size=3),
        Param("R", kind="vector", default=[1.0] * 3,
              doc="diagonal of the measurement covariance R (eq 35)", size=3),
        Param("xi", kind="float", default=3.0,
              doc="forgetting factor xi of eq 35 (adaptive: weight xi^-age; 1 = running mean)",
              low=1.0),
        Param("covariance", kind="choice", default="adaptive",
              choices=("adaptive", "fading_memory"),
              doc="eq 35 read as an innovation EWMA estimate of R (adaptive) or as the "
                  "literal scaling of Q and R by xi^(-k-1) (fading_memory)"),
        Param("adapt_q", kind="bool", default=False,
              doc="adaptive: also estimate Q from the corrections (K nu)^2"),
        Param("prior_weight", kind="float", default=1.0, low=0.0,
              doc="adaptive: weight of the initial R (and Q), in samples"),
        Param("r_floor", kind="vector", default=[1e-8] * 3, low=0.0, size=3,
              doc="adaptive: lower bound of the R estimate (keeps P^- + R invertible)"),
        Param("q_floor", kind="vector", default=[1e-12] * 3, low=0.0, size=3,
              doc="adaptive with adapt_q: lower bound of the Q estimate"),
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
    state_attrs = ("kf.x", "kf.P", "kf.Q", "kf.R", "_w", "_r", "_q", "steps", "_est", "_var",
                   "_rest")   # filterpy's filter in the interpreted mode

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
        self._adaptive = self.covariance == "adaptive"
        kf.alpha = 1.0 if self._adaptive else math.sqrt(self.xi)
        self.kf = kf
        self._b = 1.0 / self.xi
        self._w = float(self.prior_weight)
        self._r = [float(v) for v in self.R]
        self._q = [float(v) for v in self.Q]
        self._rf = [max(float(v), 1e-300) for v in self.r_floor]
        self._qf = [float(v) for v in self.q_floor]
        self.steps = 0
        self._u = np.zeros((2, 1))
        self._z = np.zeros((3, 1))
        self._est = list(self.pose0)
        self._var = list(self.P0)
        self._rest = list(self._r)
        self.use_kernel([self._T, self.d, float(self._adaptive), kf.alpha ** 2, self._b,
                         float(self.adapt_q), float(self.wrap_innovation), self.max_variance,
                         *self._rf, *self._qf],
                        kalman_state(kf.x, kf.P, kf.Q, kf.R, self._w), interpreted=False)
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
        if self._adaptive:
            self._adapt_r(zv)
        kf.update(zv)
        if self._adaptive and self.adapt_q:
            self._adapt_q()
        self.steps += 1
        est = kf.x[:, 0].tolist()
        var = kf.P.diagonal().tolist()
        if not (math.isfinite(sum(est) + sum(var)) and max(var) <= self.max_variance):
            self._diverged(est, var)
        self._est[:] = est
        self._var[:] = var

    def _adapt_r(self, zv) -> None:
        """eq 35 as an EWMA of the innovations: R^ = (1 - d) R^ + d (nu^2 - P^-), d = 1/w."""
        kf = self.kf
        self._w = w = self._w * self._b + 1.0
        d = 1.0 / w
        x, P, R, r, rf = kf.x, kf.P, kf.R, self._r, self._rf
        for i in range(3):
            nu = zv[i, 0] - x[i, 0]
            v = r[i] + d * (nu * nu - P[i, i] - r[i])
            r[i] = v if v > rf[i] else rf[i]
            R[i, i] = r[i]
        self._rest[:] = r

    def _adapt_q(self) -> None:
        """Q^ = (1 - d) Q^ + d (K nu)^2 (residual form), used by the next predict."""
        kf = self.kf
        d = 1.0 / self._w
        dx = kf.y if kf.K is None else kf.K @ kf.y
        q, qf, Q = self._q, self._qf, kf.Q
        for i in range(3):
            v = q[i] + d * (dx[i, 0] * dx[i, 0] - q[i])
            q[i] = v if v > qf[i] else qf[i]
            Q[i, i] = q[i]

    def output(self, t: float) -> None:
        self.pose[:] = self._est
        self.variance[:] = self._var
        self.r_estimate[:] = self._rest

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


KalmanPose.kernel = Kernel(output=kalman_output, update=kalman_update)
