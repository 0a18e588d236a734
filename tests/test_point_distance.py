"""The distance of a point from an ellipse (``Ellipse.point_distance``), checked from first principles;
and the point–segment distance from a link's unit direction (``unit_segment_d2``) against dense samples.

* against an independent brute force: dense samples of the boundary (a_x cos u, a_y sin u), the best one
  refined by golden sections in u, for points outside, on and inside, near the axes and near the boundary,
  for semi-axis ratios from 1 to 1000;
* a point inside or on the ellipse is at distance 0 exactly, nan stays nan;
* scaling the ellipse and the point by k scales the distance by k; the four mirror images of a point agree;
* floats and arrays give the same bits; every point has converged well before the default step cap (the
  result with a cap of 20 steps is the result with 200, ratios up to 1000).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from grasp2f.model.distance import point_segment_d2, unit_segment_d2
from grasp2f.model.ops import MATH_OPS
from grasp2f.model.shape import Ellipse

GOLD = (math.sqrt(5.0) - 1.0) / 2.0
AXES = [(0.04, 0.03), (1.0, 1.0), (1.0, 0.5), (0.3, 1.0), (1.0, 0.1), (1.0, 0.01), (0.001, 1.0)]


def brute_distance(ax: float, ay: float, x: float, y: float, samples: int = 4001) -> float:
    """min over the boundary of |p − (a_x cos u, a_y sin u)|: dense samples, then golden sections; 0 inside."""
    if (x / ax) ** 2 + (y / ay) ** 2 <= 1.0:
        return 0.0
    x, y = abs(x), abs(y)

    def d2(u: float) -> float:
        return (x - ax * math.cos(u)) ** 2 + (y - ay * math.sin(u)) ** 2

    us = np.linspace(0.0, 0.5 * math.pi, samples)
    vals = (x - ax * np.cos(us)) ** 2 + (y - ay * np.sin(us)) ** 2
    k = int(np.argmin(vals))
    lo, hi = us[max(k - 1, 0)], us[min(k + 1, samples - 1)]
    for _ in range(90):  # the bracket shrinks by 0.618 a step: far below double precision in u
        m1, m2 = hi - GOLD * (hi - lo), lo + GOLD * (hi - lo)
        if d2(m1) <= d2(m2):
            hi = m2
        else:
            lo = m1
    return math.sqrt(min(d2(0.5 * (lo + hi)), d2(0.0), d2(0.5 * math.pi)))


def _points(ax: float, ay: float, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Points around the ellipse: along rays at 10⁻⁶ … 30 of its size, near both axes, and inside."""
    u = rng.uniform(0.0, 2.0 * math.pi, n)
    scale = 1.0 + 10.0 ** rng.uniform(-6.0, 1.5, n)
    x, y = ax * np.cos(u) * scale, ay * np.sin(u) * scale
    near_axes = rng.uniform(-3.0, 3.0, (2, n // 4)) * np.array([[ax], [ay]])
    near_axes[rng.integers(0, 2, n // 4), np.arange(n // 4)] *= 1e-7
    inside = rng.uniform(0.0, 0.999, n // 4) * np.array([[ax], [ay]]) * np.stack(
        [np.cos(u[: n // 4]), np.sin(u[: n // 4])])
    return np.concatenate([x, near_axes[0], inside[0]]), np.concatenate([y, near_axes[1], inside[1]])


@pytest.mark.parametrize("axes", AXES, ids=[f"{a}x{b}" for a, b in AXES])
def test_against_brute_force(axes):
    ax, ay = axes
    e = Ellipse(axes)
    x, y = _points(ax, ay, 240, np.random.default_rng(7))
    d = e.point_distance(x, y)
    ref = np.array([brute_distance(ax, ay, float(p), float(q)) for p, q in zip(x, y)])
    size = max(ax, ay)
    assert_allclose(d, ref, rtol=1e-9, atol=1e-12 * size)
    inside = (x / ax) ** 2 + (y / ay) ** 2 <= 1.0
    assert inside.any() and (~inside).any()
    assert np.all(d[inside] == 0.0)
    assert np.all(d[~inside] > 0.0)


@pytest.mark.parametrize("axes", AXES + [(1.0, 1e-3)], ids=[f"{a}x{b}" for a, b in AXES + [(1.0, 1e-3)]])
def test_converges_well_before_the_cap_and_floats_match_arrays(axes):
    ax, ay = axes
    e = Ellipse(axes)
    x, y = _points(ax, ay, 4000, np.random.default_rng(11))
    d = e.point_distance(x, y)
    assert np.array_equal(e.point_distance(x, y, max_iter=20), d)
    assert np.array_equal(e.point_distance(x, y, max_iter=200), d)
    for k in np.random.default_rng(3).integers(0, x.size, 60):
        assert e.point_distance(float(x[k]), float(y[k]), MATH_OPS) == d[k]


def test_boundary_points_and_nan():
    e = Ellipse((2.0, 0.5))
    u = np.linspace(0.0, 2.0 * math.pi, 97)
    x, y = 2.0 * np.cos(u), 0.5 * np.sin(u)
    assert_allclose(e.point_distance(x, y), 0.0, atol=1e-15)
    assert e.point_distance(0.0, 0.0, MATH_OPS) == 0.0  # the centre: no 0/0 step
    assert np.all(e.point_distance(np.zeros(3), np.array([0.0, 1e-300, -0.25])) == 0.0)
    assert math.isnan(float(e.point_distance(math.nan, 1.0)))
    assert math.isnan(e.point_distance(math.nan, 1.0, MATH_OPS))
    assert np.isnan(e.point_distance(np.array([1.0, math.nan]), np.array([math.nan, 3.0]))).all()


@settings(max_examples=60, deadline=None)
@given(ax=st.floats(0.01, 10.0), ratio=st.floats(0.02, 1.0), px=st.floats(-5.0, 5.0), py=st.floats(-5.0, 5.0),
       k=st.floats(0.01, 100.0))
def test_scaling_and_mirrors(ax, ratio, px, py, k):
    ay = ax * ratio
    x, y = px * ax, py * ay
    d = float(Ellipse((ax, ay)).point_distance(x, y))
    assert_allclose(float(Ellipse((k * ax, k * ay)).point_distance(k * x, k * y)), k * d, rtol=1e-12,
                    atol=1e-14 * k * ax)
    mirrors = Ellipse((ax, ay)).point_distance(np.array([x, -x, x, -x]), np.array([y, y, -y, -y]))
    assert np.all(mirrors == d)
    assert_allclose(d, brute_distance(ax, ay, x, y), rtol=1e-9, atol=1e-12 * ax)


def test_unit_segment_d2_both_ways_against_samples():
    """dist(p, ab)² from d = p − a on [0, L] and from d = a − p on [−L, 0]: against the end-point formula
    (``point_segment_d2``) to 1e-13 and 20 001 samples of ab to their spacing."""
    rng = np.random.default_rng(5)
    for _ in range(200):
        a, b, p = rng.uniform(-2.0, 2.0, (3, 2))
        length = float(np.hypot(*(b - a)))
        u = (b - a) / length
        s = np.linspace(0.0, 1.0, 20001)[:, None]
        ref = float(np.min(np.sum((a + s * (b - a) - p) ** 2, axis=1)))
        fwd = unit_segment_d2(*(p - a), *u, 0.0, length)
        back = unit_segment_d2(*(a - p), *u, -length, 0.0, MATH_OPS)
        spacing = length / 20000.0
        assert ref - 2.0 * spacing * math.sqrt(ref) - spacing**2 <= fwd <= ref + 1e-15  # the samples bound it above
        exact = point_segment_d2(*a, *b, *p)
        assert_allclose([fwd, back], exact, rtol=1e-13, atol=1e-15)
    assert math.isnan(float(unit_segment_d2(math.nan, 0.0, 1.0, 0.0, 0.0, 1.0)))


@pytest.mark.parametrize("ratio", [1e4, 1e6, 1e8])
def test_flat_objects_near_their_flat_side(ratio):
    """Points just above the flat side of a very flat ellipse, where the root t ≈ a_y d is far below a_x²:
    the distance to 1e-9 of a_y (a step test scaled by max(a_x², a_y²) stopped these points early)."""
    ax, ay = 1.0, 1.0 / ratio
    e = Ellipse((ax, ay))
    rng = np.random.default_rng(int(math.log10(ratio)))
    x = rng.uniform(-0.95, 0.95, 80) * ax
    y = ay * (1.0 + 10.0 ** rng.uniform(-3.0, 1.0, 80)) * np.sqrt(1.0 - (x / ax) ** 2)
    d = e.point_distance(x, y)
    ref = np.array([brute_distance(ax, ay, float(p), float(q)) for p, q in zip(x, y)])
    assert_allclose(d, ref, rtol=1e-7, atol=1e-9 * ay)
    assert np.array_equal(e.point_distance(x, y, max_iter=30), d)
    for p, q, want in ((0.6, 1.8e-7, 1e-7), (0.6, 1.008e-6, 1e-6)):  # found by review: 8.99e-8 and 9.98e-7 before
        assert_allclose(float(Ellipse((1.0, 1e-7 if q < 1e-6 else 1e-8)).point_distance(p, q)), want, rtol=1e-9)


def test_capsules_on_a_tangent_line_touch():
    """A link along a tangent line of the ellipse, moved off it by ε of 10⁻¹⁴ of the size either way, with the
    tangent point inside the link: the distance is ≈ 0, so the margin is ≈ −w/2 — not the end points'
    distance (a review found 17 % of such links reported clear, margin > 0, where the rounding put the line
    through the ellipse)."""
    rng = np.random.default_rng(23)
    worst = 0.0
    for _ in range(3000):
        ax, ay = rng.uniform(0.2, 3.0, 2)
        e = Ellipse((float(ax), float(ay)))
        u = rng.uniform(0.0, 2.0 * math.pi)
        q = np.array([ax * math.cos(u), ay * math.sin(u)])
        tangent = np.array([-ax * math.sin(u), ay * math.cos(u)])
        tangent /= np.hypot(*tangent)
        normal = np.array([tangent[1], -tangent[0]])  # outward
        eps = rng.uniform(-1e-14, 1e-14) * max(ax, ay)
        lo, hi = rng.uniform(0.05, 2.0, 2)
        a, b = q - lo * tangent + eps * normal, q + hi * tangent + eps * normal
        w = float(rng.uniform(0.01, 0.5))
        margin = float(e.link_margin(*a, *b, 0.0, 0.0, MATH_OPS, None, w))
        assert margin == float(e.link_margin(*a, *b, 0.0, 0.0, width=w))  # floats and arrays alike
        worst = max(worst, abs(margin + 0.5 * w) / max(ax, ay))
    assert worst < 1e-12
