"""Fuzzy estimate of the AFC inertia matrix IN from the heading (Mamdani, centroid)."""
from __future__ import annotations

import math

import numpy as np

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, jitable, kernel_slot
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


@jitable
def membership(y, a, b, c):
    """Triangular membership of the float y in (a, b, c) (a < b < c)."""
    m = min((y - a) / (b - a), (c - y) / (c - b))
    return 0.0 if m < 0.0 else (1.0 if m > 1.0 else m)


@jitable
def rule_weight(p, o_in, u, s_out, side):
    """Strength of output set s_out (side 1: IN_R, 2: IN_L): max over the RULES that name
    it of the membership of u in their input set (min implication, max aggregation)."""
    w = 0.0
    for rule in RULES:
        if rule[side] == s_out:
            k = o_in + 3 * rule[0]
            w = max(w, membership(u, p[k], p[k + 1], p[k + 2]))
    return w


@jitable
def clipped(p, o, w, y):
    """min(w, tri_o(y)): one rule's clipped output set, the set's corners at p[o:o+3]."""
    return min(w, membership(y, p[o], p[o + 1], p[o + 2]))


@jitable
def moments(x1, x2, m1, m2):
    """Area and first moment of the line from (x1, m1) to (x2, m2) (eq 16's integrals)."""
    dx = x2 - x1
    return dx * (m1 + m2) / 2, dx * (m1 * (2 * x1 + x2) + m2 * (x1 + 2 * x2)) / 6


@jitable
def piece(p, o, w, x1, xk, x2):
    """Area and moment of min(w, tri_o) over [x1, x2], linear on each side of xk."""
    xk = min(max(xk, x1), x2)
    m1, mk, m2 = clipped(p, o, w, x1), clipped(p, o, w, xk), clipped(p, o, w, x2)
    a1, s1 = moments(x1, xk, m1, mk)
    a2, s2 = moments(xk, x2, mk, m2)
    return a1 + a2, s1 + s2


@jitable
def centroid(p, o_in, o_out, u, side):
    """Eq 16, exactly: the centroid of max_i min(w_i, tri_i(y)) over Table 2's universe.

    The five output triangles have their feet at the neighbouring peaks, so between two
    peaks only two sets are non-zero: the falling one, min(w_i, fall_i), non-increasing,
    and the rising one, min(w_i+1, rise_i+1), non-decreasing. The aggregate is the first
    up to the point where they cross, the second after it, and each is linear on both
    sides of the point where its edge meets its level: closed-form integrals per piece.
    """
    area, moment = 0.0, 0.0
    w0 = rule_weight(p, o_in, u, 0, side)
    a, b = p[o_out], p[o_out + 1]                       # outer left: set 0 rises
    da, dm = piece(p, o_out, w0, a, a + w0 * (b - a), b)
    area, moment = area + da, moment + dm
    wi = w0
    for i in range(4):
        oi, oj = o_out + 3 * i, o_out + 3 * i + 3
        wj = rule_weight(p, o_in, u, i + 1, side)
        lo, hi = p[oi + 1], p[oj + 1]                   # the two peaks
        if wi >= 0.5 and wj >= 0.5:
            cross = (lo + hi) / 2                       # the edges cross at 1/2
        elif wi <= wj:
            cross = lo + wi * (hi - lo)                 # the rising edge reaches w_i
        else:
            cross = hi - wj * (hi - lo)                 # the falling edge reaches w_j
        da, dm = piece(p, oi, wi, lo, hi - wi * (hi - lo), cross)
        area, moment = area + da, moment + dm
        da, dm = piece(p, oj, wj, cross, lo + wj * (hi - lo), hi)
        area, moment = area + da, moment + dm
        wi = wj
    o4 = o_out + 12                                     # outer right: set 4 falls
    b, c = p[o4 + 1], p[o4 + 2]
    da, dm = piece(p, o4, wi, b, c - wi * (c - b), c)
    area, moment = area + da, moment + dm
    if area <= 0.0:                                     # no rule fires: not a number
        return math.nan
    return moment / area


