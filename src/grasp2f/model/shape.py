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

Today's shape is the thesis's circle (:class:`Circle`).  A new shape is a new
class here with the same methods; nothing else in the model reads a radius.
"""

from __future__ import annotations

__all__ = ["Circle"]

from dataclasses import dataclass

from ..checks import check_numbers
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

    def contact_offsets(self, s1, c1, s2, c2):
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

    def link_margin(self, ax, ay, bx, by, cx, cy, ops=NUMPY_OPS):
        """How far the segment ab stays outside the shape centred at c: dist(ab, c) − r.

        Continuous, ≥ 0 exactly when the segment does not enter the open disc.
        Float or array inputs of one shape (...); ``ops`` as in
        :mod:`grasp2f.model.ops`.
        """
        abx, aby, apx, apy = bx - ax, by - ay, cx - ax, cy - ay
        s = ops.clip((apx * abx + apy * aby) / (abx * abx + aby * aby), 0.0, 1.0)
        dx, dy = apx - s * abx, apy - s * aby
        return ops.sqrt(dx * dx + dy * dy) - self.radius

    def arrival_margin(self, jx, jy, px, py, cx, cy, length):
        """How a link ending at the contact P arrives: (J − P)·(P − C) / length = r cos γ.

        γ is the angle between the link (tip to joint J) and the outward normal
        at P.  ≥ 0 exactly when J lies on the outer side of the tangent line at
        P, so that the link (the disc being convex) meets the object at P only.
        """
        return ((jx - px) * (px - cx) + (jy - py) * (py - cy)) / length
