"""Applied wheel torque from the measured motor current, filtered like encoder.accel."""
from __future__ import annotations


from cosim.block import BASE, Block, Kernel, Param, Port, kernel_slot
from cosim.errors import ParameterError

from blocks.robot.presets import MOTOR
from blocks.robot.params import WHEELS


class TorqueFromCurrent(Block):
    """tau = K_t i (Figure 10's linear current-torque line), the AFC's torque measurement.

    The paper states eq 28 (torque from speed) for its motor; with a current-controlled
    motor the applied torque is K_t i, and eq 28 is then not a torque measurement at all
    (docs/estimation-and-sensors.md). The output is passed through the filter that
    matches encoder.accel with accel_window W (N = round(W / T) samples): the triangular
    weights 1, 2, .., N, .., 2, 1 (sum N^2) over the torques of samples k-1 .. k-2N+1, so
    that the AFC's tau - IN theta_ddot (eq 14) compares torque and acceleration with the
    same delay (N T + T) and the same low-pass; then the torque cancels from the estimate
    when IN = M. W = 0 (N = 1) gives the previous sample's torque, matching eq 30 over one
    sample (acceleration at t - T). Output reads 0 until the window is filled.
    """

    type_name = "torque_from_current"
    inputs = (Port("current", size=2, unit="A", doc="measured motor currents [right, left]",
                   elements=WHEELS, feedthrough=False),)
    outputs = (Port("torque", size=2, unit="N m",
                    doc="filtered applied torques [right, left]", elements=WHEELS),)
    params = (
        Param("kt", kind="float", default=MOTOR["kt"], unit="N m/A",
              doc="motor torque constant K_t"),
        Param("match_window", kind="float", default=0.0, unit="s", low=0.0,
              doc="accel_window of the encoder whose eq 30 this torque is matched to"),
    )
    sample_time = BASE
    state_attrs = ("_hist", "_head", "_filled")

    def check(self) -> None:
        if not self.kt > 0.0:
            raise ParameterError(f"must be > 0, got {self.kt:g}", "kt")

    def initialize(self, ctx) -> None:
        n = max(1, round(self.match_window / ctx.period))
        w = [min(j + 1, 2 * n - 1 - j) / (n * n) for j in range(2 * n - 1)]
        # z: ring head, samples filled, then the ring of torques at k-1, k-2, ... (2 each)
        self.use_kernel([self.kt, len(w), *w], [0.0, 0.0] + [0.0] * (2 * len(w)))
        self.torque[:] = [0.0, 0.0]

    output = update = kernel_slot   # the kernel's, from initialize


def torque_output(t, p, x, z, u, y):
    """Kernel: the triangular-weighted torques of the ring (p = kt, m, w_0..w_m-1); the
    output holds 0 until the ring is filled."""
    m = int(p[1])
    if z[1] < m:
        return
    i = int(z[0])
    r = 0.0
    l_ = 0.0
    for j in range(m):
        o = 2 + 2 * ((i + j) % m)
        r += p[2 + j] * z[o]
        l_ += p[2 + j] * z[o + 1]
    y[0][0] = r
    y[0][1] = l_


def torque_update(t, p, x, z, u, y):
    """Kernel: tau = K_t i into the ring's new head (Figure 10's line)."""
    m = int(p[1])
    i = int(z[0]) - 1
    if i < 0:
        i = m - 1
    z[0] = i
    z[2 + 2 * i] = p[0] * u[0][0]
    z[3 + 2 * i] = p[0] * u[0][1]
    z[1] = min(z[1] + 1.0, float(m))


TorqueFromCurrent.kernel = Kernel(output=torque_output, update=torque_update)
