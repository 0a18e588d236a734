"""The hand: a palm and two fingers, and where the object sits (thesis Fig. 3.10).

Palm frame: origin midway between the finger base joints, x_p toward the
base of finger 2, y_p out of the palm; bases at (∓a/2, 0); the object centre
at (0, h); ψ is the angle from x_p to x_o.
"""

from __future__ import annotations

__all__ = ["Hand", "JOINTS", "finger_joints", "check_hand"]

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from ..checks import check_bool, check_numbers, shown
from ..errors import ModelError

JOINTS = (1, 2, 4, 5)
"""Joint numbers (thesis Fig. 3.10) of the thesis's hand, two two-link fingers: :attr:`Hand.joints` of
every two-link hand, the order of its joint-indexed arrays."""


def finger_joints(finger: int, links: int) -> tuple[int, ...]:
    """Joint numbers of finger 1 (1, 2, 3) or 2 (4, 5, 6) with ``links`` links, base joint first."""
    first = 1 if finger == 1 else 4
    return tuple(range(first, first + links))


@dataclass(frozen=True)
class Hand:
    """A planar gripper with two fingers of two or three links each (thesis Fig. 3.10, and §6.3's three-link finger).

    Every number is checked and stored as a Python float (sequences as tuples of floats).

    Attributes
    ----------
    palm_width : float
        a > 0, distance between the finger base joints; bases at (∓a/2, 0) in
        the palm frame.
    object_height : float
        h, height of the object centre above the palm (palm frame y_p).
    finger1, finger2 : tuple of float
        Link lengths > 0, base link first: (l_i1, l_i2) of a two-link finger,
        (l_i1, l_i2, l_i3) of a three-link one.  Finger 1's joints are 1, 2
        (and 3), finger 2's 4, 5 (and 6): :attr:`joints`.
    tilt_deg : float
        ψ, angle from x_p to the object x_o-axis (the contact chord),
        counter-clockwise, degrees.
    knuckles : {"out", "in"}
        Inverse-kinematics branch: "out" is S = −1 (preferred), "in" is
        S = +1 in Eqs. (3.168)–(3.169).
    clearance : bool
        Impose the clearance family (links outside the object, middle joints
        above the palm, fingers apart; :mod:`grasp2f.model.clearance`).  False
        is the thesis's model, literally.
    object_offset : float
        e, the x_p of the object centre: the centre is at (e, h) in the palm
        frame (default 0, the thesis's centred object); finite.
    tip_radius : float or (float, float)
        ρ ≥ 0 of the fingertip disc of finger 1 and 2 (one number: both), in
        the lengths of the hand.  The disc touches the object at the contact
        point P; its centre T = P + ρ n (n the outward normal at P) is what the
        distal link reaches.  Default 0: a point fingertip.  Stored as a pair.
    joint_limits_deg : tuple of 4 (lo, hi) pairs, or None
        Limits on the joint angles φ1, φ2, φ4, φ5 as :func:`grasp2f.evaluate`
        reports them (degrees in (−180, 180]; φ1, φ4 from x_p, φ2, φ5
        relative to the first link), −180 ≤ lo ≤ hi ≤ 180 each.  None (the
        default): no joint-limit rows.  Stored as a tuple of tuples.
        One pair per joint of :attr:`joints`, in that order (φ3, φ6 of a
        three-link finger relative to its second link).
    posture_deg : float or (float, float)
        γ of a three-link finger: the angle from the inward contact normal û_n
        to its distal link (from the distal joint to the tip), degrees,
        counter-clockwise for finger 1 and clockwise for finger 2, so a
        mirrored hand has mirrored postures (one number: both fingers;
        default 0, the distal link along the normal).  Finite, in
        [−180, 180]; unused by a two-link finger.  Stored as a pair.
    link_width : float or (float, float)
        w ≥ 0 of the links of finger 1 and 2 (one number: both), in the
        lengths of the hand: each link is a capsule, the points within w/2 of
        its segment (:mod:`grasp2f.model.clearance`).  Default 0: segments, the
        thesis's links.  Stored as a pair.

    Raises
    ------
    ModelError
        A size that is not a finite number > 0, a tilt or offset that is not
        finite, knuckles other than "out"/"in", a clearance that is not a
        bool, a tip radius or link width that is not finite and ≥ 0, a finger of other than
        2 or 3 links, a posture outside [−180, 180], or joint limits that
        are not one pair −180 ≤ lo ≤ hi ≤ 180 per joint (a config's values are checked
        the same way before they get here, with the field named).
    """

    palm_width: float
    object_height: float
    finger1: tuple[float, ...]
    finger2: tuple[float, ...]
    tilt_deg: float = 0.0
    knuckles: str = "out"
    clearance: bool = True
    object_offset: float = 0.0
    tip_radius: tuple[float, float] = (0.0, 0.0)
    joint_limits_deg: tuple[tuple[float, float], ...] | None = None
    posture_deg: tuple[float, float] = (0.0, 0.0)
    link_width: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if not (isinstance(self.knuckles, str) and self.knuckles in ("out", "in")):
            raise ModelError(f"knuckles must be 'out' or 'in' (got {shown(self.knuckles)})")
        check_bool(self.clearance, "clearance")
        check_numbers("palm_width", (self.palm_width,), 1, positive=True)
        check_numbers("object_height", (self.object_height,), 1, positive=True)
        for name in ("finger1", "finger2"):
            links = getattr(self, name)
            check_numbers(name, links, 3 if _length(links) == 3 else 2, positive=True)
        check_numbers("tilt_deg", (self.tilt_deg,), 1)
        check_numbers("object_offset", (self.object_offset,), 1)
        for name in ("palm_width", "object_height", "tilt_deg", "object_offset"):  # Python floats, as Load stores
            object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, "finger1", tuple(float(v) for v in self.finger1))
        object.__setattr__(self, "finger2", tuple(float(v) for v in self.finger2))
        tips: Any = self.tip_radius
        if _is_number(tips):
            tips = (tips, tips)
        check_numbers("tip_radius", tips, 2, nonnegative=True)
        object.__setattr__(self, "tip_radius", (float(tips[0]), float(tips[1])))
        widths: Any = self.link_width
        if _is_number(widths):
            widths = (widths, widths)
        check_numbers("link_width", widths, 2, nonnegative=True)
        object.__setattr__(self, "link_width", (float(widths[0]), float(widths[1])))
        posture: Any = self.posture_deg
        if _is_number(posture):
            posture = (posture, posture)
        check_numbers("posture_deg", posture, 2)
        if not all(-180.0 <= float(v) <= 180.0 for v in posture):
            raise ModelError(f"posture_deg must be in [-180, 180] degrees (got {shown(self.posture_deg)})")
        object.__setattr__(self, "posture_deg", (float(posture[0]), float(posture[1])))
        if self.joint_limits_deg is not None:
            object.__setattr__(self, "joint_limits_deg", _joint_limits(self.joint_limits_deg, self.joints))

    @cached_property
    def joints(self) -> tuple[int, ...]:
        """Joint numbers in the order of every joint-indexed array: 1, 2 (3) of finger 1, then 4, 5 (6).

        (1, 2, 4, 5) for two two-link fingers (:data:`JOINTS`), the thesis's numbering.
        """
        return finger_joints(1, len(self.finger1)) + finger_joints(2, len(self.finger2))

    @property
    def three_link(self) -> bool:
        """Some finger has three links."""
        return len(self.finger1) == 3 or len(self.finger2) == 3

    @cached_property
    def posture_trig(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(cos γ, sin γ) of each finger's posture (a frozen hand's constants, computed once)."""
        g1, g2 = (math.radians(v) for v in self.posture_deg)
        return (math.cos(g1), math.sin(g1)), (math.cos(g2), math.sin(g2))

    @cached_property
    def plain(self) -> bool:
        """Two-link fingers, no object offset and point fingertips: the thesis's placement (the fast paths skip
        the extras)."""
        return self.object_offset == 0.0 and self.tip_radius == (0.0, 0.0) and not self.three_link

    @cached_property
    def tilt_trig(self) -> tuple[float, float] | None:
        """(sin ψ, cos ψ) of the tilt, None when ψ = 0 (a frozen hand's constant, computed once)."""
        psi = math.radians(self.tilt_deg)
        return None if psi == 0.0 else (math.sin(psi), math.cos(psi))

    @property
    def knuckle_sign(self) -> int:
        """S of Eqs. (3.168)–(3.169): −1 for knuckles out, +1 for in."""
        return -1 if self.knuckles == "out" else 1


def check_hand(hand, name: str = "hand") -> Hand:
    """``hand`` when it is a :class:`Hand`, else :class:`ModelError`."""
    if isinstance(hand, Hand):
        return hand
    raise ModelError(f"{name} must be a grasp2f.Hand (got {type(hand).__name__}: {shown(hand)})")


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _length(v) -> int:
    try:
        return len(v)
    except TypeError:
        return 0


def _joint_limits(limits, joints: tuple[int, ...]) -> tuple[tuple[float, float], ...]:
    """``limits`` as one (lo, hi) float pair per joint, −180 ≤ lo ≤ hi ≤ 180, else :class:`ModelError`."""
    try:
        pairs = [tuple(p) for p in limits]
    except TypeError:
        pairs = []
    if len(pairs) != len(joints):
        raise ModelError(f"joint_limits_deg must be {len(joints)} [lo, hi] pairs, one per joint "
                         f"{', '.join(map(str, joints))} (got {shown(limits)})")
    out = []
    for j, p in zip(joints, pairs):
        check_numbers(f"joint_limits_deg (joint {j})", p, 2)
        lo, hi = float(p[0]), float(p[1])
        if not -180.0 <= lo <= hi <= 180.0:
            raise ModelError(f"joint_limits_deg (joint {j}) must be [lo, hi] with -180 <= lo <= hi <= 180 "
                             f"degrees (got {shown(list(p))})")
        out.append((lo, hi))
    return tuple(out)
