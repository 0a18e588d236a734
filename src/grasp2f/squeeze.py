"""How hard may I squeeze?  The feasible λ' interval, in closed form.

At a fixed grasp angle and load every constraint row is affine in λ'
(:mod:`grasp2f.constraints`): 2 sin θ · margin_k = a_k + b_k λ'.  Rows with
b_k > 0 bound λ' from below (λ' ≥ −a_k/b_k), rows with b_k < 0 from above,
rows with b_k = 0 either always or never hold.  Intersected with λ' ≥ 0 (and
an optional λ' ≤ λ'max) this is one interval or empty: the feasible squeeze
set is convex.
"""

from __future__ import annotations

__all__ = ["SqueezeInterval", "squeeze_function", "squeeze_interval", "squeeze_range"]

import math
import numbers
from dataclasses import dataclass

import numpy as np

from .clearance import pose_clearance
from .constraints import GEOMETRIC, constraints_of, row_table
from .contact import contact_components, sincos_deg, sincos_deg_scalar
from .errors import ModelError
from .evaluate import _RAD, BLOCK, flat_block
from .kinematics import MATH_OPS, NUMPY_OPS, finger_poses, pose_torques, tip_forces
from .problem import NOMINAL_LOAD, THETA_EDGE_DEG, VERDICT_RTOL, GraspProblem, Load, as_problem, check_grasp_angle
from .squeeze_scalar import compile_kernel


def _ab_rows(problem: GraspProblem, s, c, lx, ly, m, ops, columns):
    """Every load row as a + b λ' (scaled: 2 sin θ-free, divided by its weight) and the pose verdict.

    The forces are C' = C'_p + λ' C'_h with C'_p the forces at λ' = 0
    (Eq. 3.39) and C'_h = (sin θ, cos θ, sin θ, −cos θ) (Eq. 3.24); the
    torques follow linearly (:func:`~grasp2f.kinematics.pose_torques`).  The
    rows are those of :func:`~grasp2f.constraints.row_table` through
    ``columns(xs, const)``.  Works on arrays (``ops = NUMPY_OPS``) and on
    Python floats (``MATH_OPS``, the scalar path).

    Returns
    -------
    (a, b, geom) : lists of float or ndarray, shape (...)
        a_k, b_k per load row; ``geom`` the geometric margins (reach, then
        clearance; nan where a finger cannot reach).
    """
    xp = list(contact_components(s, c, 0.0, lx, ly, m))
    xh = [s, c, s, -c]
    geom: list = []
    hand = problem.hand
    if hand is not None:
        f1, f2 = finger_poses(hand, problem.radius, s, c, ops)
        geom = [f1.far, f1.near, f2.far, f2.near]
        if hand.clearance:
            geom += pose_clearance(hand, problem.radius, f1, f2, ops)
        if problem.torque is not None:
            for x in (xp, xh):
                f1x, f1y, f2x, f2y = tip_forces(hand, s, c, *x[:4])
                x += pose_torques(f1, f1x, f1y, hand.palm_width) + pose_torques(f2, f2x, f2y, hand.palm_width)
    return columns(xp, 1.0), columns(xh, 0.0), geom


