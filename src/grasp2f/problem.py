"""The numeric description of a grasp problem, in the thesis's normalised form.

Everything the numeric core needs lives in these frozen dataclasses; the
pydantic models in :mod:`grasp2f.config` validate a TOML file and build them.
All forces are divided by the nominal load magnitude F_nom (SPEC §2):
λ' = λ/F_nom, C'_n,max = C_n,max/F_nom (4.15), τ'_max = τ_max/(a F_nom) (4.26),
M* = M/(r F_nom) (5.27).  Lengths are in any one consistent unit.
"""

from __future__ import annotations

__all__ = ["JOINTS", "Hand", "GraspProblem", "Load", "NOMINAL_LOAD", "THETA_EDGE_DEG", "VERDICT_RTOL", "as_problem",
           "check_grasp_angle", "check_count"]

from dataclasses import dataclass
from functools import cached_property

from .errors import ModelError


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
        knuckles other than "out"/"in" (a config's values are checked the same
        way before they get here, with the field named).
    """

    palm_width: float
    object_height: float
    finger1: tuple[float, float]
    finger2: tuple[float, float]
    tilt_deg: float = 0.0
    knuckles: str = "out"
    clearance: bool = True

    def __post_init__(self) -> None:
        if self.knuckles not in ("out", "in"):
            raise ModelError(f"knuckles must be 'out' or 'in' (got {self.knuckles!r})")
        _check_numbers("palm_width", (self.palm_width,), 1, positive=True)
        _check_numbers("object_height", (self.object_height,), 1, positive=True)
        _check_numbers("finger1", self.finger1, 2, positive=True)
        _check_numbers("finger2", self.finger2, 2, positive=True)
        _check_numbers("tilt_deg", (self.tilt_deg,), 1)

    @property
    def knuckle_sign(self) -> int:
        """S of Eqs. (3.168)–(3.169): −1 for knuckles out, +1 for in."""
        return -1 if self.knuckles == "out" else 1


@dataclass(frozen=True)
class GraspProblem:
    """Object, hand and limits: everything but the grasp and the load.

    Attributes
    ----------
    radius : float
        r > 0, cylinder radius (same length unit as the hand).
    friction : tuple of float
        (μ1, μ2) ≥ 0, Coulomb coefficient at each contact, Eq. (4.1).
    crush : tuple of float or None
        (C'_n,max,1, C'_n,max,2) > 0, normalised crush limit per contact,
        Eq. (4.15); None: no crush constraint.
    torque : tuple of float or None
        (τ'_max,1, τ'_max,2, τ'_max,4, τ'_max,5) > 0, normalised joint torque
        limits, Eq. (4.26); two-sided |τ'_j| ≤ τ'_max,j.  Needs a hand.
    hand : Hand or None
        The gripper; None: no reach or torque constraints.

    Raises
    ------
    ModelError
        A radius or limit that is not a finite number > 0 (an infinite limit
        is None), a friction coefficient that is not finite and ≥ 0, or a
        torque limit without a hand.
    """

    radius: float
    friction: tuple[float, float] = (1.0, 1.0)
    crush: tuple[float, float] | None = None
    torque: tuple[float, float, float, float] | None = None
    hand: Hand | None = None

    def __post_init__(self) -> None:
        _check_numbers("radius", (self.radius,), 1, positive=True)
        _check_numbers("friction", self.friction, 2, nonnegative=True)
        if self.crush is not None:
            _check_numbers("crush", self.crush, 2, positive=True, none_ok=True)
        if self.torque is not None:
            _check_numbers("torque", self.torque, 4, positive=True, none_ok=True)
        if self.torque is not None and self.hand is None:
            raise ModelError("a torque limit needs a hand (joint torques depend on the finger pose)")

    @cached_property
    def rows(self):
        """The problem's load rows (:func:`grasp2f.constraints.row_table`), built on first use.

        A GraspProblem is frozen, so its rows never change: every analysis
        of this problem reads this one table.
        """
        from .constraints import row_table

        return row_table(self)


@dataclass(frozen=True)
class Load:
    """An external load on the object, normalised by the nominal magnitude.

    Attributes
    ----------
    angle_deg : float
        α, counter-clockwise from +y_o to the force: F_ext = F(−sin α, cos α).
    force : float
        F* = F/F_nom ≥ 0, Eq. (5.5).
    moment : float
        M* = M/(r F_nom), Eq. (5.27); counter-clockwise positive about z_o.
    """

    angle_deg: float = 180.0
    force: float = 1.0
    moment: float = 0.0



def _check_numbers(name: str, values, n: int, *, positive: bool = False, nonnegative: bool = False,
                   none_ok: bool = False) -> None:
    """Raise :class:`ModelError` unless ``values`` is ``n`` finite numbers (> 0 or ≥ 0 when asked)."""
    import math

    try:
        ok = len(values) == n and all(not isinstance(v, bool) and math.isfinite(float(v)) for v in values)
    except (TypeError, ValueError, OverflowError):
        ok = False
    if ok and positive:
        ok = all(float(v) > 0.0 for v in values)
    if ok and nonnegative:
        ok = all(float(v) >= 0.0 for v in values)
    if not ok:
        what = "a number" if n == 1 else f"{n} numbers"
        sign = " > 0" if positive else " ≥ 0" if nonnegative else ""
        shown = values[0] if n == 1 and isinstance(values, tuple) and len(values) == 1 else values
        raise ModelError(f"{name} must be {what}, finite{sign}{' (None: no limit)' if none_ok else ''} "
                         f"(got {shown!r})")


NOMINAL_LOAD = Load()
"""The thesis's nominal load: α = 180°, F* = 1, M* = 0 (Ch. IV)."""



