"""Active force control (AFC, eq 14-15): estimate the disturbance torque and feed it forward."""
from __future__ import annotations

import dataclasses
import math

from cosim.block import BASE, CONTINUOUS, Block, Kernel, Param, Port, jitable
from cosim.errors import ParameterError

from blocks.robot.model import RobotModel
from blocks.robot.params import INERTIA_SOURCE, ROBOT_PARAMS, WHEELS

IN_LOW, IN_HIGH = 0.4, 1.4
"""Bounds of eq 15 on IN, as fractions of diag(M_red)."""


class InertiaClip:
    """Eq 15's bounds on an input IN: clip [IN_r, IN_l] to [lo, hi], warn once (RAC and AFC)."""

    def __init__(self, who: str, lo: float, hi: float, warn) -> None:
        self.who, self.lo, self.hi, self._warn = who, lo, hi, warn
        self._warned = False

    def __call__(self, inr: float, inl: float) -> tuple[float, float]:
        lo, hi = self.lo, self.hi
        if lo <= inr <= hi and lo <= inl <= hi:
            return inr, inl
        if not self._warned:
            self._warned = True
            self._warn(f"{self.who} inertia input [{inr:g}, {inl:g}] outside eq 15's bounds "
                       f"[{lo:.4g}, {hi:.4g}] kg m^2: clipped (warned once)")
        return min(max(inr, lo), hi), min(max(inl, lo), hi)


class Afc(Block):
    """AFC inner loop: tau_d* = tau_meas - IN theta_ddot_meas (eq 14), torque = cmd + tau_d*.

    IN is diagonal [IN_r, IN_l], bounded by eq 15: 0.4 M < IN < 1.4 M elementwise on
    M = diag(M_red) of the robot params. inertia_source model: IN = M; constant:
    inertia_value (out of bounds is a parameter error); input: the inertia port (e.g. the
    fuzzy estimate), clipped to the bounds with one warning.
    form ideal (the paper's simulation): torque_meas and wheel_accel are feedthrough at t,
    so torque -> plant -> wheel_accel -> AFC is an algebraic loop the engine solves each
    step; its fixed-point iteration contracts for 0 < IN < 2 M. The solved loop makes the
    plant behave as theta_ddot = IN^-1 torque_cmd whatever the disturbance.
    form delayed (the experiment, eq 30): a discrete block (every base step) that latches
    torque_meas, wheel_accel (and inertia) in update(t) and feeds forward the previous
    sample's estimate, optionally low-pass filtered (filter_time_constant T > 0:
    est += (1 - exp(-h/T)) (raw - est)). The estimate starts at 0.
    current_cmd = torque/kt is the current command for a DC motor in current mode.
    """

    type_name = "afc"
    inputs = (
        Port("torque_cmd", size=2, unit="N m", doc="torque command of the outer loop (e.g. RAC)",
             elements=WHEELS),
        Port("torque_meas", size=2, unit="N m", doc="measured applied torque (e.g. motor tau)",
             elements=WHEELS),
        Port("wheel_accel", size=2, unit="rad/s^2", doc="measured wheel accelerations",
             elements=WHEELS),
        Port("inertia", size=2, unit="kg m^2", doc="IN diagonal, used when inertia_source = input",
             optional=True, elements=WHEELS),
    )
    outputs = (
        Port("torque", size=2, unit="N m", doc="torque_cmd + disturbance_est", elements=WHEELS),
        Port("current_cmd", size=2, unit="A", doc="torque / kt", elements=WHEELS),
        Port("disturbance_est", size=2, unit="N m",
             doc="estimated disturbance torque tau_d* (sign: to add)", elements=WHEELS),
    )
    params = (
        Param("form", kind="choice", default="ideal",
              doc="ideal: solved algebraic loop; delayed: previous sample's measurements",
              choices=("ideal", "delayed")),
        Param("kt", kind="float", default=0.265, unit="N m/A",
              doc="motor torque constant for current_cmd", low=0.0),
        Param("filter_time_constant", kind="float", default=0.0, unit="s",
              doc="low-pass on the estimate, delayed form only (0 = off)", low=0.0),
    ) + INERTIA_SOURCE + ROBOT_PARAMS
    sample_time = CONTINUOUS

    def check(self) -> None:
        self.model = RobotModel.of(self)
        if not self.kt > 0.0:
            raise ParameterError(f"must be > 0, got {self.kt:g}", "kt")
        m = self.model.m11
        self._lo, self._hi = IN_LOW * m, IN_HIGH * m
        if self.inertia_source == "constant":
            iv = self.inertia_value
            if len(iv) != 2:
                raise ParameterError(f"needs two values [right, left] with inertia_source "
                                     f"constant, got {iv}", "inertia_value")
            for v in iv:
                if not self._lo <= v <= self._hi:
                    raise ParameterError(
                        f"{v:g} kg m^2 is outside eq 15's bounds [{self._lo:.4g}, "
                        f"{self._hi:.4g}] (0.4 M .. 1.4 M, M = {m:.4g})", "inertia_value")
        self._delayed = self.form == "delayed"
        if self.filter_time_constant > 0.0 and not self._delayed:
            raise ParameterError("applies to form delayed only (the ideal loop is solved "
                                 "exactly)", "filter_time_constant")
        if self._delayed:               # only the delayed form is discrete and has an update
            self.sample_time = BASE
            self.update = self._latch

    def port_specs(self):
        if not self._delayed:
            return self.inputs, self.outputs
        cmd, *latched = self.inputs
        return (cmd, *(dataclasses.replace(p, feedthrough=False) for p in latched)), \
            self.outputs

    def initialize(self, ctx) -> None:
        self._in = (self.model.diagonal if self.inertia_source == "model"
                    else list(self.inertia_value))
        self._use_input = self.inertia_source == "input"
        self._clip = InertiaClip("AFC", self._lo, self._hi, ctx.warn)
        tf = self.filter_time_constant
        self._alpha = 1.0 - math.exp(-ctx.period / tf) if tf > 0.0 else 1.0
        self._est = [0.0, 0.0]
        self._inv_kt = 1.0 / self.kt
        # no output(0.0) here: the inputs (e.g. a fuzzy IN) are computed in the first step

        if not self._use_input:  # the clip's warning is Python: an input IN stays interpreted
            self.use_kernel([float(self._delayed), self._inv_kt, self._alpha, *self._in],
                            self._est)

    def _inertia(self) -> tuple[float, float]:
        if not self._use_input:
            return self._in
        return self._clip(*self.inertia)

    def _raw_estimate(self) -> tuple[float, float]:
        inr, inl = self._inertia()
        tm, acc = self.torque_meas, self.wheel_accel
        return tm[0] - inr * acc[0], tm[1] - inl * acc[1]

    def output(self, t: float) -> None:
        if self._delayed:
            dr, dl = self._est
        else:
            dr, dl = self._raw_estimate()
        afc_torque(self._inv_kt, self.torque_cmd, dr, dl, self.torque, self.current_cmd,
                   self.disturbance_est)

    def _latch(self, t: float) -> None:
        """update(t) of the delayed form: the estimate from the measurements at t."""
        dr, dl = self._raw_estimate()
        afc_filter(self._est, self._alpha, dr, dl)


