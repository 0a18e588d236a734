"""The numeric description of a grasp problem, in the thesis's normalised form.

Everything the numeric core needs lives in these frozen dataclasses; the
pydantic models in :mod:`grasp2f.config` validate a TOML file and build them.
All forces are divided by the nominal load magnitude F_nom (SPEC §2):
λ' = λ/F_nom, C'_n,max = C_n,max/F_nom (4.15), τ'_max = τ_max/(a F_nom) (4.26),
M* = M/(r F_nom) (5.27).  Lengths are in any one consistent unit.
"""

from __future__ import annotations

__all__ = ["JOINTS", "Hand", "GraspProblem", "Load", "NOMINAL_LOAD", "THETA_EDGE_DEG", "VERDICT_RTOL", "as_problem",
           "check_real", "check_rtol", "check_count", "check_bool", "check_callable", "check_choice", "check_names",
           "check_instance", "check_pair", "check_theta", "check_grasp_angle", "check_squeeze", "check_squeezes",
           "check_squeeze_max", "check_squeeze_keywords", "check_load", "check_hand", "as_real_array",
           "check_load_arrays", "check_broadcast"]

import math
import numbers
import sys
from dataclasses import dataclass
from functools import cached_property

from .errors import ModelError

_FLOAT_MAX = sys.float_info.max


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
            raise ModelError(f"knuckles must be 'out' or 'in' (got {_shown(self.knuckles)})")
        check_bool(self.clearance, "clearance")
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
        is None), a friction coefficient that is not finite and ≥ 0, a hand
        that is not a :class:`Hand`, or a torque limit without a hand.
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
        if self.hand is not None and not isinstance(self.hand, Hand):
            raise ModelError(f"hand must be a grasp2f.Hand or None (got {type(self.hand).__name__}: "
                             f"{_shown(self.hand)})")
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



def _check_numbers(name: str, values, n: int, *, positive: bool = False, nonnegative: bool = False,
                   none_ok: bool = False) -> None:
    """Raise :class:`ModelError` unless ``values`` is ``n`` finite numbers (> 0 or ≥ 0 when asked)."""
    try:
        ok = len(values) == n and all(_is_real(v) and math.isfinite(float(v)) for v in values)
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


# ---------------------------------------------------------------------------------------------------------------
# Argument checks shared by every public function: one place, one message format
# ("NAME must be WHAT IS ALLOWED (got VALUE)"), ModelError naming the argument.

_THETA_MAX = 180.0 - THETA_EDGE_DEG


def _shown(value) -> str:
    """``repr(value)``, cut to 80 characters (a huge int or array stays one readable line)."""
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _num(x: float) -> str:
    """A bound as a person writes it: 0, 1, 1e-9, 0.5, 360."""
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return f"{x:g}".replace("e-0", "e-").replace("e+0", "e+")


