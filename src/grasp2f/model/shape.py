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

from ..checks import check_numbers, shown
from ..errors import ModelError
from .ops import NUMPY_OPS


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

    def link_margin(self, ax, ay, bx, by, cx, cy, ops=NUMPY_OPS, tilt=None):
        """How far the segment ab stays outside the shape centred at c: dist(ab, c) − r.

        Continuous, ≥ 0 exactly when the segment does not enter the open disc.
        Float or array inputs of one shape (...); ``ops`` as in
        :mod:`grasp2f.model.ops`.
        """
        abx, aby, apx, apy = bx - ax, by - ay, cx - ax, cy - ay
        s = ops.clip((apx * abx + apy * aby) / (abx * abx + aby * aby), 0.0, 1.0)
        dx, dy = apx - s * abx, apy - s * aby
        return ops.sqrt(dx * dx + dy * dy) - self.radius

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

    def _unit(self, px, py, cx, cy, tilt):
        """p in the frame where the ellipse is the unit circle: turned by −ψ about c, divided by the semi-axes."""
        ax, ay = self.semi_axes
        dx, dy = px - cx, py - cy
        if tilt is not None:
            sp, cp = tilt
            dx, dy = cp * dx + sp * dy, cp * dy - sp * dx
        return dx / ax, dy / ay

    def link_margin(self, ax, ay, bx, by, cx, cy, ops=NUMPY_OPS, tilt=None):
        """How far the segment ab stays outside the ellipse centred at c: r (d' − 1), lengths.

        In the frame where the ellipse is the unit circle (turned by −ψ, axes
        divided by a_x, a_y) the segment's distance d' from the centre is a
        quadratic's minimum over the segment's parameter, in closed form;
        d' ≥ 1 exactly when the segment does not enter the open ellipse, so
        the margin changes sign exactly where the link touches it.  For
        a_x = a_y = r it is dist(ab, c) − r.
        """
        ux, uy = self._unit(ax, ay, cx, cy, tilt)
        vx, vy = self._unit(bx, by, cx, cy, tilt)
        abx, aby, apx, apy = vx - ux, vy - uy, -ux, -uy
        s = ops.clip((apx * abx + apy * aby) / (abx * abx + aby * aby), 0.0, 1.0)
        dx, dy = apx - s * abx, apy - s * aby
        return self.reference_length * (ops.sqrt(dx * dx + dy * dy) - 1.0)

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
