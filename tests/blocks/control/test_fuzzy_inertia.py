"""fuzzy_inertia: Mamdani IN estimator (Tables 1-2, five rules, eq 16 centroid)."""
import math

import numpy as np
import pytest

from blocks.control.fuzzy_inertia import (INERTIA_BOUNDS, PHI_BOUNDS_DEG, FuzzyInertia,
                                          triangles)
from cosim.errors import ParameterError
from cosim.testing import harness

# Triangle corners derived by hand from the tables (peaks at the range middles, feet at the
# neighbouring peaks, outer feet at the table ends): the references below use these.
PHI_SETS = [(-6.7, -5.75, -4.05), (-5.75, -4.05, -2.6), (-4.05, -2.6, -1.175),
            (-2.6, -1.175, 0.275), (-1.175, 0.275, 1.0)]
IN_SETS = [(0.27, 0.285, 0.315), (0.285, 0.315, 0.345), (0.315, 0.345, 0.38),
           (0.345, 0.38, 0.415), (0.38, 0.415, 0.43)]
RULES_R = (0, 1, 2, 3, 4)      # phi VL..VH -> IN_R VS..VL
RULES_L = (4, 3, 2, 1, 0)      # phi VL..VH -> IN_L VL..VS
GRID_DEG = np.linspace(-5.75, 0.275, 61)


def block(**params):
    """The block with Table 1 in degrees (the reading these grid tests were written for)."""
    params = {"phi_unit": "deg", "wrap": True, **params}
    return harness(FuzzyInertia, params, inputs={"phi": [0.0]})


def rad_block(**params):
    return harness(FuzzyInertia, params, inputs={"phi": [0.0]})


def at(b, phi_rad):
    b.phi[0] = phi_rad
    b.output(0.0)
    return tuple(b.inertia)


def brute_force(phi_deg, n=200001):
    """Plain-numpy Mamdani on a dense output grid (trapezoid rule)."""
    phi = min(max(phi_deg, -5.75), 0.275)
    mu = [max(0.0, min((phi - a) / (b - a), (c - phi) / (c - b))) for a, b, c in PHI_SETS]
    y = np.linspace(0.27, 0.43, n)
    tri = [np.clip(np.minimum((y - a) / (b - a), (c - y) / (c - b)), 0, 1)
           for a, b, c in IN_SETS]
    out = []
    for rules in (RULES_R, RULES_L):
        agg = np.max([np.minimum(mu[i], tri[rules[i]]) for i in range(5)], axis=0)
        out.append(np.trapezoid(agg * y, y) / np.trapezoid(agg, y))
    return out


def test_triangles_from_the_tables():
    np.testing.assert_allclose(triangles(PHI_BOUNDS_DEG), PHI_SETS, atol=1e-12)
    np.testing.assert_allclose(triangles(INERTIA_BOUNDS), IN_SETS, atol=1e-12)


def test_matches_scikit_fuzzy_on_a_grid():
    fuzz = pytest.importorskip("skfuzzy")
    b = block(lut_points=0)
    x_phi = np.linspace(-6.7, 1.0, 7701)
    y = np.linspace(0.27, 0.43, 1601)
    mf_in = [fuzz.trimf(x_phi, list(s)) for s in PHI_SETS]
    mf_out = [fuzz.trimf(y, list(s)) for s in IN_SETS]
    for d in GRID_DEG:
        mu = [fuzz.interp_membership(x_phi, m, d) for m in mf_in]
        ref = []
        for rules in (RULES_R, RULES_L):
            agg = np.zeros_like(y)
            for i in range(5):
                agg = np.fmax(agg, np.fmin(mu[i], mf_out[rules[i]]))
            ref.append(fuzz.defuzz(y, agg, "centroid"))
        assert b.exact(math.radians(d)) == pytest.approx(ref, abs=1e-6)


def test_matches_brute_force_numpy_on_a_grid():
    b = block(lut_points=0)
    for d in list(GRID_DEG[::3]) + [-9.0, 3.0]:
        assert b.exact(math.radians(d)) == pytest.approx(brute_force(d), abs=1e-8)


def test_single_rule_gives_the_consequent_centroid():
    """At an input peak one rule fires fully: IN = centroid of a triangle = (a+b+c)/3."""
    b = block()
    for i, (_, peak, _) in enumerate(PHI_SETS):
        r, l = at(b, math.radians(peak))
        assert r == pytest.approx(sum(IN_SETS[RULES_R[i]]) / 3, abs=1e-12)
        assert l == pytest.approx(sum(IN_SETS[RULES_L[i]]) / 3, abs=1e-12)