def _range_block(problem, table, th, al, f, m, squeeze_max, zero_rtol, tie_rtol):
    """:func:`squeeze_range` on one block of flat arrays: (lo, hi), each shape (n,)."""
    t = th * _RAD
    s, c = np.sin(t), np.cos(t)
    sa, ca = sincos_deg(al)  # exact at multiples of 90°
    lx, ly = -f * sa, f * ca
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        a_list, b_list, geom = _ab_rows(problem, s, c, lx, ly, m, NUMPY_OPS,
                                        lambda xs, const: table.columns(xs, const, scaled=True))
        ok = np.ones(t.shape, bool)
        for g in geom:  # reach and clearance: θ only (nan, an unreachable pose, fails)
            ok &= g >= 0
        lo = np.zeros(t.shape)
        hi = np.full(t.shape, float(squeeze_max))
        for a, b in zip(a_list, b_list):
            tol = np.maximum(np.abs(a), np.abs(b))
            np.maximum(tol, 1.0, out=tol)
            tol *= zero_rtol
            x = np.divide(a, b)
            np.negative(x, out=x)
            np.maximum(lo, x, out=lo, where=b > tol)
            np.minimum(hi, x, out=hi, where=b < -tol)
            never = np.abs(b) <= tol
            never &= a < -tol
            ok &= np.isfinite(a)  # b is finite wherever the pose exists (C'_h is bounded)
            ok &= ~never
        lo[lo <= VERDICT_RTOL] = 0.0  # λ'min is 0 only to rounding: a λ'min of 1e-10 is a real bound
        ok &= lo <= hi + tie_rtol * np.maximum(1.0, np.abs(hi))
        lo[~ok] = np.nan
        np.maximum(lo, hi, out=hi)
        hi[~ok] = np.nan
    return lo, hi


def squeeze_range(problem: GraspProblem, angle_deg, load_angle_deg=180.0, force=1.0, moment=0.0, *,
                  squeeze_max=math.inf, zero_rtol: float = 1e-12, tie_rtol: float = 1e-9, block: int = BLOCK):
    """Vectorised feasible squeeze interval [λ'min, λ'max] per grasp.

    Parameters
    ----------
    problem : GraspProblem
    angle_deg, load_angle_deg, force, moment : array_like
        θ (degrees, in (0, 180)), α (degrees), F*, M*; broadcast together.
    squeeze_max : float
        Upper limit of the controller's squeeze (default unbounded).
    zero_rtol : float
        Relative size below which a row's λ'-coefficient counts as zero.
    tie_rtol : float
        Bounds that cross by less than this (relative) meet in one point.
    block : int
        Grasps per block of the kernel (speed and memory only).

    Returns
    -------
    (lo, hi) : ndarray, each of the broadcast shape
        The interval, nan where no squeeze holds; hi is inf when unbounded.

    Examples
    --------
    >>> from grasp2f import load_config, squeeze_range
    >>> lo, hi = squeeze_range(load_config("configs/whalen1988.toml"), [100.0, 135.0, 170.0])
    >>> lo.round(6).tolist(), hi.round(6).tolist()
    ([0.350104, 0.0, nan], [1.099238, 1.62132, nan])
    """
    problem = as_problem(problem)
    check_grasp_angle(angle_deg, "angle_deg")
    if not (isinstance(block, (int, np.integer)) and block >= 1):
        raise ModelError(f"block must be an integer ≥ 1 (got {block!r})")
    arrays = np.broadcast_arrays(*(np.asarray(v, float) for v in (angle_deg, load_angle_deg, force, moment)))
    n = arrays[0].size
    lo, hi = np.empty(n), np.empty(n)
    table = row_table(problem)
    for start in range(0, n, block):
        stop = min(n, start + block)
        th, al, f, m = (flat_block(v, start, stop) for v in arrays)
        lo[start:stop], hi[start:stop] = _range_block(problem, table, th, al, f, m, squeeze_max, zero_rtol, tie_rtol)
    return lo.reshape(arrays[0].shape), hi.reshape(arrays[0].shape)


COMPILE_AFTER = 400
"""Calls of :func:`squeeze_interval` on one problem before its kernel is compiled.

Compiling (:func:`~grasp2f.squeeze_scalar.compile_kernel`, 10–20 ms) costs
about as much as this many calls of the generic scalar path (~30 µs each,
the compiled kernel ~5.5 µs), so a problem asked about only a few times never
pays for it, and none pays more than about twice the best of the two paths.
"""

_KERNELS: dict[int, list] = {}


