"""The numeric description of a grasp problem, in the thesis's normalised form.

Everything the numeric core needs lives in these frozen dataclasses; the
pydantic models in :mod:`grasp2f.config` validate a TOML file and build them.
All forces are divided by the nominal load magnitude F_nom (docs/model.md §2):
λ' = λ/F_nom, C'_n,max = C_n,max/F_nom (4.15), τ'_max = τ_max/(a F_nom) (4.26),
M* = M/(r F_nom) (5.27).  Lengths are in any one consistent unit.
"""

from __future__ import annotations

__all__ = ["JOINTS", "Hand", "GraspProblem", "RADIUS_RANGE", "LENGTH_RATIO_MAX", "Load", "NOMINAL_LOAD",
           "THETA_EDGE_DEG", "VERDICT_RTOL", "as_problem",
           "check_load"]

import math
import sys
from dataclasses import dataclass
from functools import cached_property

from .checks import THETA_EDGE_DEG, check_numbers, check_real, shown
from .errors import ModelError
from .model.hand import JOINTS, Hand
from .model.shape import Circle, Ellipse

_FLOAT_MAX = sys.float_info.max


RADIUS_RANGE = (1e-6, 1e6)
"""The object radius, in any one length unit: with every other length within LENGTH_RATIO_MAX of it,
every length lies in [1e-14, 1e14] and the squares and products of the geometry stay exact."""

LENGTH_RATIO_MAX = 1e8
"""Every length of the hand (palm width, object height, link lengths) within this factor of the radius."""


def _floats(values) -> tuple:
    """A checked sequence of numbers (None: no limit) as a tuple of Python floats."""
    return tuple(None if v is None else float(v) for v in values)