def test_table_matches_the_inference_within_1e_6():
    b = block()                                            # default lut_points
    phis = np.radians(np.concatenate([np.random.default_rng(3).uniform(-7, 1.5, 4000),
                                      np.linspace(-5.8, 0.3, 3001)]))
    ref = np.column_stack(b.exact(phis))
    assert np.abs(np.array([at(b, phi) for phi in phis]) - ref).max() < 1e-6
    coarse = block(lut_points=21)                          # the claim depends on resolution
    assert np.abs(np.array([at(coarse, phi) for phi in phis]) - ref).max() > 1e-6


def test_outputs_monotone_and_within_table_2():
    b = block()
    vals = np.array([at(b, math.radians(d)) for d in np.linspace(-8, 2, 400)])
    assert np.all(np.diff(vals[:, 0]) >= -1e-12) and np.all(np.diff(vals[:, 1]) <= 1e-12)
    assert vals.min() >= 0.27 and vals.max() <= 0.43
    assert vals[0, 0] < 0.3 < 0.4 < vals[-1, 0]


def test_saturates_outside_the_table_and_wraps_at_180_deg():
    b = block()
    low, high = at(b, math.radians(-5.75)), at(b, math.radians(0.275))
    assert at(b, math.radians(-40.0)) == low
    assert at(b, math.radians(90.0)) == high
    assert at(b, math.radians(180.0)) == high              # 180 is in (-180, 180]
    assert at(b, math.radians(-180.0)) == high             # wraps to +180
    assert at(b, math.radians(181.0)) == low               # wraps to -179
    assert at(b, math.radians(-3.0) + 4 * math.pi) == pytest.approx(at(b, math.radians(-3.0)))
    nowrap = block(wrap=False)
    assert at(nowrap, math.radians(181.0)) == high


def test_radians_by_default_at_a_known_heading_by_hand():
    """Default: Table 1 in radians of unwrapped heading (no wrap), relative to phi_origin.

    phi = -1.0 rad lies between the peaks of H (-1.175) and VH (0.275): mu_H =
    (0.275 - (-1.0))/1.45 = 0.87931, mu_VH = (-1.0 - (-1.175))/1.45 = 0.12069. IN_R fires
    L (0.345, 0.38, 0.415) at 0.87931 and VL (0.38, 0.415, 0.43) at 0.12069; the centroid
    of that piecewise-linear aggregate, integrated by hand below (trapezoids on the exact
    breakpoints), is the reference.
    """
    b = rad_block(lut_points=0)
    assert (b.phi_unit, b.wrap, b.phi_origin) == ("rad", False, 0.0)
    mu_h, mu_vh = (0.275 - -1.0) / 1.45, (-1.0 - -1.175) / 1.45
    assert mu_h + mu_vh == pytest.approx(1.0)
    # IN_R aggregate: L clipped at mu_h, VL clipped at mu_vh; breakpoints by hand
    y1 = 0.345 + mu_h * 0.035            # L rises to mu_h
    y2 = 0.415 - mu_h * 0.035            # L falls from mu_h
    y3 = 0.415 - mu_vh * 0.035           # L falls to mu_vh (VL already at mu_vh there)
    y4 = 0.415 + (1 - mu_vh) * 0.015     # VL falls from mu_vh to 0 at 0.43
    knots = [(0.345, 0.0), (y1, mu_h), (y2, mu_h), (y3, mu_vh), (y4, mu_vh), (0.43, 0.0)]
    area = moment = 0.0
    for (xa, ma), (xb, mb) in zip(knots[:-1], knots[1:]):
        area += (xb - xa) * (ma + mb) / 2
        moment += (xb - xa) * (ma * (2 * xa + xb) + mb * (xa + 2 * xb)) / 6
    assert b.exact(-1.0)[0] == pytest.approx(moment / area, abs=1e-12)
    assert b.exact(-1.0) == pytest.approx(brute_force(-1.0), abs=1e-8)
    # unwrapped: -1 rad - 2 pi is beyond VL's peak (saturates low), not the same as -1 rad
    assert at(rad_block(), -1.0 - 2 * math.pi) == at(rad_block(), -5.75)
    # phi_origin shifts the table: the entry heading -pi reads as 0 of Table 1
    shifted = rad_block(phi_origin=-math.pi, lut_points=0)
    assert shifted.exact(-math.pi - 1.0) == pytest.approx(b.exact(-1.0), abs=1e-12)
    assert list(shifted.is_saturated(np.array([-math.pi, -math.pi + 0.5, -math.pi - 6.0]))) \
        == [False, True, True]


def test_degrees_stay_a_parameter():
    deg = block(lut_points=0)
    rad = rad_block(lut_points=0)
    assert deg.exact(math.radians(-2.0)) == pytest.approx(rad.exact(-2.0), abs=1e-12)
    assert at(rad_block(wrap=True), -3.0 + 4 * math.pi) == pytest.approx(
        at(rad_block(), -3.0), abs=1e-9)


