"""Argument checks shared by every public function: one place, one message format.

Every check raises :class:`~grasp2f.errors.ModelError` whose message starts
with the argument's name: ``NAME must be WHAT IS ALLOWED (got VALUE)``.  The
pydantic models of :mod:`grasp2f.config` check a file's values before they
get here, naming the field; these checks guard the Python API.
"""

from __future__ import annotations

__all__ = ["THETA_EDGE_DEG", "check_real", "check_rtol", "check_count", "check_bool", "check_callable",
           "check_choice", "check_names", "check_instance", "check_pair", "check_theta", "check_grasp_angle",
           "check_squeeze", "check_squeezes", "check_squeeze_max", "check_squeeze_keywords", "as_real_array",
           "check_load_arrays", "check_broadcast", "check_numbers", "shown"]

import math
import numbers
import sys

from .errors import ModelError

_FLOAT_MAX = sys.float_info.max

THETA_EDGE_DEG = 1e-9
"""How close to the singular ends θ = 0°, 180° a grasp angle may be, degrees.

The model divides by sin θ (Eq. 3.39): every command accepts θ in
[1e-9°, 180° − 1e-9°], where sin θ ≥ 1.7e-11 and every margin is evaluated
to full precision, and rejects anything closer (``feasible`` searches the
same closed interval and reports a set that reaches it as reaching 0°/180°).
"""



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



def check_numbers(name: str, values, n: int, *, positive: bool = False, nonnegative: bool = False,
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


shown = _shown