@dataclass(frozen=True)
class GraspProblem:
    """Object, hand and limits: everything but the grasp and the load.

    Every number is checked and stored as a Python float (sequences as tuples of floats).

    Attributes
    ----------
    radius : float
        r > 0, the object's reference length (same length unit as the hand):
        the cylinder's radius, or √(a_x a_y) for an ellipse (then it must be
        that value, to 1e-12 relative; :meth:`ellipse` computes it).
    friction : tuple of float
        (μ1, μ2) ≥ 0, Coulomb coefficient at each contact, Eq. (4.1).
    crush : tuple of float or None
        (C'_n,max,1, C'_n,max,2) > 0, normalised crush limit per contact,
        Eq. (4.15); None: no crush constraint.
    torque : tuple of float or None
        τ'_max,j > 0 per joint of ``hand.joints`` ((τ'_max,1, τ'_max,2,
        τ'_max,4, τ'_max,5) for two-link fingers; joints 3 and 6 of three-link
        fingers in their places), normalised joint torque limits, Eq. (4.26);
        two-sided |τ'_j| ≤ τ'_max,j.  Needs a hand.
    hand : Hand or None
        The gripper; None: no reach or torque constraints.
    semi_axes : (float, float) or None
        (a_x, a_y) > 0 of an elliptical object, a_x along the contact chord
        x_o (:class:`~grasp2f.model.shape.Ellipse`); None: a circle of radius r.

    Raises
    ------
    ModelError
        A radius or limit that is not a finite number > 0 (an infinite limit
        is None), a friction coefficient that is not finite and ≥ 0, a hand
        that is not a :class:`Hand`, a torque limit without a hand, a radius
        outside :data:`RADIUS_RANGE`, an object not wholly above the palm
        (h > r for a circle; h above the ellipse's lowest point, tilted by ψ),
        semi-axes whose √(a_x a_y) is not r, or a length more than
        :data:`LENGTH_RATIO_MAX` times larger or smaller than r.
    """

    radius: float
    friction: tuple[float, float] = (1.0, 1.0)
    crush: tuple[float, float] | None = None
    torque: tuple[float, ...] | None = None
    hand: Hand | None = None
    semi_axes: tuple[float, float] | None = None

    @classmethod
    def ellipse(cls, semi_axes, friction=(1.0, 1.0), crush=None, torque=None, hand=None) -> GraspProblem:
        """A problem with an elliptical object: r is set to its reference length √(a_x a_y).

        Parameters
        ----------
        semi_axes : (float, float)
            (a_x, a_y) > 0, along the contact chord x_o and across it (y_o), in
            the hand's length unit.
        friction, crush, torque, hand
            As for :class:`GraspProblem`.

        Returns
        -------
        GraspProblem

        Raises
        ------
        ModelError
            As :class:`GraspProblem`; the ellipse must sit wholly above the
            palm (h > √(a_x² sin²ψ + a_y² cos²ψ)).
        """
        e = Ellipse(tuple(semi_axes))
        return cls(e.reference_length, friction, crush, torque, hand, e.semi_axes)

    def __post_init__(self) -> None:
        check_numbers("radius", (self.radius,), 1, positive=True)
        check_numbers("friction", self.friction, 2, nonnegative=True)
        if self.crush is not None:
            check_numbers("crush", self.crush, 2, positive=True, none_ok=True)
        if self.torque is not None:
            n = len(self.hand.joints) if isinstance(self.hand, Hand) else 4
            check_numbers("torque", self.torque, n, positive=True, none_ok=True)
        if self.hand is not None and not isinstance(self.hand, Hand):
            raise ModelError(f"hand must be a grasp2f.Hand or None (got {type(self.hand).__name__}: "
                             f"{shown(self.hand)})")
        if self.torque is not None and self.hand is None:
            raise ModelError("a torque limit needs a hand (joint torques depend on the finger pose)")
        # stored as Python floats (numpy scalars or ints in, floats out): the scalar paths do plain float arithmetic
        object.__setattr__(self, "radius", float(self.radius))
        object.__setattr__(self, "friction", _floats(self.friction))
        if self.crush is not None:
            object.__setattr__(self, "crush", _floats(self.crush))
        if self.torque is not None:
            object.__setattr__(self, "torque", _floats(self.torque))
        r = self.radius
        lo, hi = RADIUS_RANGE
        if not lo <= r <= hi:
            raise ModelError(f"radius must be between {lo:g} and {hi:g} (any length unit; got {r!r}): squared "
                             "lengths of the kinematics would overflow or underflow")
        if self.semi_axes is not None:
            e = Ellipse(self.semi_axes)  # checks them
            object.__setattr__(self, "semi_axes", e.semi_axes)
            if not math.isclose(r, e.reference_length, rel_tol=1e-12):
                raise ModelError(f"radius must be the ellipse's reference length sqrt(a_x a_y) = "
                                 f"{e.reference_length!r} (got {r!r})")
            for k, x in enumerate(e.semi_axes):
                if not r / LENGTH_RATIO_MAX <= x <= r * LENGTH_RATIO_MAX:
                    raise ModelError(f"semi_axes[{k}] must be within a factor {LENGTH_RATIO_MAX:g} of the reference "
                                     f"length sqrt(a_x a_y) = {r!r} (got {x!r})")
        if self.hand is not None:
            h = self.hand
            if self.semi_axes is not None:
                low = self.shape.lowest_point(h.tilt_deg)
                if not h.object_height > low:
                    raise ModelError(f"object_height must be > {low!r}, how far the ellipse reaches below its centre "
                                     f"at tilt {h.tilt_deg!r}° (got {h.object_height!r}): the object would cut the "
                                     "palm")
            elif not h.object_height > r:
                raise ModelError(f"object_height must be > radius = {r!r} (got {h.object_height!r}): the object "
                                 "would cut the palm")
            for name, x in (("palm_width", h.palm_width), ("object_height", h.object_height),
                            *((f"finger{i}[{k}]", v) for i, f in ((1, h.finger1), (2, h.finger2))
                              for k, v in enumerate(f))):
                if not r / LENGTH_RATIO_MAX <= float(x) <= r * LENGTH_RATIO_MAX:
                    raise ModelError(f"{name} must be within a factor {LENGTH_RATIO_MAX:g} of radius = {r!r} "
                                     f"(got {x!r}): the length ratios of the model would overflow")
            for name, per in (("tip_radius", h.tip_radius), ("link_width", h.link_width)):
                for k, x in enumerate(per):
                    if x != 0.0 and not r / LENGTH_RATIO_MAX <= x <= r * LENGTH_RATIO_MAX:
                        raise ModelError(f"{name}[{k}] must be 0 or within a factor {LENGTH_RATIO_MAX:g} of radius "
                                         f"= {r!r} (got {x!r}): the length ratios of the model would overflow")
            if not abs(h.object_offset) <= r * LENGTH_RATIO_MAX:
                raise ModelError(f"object_offset must be within ±{LENGTH_RATIO_MAX:g} × radius = {r!r} (got "
                                 f"{h.object_offset!r}): the length ratios of the model would overflow")

    @cached_property
    def shape(self) -> Circle | Ellipse:
        """The object's shape (:mod:`grasp2f.model.shape`): the ellipse of ``semi_axes``, else a circle of radius r."""
        if self.semi_axes is not None:
            return Ellipse(self.semi_axes)
        return Circle(self.radius)

    @cached_property
    def constraints(self):
        """The problem's constraint rows in order (:func:`grasp2f.constraints_of`), built on first use."""
        from .model.rows import build_constraints

        return build_constraints(self)

    @cached_property
    def rows(self):
        """The problem's load rows (:func:`grasp2f.model.rows.row_table`), built on first use.

        A GraspProblem is frozen, so its rows never change: every analysis
        of this problem reads this one table.
        """
        from .model.rows import row_table

        return row_table(self)