def _tier(problem: GraspProblem) -> list:
    """``[problem, calls so far, general kernel or None, kernel of the default keywords or None]``, by identity.

    Identity, because hashing costs more.  A GraspProblem is frozen: its rows,
    hence its kernels, never change.  The entry keeps the problem itself, so
    that its id cannot be reused while the entry lives; the cache is emptied
    when it reaches 64 problems.
    """
    hit = _KERNELS.get(id(problem))
    if hit is not None and hit[0] is problem:
        return hit
    global _LAST
    if len(_KERNELS) >= 64:
        _KERNELS.clear()
        _LAST = (_NOBODY, None)
    hit = _KERNELS[id(problem)] = [problem, 0, None, None]
    return hit


_INF, _ZERO_RTOL, _TIE_RTOL = math.inf, 1e-12, 1e-9
"""squeeze_interval's defaults, as objects: a call that leaves them out passes these very objects."""

_NOBODY = object()  # matches no argument (not even None)
_LAST: tuple = (_NOBODY, None)
"""The problem last asked with the default keywords and its compiled kernel (a loop over one problem's grasps).

One tuple, read once and rebound whole, so that a thread never pairs one
problem with another's kernel."""


_SCALAR_TABLES: dict[int, tuple] = {}


def _scalar_table(problem: GraspProblem):
    """:func:`_build_scalar_table`, cached by the problem's identity (hashing a problem costs more)."""
    hit = _SCALAR_TABLES.get(id(problem))
    if hit is not None and hit[0] is problem:
        return hit[1]
    if len(_SCALAR_TABLES) >= 64:
        _SCALAR_TABLES.clear()
    built = _build_scalar_table(problem)
    _SCALAR_TABLES[id(problem)] = (problem, built)  # the reference keeps the id from being reused
    return built


def _build_scalar_table(problem: GraspProblem):
    """The :class:`~grasp2f.constraints.RowTable` of ``problem`` compiled to plain Python.

    Returns the load-row names, the geometric-row names, and ``columns(xs,
    const)``: the table's scaled :meth:`~grasp2f.constraints.RowTable.columns`
    on Python floats, generated from the table's terms (the same products in
    the same order, so the same rounding; a factor ±1 is exact and left out).
    """
    table = row_table(problem)
    w = table.weights
    exprs = []
    for k in range(len(w)):
        acc = ""
        for j in np.nonzero(table.basis[k])[0]:
            coef = float(table.basis[k, j] / w[k])
            term = f"x[{j}]" if coef == 1.0 else f"(-x[{j}])" if coef == -1.0 else f"{coef!r} * x[{j}]"
            acc = term if not acc else f"{acc} + {term}"
        lim = float(table.limit[k] / w[k])
        exprs.append(f"{acc} + const * {lim!r}" if lim != 0.0 else acc)
    columns = eval(f"lambda x, const: [{', '.join(exprs)}]")  # the source is built above from float reprs
    geo = tuple(c.name for c in constraints_of(problem) if c.family in GEOMETRIC)
    return tuple(c.name for c in table.constraints), geo, columns


def _classify(names, a, b, zero_rtol: float):
    """Split rows a_k + b_k λ' ≥ 0 into lower bounds, upper bounds (−a/b, name) and rows that never hold."""
    lows, highs, never = [], [], []
    for k, name in enumerate(names):
        ak, bk = a[k], b[k]
        tk, tb = abs(ak), abs(bk)
        tk = zero_rtol * (tb if tb > tk else tk) if tk > 1.0 or tb > 1.0 else zero_rtol  # zero_rtol·max(1, |a|, |b|)
        if ak - ak != 0.0 or bk - bk != 0.0:  # inf or nan
            never.append(name)
        elif bk > tk:
            lows.append((-ak / bk, name))
        elif bk < -tk:
            highs.append((-ak / bk, name))
        elif ak < -tk:
            never.append(name)
    return lows, highs, never


def _pick(items, best, tie_rtol: float):
    """The binding bound among (value, name) pairs and the names tied with it; (None, ()) without any."""
    if not items:
        return None, ()
    v = best(x for x, _ in items)
    tol = tie_rtol * max(1.0, abs(v))
    return v, tuple(dict.fromkeys(n for x, n in items if abs(x - v) <= tol))


