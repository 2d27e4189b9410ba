"""The differential-drive robot model shared by the plant, RAC and AFC blocks (plain floats).

Generalised coordinates q = [x, y, phi, theta_r, theta_l]; (x, y) is the mass centre P of the
platform, a distance d ahead of the wheel axle; the wheels sit at -b (right) and +b (left)
across the heading. The constraints (eq 1) give q_dot = S(q) eta with eta = [theta_r_dot,
theta_l_dot] and S = [J(phi); I_2], J the 3x2 Jacobian of eq 6. Projecting eq 12 with S
(S^T A^T = 0 removes the constraint forces):

    M_red eta_dot + c(eta) = tau + tau_dist,   M_red = S^T M S,  c = S^T (M S_dot eta + V)

In body velocities V = r (theta_r_dot + theta_l_dot)/2, w = r (theta_r_dot - theta_l_dot)/(2b)
the kinetic energy of eq 9-11 is  T = m V^2/2 + I_eff w^2/2 + I_w |eta|^2/2  with
I_eff = I + (m - 4 m_w) d^2, independent of q: M_red is constant,

    M_red = [[a + g + I_w, a - g], [a - g, a + g + I_w]],  a = m r^2/4,  g = I_eff r^2/(4 b^2)

and  c = (r/2) m_c d [-w^2 + w V/b, -w^2 - w V/b]  with the platform mass m_c = m - 2 m_w
(the centrifugal and Coriolis terms; they do no work). See docs/robot-model.md.
"""
from __future__ import annotations

from cosim.errors import ParameterError


class RobotModel:
    """Constant quantities of the reduced model computed once from r, b, d, m, m_w, I, I_w."""

    __slots__ = ("r", "b", "d", "m", "m_w", "I", "I_w", "m11", "m12", "inv11", "inv12",
                 "kc")

    def __init__(self, r: float, b: float, d: float, m: float, m_w: float, I: float,
                 I_w: float):
        """Raises ParameterError naming the parameter that makes the model unphysical."""
        self.r, self.b, self.d, self.m, self.m_w, self.I, self.I_w = r, b, d, m, m_w, I, I_w
        self._check_values()
        i_eff = I + (m - 4.0 * m_w) * d * d
        a = m * r * r / 4.0
        g = i_eff * r * r / (4.0 * b * b)
        self.m11 = a + g + I_w
        self.m12 = a - g
        if not self.m11 > abs(self.m12):
            raise ParameterError(
                f"the reduced inertia matrix [[{self.m11:g}, {self.m12:g}], [{self.m12:g}, "
                f"{self.m11:g}]] is not positive definite", "I",
                hint="I must exceed (4 m_w - m) d^2 - 2 I_w b^2/r^2")
        det = self.m11 * self.m11 - self.m12 * self.m12
        self.inv11 = self.m11 / det
        self.inv12 = -self.m12 / det
        self.kc = 0.5 * r * (m - 2.0 * m_w) * d

    @classmethod
    def of(cls, block) -> "RobotModel":
        """Build (and so check) from a block's r, b, d, m, m_w, I, I_w attributes."""
        return cls(block.r, block.b, block.d, block.m, block.m_w, block.I, block.I_w)

    @property
    def matrix(self) -> list[list[float]]:
        """The reduced inertia matrix M_red (2x2, [right, left])."""
        return [[self.m11, self.m12], [self.m12, self.m11]]

    @property
    def diagonal(self) -> list[float]:
        """diag(M_red): the per-wheel inertia a diagonal IN estimate starts from (eq 15)."""
        return [self.m11, self.m11]

    def coriolis(self, wr: float, wl: float) -> tuple[float, float]:
        """c(eta): centrifugal/Coriolis torques at wheel speeds (wr, wl) [N m]."""
        r, b = self.r, self.b
        v = 0.5 * r * (wr + wl)
        w = 0.5 * r * (wr - wl) / b
        k = self.kc * w
        return k * (v / b - w), k * (-v / b - w)

    def _check_values(self) -> None:
        for name in ("r", "b", "m", "I", "I_w"):
            if not getattr(self, name) > 0.0:
                raise ParameterError(f"must be > 0, got {getattr(self, name):g}", name)
        if not self.d >= 0.0:
            raise ParameterError(f"must be >= 0, got {self.d:g}", "d",
                                 hint="d is the distance of the mass centre ahead of the axle")
        if not 0.0 <= 2.0 * self.m_w <= self.m:
            raise ParameterError(
                f"must be in [0, m/2] (m = {self.m:g} kg includes both wheels), got "
                f"{self.m_w:g}", "m_w")
