"""DC motor pair driving the two wheels (the motor contract a vendor FMU also implements)."""
from __future__ import annotations

import dataclasses

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, kernel_slot
from cosim.errors import ParameterError

from .presets import MOTOR
from .params import WHEELS


class DcMotor(Block):
    """Two DC motors with gearbox, referred to the wheel axis: tau = K_t i (eq 14 text).

    mode current, tau_i = 0: i = command (ideal current source; command is feedthrough);
    mode current, tau_i > 0: di/dt = (command - i)/tau_i (current loop, 2 states);
    mode voltage: L di/dt = command - R i - ke omega (armature, 2 states).
    Then tau = kt i. With states, command is read only in derivatives (no feedthrough).
    kt, ke are referred to the wheel axis (motor constants times the gear ratio); omega is
    the wheel speed, gear_ratio * omega the motor-shaft speed. kn (eq 28, tau = K_n mu n,
    n in r/min) documents the datasheet's speed-torque line; it does not enter the model.
    Motor contract (same names in the FMU): inputs command, omega; outputs tau, current.
    """

    type_name = "dc_motor"
    inputs = (
        Port("command", size=2,
             doc="current command [A] (mode current) or voltage [V] (mode voltage)",
             elements=WHEELS),
        Port("omega", size=2, unit="rad/s",
             doc="wheel speeds, for the back EMF (read in derivatives only)", feedthrough=False,
             optional=True, elements=WHEELS),
    )
    outputs = (
        Port("tau", size=2, unit="N m", doc="torques at the wheel axes [right, left]",
             elements=WHEELS),
        Port("current", size=2, unit="A", doc="armature currents [right, left]", elements=WHEELS),
    )
    params = (
        Param("mode", kind="choice", default="current",
              doc="what command is: current [A] or voltage [V]", choices=("current", "voltage")),
        Param("kt", kind="float", default=MOTOR["kt"], unit="N m/A",
              doc="torque constant at the wheel axis (K_t)"),
        Param("ke", kind="float", default=0.265, unit="V s/rad",
              doc="back-EMF constant at the wheel axis"),
        Param("R", kind="float", default=1.0, unit="ohm", doc="armature resistance"),
        Param("L", kind="float", default=0.001, unit="H",
              doc="armature inductance (> 0 in voltage mode)"),
        Param("tau_i", kind="float", default=0.0, unit="s",
              doc="current-loop time constant (0 = ideal source)"),
        Param("gear_ratio", kind="float", default=MOTOR["gear_ratio"],
              doc="motor-shaft speed / wheel speed (1:30)"),
        Param("kn", kind="float", default=MOTOR["kn"], unit="N m/(r/min)",
              doc="speed-torque constant K_n of eq 28 (documentation only)"),
    )
    sample_time = CONTINUOUS
    n_states = 2

    def check(self) -> None:
        for name in ("kt", "gear_ratio"):
            if not getattr(self, name) > 0.0:
                raise ParameterError(f"must be > 0, got {getattr(self, name):g}", name)
        for name in ("ke", "tau_i", "kn", "R"):
            if getattr(self, name) < 0.0:
                raise ParameterError(f"must be >= 0, got {getattr(self, name):g}", name)
        if self.mode == "voltage":
            if not self.L > 0.0:
                raise ParameterError(
                    f"must be > 0 in voltage mode, got {self.L:g}", "L",
                    hint="the armature current is a state: L di/dt = V - R i - ke omega")
        self._ideal = self.mode == "current" and self.tau_i == 0.0

    def state_count(self) -> int:
        return 0 if self._ideal else 2

    def port_specs(self):
        if self._ideal:
            return self.inputs, self.outputs
        cmd = dataclasses.replace(self.inputs[0], feedthrough=False)
        return (cmd, self.inputs[1]), self.outputs

    def initialize(self, ctx) -> None:
        if not self._ideal:
            self.x[:] = [0.0, 0.0]
        # p: ideal, current mode, kt, 1/tau_i (current loop), R, ke, 1/L (voltage)
        current = self.mode == "current"
        self.use_kernel([float(self._ideal), float(current), self.kt,
                         1.0 / self.tau_i if current and not self._ideal else 0.0,
                         self.R, self.ke, 0.0 if current else 1.0 / self.L])
        self.output(0.0)

    output = kernel_slot   # the kernel's, from initialize


def motor_output(t, p, x, z, u, y):
    """Kernel: tau = K_t i (eq 14 text); i = command (ideal) or the state."""
    cmd, tau, cur = u[0], y[0], y[1]
    if p[0] == 1.0:
        ir, il = cmd[0], cmd[1]
    else:
        ir, il = x[0], x[1]
    cur[0] = ir
    cur[1] = il
    tau[0] = p[2] * ir
    tau[1] = p[2] * il


def motor_derivatives(t, p, x, z, u, dx):
    """Kernel: di/dt = (command - i)/tau_i, or (V - R i - ke omega)/L."""
    ir, il = x[0], x[1]
    ur, ul = u[0][0], u[0][1]
    if p[1] == 1.0:
        k = p[3]
        dx[0] = k * (ur - ir)
        dx[1] = k * (ul - il)
    else:
        wr, wl = u[1][0], u[1][1]
        R, ke, k = p[4], p[5], p[6]
        dx[0] = k * (ur - R * ir - ke * wr)
        dx[1] = k * (ul - R * il - ke * wl)


DcMotor.kernel = Kernel(output=motor_output, derivatives=motor_derivatives)