def _is_real(value) -> bool:
    """A real number (int, float, numpy integer or floating, Fraction), not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _allowed(lo: float, hi: float, lo_open: bool, hi_open: bool, finite: bool) -> str:
    """What :func:`check_real` accepts, in words: "a number in [0, 1)", "a finite number ≥ 0", …"""
    lo_inf, hi_inf = lo == -math.inf, hi == math.inf
    if not lo_inf and not hi_inf:
        return f"a number in {'(' if lo_open else '['}{_num(lo)}, {_num(hi)}{')' if hi_open else ']'}"
    if lo_inf and hi_inf:
        return "a finite number" if finite else "a number (±inf allowed)"
    bound = f"{'>' if lo_open else '≥'} {_num(lo)}" if not lo_inf else f"{'<' if hi_open else '≤'} {_num(hi)}"
    return f"a finite number {bound}" if finite else f"a number {bound}, or {'inf' if hi_inf else '-inf'}"


def check_real(value, name: str, *, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,
               hi_open: bool = False, finite: bool = True) -> float:
    """``value`` as a float in the given range, else :class:`ModelError` naming ``name``.

    Parameters
    ----------
    value : real number
        int, float, numpy integer/floating or a 0-d numeric array; bools,
        strings, None, complex numbers and sequences are refused.
    name : str
        The argument's name, for the message.
    lo, hi : float
        The range (default: the whole real line); ``lo_open``/``hi_open``
        exclude the end itself.
    finite : bool
        Refuse ±inf (default); with False an infinite end of the range is
        allowed (e.g. ``squeeze_max = inf``).  nan is always refused.

    Returns
    -------
    float

    Examples
    --------
    >>> check_real(0.5, "zero_rtol", lo=0.0, hi=1.0, hi_open=True)
    0.5
    >>> check_real(-1, "squeeze", lo=0.0)
    Traceback (most recent call last):
    ...
    grasp2f.errors.ModelError: squeeze must be a finite number ≥ 0 (got -1)
    """
    v: float | None = value if type(value) is float else _as_float(value)
    if v is None:
        raise ModelError(f"{name} must be {_allowed(lo, hi, lo_open, hi_open, finite)} (got {_shown(value)})")
    if (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi) and (not finite or v - v == 0.0):
        return v
    raise ModelError(f"{name} must be {_allowed(lo, hi, lo_open, hi_open, finite)} (got {_shown(value)})")


def _as_float(value) -> float | None:
    """``float(value)`` of a real number or a 0-d numeric array; None for anything else (or beyond the float range)."""
    if type(value) is not int and not _is_real(value):
        kind = getattr(getattr(value, "dtype", None), "kind", None)
        if not (kind is not None and kind in "iuf" and getattr(value, "ndim", None) == 0):
            return None
    try:
        return float(value)
    except (OverflowError, TypeError, ValueError):
        return None


def check_rtol(value, name: str) -> float:
    """A relative tolerance: a float in [0, 1) (1 would call every value zero, or every pair of ends tied)."""
    return check_real(value, name, lo=0.0, hi=1.0, hi_open=True)


def check_squeeze(value, name: str = "squeeze") -> float:
    """λ' as a float: finite and ≥ 0."""
    if type(value) is float and 0.0 <= value <= _FLOAT_MAX:
        return value
    return check_real(value, name, lo=0.0)


def check_squeezes(values, name: str = "squeezes") -> list[float]:
    """A 1-D sequence of λ' (finite, ≥ 0) as a list of floats; a string or a bare number is refused."""
    if isinstance(values, (str, bytes)) or getattr(values, "ndim", 1) != 1:
        raise ModelError(f"{name} must be a sequence of finite numbers ≥ 0 (got {_shown(values)})")
    try:
        items = list(values)
    except TypeError:
        raise ModelError(f"{name} must be a sequence of finite numbers ≥ 0 (got {_shown(values)})") from None
    return [check_squeeze(v, f"{name}[{k}]") for k, v in enumerate(items)]


def check_squeeze_max(value, name: str = "squeeze_max", *, finite: bool = False) -> float:
    """The largest squeeze λ'max as a float: ≥ 0; ``inf`` (unbounded) unless ``finite``; nan refused."""
    return check_real(value, name, lo=0.0, finite=finite)


def check_squeeze_keywords(squeeze_max, zero_rtol, tie_rtol) -> tuple[float, float, float]:
    """The keywords of the squeeze functions as floats: λ'max ≥ 0 (inf allowed), two tolerances in [0, 1).

    For :func:`~grasp2f.squeeze_range`, :func:`~grasp2f.squeeze_interval`
    and :func:`~grasp2f.squeeze_function`; plain floats in range cost three
    comparisons.
    """
    if type(squeeze_max) is float and type(zero_rtol) is float and type(tie_rtol) is float \
            and squeeze_max >= 0.0 and 0.0 <= zero_rtol < 1.0 and 0.0 <= tie_rtol < 1.0:
        return squeeze_max, zero_rtol, tie_rtol
    return (check_squeeze_max(squeeze_max), check_rtol(zero_rtol, "zero_rtol"), check_rtol(tie_rtol, "tie_rtol"))


def _theta_error(name: str, got: str) -> ModelError:
    return ModelError(f"{name} must be a grasp angle θ in [{THETA_EDGE_DEG:g}°, 180° − {THETA_EDGE_DEG:g}°] "
                      f"(the model is singular at 0° and 180°; got {got})")


def check_theta(value, name: str = "angle_deg") -> float:
    """One grasp angle θ (degrees) as a float within the edge bound, else :class:`ModelError`."""
    if type(value) is float and THETA_EDGE_DEG <= value <= _THETA_MAX:
        return value
    v = _as_float(value)
    if v is None or not THETA_EDGE_DEG <= v <= _THETA_MAX:
        raise _theta_error(name, _shown(value))
    return v


