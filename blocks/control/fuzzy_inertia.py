"""Fuzzy estimate of the AFC inertia matrix IN from the heading (Mamdani, centroid)."""
from __future__ import annotations

import math
from bisect import bisect_right

import numpy as np

from cosim.block import CONTINUOUS, Block, Param, Port
from cosim.errors import ParameterError

PHI_BOUNDS = (-6.7, -4.8, -3.3, -1.9, -0.45, 1.0)
"""Table 1: the ranges VL, L, M, H, VH of phi, as six consecutive bounds (read in radians of
unwrapped heading by default, param phi_unit; see docs/robot-model.md)."""
PHI_BOUNDS_DEG = PHI_BOUNDS
"""The same numbers under their old name (they were read as degrees before)."""
INERTIA_BOUNDS = (0.27, 0.30, 0.33, 0.36, 0.40, 0.43)
"""Table 2: the ranges VS, S, M, L, VL of IN_R and IN_L [kg m^2], as six bounds."""
RULES = ((0, 0, 4), (1, 1, 3), (2, 2, 2), (3, 3, 1), (4, 4, 0))
"""The paper's five rules as (phi set, IN_R set, IN_L set): VL -> (VS, VL) ... VH -> (VL, VS)."""


def triangles(bounds) -> np.ndarray:
    """The five triangles of a variable from its six consecutive range bounds.

    Rows (left foot, peak, right foot). Peak = middle of the set's range; feet = the
    neighbouring peaks (so neighbours cross at 1/2 and the memberships sum to 1 between
    the outer peaks); the outer sets' outer feet are the universe ends bounds[0], bounds[-1].
    """
    b = [float(v) for v in bounds]
    peaks = [(lo + hi) / 2 for lo, hi in zip(b[:-1], b[1:])]
    feet = [b[0]] + peaks + [b[-1]]
    return np.array([(feet[i], peaks[i], feet[i + 2]) for i in range(len(peaks))])


def tri(y, a, b, c):
    """Triangular membership of y in (a, b, c) (a < b < c); numpy broadcasting."""
    y = np.asarray(y, dtype=float)
    return np.clip(np.minimum((y - a) / (b - a), (c - y) / (c - b)), 0.0, 1.0)