@dataclass(frozen=True)
class SqueezeInterval:
    """The feasible squeeze at one grasp angle and load.

    Attributes
    ----------
    angle_deg : float
    load : Load
    lo, hi : float or None
        λ'min, λ'max (hi may be inf); None when no squeeze holds.
    lo_binding, hi_binding : tuple of str
        Constraints binding at each end (empty: λ' = 0 or the squeeze_max /
        unbounded end).
    conflict : tuple of str
        When no squeeze holds: the constraints that cannot be satisfied
        together (a lower-bounding and an upper-bounding row, or a row that
        fails for every λ').
    """

    angle_deg: float
    load: Load
    lo: float | None
    hi: float | None
    lo_binding: tuple
    hi_binding: tuple
    conflict: tuple

    @property
    def holds(self) -> bool:
        return self.lo is not None


def squeeze_interval(problem: GraspProblem, angle_deg: float, load: Load = NOMINAL_LOAD, *,
                     squeeze_max: float = _INF, zero_rtol: float = _ZERO_RTOL,
                     tie_rtol: float = _TIE_RTOL) -> SqueezeInterval:
    """Closed-form feasible squeeze interval with the binding constraints.

    Parameters
    ----------
    problem : GraspProblem
    angle_deg : float
        θ in (0°, 180°).
    load : Load
    squeeze_max : float
        The controller's largest squeeze (λ'); default unbounded.
    zero_rtol : float
        Relative size below which a λ'-coefficient counts as zero.
    tie_rtol : float
        Relative tolerance under which two bounds tie (both are named).

    Returns
    -------
    SqueezeInterval

    Notes
    -----
    The first :data:`COMPILE_AFTER` calls on a problem take the generic scalar
    path (:func:`_generic`, ~30 µs); then the problem's rows are compiled to
    straight-line Python (:mod:`grasp2f.squeeze_scalar`, ~5.5 µs a call), which
    gives the same result bit for bit; a call with the default keywords runs
    the kernel with them compiled in (that of :func:`squeeze_function`).  For
    many calls on one problem, :func:`squeeze_function` compiles at once.

    Examples
    --------
    At the thesis grasp θ = 135° the crush limit C'max = 1.5 caps the squeeze
    at λ' sin θ + 1/(2√2) = 1.5, i.e. λ'max = 3/√2 − 1/2:

    >>> from grasp2f import load_config, squeeze_interval
    >>> si = squeeze_interval(load_config("configs/whalen1988.toml"), 135.0)
    >>> si.lo, round(si.hi, 12), si.hi_binding
    (0.0, 1.62132034356, ('crush contact 1', 'crush contact 2'))
    """
    last = _LAST
    if problem is last[0] and squeeze_max is _INF and zero_rtol is _ZERO_RTOL and tie_rtol is _TIE_RTOL:
        return last[1](angle_deg, load)  # the defaults compiled in (as squeeze_function); it checks θ and load
    entry = _KERNELS.get(id(problem))
    if entry is not None and entry[0] is problem:
        kernel = entry[3]
        if kernel is not None and squeeze_max is _INF and zero_rtol is _ZERO_RTOL and tie_rtol is _TIE_RTOL:
            _remember(problem, kernel)
            return kernel(angle_deg, load)
        kernel = entry[2]
        if kernel is not None and type(angle_deg) is float and THETA_EDGE_DEG <= angle_deg <= _THETA_MAX \
                and type(load) is Load and type(squeeze_max) is float and type(zero_rtol) is float \
                and type(tie_rtol) is float:
            return kernel(angle_deg, load, squeeze_max, zero_rtol, tie_rtol)
    defaults = squeeze_max is _INF and zero_rtol is _ZERO_RTOL and tie_rtol is _TIE_RTOL
    if not defaults:
        squeeze_max, zero_rtol, tie_rtol = _checked_keywords(squeeze_max, zero_rtol, tie_rtol)
    if type(problem) is not GraspProblem:
        problem = as_problem(problem)
    if not (type(angle_deg) is float and THETA_EDGE_DEG <= angle_deg <= _THETA_MAX):
        angle_deg = _checked_angle(angle_deg)
    if type(load) is not Load:
        load = _checked_load(load)
    entry = _tier(problem)
    if entry[3 if defaults else 2] is None:
        entry[1] += 1
        if entry[1] < COMPILE_AFTER:
            return _generic(problem, angle_deg, load, squeeze_max, zero_rtol, tie_rtol)
        if defaults:
            entry[3] = compile_kernel(problem, _generic, fixed=(_INF, _ZERO_RTOL, _TIE_RTOL)).interval
        else:
            entry[2] = compile_kernel(problem, _generic).interval
    if defaults:
        return entry[3](angle_deg, load)
    return entry[2](angle_deg, load, squeeze_max, zero_rtol, tie_rtol)


