"""The object's shape: where a grasp angle puts the contacts, and what a link may not cross.

A shape answers two questions, in its own frame (origin at the object's
reference point, x_o along the chord from contact 1 to contact 2, y_o away
from the palm for an upright grasp):

* **contact** — for grasp angle θ, the boundary point of contact 1 whose
  outward normal is (−sin θ, cos θ), and its mirror for contact 2, whose
  outward normal is (sin θ, cos θ).  The inward normals and the tangents of
  the local contact frames follow (û_in × û_it = ẑ):
  û_1n = (sin θ, −cos θ), û_1t = (cos θ, sin θ), û_2n = (−sin θ, −cos θ),
  û_2t = (cos θ, −sin θ) — the thesis's frames (Fig. 3.2), whatever the shape.
* **clearance** — whether a link segment stays outside the shape, as a
  continuous margin (length units) that changes sign exactly on the boundary:
  for a link ending at its contact, that it arrives from the outer side of the
  tangent line there; for any other link, its distance from the shape.

The shapes are the thesis's circle (:class:`Circle`) and the ellipse
(:class:`Ellipse`), both symmetric about y_o, so that contact 2 is the mirror
of contact 1 and the chord is along x_o.  A new shape is a new class here with
the same methods; nothing else in the model reads a radius or a semi-axis.

Every method takes floats or arrays of one shape (...) and an ``ops``
(:mod:`grasp2f.model.ops`); ``tilt`` is (sin ψ, cos ψ) of the object's tilt ψ
in the palm frame (the circle ignores it).
"""

from __future__ import annotations

__all__ = ["Circle", "Ellipse", "as_shape", "SHAPES"]

import math
from dataclasses import dataclass
from itertools import pairwise

from ..checks import check_numbers, shown
from ..errors import ModelError
from .distance import point_segment_distance
from .ops import NUMPY_OPS

NEWTON_RTOL = 1e-14
"""Default relative step tolerance of the one root of an ellipse's point distance (:meth:`Ellipse.point_distance`)."""
NEWTON_MAX_ITER = 60
"""Default cap on its Newton steps (a handful suffice: the start is within the semi-axes' ratio of the root)."""
_INF = math.inf
_TINY = 5e-324  # the least positive double: x + _TINY == x for every x ≥ 2⁻¹⁰²⁰


@dataclass(frozen=True)
class Circle:
    """A circular cross-section of radius r (the thesis's cylinder).

    Attributes
    ----------
    radius : float
        r > 0, finite; the reference length of the object (M* = M/(r F_nom),
        Eq. 5.27).

    Raises
    ------
    ModelError
        A radius that is not a finite number > 0.
    """

    radius: float

    def __post_init__(self) -> None:
        check_numbers("radius", (self.radius,), 1, positive=True)

    @property
    def reference_length(self) -> float:
        """r: the length that normalises moments (M* = M/(r F_nom))."""
        return self.radius

    def lowest_point(self, tilt_deg: float = 0.0) -> float:
        """How far the object reaches below its centre in the palm frame: r, whatever the tilt."""
        return self.radius

    def contact_offsets(self, s1, c1, s2, c2, ops=NUMPY_OPS):
        """Contact points relative to the centre for the rotated grasp angles θ ± ψ.

        Parameters
        ----------
        s1, c1, s2, c2 : float or ndarray, shape (...)
            sin and cos of θ + ψ (contact 1) and θ − ψ (contact 2), ψ the
            object's tilt in the palm frame (see :func:`~grasp2f.model.grasp.contact_trig`).

        Returns
        -------
        (x1, y1, x2, y2) : float or ndarray, shape (...)
            P_1 − C = r(−sin(θ+ψ), cos(θ+ψ)), P_2 − C = r(sin(θ−ψ), cos(θ−ψ)),
            palm frame (Eqs. 3.152–3.155).
        """
        r = self.radius
        return -r * s1, r * c1, r * s2, r * c2

    def link_margin(self, ax, ay, bx, by, cx, cy, ops=NUMPY_OPS, tilt=None, width=0.0):
        """How far the link ab of width w stays outside the shape centred at c: dist(ab, c) − r − w/2.

        Continuous, ≥ 0 exactly when the capsule of the segment (the points
        within w/2 of it) does not enter the open disc.  Float or array inputs
        of one shape (...); ``ops`` as in :mod:`grasp2f.model.ops`; ``width``
        w ≥ 0 in the object's length unit (0, the default: the segment itself,
        dist(ab, c) − r).
        """
        margin = point_segment_distance(ax, ay, bx, by, cx, cy, ops) - self.radius
        return margin if width == 0.0 else margin - 0.5 * width

    def link_margins(self, pts, cx, cy, ops=NUMPY_OPS, tilt=None, width=0.0, *, lengths=None):
        """:meth:`link_margin` of each link of a chain of points (x, y), link k from point k to k + 1 (``lengths``
        unused: the circle's distance needs no root)."""
        return [self.link_margin(a[0], a[1], b[0], b[1], cx, cy, ops, tilt, width) for a, b in pairwise(pts)]

    def arrival_margin(self, jx, jy, px, py, cx, cy, length, ops=NUMPY_OPS, tilt=None):
        """How a link ending at the contact P arrives: (J − P)·(P − C) / length = r cos γ.

        γ is the angle between the link (tip to joint J) and the outward normal
        at P.  ≥ 0 exactly when J lies on the outer side of the tangent line at
        P, so that the link (the disc being convex) meets the object at P only.
        """
        return ((jx - px) * (px - cx) + (jy - py) * (py - cy)) / length