def centroid(weights, out_sets: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Exact centroids (eq 16) of max_i min(w_i, tri_i(y)) over [lo, hi], one per row.

    weights: [N, n_sets] rule strengths per output set. The aggregate is the max/min of
    lines (rising and falling edges, the levels w_i, zero), so its breakpoints are
    intersections of two of those lines; between them it is linear and the integrals of
    eq 16 have closed forms. Intersections that are no breakpoint only split a segment.
    """
    w = np.atleast_2d(np.asarray(weights, dtype=float))
    n = w.shape[0]
    a, b, c = out_sets[:, 0], out_sets[:, 1], out_sets[:, 2]
    edge_p = np.concatenate([1.0 / (b - a), -1.0 / (c - b), [0.0]])
    edge_q = np.concatenate([-a / (b - a), c / (c - b), [0.0]])
    p = np.concatenate([np.broadcast_to(edge_p, (n, edge_p.size)), np.zeros_like(w)], axis=1)
    q = np.concatenate([np.broadcast_to(edge_q, (n, edge_q.size)), w], axis=1)
    dp = p[:, :, None] - p[:, None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        cross = (q[:, None, :] - q[:, :, None]) / dp
    cross = np.where(np.isfinite(cross), np.clip(cross, lo, hi), lo).reshape(n, -1)
    ends = np.broadcast_to([lo, hi], (n, 2))
    knots = np.sort(np.concatenate([ends, cross], axis=1), axis=1)
    mu = np.minimum(w[:, :, None], tri(knots[:, None, :], a[:, None], b[:, None],
                                       c[:, None])).max(axis=1)
    x1, x2, m1, m2 = knots[:, :-1], knots[:, 1:], mu[:, :-1], mu[:, 1:]
    area = np.sum((x2 - x1) * (m1 + m2), axis=1) / 2
    if np.any(area <= 0.0):
        raise ValueError("no rule fires: the aggregated output set is empty")
    moment = np.sum((x2 - x1) * (m1 * (2 * x1 + x2) + m2 * (x1 + 2 * x2)), axis=1) / 6
    return moment / area


def infer(phi_deg, in_sets: np.ndarray, out_sets: np.ndarray, lo: float, hi: float):
    """(IN_R, IN_L) arrays for headings in the unit of in_sets: min implication, max aggregation.

    phi is saturated at the outer sets' peaks (the outer sets act as shoulders).
    """
    phi = np.clip(np.atleast_1d(np.asarray(phi_deg, dtype=float)), in_sets[0, 1],
                  in_sets[-1, 1])
    mu = tri(phi[:, None], in_sets[:, 0], in_sets[:, 1], in_sets[:, 2])
    w_r = np.zeros((phi.size, len(out_sets)))
    w_l = np.zeros_like(w_r)
    for s_phi, s_r, s_l in RULES:
        w_r[:, s_r] = np.maximum(w_r[:, s_r], mu[:, s_phi])
        w_l[:, s_l] = np.maximum(w_l[:, s_l], mu[:, s_phi])
    return centroid(w_r, out_sets, lo, hi), centroid(w_l, out_sets, lo, hi)


def wrap_deg(phi_deg: float) -> float:
    """Wrap an angle in degrees to (-180, 180]."""
    w = phi_deg - 360.0 * math.floor((phi_deg + 180.0) / 360.0)
    return 180.0 if w == -180.0 else w


class FuzzyInertia(Block):
    """Fuzzy estimate of the wheel inertias IN_R, IN_L from the heading phi.

    Mamdani inference (paper section "Estimation of inertial matrix", Tables 1 and 2, eq 16):
    the heading u = phi - phi_origin is fuzzified into five triangular sets VL..VH, the five
    rules map them to the output sets VS..VL (VL -> IN_R VS, IN_L VL; ... VH -> IN_R VL,
    IN_L VS), implication is min, aggregation max, and the crisp value is the centroid of
    eq 16 (computed exactly for the piecewise-linear aggregate). Triangles: peak at the
    middle of each table range, feet at the neighbouring peaks.

    phi_unit rad (default): Table 1's universe -6.7 .. 1 is read in radians of unwrapped
    heading (the span of a clockwise roundabout with one full turn; docs/robot-model.md
    gives the reason), phi_origin is the heading the table's 0 stands for (the entry
    heading), and the heading is not wrapped. phi_unit deg: the table in degrees (the
    paper's column label), with wrap: true wrapping u to (-180, 180] deg as before.
    u is saturated at the outer peaks, so headings beyond the table give the outer sets'
    values. Per call, a table of the same inference (lut_points nodes between the outer
    peaks) is interpolated linearly; lut_points = 0 runs the inference directly.
    """

    type_name = "fuzzy_inertia"
    inputs = (Port("phi", size=1, unit="rad", doc="heading of the robot"),)
    outputs = (Port("inertia", size=2, unit="kg m^2",
                    doc="estimated inertias [IN_R, IN_L] (diagonal of IN, eq 14)",
                    elements=("IN_R", "IN_L")),
               Port("saturated", size=1,
                    doc="1 while the heading is beyond Table 1's outer peaks (IN at an "
                        "outer value), else 0"),)
    params = (
        Param("phi_bounds", kind="vector", default=list(PHI_BOUNDS),
              doc="bounds of the input ranges VL, L, M, H, VH (Table 1), in phi_unit", size=6),
        Param("phi_unit", kind="choice", default="rad", choices=("rad", "deg"),
              doc="unit Table 1 is read in: rad (unwrapped heading) or deg"),
        Param("phi_origin", kind="float", default=0.0, unit="rad",
              doc="heading that Table 1's 0 stands for: the block reads phi - phi_origin"),
        Param("inertia_bounds", kind="vector", default=list(INERTIA_BOUNDS), unit="kg m^2",
              doc="bounds of the output ranges VS, S, M, L, VL (Table 2)", size=6),
        Param("wrap", kind="bool", default=False,
              doc="wrap phi - phi_origin to (-pi, pi] (rad) or (-180, 180] (deg) first"),
        Param("lut_points", kind="int", default=2001,
              doc="nodes of the interpolation table (0 = exact inference every call)", low=0),
    )
    sample_time = CONTINUOUS

    def check(self) -> None:
        for name in ("phi_bounds", "inertia_bounds"):
            b = getattr(self, name)
            if any(hi <= lo for lo, hi in zip(b[:-1], b[1:])):
                raise ParameterError(f"must be strictly increasing, got {b}", name)
        if self.inertia_bounds[0] <= 0.0:
            raise ParameterError("inertias must be positive", "inertia_bounds")
        if self.lut_points == 1:
            raise ParameterError("must be 0 (no table) or at least 2", "lut_points")
        self._in_sets = triangles(self.phi_bounds)
        self._out_sets = triangles(self.inertia_bounds)
        self._lo_deg = float(self._in_sets[0, 1])     # outer peaks, in phi_unit
        self._hi_deg = float(self._in_sets[-1, 1])
        self._scale = 1.0 if self.phi_unit == "rad" else 180.0 / math.pi
        self._half_turn = math.pi if self.phi_unit == "rad" else 180.0

    def _table_input(self, phi: float) -> float:
        """phi [rad] as the table reads it: (phi - phi_origin) in phi_unit, wrapped if asked."""
        u = (phi - self.phi_origin) * self._scale
        h = self._half_turn
        if self.wrap and not -h < u <= h:
            u = wrap_deg(u * 180.0 / h) * h / 180.0
        return u

    def is_saturated(self, phi) -> np.ndarray:
        """True where phi [rad, array] lies beyond the outer peaks (IN at an outer value)."""
        u = np.array([self._table_input(v) for v in
                      np.atleast_1d(np.asarray(phi, dtype=float)).tolist()])
        return (u <= self._lo_deg) | (u >= self._hi_deg)

    def exact(self, phi):
        """(IN_R, IN_L) from the inference itself (no table); phi [rad] a float or array."""
        d = np.array([self._table_input(v) for v in
                      np.atleast_1d(np.asarray(phi, dtype=float)).tolist()])
        b = self.inertia_bounds
        r, l = infer(d, self._in_sets, self._out_sets, b[0], b[-1])
        return (float(r[0]), float(l[0])) if np.ndim(phi) == 0 else (r, l)

    def initialize(self, ctx) -> None:
        self._nodes: list[float] = []
        if self.lut_points:
            peaks = self._in_sets[:, 1]
            mids = [(p + q) / 2 for p, q in zip(peaks[:-1], peaks[1:])]
            grid = np.linspace(self._lo_deg, self._hi_deg, self.lut_points)
            nodes = np.unique(np.concatenate([grid, peaks, mids]))
            b = self.inertia_bounds
            r, l = infer(nodes, self._in_sets, self._out_sets, b[0], b[-1])
            self._nodes = nodes.tolist()
            self._lut_r = r.tolist()
            self._lut_l = l.tolist()
            self._last = len(self._nodes) - 2
        self.output(0.0)

    def output(self, t: float) -> None:
        d = self._table_input(self.phi[0])
        self.saturated[0] = 1.0 if (d <= self._lo_deg or d >= self._hi_deg) else 0.0
        if not self._nodes:
            self.inertia[:] = self.exact(self.phi[0])
            return
        nodes = self._nodes
        if d <= nodes[0]:
            self.inertia[0] = self._lut_r[0]
            self.inertia[1] = self._lut_l[0]
            return
        i = min(bisect_right(nodes, d) - 1, self._last)
        f = (d - nodes[i]) / (nodes[i + 1] - nodes[i])
        if f > 1.0:
            f = 1.0
        r, l = self._lut_r, self._lut_l
        self.inertia[0] = r[i] + f * (r[i + 1] - r[i])
        self.inertia[1] = l[i] + f * (l[i + 1] - l[i])