JOINTS = (1, 2, 4, 5)
"""Joint numbers (thesis Fig. 3.10) in the order of every joint-indexed array."""

THETA_EDGE_DEG = 1e-9
"""How close to the singular ends θ = 0°, 180° a grasp angle may be, degrees.

The model divides by sin θ (Eq. 3.39): every command accepts θ in
[1e-9°, 180° − 1e-9°], where sin θ ≥ 1.7e-11 and every margin is evaluated
to full precision, and rejects anything closer (``feasible`` searches the
same closed interval and reports a set that reaches it as reaching 0°/180°).
"""


VERDICT_RTOL = 1e-15
"""Rounding allowance of a holds/fails verdict computed from a sum of terms (tolerance, withstand).

A margin counts as holding when it is ≥ −VERDICT_RTOL × (the sum of the sizes of
the terms it is made of): a few units in the last place, so that the verdicts of
``tolerance`` and ``withstand`` differ from ``evaluate``'s exact sign only where a
margin is zero to rounding (at a boundary, within ~1e-14° of an endpoint).
"""


def check_grasp_angle(angle_deg, name: str = "angle_deg") -> None:
    """Raise :class:`ModelError` unless every θ is finite and within the edge bound.

    Parameters
    ----------
    angle_deg : float or array_like
        Grasp angle(s) θ in degrees.
    name : str
        The argument's name, for the message.
    """
    import numpy as np

    a = np.asarray(angle_deg, float)
    bad = ~np.isfinite(a) | (a < THETA_EDGE_DEG) | (a > 180.0 - THETA_EDGE_DEG)
    if np.any(bad):
        v = float(a[bad].flat[0]) if a.ndim else float(a)
        raise ModelError(f"{name} must be a grasp angle θ in [{THETA_EDGE_DEG:g}°, 180° − {THETA_EDGE_DEG:g}°] "
                         f"(the model is singular at 0° and 180°; got {v!r})")


def check_count(value, name: str, minimum: int = 1) -> int:
    """``value`` as an int ≥ ``minimum`` (bools and floats refused), else :class:`ModelError` naming ``name``."""
    import operator

    try:
        n = operator.index(value)
    except TypeError:
        raise ModelError(f"{name} must be an integer ≥ {minimum} (got {value!r})") from None
    if isinstance(value, bool) or n < minimum:
        raise ModelError(f"{name} must be an integer ≥ {minimum} (got {value!r})")
    return n


def as_problem(obj) -> GraspProblem:
    """The GraspProblem of ``obj``: itself, or the ``.problem`` of a Spec."""
    if isinstance(obj, GraspProblem):
        return obj
    p = getattr(obj, "problem", None)
    if isinstance(p, GraspProblem):
        return p
    raise ModelError(f"expected a GraspProblem or a Spec from load_config (got {type(obj).__name__})")
