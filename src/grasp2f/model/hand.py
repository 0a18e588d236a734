"""The hand: a palm and two fingers, and where the object sits (thesis Fig. 3.10).

Palm frame: origin midway between the finger base joints, x_p toward the
base of finger 2, y_p out of the palm; bases at (∓a/2, 0); the object centre
at (0, h); ψ is the angle from x_p to x_o.
"""

from __future__ import annotations

__all__ = ["Hand", "JOINTS", "check_hand"]

from dataclasses import dataclass

from ..checks import check_bool, check_numbers, shown
from ..errors import ModelError

JOINTS = (1, 2, 4, 5)
"""Joint numbers (thesis Fig. 3.10) in the order of every joint-indexed array."""


@dataclass(frozen=True)
class Hand:
    """A planar gripper with two two-link fingers (thesis Fig. 3.10).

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
        above the palm, fingers apart; :mod:`grasp2f.clearance`).  False is
        the thesis's model, literally.

    Raises
    ------
    ModelError
        A size that is not a finite number > 0, a tilt that is not finite, or
        knuckles other than "out"/"in", or a clearance that is not a bool (a
        config's values are checked the same way before they get here, with
        the field named).
    """

    palm_width: float
    object_height: float
    finger1: tuple[float, float]
    finger2: tuple[float, float]
    tilt_deg: float = 0.0
    knuckles: str = "out"
    clearance: bool = True

    def __post_init__(self) -> None:
        if not (isinstance(self.knuckles, str) and self.knuckles in ("out", "in")):
            raise ModelError(f"knuckles must be 'out' or 'in' (got {shown(self.knuckles)})")
        check_bool(self.clearance, "clearance")
        check_numbers("palm_width", (self.palm_width,), 1, positive=True)
        check_numbers("object_height", (self.object_height,), 1, positive=True)
        check_numbers("finger1", self.finger1, 2, positive=True)
        check_numbers("finger2", self.finger2, 2, positive=True)
        check_numbers("tilt_deg", (self.tilt_deg,), 1)

    @property
    def knuckle_sign(self) -> int:
        """S of Eqs. (3.168)–(3.169): −1 for knuckles out, +1 for in."""
        return -1 if self.knuckles == "out" else 1


def check_hand(hand, name: str = "hand") -> Hand:
    """``hand`` when it is a :class:`Hand`, else :class:`ModelError`."""
    if isinstance(hand, Hand):
        return hand
    raise ModelError(f"{name} must be a grasp2f.Hand (got {type(hand).__name__}: {shown(hand)})")