@jitable
def wrap_deg(phi_deg):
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
        ins, outs = triangles(self.phi_bounds), triangles(self.inertia_bounds)
        self._lo, self._hi = float(ins[0, 1]), float(ins[-1, 1])   # outer peaks, phi_unit
        rad = self.phi_unit == "rad"
        # p: [scale, origin, wrap, half turn, outer peaks (2), input sets (15), output
        # sets (15), N nodes (0: no table); initialize appends nodes per unit of u (the
        # search's first guess), the N nodes, N IN_R, N IN_L]
        self._p = [1.0 if rad else 180.0 / math.pi, self.phi_origin, float(self.wrap),
                   math.pi if rad else 180.0, self._lo, self._hi,
                   *ins.ravel().tolist(), *outs.ravel().tolist(), 0.0]

    def is_saturated(self, phi) -> np.ndarray:
        """True where phi [rad, array] lies beyond the outer peaks (IN at an outer value)."""
        p = self._p
        u = np.array([table_input(p, v) for v in np.atleast_1d(np.asarray(phi, float))])
        return (u <= self._lo) | (u >= self._hi)

    def exact(self, phi):
        """(IN_R, IN_L) from the inference itself (no table); phi [rad] a float or array."""
        p = self._p
        r, l = zip(*[inference(p, table_input(p, float(v)))
                     for v in np.atleast_1d(np.asarray(phi, float))])
        return (r[0], l[0]) if np.ndim(phi) == 0 else (np.array(r), np.array(l))

    def initialize(self, ctx) -> None:
        p = list(self._p)
        if self.lut_points:
            peaks = [p[O_IN + 3 * k + 1] for k in range(5)]
            mids = [(a + b) / 2 for a, b in zip(peaks[:-1], peaks[1:])]
            grid = np.linspace(self._lo, self._hi, self.lut_points)
            nodes = np.unique(np.concatenate([grid, peaks, mids])).tolist()
            r, l = zip(*[inference(p, u) for u in nodes])
            p[O_LUT] = float(len(nodes))
            p += [(len(nodes) - 1) / (nodes[-1] - nodes[0]), *nodes, *r, *l]
        self.use_kernel(p)
        self.output(0.0)

    output = kernel_slot   # the kernel's, from initialize


O_IN, O_OUT, O_LUT = 6, 21, 36
"""Offsets in p of the input sets, the output sets and the table (fuzzy_output's p)."""


@jitable
def table_input(p, phi):
    """phi [rad] as the table reads it: (phi - phi_origin) in phi_unit, wrapped if asked."""
    u = (phi - p[1]) * p[0]
    h = p[3]
    if p[2] == 1.0 and not -h < u <= h:
        u = wrap_deg(u * 180.0 / h) * h / 180.0
    return u


@jitable
def inference(p, u):
    """(IN_R, IN_L) at the table input u, saturated at the outer peaks (the outer sets act
    as shoulders): min implication, max aggregation, the centroid of eq 16."""
    u = min(max(u, p[4]), p[5])
    return centroid(p, O_IN, O_OUT, u, 1), centroid(p, O_IN, O_OUT, u, 2)


def fuzzy_output(t, p, x, z, u, y):
    """Kernel: IN from the table (linear between nodes) or the inference; saturated flag."""
    d = table_input(p, u[0][0])
    inertia = y[0]
    y[1][0] = 1.0 if (d <= p[4] or d >= p[5]) else 0.0
    n = int(p[O_LUT])
    if d != d:                                   # NaN heading: NaN out (the engine stops)
        inertia[0] = inertia[1] = d
        return
    if n == 0:
        inertia[0], inertia[1] = inference(p, d)
        return
    o = O_LUT + 2
    if d <= p[o]:
        inertia[0] = p[o + n]
        inertia[1] = p[o + 2 * n]
        return
    g = (d - p[o]) * p[O_LUT + 1]       # i: nodes[i] <= d < nodes[i + 1], at most n - 2,
    i = n - 2 if g > n - 2 else int(g)  # guessed from the near-uniform grid, then walked
    while i > 0 and p[o + i] > d:
        i -= 1
    while i < n - 2 and p[o + i + 1] <= d:
        i += 1
    f = (d - p[o + i]) / (p[o + i + 1] - p[o + i])
    if f > 1.0:
        f = 1.0
    r, l = o + n + i, o + 2 * n + i
    inertia[0] = p[r] + f * (p[r + 1] - p[r])
    inertia[1] = p[l] + f * (p[l + 1] - p[l])


FuzzyInertia.kernel = Kernel(output=fuzzy_output)