@jitable
def afc_torque(inv_kt, tc, dr, dl, torque, current, est):
    """torque = cmd + tau_d*, current_cmd = torque / kt (eq 14)."""
    tr, tl = tc[0] + dr, tc[1] + dl
    torque[0] = tr
    torque[1] = tl
    current[0] = tr * inv_kt
    current[1] = tl * inv_kt
    est[0] = dr
    est[1] = dl


@jitable
def afc_filter(est, a, dr, dl):
    """The delayed form's estimate: est += a (raw - est)."""
    est[0] += a * (dr - est[0])
    est[1] += a * (dl - est[1])


def afc_output(t, p, x, z, u, y):
    """Kernel: p = [delayed, 1/kt, alpha, IN_r, IN_l]; z = the delayed form's estimate."""
    if p[0] == 1.0:
        dr, dl = z[0], z[1]
    else:
        tm, acc = u[1], u[2]
        dr, dl = tm[0] - p[3] * acc[0], tm[1] - p[4] * acc[1]
    afc_torque(p[1], u[0], dr, dl, y[0], y[1], y[2])


def afc_update(t, p, x, z, u, y):
    """Kernel: the delayed form latches the estimate from the measurements at t (eq 30)."""
    tm, acc = u[1], u[2]
    afc_filter(z, p[2], tm[0] - p[3] * acc[0], tm[1] - p[4] * acc[1])


Afc.kernel = Kernel(output=afc_output, update=afc_update)