@dataclass(frozen=True)
class Ellipse:
    """An elliptical cross-section with semi-axes a_x along x_o (the contact chord) and a_y along y_o.

    Contact 1 at grasp angle θ is the boundary point with outward normal
    (−sin θ, cos θ): P_1 = (−a_x² sin θ, a_y² cos θ)/D, D = √(a_x² sin²θ +
    a_y² cos²θ), contact 2 its mirror (a_x² sin θ, a_y² cos θ)/D.  With
    a_x = a_y = r it is the circle.

    Attributes
    ----------
    semi_axes : (float, float)
        (a_x, a_y), each finite and > 0, in the hand's length unit.

    Raises
    ------
    ModelError
        Semi-axes that are not two finite numbers > 0.
    """

    semi_axes: tuple[float, float]

    def __post_init__(self) -> None:
        check_numbers("semi_axes", self.semi_axes, 2, positive=True)
        object.__setattr__(self, "semi_axes", (float(self.semi_axes[0]), float(self.semi_axes[1])))

    @property
    def reference_length(self) -> float:
        """r = √(a_x a_y): the length that normalises moments (M* = M/(r F_nom)); the circle's radius when a_x = a_y."""
        ax, ay = self.semi_axes
        return math.sqrt(ax * ay)

    def lowest_point(self, tilt_deg: float = 0.0) -> float:
        """How far the ellipse reaches below its centre when turned by ψ: √(a_x² sin²ψ + a_y² cos²ψ)."""
        ax, ay = self.semi_axes
        p = math.radians(tilt_deg)
        return math.hypot(ax * math.sin(p), ay * math.cos(p))

    def contact_offsets(self, s1, c1, s2, c2, ops=NUMPY_OPS):
        """Contact points relative to the centre, in the ellipse's own frame (x_o, y_o).

        Parameters
        ----------
        s1, c1, s2, c2 : float or ndarray, shape (...)
            sin and cos of the grasp angle of contact 1 and of contact 2 (both
            θ for a grasp; the object frame, no tilt).

        Returns
        -------
        (x1, y1, x2, y2) : float or ndarray, shape (...)
            P_1 = (−a_x² s1, a_y² c1)/D_1, P_2 = (a_x² s2, a_y² c2)/D_2, lengths.
        """
        ax, ay = self.semi_axes
        ax2, ay2 = ax * ax, ay * ay
        d1 = ops.sqrt(ax2 * s1 * s1 + ay2 * c1 * c1)
        d2 = ops.sqrt(ax2 * s2 * s2 + ay2 * c2 * c2)
        return -ax2 * s1 / d1, ay2 * c1 / d1, ax2 * s2 / d2, ay2 * c2 / d2

    def chord_terms(self, s, c, ops=NUMPY_OPS):
        """(g, gY) of the contact forces (docs/model.md §4): contact 2 at r (X, Y), g = sin θ / X.

        X = a_x² sin θ/(D r), Y = a_y² cos θ/(D r), so g = D r/a_x² (finite and
        > 0 on the closed θ-range) and g Y = (a_y/a_x)² cos θ.  For the circle
        (1, cos θ).
        """
        ax, ay = self.semi_axes
        d = ops.sqrt(ax * ax * s * s + ay * ay * c * c)
        return d * (self.reference_length / (ax * ax)), ((ay / ax) ** 2) * c

    def _local(self, px, py, cx, cy, tilt):
        """p in the ellipse's own frame: relative to the centre c, turned by −ψ (lengths)."""
        dx, dy = px - cx, py - cy
        if tilt is not None:
            sp, cp = tilt
            dx, dy = cp * dx + sp * dy, cp * dy - sp * dx
        return dx, dy

    def _unit(self, px, py, cx, cy, tilt):
        """p in the frame where the ellipse is the unit circle: turned by −ψ about c, divided by the semi-axes."""
        ax, ay = self.semi_axes
        dx, dy = self._local(px, py, cx, cy, tilt)
        return dx / ax, dy / ay

    def link_margin(self, ax, ay, bx, by, cx, cy, ops=NUMPY_OPS, tilt=None, width=0.0, *,
                    rtol=NEWTON_RTOL, max_iter=NEWTON_MAX_ITER, ends=None):
        """How far the link ab of width w stays outside the ellipse centred at c, lengths.

        Width 0 (the default): r (d' − 1).  In the frame where the ellipse is
        the unit circle (turned by −ψ, axes divided by a_x, a_y) the segment's
        distance d' from the centre is a quadratic's minimum over the
        segment's parameter, in closed form; d' ≥ 1 exactly when the segment
        does not enter the open ellipse, so the margin changes sign exactly
        where the link touches it.  For a_x = a_y = r it is dist(ab, c) − r.

        Width w > 0: the link is a capsule (the points within w/2 of ab), and
        the margin is D − w/2 with D the segment's *signed* separation from
        the ellipse: its Euclidean distance (:meth:`segment_distance`) where
        d' ≥ 1, and r (d' − 1) ≤ 0 where the segment enters the ellipse.  Both
        are 0 where d' = 1, so D is continuous, and D − w/2 ≥ 0 exactly when
        the capsule stays out of the open ellipse.

        Parameters
        ----------
        ax, ay, bx, by : float or ndarray, shape (...)
            The segment's end points, palm frame.
        cx, cy : float or ndarray, shape (...)
            The ellipse's centre, palm frame.
        ops : NUMPY_OPS or MATH_OPS
        tilt : (float, float) or None
            (sin ψ, cos ψ) of the ellipse's tilt; None for ψ = 0.
        width : float
            w ≥ 0, the link's width (same length unit).
        rtol, max_iter : float, int
            The tolerance and the iteration cap of the distance's one root
            (:meth:`point_distance`); used only for w > 0.
        ends : (float or ndarray, float or ndarray), optional
            The :meth:`point_distance` of a and of b, if already known (a
            chain of links shares its joints: :meth:`link_margins`).

        Returns
        -------
        float or ndarray, shape (...)
        """
        if width == 0.0:
            return self._entry(self._unit(ax, ay, cx, cy, tilt), self._unit(bx, by, cx, cy, tilt), ops)[1]
        a = self._local(ax, ay, cx, cy, tilt)
        b = self._local(bx, by, cx, cy, tilt)
        if ends is None:
            ends = (self.point_distance(a[0], a[1], ops, rtol=rtol, max_iter=max_iter),
                    self.point_distance(b[0], b[1], ops, rtol=rtol, max_iter=max_iter))
        return self._capsule_margin(a, b, ends, width, ops)

    def _entry(self, ua, ub, ops):
        """(d', r (d' − 1), s) of the segment from ua to ub in the frame where the ellipse is the unit circle.

        d' is the segment's least distance from the centre there, at the
        projection of the centre clipped to the segment, parameter s ∈ [0, 1]
        (the same parameter in every affine frame); d' ≥ 1 exactly when the
        segment does not enter the open ellipse.
        """
        (ux, uy), (vx, vy) = ua, ub
        abx, aby, apx, apy = vx - ux, vy - uy, -ux, -uy
        s = ops.clip((apx * abx + apy * aby) / (abx * abx + aby * aby), 0.0, 1.0)
        dx, dy = apx - s * abx, apy - s * aby
        d = ops.sqrt(dx * dx + dy * dy)
        return d, self.reference_length * (d - 1.0), s

    def _capsule_margin(self, a, b, ends, width, ops, length=None):
        """D − w/2 of the link from a to b (the ellipse's own frame) with the end points' distances ``ends``."""
        ex, ey = self.semi_axes
        d, inside, foot = self._entry((a[0] / ex, a[1] / ey), (b[0] / ex, b[1] / ey), ops)
        dist = self.segment_distance(a, b, ops, ends=ends, length=length, centre_foot=foot)
        return ops.where(d >= 1.0, dist, inside) - 0.5 * width

    def link_margins(self, pts, cx, cy, ops=NUMPY_OPS, tilt=None, width=0.0, *,
                     rtol=NEWTON_RTOL, max_iter=NEWTON_MAX_ITER, lengths=None):
        """:meth:`link_margin` of each link of a chain of points, each point's distance found once.

        Parameters
        ----------
        pts : list of (float or ndarray, float or ndarray)
            The chain's points (x, y), palm frame; link k from point k to k + 1.
        cx, cy, ops, tilt, width, rtol, max_iter
            As for :meth:`link_margin`.
        lengths : sequence of float, optional
            The links' lengths, if known (a finger's link lengths): saves the
            square root of :meth:`segment_distance`.

        Returns
        -------
        list of float or ndarray, shape (...)
            One margin per link, those of :meth:`link_margin` (bit for bit
            without ``lengths``; with them to rounding).
        """
        if width == 0.0:  # each point in the unit-circle frame once (a joint is the end of two links)
            unit = [self._unit(x, y, cx, cy, tilt) for x, y in pts]
            return [self._entry(unit[k], unit[k + 1], ops)[1] for k in range(len(pts) - 1)]
        local = [self._local(x, y, cx, cy, tilt) for x, y in pts]  # each point turned and its distance found once
        dist = [self.point_distance(u, v, ops, rtol=rtol, max_iter=max_iter) for u, v in local]
        return [self._capsule_margin(local[k], local[k + 1], (dist[k], dist[k + 1]), width, ops,
                                     None if lengths is None else lengths[k]) for k in range(len(pts) - 1)]

    def point_distance(self, x, y, ops=NUMPY_OPS, *, rtol=NEWTON_RTOL, max_iter=NEWTON_MAX_ITER):
        """The distance of the point (x, y) of the ellipse's own frame from the ellipse, lengths (0 inside).

        The nearest boundary point of (x, y) (taken with x, y ≥ 0, by symmetry)
        is q = (a_x² x/(t + a_x²), a_y² y/(t + a_y²)) with t ≥ 0 the root of
        S(t) = 1, where

            S(t) = w_x² + w_y²,   w_x = a_x x/(t + a_x²),   w_y = a_y y/(t + a_y²)

        (the normal of the ellipse at q points at (x, y)).  Newton's method
        runs on Φ(t) = S(t)^(−1/2) − 1 rather than on S − 1: Φ is increasing
        and *concave* for t > −min(a_x², a_y²) (1 + Φ is the power mean of
        order −2 of the u_i = (t + a_i²)/(a_i x_i), affine in t), and exactly
        linear for a circle, so a step from any t lands at or below the root
        and every later step climbs to it monotonically and quadratically; on
        the nearly linear Φ of a moderate ellipse that takes three or four
        steps.  The step is −Φ/Φ' = S (√S − 1) / (w_x²/(t + a_x²) + w_y²/(t +
        a_y²)).  With g = √(a_x² x² + a_y² y²) the root lies in [g − max(a_x²,
        a_y²), g − min(a_x², a_y²)]; the start is the middle of that interval
        (or 0).  The distance is then |(x, y) − q| = t √((x/(t + a_x²))² +
        (y/(t + a_y²))²), accurate near the boundary too.

        Parameters
        ----------
        x, y : float or ndarray, shape (...)
            The point, relative to the centre, along x_o and y_o.
        ops : NUMPY_OPS or MATH_OPS
        rtol : float
            A point stops after its first Newton step ≤ rtol (t + min(a_x²,
            a_y²)) (the error after it is then of order rtol² of that size).
            After the first step every step climbs, so a step that is not
            positive — rounding noise at the root, of either sign — stops the
            point too: no point cycles in its last bits.  The first two steps
            are taken by every point; each point of an array then takes the
            steps it would take alone, so floats and arrays give the same
            bits.
        max_iter : int
            At most this many steps (values below 2 count as 2; the default
            is never reached in double precision: tests/test_point_distance.py
            finds every point converged within 20 steps for semi-axis ratios
            up to 1000, and 22 at 10⁸).

        Returns
        -------
        float or ndarray, shape (...)
            The distance; 0 for a point inside or on the ellipse (t stays 0);
            nan where x or y is nan.
        """
        ex, ey = self.semi_axes
        ex2, ey2 = ex * ex, ey * ey
        small = min(ex2, ey2)
        x, y = ops.abs(x), ops.abs(y)
        gx, gy = ex * x, ey * y
        t = ops.maximum(ops.sqrt(gx * gx + gy * gy) - 0.5 * (ex2 + ey2), 0.0)
        active = None
        for k in range(max(int(max_iter), 2)):
            sx, sy = t + ex2, t + ey2
            wx, wy = gx / sx, gy / sy
            wx2, wy2 = wx * wx, wy * wy
            sq = wx2 + wy2
            # + TINY: the centre's step is −0/TINY = −0, not 0/0 (TINY leaves every other sum as it is)
            step = sq * (ops.sqrt(sq) - 1.0) / (wx2 / sx + wy2 / sy + _TINY)
            new = ops.maximum(t + step, 0.0)
            if k == 0:  # every point takes the first two steps (the first may go down, to the root or below)
                t = new
                continue
            # every later step climbs (Φ concave), so a step that does not (rounding noise at the root) stops
            moved = step > rtol * (new + small)
            if active is None:
                t, active = new, moved
            else:
                t = ops.where(active, new, t)  # a point that has stopped keeps its t: floats and arrays step alike
                active = ops.logical_and(active, moved)
            if ops.none_true(active):
                break
        qx, qy = x / (t + ex2), y / (t + ey2)
        return t * ops.sqrt(qx * qx + qy * qy)

    def segment_distance(self, a, b, ops=NUMPY_OPS, *, rtol=NEWTON_RTOL, max_iter=NEWTON_MAX_ITER, ends=None,
                         length=None, centre_foot=None):
        """The distance of the segment ab of the ellipse's own frame from the ellipse, lengths, where they are apart.

        The distance of a point of the segment from the (convex) ellipse is a
        convex function of the segment's parameter, so its least value on the
        segment is either at an end point (:meth:`point_distance`) or where
        the segment's nearest point is interior, and then the nearest points
        are along the segment's normal n' (pointing from the centre's side to
        the line): there the distance is the line's, n'·a − h(n'), with h(n) =
        √(a_x² n_x² + a_y² n_y²) the ellipse's support function, attained at
        the support point q = (a_x² n'_x, a_y² n'_y)/h(n') whose foot on the
        line is a + s (b − a).  So the distance is the least of the two
        end-point distances and, when the line misses the ellipse (n'·a −
        h(n') > 0) and 0 ≤ s ≤ 1, the line's distance.  When the line meets
        the ellipse (n'·a − h(n') ≤ 0) the segment is as far as its end
        nearer the chord — unless the centre's foot in the frame where the
        ellipse is the unit circle (where the chord is centred) is interior to
        the segment: then the segment enters the ellipse, or touches it (the
        tangent case, exactly or by rounding), and the distance is 0.

        In terms of d = b − a and L = |d|: n = (−d_y, d_x)/L, σ = L n·a =
        d_x a_y − d_y a_x, n' = sign(σ) n, L h(n') = H = √(a_x² d_y² + a_y²
        d_x²); the line's distance is (|σ| − H)/L and s L² = q·d − a·d =
        sign(σ) (a_y² − a_x²) d_x d_y / H − a·d.

        Parameters
        ----------
        a, b : (float or ndarray, float or ndarray)
            The end points (x, y) relative to the centre, along x_o and y_o,
            each coordinate of shape (...), a ≠ b.
        ops : NUMPY_OPS or MATH_OPS
        rtol, max_iter : float, int
            For :meth:`point_distance`.
        ends : (float or ndarray, float or ndarray), optional
            The :meth:`point_distance` of a and of b, if already known.
        length : float, optional
            L = |b − a| if known (a link's length), else computed.
        centre_foot : float or ndarray, shape (...), optional
            The parameter in [0, 1] of the centre's projection on the segment
            in the unit-circle frame, clipped (:meth:`link_margin` has it),
            else computed.

        Returns
        -------
        float or ndarray, shape (...)
            The distance where the segment misses the ellipse; a number
            ≥ 0 that means nothing where it enters it (:meth:`link_margin`
            selects).
        """
        ex, ey = self.semi_axes
        (ax, ay), (bx, by) = a, b
        if ends is None:
            ends = (self.point_distance(ax, ay, ops, rtol=rtol, max_iter=max_iter),
                    self.point_distance(bx, by, ops, rtol=rtol, max_iter=max_iter))
        da, db = ends
        dx, dy = bx - ax, by - ay
        if length is None:
            length = ops.sqrt(dx * dx + dy * dy)
        sigma = dx * ay - dy * ax
        big_h = ops.sqrt((ex * ex) * (dy * dy) + (ey * ey) * (dx * dx))
        sign = ops.where(sigma < 0.0, -1.0, 1.0)
        line = (ops.abs(sigma) - big_h) / length
        s_l2 = ((ey * ey - ex * ex) * (dx * dy)) * sign / big_h - (ax * dx + ay * dy)
        interior = ops.logical_and(line > 0.0, ops.logical_and(s_l2 >= 0.0, s_l2 <= length * length))
        if centre_foot is None:
            centre_foot = self._entry((ax / ex, ay / ey), (bx / ex, by / ey), ops)[2]
        touching = ops.logical_and(line <= 0.0, ops.logical_and(centre_foot > 0.0, centre_foot < 1.0))
        return ops.minimum(ops.minimum(da, db), ops.where(interior, line, ops.where(touching, 0.0, _INF)))

    def arrival_margin(self, jx, jy, px, py, cx, cy, length, ops=NUMPY_OPS, tilt=None):
        """How a link ending at the contact P arrives: r (J − P)·n / length, n the outward unit normal at P.

        ≥ 0 exactly when J lies on the outer side of the tangent line at P, so
        that the link (the ellipse being convex) meets the object at P only.
        The normal is the gradient of the ellipse's implicit function at P.
        """
        ax, ay = self.semi_axes
        ux, uy = self._unit(px, py, cx, cy, tilt)
        gx, gy = ux / ax, uy / ay  # the gradient in the ellipse's frame (up to a factor 2)
        if tilt is not None:
            sp, cp = tilt
            gx, gy = cp * gx - sp * gy, sp * gx + cp * gy
        norm = ops.sqrt(gx * gx + gy * gy)
        return self.reference_length * ((jx - px) * gx + (jy - py) * gy) / (norm * length)


SHAPES = ("circle", "ellipse")
"""The object shapes (``[object] shape``)."""


def as_shape(shape_or_radius, name: str = "radius"):
    """The object's shape from a shape or a radius.

    Parameters
    ----------
    shape_or_radius : Circle, Ellipse or float
        A shape is returned as is; a number r > 0 gives ``Circle(r)``.
    name : str
        The argument's name in the error message.

    Returns
    -------
    Circle or Ellipse

    Raises
    ------
    ModelError
        Anything else (a bool, a non-finite or non-positive radius), naming ``name``.
    """
    if isinstance(shape_or_radius, (Circle, Ellipse)):
        return shape_or_radius
    if isinstance(shape_or_radius, bool):
        raise ModelError(f"{name} must be a number > 0 or a shape (got {shown(shape_or_radius)})")
    try:
        return Circle(shape_or_radius)
    except ModelError:
        raise ModelError(f"{name} must be a number > 0 or a shape (got {shown(shape_or_radius)})") from None