def squeeze_function(problem: GraspProblem, *, squeeze_max: float = _INF, zero_rtol: float = _ZERO_RTOL,
                     tie_rtol: float = _TIE_RTOL):
    """The problem's scalar squeeze interval as one compiled function: compile once, call many times.

    Parameters
    ----------
    problem : GraspProblem
    squeeze_max, zero_rtol, tie_rtol : float
        As in :func:`squeeze_interval`, fixed for every call.

    Returns
    -------
    callable
        ``squeeze_at(angle_deg, load=NOMINAL_LOAD) -> SqueezeInterval``: the
        result of ``squeeze_interval(problem, angle_deg, load, ...)``, bit for
        bit, binding names included.  It checks its arguments as
        :func:`squeeze_interval` does (θ within the edge bound, ``load`` a
        :class:`Load`) and raises :class:`~grasp2f.ModelError` otherwise.

    Notes
    -----
    The problem's rows are traced and compiled now (10–20 ms; see
    :mod:`grasp2f.squeeze_scalar`), with the three constants above written
    into the code, so a call skips what :func:`squeeze_interval` does per call
    (the argument checks of every keyword, the kernel cache look-up).  This is
    the counterpart of an LP model built once per problem and re-solved per
    grasp: use it for many grasps of one problem, e.g. a controller's loop.

    Examples
    --------
    >>> from grasp2f import Load, load_config, squeeze_function
    >>> at = squeeze_function(load_config("configs/whalen1988.toml"))
    >>> si = at(135.0, Load(180.0, 1.0))
    >>> round(si.hi, 12), si.hi_binding
    (1.62132034356, ('crush contact 1', 'crush contact 2'))
    """
    problem = as_problem(problem)
    at = compile_kernel(problem, _generic, fixed=_checked_keywords(squeeze_max, zero_rtol, tie_rtol)).interval
    at.__qualname__ = at.__name__ = "squeeze_at"
    at.__doc__ = "The squeeze interval of this problem at (angle_deg, load): see grasp2f.squeeze_function."
    return at


def _checked_keywords(squeeze_max, zero_rtol, tie_rtol) -> tuple[float, float, float]:
    """The three keywords of the scalar paths as floats, or :class:`ModelError` naming the one that is not a number."""
    out = []
    for name, value in (("squeeze_max", squeeze_max), ("zero_rtol", zero_rtol), ("tie_rtol", tie_rtol)):
        if type(value) is not float:
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ModelError(f"{name} must be a number (got {value!r})")
            try:
                value = float(value)
            except OverflowError:
                raise ModelError(f"{name} must be a number within the float range (got {value!r})") from None
        out.append(value)
    return out[0], out[1], out[2]


def _remember(problem: GraspProblem, kernel) -> None:
    global _LAST
    _LAST = (problem, kernel)


def _checked_angle(angle_deg) -> float:
    """θ as a float, or :class:`ModelError` (the scalar paths' slow branch)."""
    check_grasp_angle(angle_deg, "angle_deg")
    return float(angle_deg)


