"""Applied wheel torque from the measured motor current, filtered like encoder.accel."""
from __future__ import annotations


from cosim.block import BASE, Block, Param, Port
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
        self._w = [min(j + 1, 2 * n - 1 - j) / (n * n) for j in range(2 * n - 1)]
        self._hist = [[0.0, 0.0] for _ in range(2 * n - 1)]   # torques at k-1, k-2, ...
        self._head = 0
        self._filled = 0
        self.torque[:] = [0.0, 0.0]

    def output(self, t: float) -> None:
        if self._filled < len(self._hist):
            return
        h, i, m = self._hist, self._head, len(self._hist)
        r = l_ = 0.0
        for j, w in enumerate(self._w):
            v = h[(i + j) % m]
            r += w * v[0]
            l_ += w * v[1]
        self.torque[0] = r
        self.torque[1] = l_

    def update(self, t: float) -> None:
        m = len(self._hist)
        self._head = i = (self._head - 1) % m
        self._hist[i][0] = self.kt * self.current[0]
        self._hist[i][1] = self.kt * self.current[1]
        self._filled = min(self._filled + 1, m)