@dataclass(frozen=True)
class Load:
    """An external load on the object, normalised by the nominal magnitude.

    Attributes
    ----------
    angle_deg : float
        α, counter-clockwise from +y_o to the force: F_ext = F(−sin α, cos α);
        any finite number (α is periodic).
    force : float
        F* = F/F_nom, finite and ≥ 0, Eq. (5.5).
    moment : float
        M* = M/(r F_nom), finite, Eq. (5.27); counter-clockwise positive about z_o.

    Raises
    ------
    ModelError
        A field that is not a finite real number (bools, strings and None are
        refused), or F* < 0.  Every field is stored as a Python float.
    """

    angle_deg: float = 180.0
    force: float = 1.0
    moment: float = 0.0

    def __post_init__(self) -> None:
        a, f, m = self.angle_deg, self.force, self.moment
        # the fast path (a Load is built in loops): three plain floats, finite, F* ≥ 0 (nan fails every test)
        if type(a) is float and type(f) is float and type(m) is float and a - a == 0.0 and 0.0 <= f <= _FLOAT_MAX \
                and m - m == 0.0:
            return
        object.__setattr__(self, "angle_deg", check_real(a, "Load.angle_deg"))
        object.__setattr__(self, "force", check_real(f, "Load.force", lo=0.0))
        object.__setattr__(self, "moment", check_real(m, "Load.moment"))



NOMINAL_LOAD = Load()
"""The thesis's nominal load: α = 180°, F* = 1, M* = 0 (Ch. IV)."""



VERDICT_RTOL = 1e-15
"""Rounding allowance of a holds/fails verdict computed from a sum of terms (tolerance, withstand).

A margin counts as holding when it is ≥ −VERDICT_RTOL × (the sum of the sizes of
the terms it is made of): a few units in the last place, so that the verdicts of
``tolerance`` and ``withstand`` differ from ``evaluate``'s exact sign only where a
margin is zero to rounding (at a boundary, within ~1e-14° of an endpoint).
"""


def check_load(load, name: str = "load") -> Load:
    """``load`` when it is a :class:`Load` (which validated its fields), else :class:`ModelError`."""
    if type(load) is Load or isinstance(load, Load):
        return load
    raise ModelError(f"{name} must be a grasp2f.Load (got {type(load).__name__}: {shown(load)})")


def as_problem(obj, name: str = "problem") -> GraspProblem:
    """The GraspProblem of ``obj``: itself, or the ``.problem`` of a Spec; else :class:`ModelError` naming ``name``."""
    if isinstance(obj, GraspProblem):
        return obj
    p = getattr(obj, "problem", None)
    if isinstance(p, GraspProblem):
        return p
    raise ModelError(f"{name}: expected a GraspProblem or a Spec from load_config (got {type(obj).__name__})")
