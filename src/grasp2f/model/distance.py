"""Distances between the parts of a hand: points, segments and the round shapes built on them.

A link of width w is a capsule: the points within w/2 of its segment; a
fingertip disc of radius ρ is the points within ρ of its centre.  Two such
parts are clear of each other exactly when the distance between their core
sets (segment or point) is at least the sum of their radii, so every margin
here is a distance (or a signed distance) minus radii, in length units.

* :func:`point_segment_distance` — dist(p, ab), closed form (the nearest
  point of the segment is the projection of p clipped to the segment);
  :func:`unit_segment_d2` the same from the difference of the points and the
  link's unit direction and length (what a hand's links know already).
* :func:`segment_segment_margin` — the *signed* distance of two segments:
  their distance when they are apart, minus the least of the four end-point
  distances when they cross (see there), so that it is continuous and changes
  sign exactly where the segments start to touch.

Every function takes floats or arrays of one shape (...) and an ``ops``
(:mod:`grasp2f.model.ops`), and performs the same operations in the same
order for both.
"""

from __future__ import annotations

__all__ = ["point_segment_d2", "point_segment_distance", "unit_segment_d2", "segment_segment_distance",
           "segment_segment_margin", "signed_distance"]

from .ops import NUMPY_OPS


def point_segment_d2(ax, ay, bx, by, px, py, ops=NUMPY_OPS):
    """dist(p, ab)²: the squared distance of p from the segment ab (:func:`point_segment_distance`)."""
    abx, aby, apx, apy = bx - ax, by - ay, px - ax, py - ay
    s = ops.clip((apx * abx + apy * aby) / (abx * abx + aby * aby), 0.0, 1.0)
    dx, dy = apx - s * abx, apy - s * aby
    return dx * dx + dy * dy


def unit_segment_d2(dx, dy, ux, uy, lo, hi, ops=NUMPY_OPS):
    """dist(p, ab)² from d = ±(p − a), the unit direction u of ab and the projection's range [lo, hi].

    The nearest point of the segment is a + s u with s = u·(p − a) clipped to
    [0, L] (L = |ab|).  Given d = p − a, pass [lo, hi] = [0, L]: c = clip(u·d,
    0, L) and the distance² is |d − c u|².  Given d = a − p (the difference
    the other way round, as a hand's pair rows have it), pass [−L, 0]: then
    s = −clip(u·d, −L, 0) and p − a − s u = −(d − c u), the same expression.
    Eleven operations, against the seventeen of :func:`point_segment_d2`
    from the end points.

    Parameters
    ----------
    dx, dy : float or ndarray, shape (...)
        d = p − a or a − p, length units.
    ux, uy : float or ndarray, shape (...)
        The unit direction of ab.
    lo, hi : float
        0, L for d = p − a; −L, 0 for d = a − p.
    ops : NUMPY_OPS or MATH_OPS

    Returns
    -------
    float or ndarray, shape (...)
        dist(p, ab)²; nan where any input is nan.
    """
    c = ops.clip(ux * dx + uy * dy, lo, hi)
    ex, ey = dx - c * ux, dy - c * uy
    return ex * ex + ey * ey


def point_segment_distance(ax, ay, bx, by, px, py, ops=NUMPY_OPS):
    """dist(p, ab): the distance of the point p from the segment from a to b, length units.

    Parameters
    ----------
    ax, ay, bx, by : float or ndarray, shape (...)
        The segment's end points a ≠ b (any one frame, e.g. the palm frame).
    px, py : float or ndarray, shape (...)
        The point, in the same frame.
    ops : NUMPY_OPS or MATH_OPS

    Returns
    -------
    float or ndarray, shape (...)
        |p − (a + s (b − a))| with s the projection's parameter clipped to [0, 1].
    """
    return ops.sqrt(point_segment_d2(ax, ay, bx, by, px, py, ops))


def segment_segment_distance(a, b, c, d, ops=NUMPY_OPS):
    """The least of the four end-point-to-segment distances of segments ab and cd, length units.

    The distance between the segments when they do not cross (the nearest
    points of two disjoint segments include an end point of one of them);
    when they cross, how far the nearest end point is from the other segment.

    Parameters
    ----------
    a, b, c, d : (float or ndarray, float or ndarray)
        The end points (x, y), each coordinate of shape (...).
    ops : NUMPY_OPS or MATH_OPS

    Returns
    -------
    float or ndarray, shape (...)
    """
    (ax, ay), (bx, by), (cx, cy), (dx, dy) = a, b, c, d
    return ops.sqrt(_least(point_segment_d2(cx, cy, dx, dy, ax, ay, ops), point_segment_d2(cx, cy, dx, dy, bx, by, ops),
                           point_segment_d2(ax, ay, bx, by, cx, cy, ops), point_segment_d2(ax, ay, bx, by, dx, dy, ops),
                           ops=ops))


def signed_distance(d2s, crossing, ops=NUMPY_OPS):
    """The signed distance of two segments from the four squared end-point distances (:func:`segment_segment_margin`).

    Parameters
    ----------
    d2s : sequence of 4 float or ndarray, shape (...)
        :func:`point_segment_d2` of each end point of one segment from the
        other (a, b from cd; c, d from ab), in that order.
    crossing : float or ndarray, shape (...)
        As for :func:`segment_segment_margin`.
    ops : NUMPY_OPS or MATH_OPS

    Returns
    -------
    float or ndarray, shape (...)
    """
    dist = ops.sqrt(_least(*d2s, ops=ops))
    return ops.where(crossing < 0.0, -dist, dist)


def segment_segment_margin(a, b, c, d, crossing, ops=NUMPY_OPS):
    """The signed distance of segments ab and cd: their distance when apart, −(least end-point distance) crossing.

    Parameters
    ----------
    a, b, c, d : (float or ndarray, float or ndarray)
        The end points (x, y), each coordinate of shape (...).
    crossing : float or ndarray, shape (...)
        < 0 exactly when the segments cross at a point interior to both (the
        pair margin of zero-width links, :mod:`grasp2f.model.clearance`:
        max(d_ab(c) d_ab(d), d_cd(a) d_cd(b))).
    ops : NUMPY_OPS or MATH_OPS

    Returns
    -------
    float or ndarray, shape (...)
        D = :func:`segment_segment_distance`, signed: D where ``crossing`` ≥ 0,
        −D where it is < 0.  Continuous: segments pass from apart to crossing
        only through a configuration where an end point of one lies on the
        other, where D = 0 on both sides; it is 0 exactly when they touch
        (an end point on the other segment, or collinear overlap) and has the
        sign of "apart" elsewhere.  nan where any point is nan.
    """
    (ax, ay), (bx, by), (cx, cy), (dx, dy) = a, b, c, d
    d2s = (point_segment_d2(cx, cy, dx, dy, ax, ay, ops), point_segment_d2(cx, cy, dx, dy, bx, by, ops),
           point_segment_d2(ax, ay, bx, by, cx, cy, ops), point_segment_d2(ax, ay, bx, by, dx, dy, ops))
    return signed_distance(d2s, crossing, ops)


def _least(*values, ops=NUMPY_OPS):
    m = values[0]
    for v in values[1:]:
        m = ops.minimum(m, v)
    return m