def _checked_load(load) -> Load:
    """``load`` when it is a :class:`Load`, else :class:`ModelError`."""
    if isinstance(load, Load):
        return load
    raise ModelError(f"load must be a grasp2f.Load (got {type(load).__name__}: {load!r})")


def _generic(problem: GraspProblem, angle_deg: float, load: Load, squeeze_max, zero_rtol, tie_rtol) -> SqueezeInterval:
    """:func:`squeeze_interval` by the generic scalar path: :func:`_ab_rows` on floats, then every row classified.

    Also the compiled kernel's answer in its rare cases (a coefficient zero to
    ``zero_rtol``, a non-finite one, ``zero_rtol`` outside [0, 1)).
    """
    names, geo_names, columns = _scalar_table(problem)
    t = math.radians(angle_deg)
    sal, cal = sincos_deg_scalar(load.angle_deg)
    a, b, geom = _ab_rows(problem, math.sin(t), math.cos(t), -load.force * sal, load.force * cal,
                          load.moment, MATH_OPS, columns)
    return _interval_from_rows(angle_deg, load, names, geo_names, a, b, geom, squeeze_max, zero_rtol, tie_rtol)


_SET_DICT = vars(SqueezeInterval)["__dict__"].__set__
_THETA_MAX = 180.0 - THETA_EDGE_DEG


def _new(angle_deg, load, lo, hi, lo_b, hi_b, conflict, _make=object.__new__, _set=_SET_DICT) -> SqueezeInterval:
    """``SqueezeInterval(...)`` at half the cost: the same fields, set at once (it has no ``__post_init__``)."""
    si = _make(SqueezeInterval)
    _set(si, {"angle_deg": angle_deg, "load": load, "lo": lo, "hi": hi, "lo_binding": lo_b, "hi_binding": hi_b,
              "conflict": conflict})
    return si


def _pose_fails(angle_deg, load, geo_names, geom) -> SqueezeInterval:
    """No squeeze holds: the hand cannot take the pose.  The failing geometric rows are named.

    A nan row belongs to an unreachable finger; its reach row (negative) is named instead.
    """
    bad = [n for n, g in zip(geo_names, geom) if g < 0]  # nan < 0 is False
    return _new(angle_deg, load, None, None, (), (), tuple(dict.fromkeys(bad)) if len(bad) > 1 else tuple(bad))


def _interval_from_rows(angle_deg, load, names, geo_names, a, b, geom, squeeze_max, zero_rtol: float,
                        tie_rtol: float) -> SqueezeInterval:
    """The squeeze interval from every row a_k + b_k λ' ≥ 0 and the geometric margins (the generic decision)."""
    for g in geom:
        if not g >= 0:  # nan (a finger cannot reach) fails too
            return _pose_fails(angle_deg, load, geo_names, geom)
    lows, highs, never = _classify(names, a, b, zero_rtol)
    if never:
        return SqueezeInterval(angle_deg, load, None, None, (), (), tuple(dict.fromkeys(never)))
    lo, lo_b = _pick(lows, max, tie_rtol)
    hi, hi_b = _pick(highs, min, tie_rtol)
    if lo is None or lo <= VERDICT_RTOL:  # 0 only to rounding: a λ'min of 1e-10 is a real bound
        lo_b = lo_b if lo is not None and abs(lo) <= VERDICT_RTOL else ()
        lo = 0.0
    if hi is None or hi >= squeeze_max:
        hi_b = hi_b if hi is not None and abs(hi - squeeze_max) <= tie_rtol * max(1.0, abs(hi)) else ()
        hi = squeeze_max
    if lo > hi + tie_rtol * max(1.0, abs(hi)):
        conflict = (lo_b or ("squeeze ≥ 0",)) + (hi_b or ("squeeze ≤ max",))
        return SqueezeInterval(angle_deg, load, None, None, (), (), tuple(dict.fromkeys(conflict)))
    return SqueezeInterval(angle_deg, load, lo, max(lo, hi), lo_b, hi_b, ())
