"""Active force control (AFC, eq 14-15): estimate the disturbance torque and feed it forward."""
from __future__ import annotations

import dataclasses
import math
import types

from cosim.block import BASE, CONTINUOUS, Block, Kernel, Param, Port, jitable, kernel_slot
from cosim.errors import ParameterError

from blocks.robot.model import RobotModel
from blocks.robot.params import INERTIA_SOURCE, ROBOT_PARAMS, WHEELS

IN_LOW, IN_HIGH = 0.4, 1.4
"""Bounds of eq 15 on IN, as fractions of diag(M_red)."""


@jitable
def clip_inertia(z, o, lo, hi, inr, inl):
    """Eq 15's bounds on an input IN: [IN_r, IN_l] clipped to [lo, hi]; the first pair out
    of bounds is recorded in z[o:o+3] (flag, IN_r, IN_l) for :class:`ClipWarning`."""
    if lo <= inr <= hi and lo <= inl <= hi:
        return inr, inl
    if z[o] == 0.0:
        z[o] = 1.0
        z[o + 1] = inr
        z[o + 2] = inl
    return min(max(inr, lo), hi), min(max(inl, lo), hi)


class ClipWarning:
    """The one warning of an input IN clipped by eq 15 (RAC and AFC), from what
    :func:`clip_inertia` recorded in the kernel's z at offset o: said once, in both modes
    (compiled: from the block's kernel_check after a chunk; interpreted: after the call)."""

    def __init__(self, who: str, lo: float, hi: float, warn, z: list, o: int) -> None:
        self.who, self.lo, self.hi, self.warn, self.z, self.o = who, lo, hi, warn, z, o
        self.warned = False

    def __call__(self) -> None:
        z, o = self.z, self.o
        if z[o] == 1.0 and not self.warned:
            self.warned = True
            self.warn(f"{self.who} inertia input [{z[o + 1]:g}, {z[o + 2]:g}] outside eq "
                      f"15's bounds [{self.lo:.4g}, {self.hi:.4g}] kg m^2: clipped "
                      f"(warned once)")

    def after(self, fn):
        """``fn(t)`` (an interpreted kernel call), then the warning if it clipped."""
        z, o = self.z, self.o

        def call(t: float) -> None:
            fn(t)
            if z[o] == 1.0 and not self.warned:
                self()
        return call


def fixed_inertia(block) -> list[float]:
    """[IN_r, IN_l] of inertia_source model or constant (input: zeros, unused)."""
    src = block.inertia_source
    return (list(block.model.diagonal) if src == "model" else
            list(block.inertia_value) if src == "constant" else [0.0, 0.0])


def watch_clip(block, who: str, lo: float, hi: float, warn, o: int, methods) -> None:
    """After use_kernel: the block's ClipWarning over its kernel z, and (input IN only) its
    interpreted ``methods`` wrapped to say it."""
    block.clip_warning = w = ClipWarning(who, lo, hi, warn, block.kernel_data()[1], o)
    if block.inertia_source == "input":
        for name in methods:
            setattr(block, name, w.after(getattr(block, name)))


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
            self.update = types.MethodType(kernel_slot, self)

    def port_specs(self):
        if not self._delayed:
            return self.inputs, self.outputs
        cmd, *latched = self.inputs
        return (cmd, *(dataclasses.replace(p, feedthrough=False) for p in latched)), \
            self.outputs

    def initialize(self, ctx) -> None:
        inertia = fixed_inertia(self)
        tf = self.filter_time_constant
        alpha = 1.0 - math.exp(-ctx.period / tf) if tf > 0.0 else 1.0
        # no output(0.0) here: the inputs (e.g. a fuzzy IN) are computed in the first step
        # p: [delayed, 1/kt, alpha, IN_r, IN_l, input IN, lo, hi];
        # z: the delayed form's estimate (2), the clip record (3)
        self.use_kernel([float(self._delayed), 1.0 / self.kt, alpha, *inertia,
                         float(self.inertia_source == "input"), self._lo, self._hi],
                        [0.0] * 5)
        watch_clip(self, "AFC", self._lo, self._hi, ctx.warn, 2,
                   ("output", "update") if self._delayed else ("output",))

    output = kernel_slot   # the kernel's, from initialize (update too, delayed form)

    def kernel_check(self) -> None:
        self.clip_warning()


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


@jitable
def afc_raw(p, z, u):
    """tau_d* = tau_meas - IN theta_ddot_meas (eq 14), IN fixed or the clipped input."""
    if p[5] == 1.0:
        inr, inl = clip_inertia(z, 2, p[6], p[7], u[3][0], u[3][1])
    else:
        inr, inl = p[3], p[4]
    tm, acc = u[1], u[2]
    return tm[0] - inr * acc[0], tm[1] - inl * acc[1]


def afc_output(t, p, x, z, u, y):
    """Kernel: p = [delayed, 1/kt, alpha, IN_r, IN_l, input IN, lo, hi]; z = the delayed
    form's estimate, the clip record."""
    if p[0] == 1.0:
        dr, dl = z[0], z[1]
    else:
        dr, dl = afc_raw(p, z, u)
    afc_torque(p[1], u[0], dr, dl, y[0], y[1], y[2])


def afc_update(t, p, x, z, u, y):
    """Kernel: the delayed form latches the estimate from the measurements at t (eq 30)."""
    dr, dl = afc_raw(p, z, u)
    afc_filter(z, p[2], dr, dl)


Afc.kernel = Kernel(output=afc_output, update=afc_update)