def check_grasp_angle(angle_deg, name: str = "angle_deg"):
    """Every θ as a float array, finite and within the edge bound, else :class:`ModelError`.

    Parameters
    ----------
    angle_deg : float or array_like
        Grasp angle(s) θ in degrees: real numbers (bools and strings are refused).
    name : str
        The argument's name, for the message.

    Returns
    -------
    ndarray of float
    """
    import numpy as np

    if type(angle_deg) is float and THETA_EDGE_DEG <= angle_deg <= _THETA_MAX:
        return np.asarray(angle_deg)
    a = _real_array(angle_deg, name, "a grasp angle θ in degrees")
    bad = ~np.isfinite(a) | (a < THETA_EDGE_DEG) | (a > _THETA_MAX)
    if np.any(bad):
        raise _theta_error(name, repr(float(a[bad].flat[0])) if a.ndim else repr(float(a)))
    return a


def _real_array(value, name: str, what: str):
    """``value`` as a float64 array of real numbers (no range check), else :class:`ModelError`."""
    import numpy as np

    a = None
    if not isinstance(value, (str, bytes)) and value is not None:
        try:
            a = np.asarray(value)
        except (TypeError, ValueError):  # ragged nested sequences
            a = None
    if a is None or a.dtype.kind not in "iuf":
        raise ModelError(f"{name} must be {what} or an array of them (got {_shown(value)})")
    return a if a.dtype == np.float64 else a.astype(np.float64)


def as_real_array(value, name: str, *, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,
                  hi_open: bool = False, finite: bool = True, nan_ok: bool = False, last_axis: int | None = None):
    """``value`` as a float64 array (no copy when it is one), every element in range, else :class:`ModelError`.

    Parameters
    ----------
    value : array_like
        Real numbers, any shape (a number is shape ()); bool, string, object
        and complex arrays, ragged sequences and None are refused.
    name : str
        The argument's name, for the message.
    lo, hi, lo_open, hi_open, finite : as in :func:`check_real`
    nan_ok : bool
        Let nan through (e.g. joint angles of an unreachable finger).
    last_axis : int, optional
        The required length of the last axis, e.g. 4 for (C'1n, C'1t, C'2n, C'2t).

    Returns
    -------
    ndarray of float64
    """
    import numpy as np

    allowed = _allowed(lo, hi, lo_open, hi_open, finite)
    a = _real_array(value, name, allowed)
    if last_axis is not None and (a.ndim == 0 or a.shape[-1] != last_axis):
        raise ModelError(f"{name} must have shape (..., {last_axis}) (got shape {a.shape})")
    if not a.size:
        return a
    vals = a[~np.isnan(a)] if nan_ok else a
    if not vals.size:
        return a
    mn, mx = float(vals.min()), float(vals.max())  # nan propagates (and fails every comparison)
    if (mn > lo if lo_open else mn >= lo) and (mx < hi if hi_open else mx <= hi) \
            and (not finite or (mn > -math.inf and mx < math.inf)):
        return a
    with np.errstate(invalid="ignore"):
        ok = (a > lo if lo_open else a >= lo) & (a < hi if hi_open else a <= hi)
        if finite:
            ok &= np.isfinite(a)
        if nan_ok:
            ok |= np.isnan(a)
    if a.ndim == 0:
        raise ModelError(f"{name} must be {allowed} (got {float(a)!r})")
    at = tuple(int(i) for i in np.argwhere(~ok)[0])
    raise ModelError(f"{name} must be {allowed}, every element (got {float(a[at])!r} at index "
                     f"{at[0] if len(at) == 1 else at})")


def check_load_arrays(load_angle_deg, force, moment):
    """(α, F*, M*) as float arrays: α and M* finite, F* finite and ≥ 0 (each named in the message)."""
    return (as_real_array(load_angle_deg, "load_angle_deg"), as_real_array(force, "force", lo=0.0),
            as_real_array(moment, "moment"))


def check_broadcast(**arrays) -> tuple[int, ...]:
    """The broadcast shape of the named arrays, else :class:`ModelError` naming them and their shapes."""
    import numpy as np

    try:
        return np.broadcast_shapes(*(np.shape(a) for a in arrays.values()))
    except ValueError:
        shapes = ", ".join(f"{k} {np.shape(a)}" for k, a in arrays.items())
        raise ModelError(f"{', '.join(arrays)} must broadcast together (got shapes {shapes})") from None


