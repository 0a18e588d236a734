"""The hand: a palm and two fingers, and where the object sits (thesis Fig. 3.10).

Palm frame: origin midway between the finger base joints, x_p toward the
base of finger 2, y_p out of the palm; bases at (∓a/2, 0); the object centre
at (0, h); ψ is the angle from x_p to x_o.
"""

from __future__ import annotations

__all__ = ["Hand", "JOINTS", "check_hand"]

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from ..checks import check_bool, check_numbers, shown
from ..errors import ModelError

JOINTS = (1, 2, 4, 5)
"""Joint numbers (thesis Fig. 3.10) in the order of every joint-indexed array."""


@dataclass(frozen=True)
class Hand:
    """A planar gripper with two two-link fingers (thesis Fig. 3.10).

    Every number is checked and stored as a Python float (sequences as tuples of floats).

    Attributes
    ----------
    palm_width : float
        a > 0, distance between the finger base joints; bases at (∓a/2, 0) in
        the palm frame.
    object_height : float
        h, height of the object centre above the palm (palm frame y_p).
    finger1, finger2 : tuple of float
        Link lengths (l_i1, l_i2) > 0 of finger 1 (joints 1, 2) and finger 2
        (joints 4, 5).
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

    Raises
    ------
    ModelError
        A size that is not a finite number > 0, a tilt or offset that is not
        finite, knuckles other than "out"/"in", a clearance that is not a
        bool, a tip radius that is not finite and ≥ 0, or joint limits that
        are not 4 pairs −180 ≤ lo ≤ hi ≤ 180 (a config's values are checked
        the same way before they get here, with the field named).
    """

    palm_width: float
    object_height: float
    finger1: tuple[float, float]
    finger2: tuple[float, float]
    tilt_deg: float = 0.0
    knuckles: str = "out"
    clearance: bool = True
    object_offset: float = 0.0
    tip_radius: tuple[float, float] = (0.0, 0.0)
    joint_limits_deg: tuple[tuple[float, float], ...] | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.knuckles, str) and self.knuckles in ("out", "in")):
            raise ModelError(f"knuckles must be 'out' or 'in' (got {shown(self.knuckles)})")
        check_bool(self.clearance, "clearance")
        check_numbers("palm_width", (self.palm_width,), 1, positive=True)
        check_numbers("object_height", (self.object_height,), 1, positive=True)
        check_numbers("finger1", self.finger1, 2, positive=True)
        check_numbers("finger2", self.finger2, 2, positive=True)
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
        if self.joint_limits_deg is not None:
            object.__setattr__(self, "joint_limits_deg", _joint_limits(self.joint_limits_deg))

    @cached_property
    def plain(self) -> bool:
        """No object offset and point fingertips: the thesis's placement (the fast paths skip the extras)."""
        return self.object_offset == 0.0 and self.tip_radius == (0.0, 0.0)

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


def _joint_limits(limits) -> tuple[tuple[float, float], ...]:
    """``limits`` as 4 (lo, hi) float pairs, −180 ≤ lo ≤ hi ≤ 180, else :class:`ModelError`."""
    try:
        pairs = [tuple(p) for p in limits]
    except TypeError:
        pairs = []
    if len(pairs) != len(JOINTS):
        raise ModelError(f"joint_limits_deg must be {len(JOINTS)} [lo, hi] pairs, one per joint "
                         f"{', '.join(map(str, JOINTS))} (got {shown(limits)})")
    out = []
    for j, p in zip(JOINTS, pairs):
        check_numbers(f"joint_limits_deg (joint {j})", p, 2)
        lo, hi = float(p[0]), float(p[1])
        if not -180.0 <= lo <= hi <= 180.0:
            raise ModelError(f"joint_limits_deg (joint {j}) must be [lo, hi] with -180 <= lo <= hi <= 180 "
                             f"degrees (got {shown(list(p))})")
        out.append((lo, hi))
    return tuple(out)