def test_bad_parameters():
    with pytest.raises(ParameterError, match="strictly increasing"):
        block(phi_bounds=[0, 1, 1, 2, 3, 4])
    with pytest.raises(ParameterError, match="at least 2"):
        block(lut_points=1)
    with pytest.raises(ParameterError, match="6 numbers"):
        block(inertia_bounds=[0.1, 0.2])


def knot_centroid(w, out_sets, lo, hi):
    """The block's former numpy eq 16 (before its kernel form), kept as an independent
    reference: every pairwise crossing of the aggregate's lines as a knot, sorted."""
    w = np.atleast_2d(w)
    a, b, c = out_sets[:, 0], out_sets[:, 1], out_sets[:, 2]
    p = np.concatenate([np.broadcast_to(np.concatenate([1 / (b - a), -1 / (c - b), [0.0]]),
                                        (len(w), 11)), np.zeros_like(w)], axis=1)
    q = np.concatenate([np.broadcast_to(np.concatenate([-a / (b - a), c / (c - b), [0.0]]),
                                        (len(w), 11)), w], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        cross = (q[:, None, :] - q[:, :, None]) / (p[:, :, None] - p[:, None, :])
    cross = np.where(np.isfinite(cross), np.clip(cross, lo, hi), lo).reshape(len(w), -1)
    x = np.sort(np.concatenate([np.broadcast_to([lo, hi], (len(w), 2)), cross], axis=1))
    tri = np.clip(np.minimum((x[:, None, :] - a[:, None]) / (b - a)[:, None],
                             (c[:, None] - x[:, None, :]) / (c - b)[:, None]), 0, 1)
    mu = np.minimum(w[:, :, None], tri).max(axis=1)
    x1, x2, m1, m2 = x[:, :-1], x[:, 1:], mu[:, :-1], mu[:, 1:]
    return (np.sum((x2 - x1) * (m1 * (2 * x1 + x2) + m2 * (x1 + 2 * x2)), axis=1) / 6
            / (np.sum((x2 - x1) * (m1 + m2), axis=1) / 2))


def knot_reference(u, phi_sets, in_sets):
    """(IN_R, IN_L) by the former numpy inference at table inputs u (saturated)."""
    u = np.clip(u, phi_sets[0][1], phi_sets[-1][1])
    s = np.asarray(phi_sets)
    mu = np.clip(np.minimum((u[:, None] - s[:, 0]) / (s[:, 1] - s[:, 0]),
                            (s[:, 2] - u[:, None]) / (s[:, 2] - s[:, 1])), 0, 1)
    out = np.asarray(in_sets)
    return (knot_centroid(mu[:, list(np.argsort(RULES_R))], out, 0.27, 0.43),
            knot_centroid(mu[:, list(np.argsort(RULES_L))], out, 0.27, 0.43))


def test_kernel_inference_equals_the_former_numpy_one_to_1e_12_with_saturation():
    """The per-step float inference (the kernel) against the former numpy inference, over
    headings through every set and far into the saturated region on both sides."""
    b = rad_block(lut_points=0)
    phis = np.concatenate([np.linspace(-12.0, 6.0, 3601),
                           np.random.default_rng(9).uniform(-7.5, 2.0, 2000)])
    r, l = b.exact(phis)
    rr, ll = knot_reference(phis, PHI_SETS, IN_SETS)
    np.testing.assert_allclose(r, rr, rtol=1e-12, atol=0)
    np.testing.assert_allclose(l, ll, rtol=1e-12, atol=0)
    sat = b.is_saturated(phis)
    assert sat.sum() > 1000 and (~sat).sum() > 1000          # both regions are swept
    for phi, rv, lv, s in zip(phis[::7], r[::7], l[::7], sat[::7]):   # the output path
        assert at(b, phi) == (rv, lv) and b.saturated[0] == float(s)


def test_table_nodes_are_the_inference_and_interpolate_between():
    b = rad_block()
    p = b.kernel_data()[0]
    n = int(p[36])
    nodes, r, l = (np.array(p[38 + k * n: 38 + (k + 1) * n]) for k in range(3))
    rr, ll = knot_reference(nodes, PHI_SETS, IN_SETS)
    np.testing.assert_allclose(r, rr, rtol=1e-12, atol=0)
    np.testing.assert_allclose(l, ll, rtol=1e-12, atol=0)
    mid = (nodes[:-1] + nodes[1:]) / 2
    got = np.array([at(b, v) for v in mid])
    np.testing.assert_allclose(got[:, 0], (r[:-1] + r[1:]) / 2, rtol=1e-12)
    assert at(b, -50.0) == (r[0], l[0]) and at(b, 50.0) == (r[-1], l[-1])
    assert np.isnan(at(b, float("nan"))).all()