def check_count(value, name: str, minimum: int = 1, maximum: int | None = None) -> int:
    """``value`` as an int in [``minimum``, ``maximum``] (bools and floats refused), else :class:`ModelError`."""
    import operator

    what = f"an integer ≥ {minimum}" if maximum is None else f"an integer in [{minimum}, {maximum}]"
    try:
        n = operator.index(value)
    except TypeError:
        raise ModelError(f"{name} must be {what} (got {_shown(value)})") from None
    if isinstance(value, bool) or n < minimum or (maximum is not None and n > maximum):
        raise ModelError(f"{name} must be {what} (got {_shown(value)})")
    return n


def check_load(load, name: str = "load") -> Load:
    """``load`` when it is a :class:`Load` (which validated its fields), else :class:`ModelError`."""
    if type(load) is Load or isinstance(load, Load):
        return load
    raise ModelError(f"{name} must be a grasp2f.Load (got {type(load).__name__}: {_shown(load)})")


def check_hand(hand, name: str = "hand") -> Hand:
    """``hand`` when it is a :class:`Hand`, else :class:`ModelError`."""
    if isinstance(hand, Hand):
        return hand
    raise ModelError(f"{name} must be a grasp2f.Hand (got {type(hand).__name__}: {_shown(hand)})")


def check_instance(value, name: str, cls: type):
    """``value`` when it is an instance of ``cls`` (e.g. :class:`~grasp2f.motion.Body`), else :class:`ModelError`."""
    if isinstance(value, cls):
        return value
    raise ModelError(f"{name} must be a grasp2f.{cls.__name__} (got {type(value).__name__}: {_shown(value)})")


def check_bool(value, name: str) -> bool:
    """``value`` as a bool (a Python or numpy bool; 0/1 and strings are refused)."""
    if value is True or value is False:
        return value
    if type(value).__name__ == "bool" and type(value).__module__ == "numpy":  # numpy.bool_, without importing numpy
        return bool(value)
    raise ModelError(f"{name} must be True or False (got {_shown(value)})")


def check_callable(value, name: str):
    """``value`` when it is callable or None, else :class:`ModelError`."""
    if value is None or callable(value):
        return value
    raise ModelError(f"{name} must be a callable or None (got {type(value).__name__}: {_shown(value)})")


def check_choice(value, name: str, allowed) -> str:
    """``value`` when it is one of the strings ``allowed``, else :class:`ModelError` listing them."""
    if isinstance(value, str) and value in allowed:
        return value
    raise ModelError(f"{name} must be one of {', '.join(allowed)} (got {_shown(value)})")


def check_names(value, name: str, allowed, what: str = "name") -> tuple[str, ...]:
    """One of the strings ``allowed`` or an iterable of them, as a tuple, else :class:`ModelError`.

    ``what`` names one item in the message: ``vary: unknown load variable 'x'; use one of …``.
    """
    if isinstance(value, str):
        items: tuple = (value,)
    else:
        try:
            items = tuple(value)
        except TypeError:
            raise ModelError(f"{name} must be one of {', '.join(allowed)} or a sequence of them "
                             f"(got {_shown(value)})") from None
    for v in items:
        if not (isinstance(v, str) and v in allowed):
            raise ModelError(f"{name}: unknown {what} {_shown(v)}; use one of {', '.join(allowed)}")
    return items


def check_pair(value, name: str, *, lo: float = -math.inf) -> tuple[float, float]:
    """``value`` as a (lo, hi) pair of finite floats ≥ ``lo`` (their order is the caller's to check)."""
    what = "finite numbers" if lo == -math.inf else f"finite numbers ≥ {_num(lo)}"
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ModelError(f"{name} must be a (lo, hi) pair of {what} (got {_shown(value)})") from None
    fa, fb = _as_float(a), _as_float(b)
    if fa is None or fb is None or not (lo <= fa <= _FLOAT_MAX and lo <= fb <= _FLOAT_MAX
                                        and fa > -math.inf and fb > -math.inf):
        raise ModelError(f"{name} must be a (lo, hi) pair of {what} (got {_shown(value)})")
    return fa, fb


def as_problem(obj, name: str = "problem") -> GraspProblem:
    """The GraspProblem of ``obj``: itself, or the ``.problem`` of a Spec; else :class:`ModelError` naming ``name``."""
    if isinstance(obj, GraspProblem):
        return obj
    p = getattr(obj, "problem", None)
    if isinstance(p, GraspProblem):
        return p
    raise ModelError(f"{name}: expected a GraspProblem or a Spec from load_config (got {type(obj).__name__})")
