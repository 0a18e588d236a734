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
from dataclasses import dataclass

import numpy as np

from .certify import MAX_STEPS, settle
from .checks import (
    THETA_EDGE_DEG,
    check_broadcast,
    check_count,
    check_grasp_angle,
    check_load_arrays,
    check_squeeze_keywords,
    check_theta,
)
from .constraints import constraints_of
from .evaluate import _RAD, BLOCK, flat_block
from .model.grasp import sincos_deg, sincos_deg_scalar
from .model.ops import MATH_OPS, NUMPY_OPS
from .model.rows import GEOMETRIC, row_values
from .problem import NOMINAL_LOAD, VERDICT_RTOL, GraspProblem, Load, as_problem, check_load


def _range_block(problem, th, al, f, m, squeeze_max, zero_rtol, max_steps):
    """:func:`squeeze_range` on one block of flat arrays: (lo, hi), each shape (n,)."""
    t = th * _RAD
    s, c = np.sin(t), np.cos(t)
    sa, ca = sincos_deg(al)  # exact at multiples of 90°
    v = row_values(problem, problem.rows, s, c, -f * sa, f * ca, m, NUMPY_OPS)
    n = t.shape
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ok = np.ones(n, bool)
        mask = np.empty(n, bool)
        for g in v.geom:  # reach and clearance: θ only (nan, an unreachable pose, fails)
            ok &= np.greater_equal(g, 0, out=mask)
        lo = np.zeros(n)
        hi = np.full(n, float(squeeze_max))
        tol, ntol, mag, x = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
        never = np.empty(n, bool)
        for a, b in zip(v.a, v.b):
            np.abs(a, out=tol)
            np.abs(b, out=mag)
            np.maximum(tol, mag, out=tol)
            np.maximum(tol, 1.0, out=tol)
            tol *= zero_rtol  # zero_rtol · max(1, |a|, |b|)
            np.negative(tol, out=ntol)
            np.divide(a, b, out=x)
            np.negative(x, out=x)
            # the bound where the row bounds λ' (a select and a plain max/min: a masked ufunc is slower)
            np.maximum(lo, np.where(np.greater(b, tol, out=mask), x, -np.inf), out=lo)
            np.minimum(hi, np.where(np.less(b, ntol, out=mask), x, np.inf), out=hi)
            np.less_equal(mag, tol, out=never)  # λ'-coefficient zero to zero_rtol …
            never &= np.less(a, ntol, out=mask)  # … and the row fails: it never holds
            np.greater(ok, never, out=ok)  # ok and not never
            ok &= np.isfinite(a, out=mask)  # b is finite wherever the pose exists (C'_h is bounded)
        unbounded = np.nonzero(np.isinf(hi) & ok)[0]
        if len(unbounded):  # an unbounded end is a real one: no λ' beyond fails, however small a falling slope
            u = np.full(len(unbounded), float(squeeze_max))
            for a, b in zip(v.a, v.b):
                bu = b[unbounded]
                np.minimum(u, np.negative(np.divide(a[unbounded], bu)), out=u, where=bu < 0)
            hi[unbounded] = u
        ok &= np.less_equal(lo, hi, out=mask)
        lo, hi, ok = _settle_ends(v, lo, hi, ok, max_steps)
        lo[~ok] = np.nan
        hi[~ok] = np.nan
    return lo, hi


def _settle_ends(v, lo, hi, ok, max_steps):
    """Both ends of every interval checked by the verdict (every row a + b λ' ≥ 0) and settled inward.

    A λ'min within rounding of 0 becomes 0 where λ' = 0 holds.  Where an end
    fails it moves to the nearest holding λ' (:func:`~grasp2f.certify.settle`);
    where none holds between the two ends there is no interval.
    """
    def verdict(i):
        """The verdict at points of grasps ``i``: their rows gathered once, as two (K, len(i)) arrays."""
        a = np.stack([ak[i] for ak in v.a])
        b = np.stack([bk[i] for bk in v.b])
        every = np.arange(a.shape[1])

        def holds(j, pts):
            if type(j) is not slice and len(j) == len(every) and np.array_equal(j, every):
                j = slice(None)  # every grasp, in order (settle's first call): views, not gathers
            return np.all(a[:, j] + b[:, j] * pts >= 0, axis=0)
        return holds

    idx = np.nonzero(ok)[0]
    if not len(idx):
        return lo, hi, ok
    near0 = idx[(lo[idx] > 0) & (lo[idx] <= VERDICT_RTOL)]
    if len(near0):
        zero = verdict(near0)(slice(None), np.zeros(len(near0)))
        lo[near0[zero]] = 0.0
    # the verdict at both ends of every grasp at once, on whole arrays (no gathers); an infinite end is no
    # point (every row rises or stays there): it is not checked
    n = lo.shape
    lo_ok, hi_ok, mask, m = ok.copy(), ok.copy(), np.empty(n, bool), np.empty(n)
    for a, b in zip(v.a, v.b):
        np.multiply(b, lo, out=m)
        m += a
        lo_ok &= np.greater_equal(m, 0, out=mask)
        np.multiply(b, hi, out=m)
        m += a
        hi_ok &= np.greater_equal(m, 0, out=mask)
    lo_ok |= np.isinf(lo)
    hi_ok |= np.isinf(hi)
    for x, other, x_ok in ((lo, hi, lo_ok), (hi, lo, hi_ok)):
        bad = np.nonzero(ok & ~x_ok)[0]
        if len(bad):
            x[bad] = settle(x[bad], other[bad], verdict(bad), max_steps=max_steps)
    ok &= np.isfinite(lo, out=mask)
    ok &= np.less_equal(lo, hi, out=mask)  # False where hi is nan
    return lo, hi, ok


def squeeze_range(problem: GraspProblem, angle_deg, load_angle_deg=180.0, force=1.0, moment=0.0, *,
                  squeeze_max=math.inf, zero_rtol: float = 1e-12, block: int = BLOCK,
                  max_steps: int = MAX_STEPS):
    """Vectorised feasible squeeze interval [λ'min, λ'max] per grasp.

    Parameters
    ----------
    problem : GraspProblem
    angle_deg, load_angle_deg, force, moment : array_like
        θ (degrees, in (0, 180)), α (degrees), F*, M*; broadcast together.
    squeeze_max : float
        Upper limit of the controller's squeeze, ≥ 0 (default unbounded).
    zero_rtol : float
        Relative size, in [0, 1), below which a row's λ'-coefficient counts as
        zero when the bounds are picked (the ends are then checked by the
        verdict itself, so it changes no verdict).
    block : int
        Grasps per block of the kernel, ≥ 1 (speed and memory only).
    max_steps : int
        Step cap of the end check (:func:`~grasp2f.certify.settle`).

    Returns
    -------
    (lo, hi) : ndarray, each of the broadcast shape
        The interval, nan where no squeeze holds; hi is inf when unbounded.
        Both ends hold by the verdict of :func:`~grasp2f.evaluate`, and
        hi ≤ squeeze_max.

    Examples
    --------
    >>> from grasp2f import load_config, squeeze_range
    >>> lo, hi = squeeze_range(load_config("configs/whalen1988.toml"), [100.0, 135.0, 170.0])
    >>> lo.round(6).tolist(), hi.round(6).tolist()
    ([0.350104, 0.0, nan], [1.099238, 1.62132, nan])
    """
    problem = as_problem(problem)
    angle_deg = check_grasp_angle(angle_deg, "angle_deg")
    load_angle_deg, force, moment = check_load_arrays(load_angle_deg, force, moment)
    check_broadcast(angle_deg=angle_deg, load_angle_deg=load_angle_deg, force=force, moment=moment)
    block = check_count(block, "block")
    squeeze_max, zero_rtol = check_squeeze_keywords(squeeze_max, zero_rtol, 0.0)[:2]
    max_steps = check_count(max_steps, "max_steps")
    arrays = np.broadcast_arrays(angle_deg, load_angle_deg, force, moment)
    n = arrays[0].size
    lo, hi = np.empty(n), np.empty(n)
    for start in range(0, n, block):
        stop = min(n, start + block)
        th, al, f, m = (flat_block(v, start, stop) for v in arrays)
        lo[start:stop], hi[start:stop] = _range_block(problem, th, al, f, m, squeeze_max, zero_rtol, max_steps)
    return lo.reshape(arrays[0].shape), hi.reshape(arrays[0].shape)


@dataclass(frozen=True)
class SqueezeInterval:
    """The feasible squeeze at one grasp angle and load.

    Attributes
    ----------
    angle_deg : float
    load : Load
    lo, hi : float or None
        λ'min, λ'max (hi may be inf); None when no squeeze holds.  Both ends
        hold by the verdict of :func:`~grasp2f.evaluate`; hi ≤ squeeze_max.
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


_THETA_MAX = 180.0 - THETA_EDGE_DEG


def squeeze_interval(problem: GraspProblem, angle_deg: float, load: Load = NOMINAL_LOAD, *,
                     squeeze_max: float = math.inf, zero_rtol: float = 1e-12,
                     tie_rtol: float = 1e-9, max_steps: int = MAX_STEPS) -> SqueezeInterval:
    """Closed-form feasible squeeze interval with the binding constraints.

    Parameters
    ----------
    problem : GraspProblem
    angle_deg : float
        θ in [1e-9°, 180° − 1e-9°].
    load : Load
    squeeze_max : float
        The controller's largest squeeze (λ'), ≥ 0; default unbounded.
    zero_rtol : float
        Relative size, in [0, 1), below which a λ'-coefficient counts as zero
        when the bounds are picked (the verdict at the ends decides).
    tie_rtol : float
        Relative tolerance, in [0, 1), under which two bounds tie: both are named.
        It names; it never widens the interval.
    max_steps : int
        Step cap of the end check (:func:`~grasp2f.certify.settle`).

    Returns
    -------
    SqueezeInterval

    Notes
    -----
    The rows are those of :func:`~grasp2f.constraints.row_values` on Python
    floats — the same operations as :func:`~grasp2f.evaluate` on arrays, so
    the same bits — and both ends are checked by that verdict: an end that
    fails by rounding moves inward to the nearest λ' that holds, and bounds
    that cross give no interval.

    Examples
    --------
    At the thesis grasp θ = 135° the crush limit C'max = 1.5 caps the squeeze
    at λ' sin θ + 1/(2√2) = 1.5, i.e. λ'max = 3/√2 − 1/2:

    >>> from grasp2f import load_config, squeeze_interval
    >>> si = squeeze_interval(load_config("configs/whalen1988.toml"), 135.0)
    >>> round(si.hi, 12), si.hi_binding
    (1.62132034356, ('crush contact 1', 'crush contact 2'))

    Both friction cones are exactly tight at λ' = 0 there (thesis Table 4.1:
    friction alone needs θ ≥ 135° without squeeze).  In floating point the
    margin at λ' = 0 is −4e-17, so ``evaluate`` says 0 fails, and the
    interval starts a rounding step above it — where ``evaluate`` holds:

    >>> 0 < si.lo < 1e-16, si.lo_binding
    (True, ('friction contact 1', 'friction contact 2'))
    """
    if type(problem) is not GraspProblem:
        problem = as_problem(problem)
    if not (type(angle_deg) is float and THETA_EDGE_DEG <= angle_deg <= _THETA_MAX):
        angle_deg = check_theta(angle_deg)
    if type(load) is not Load:
        load = check_load(load)
    squeeze_max, zero_rtol, tie_rtol = check_squeeze_keywords(squeeze_max, zero_rtol, tie_rtol)
    if type(max_steps) is not int or max_steps < 1:
        max_steps = check_count(max_steps, "max_steps")
    t = angle_deg * _RAD
    sal, cal = sincos_deg_scalar(load.angle_deg)
    f = load.force
    v = row_values(problem, problem.rows, math.sin(t), math.cos(t), -f * sal, f * cal, load.moment, MATH_OPS)
    return _interval_from_rows(angle_deg, load, problem, v, squeeze_max, zero_rtol, tie_rtol, max_steps)


def squeeze_function(problem: GraspProblem, *, squeeze_max: float = math.inf, zero_rtol: float = 1e-12,
                     tie_rtol: float = 1e-9, max_steps: int = MAX_STEPS):
    """The problem's scalar squeeze interval with its keywords fixed: check once, call many times.

    Parameters
    ----------
    problem : GraspProblem
    squeeze_max, zero_rtol, tie_rtol, max_steps
        As in :func:`squeeze_interval`, checked now and fixed for every call.

    Returns
    -------
    callable
        ``squeeze_at(angle_deg, load=NOMINAL_LOAD) -> SqueezeInterval``: the
        result of ``squeeze_interval(problem, angle_deg, load, ...)``.  It
        checks θ and ``load`` as :func:`squeeze_interval` does and raises
        :class:`~grasp2f.ModelError` otherwise.

    Examples
    --------
    >>> from grasp2f import Load, load_config, squeeze_function
    >>> at = squeeze_function(load_config("configs/whalen1988.toml"))
    >>> si = at(135.0, Load(180.0, 1.0))
    >>> round(si.hi, 12), si.hi_binding
    (1.62132034356, ('crush contact 1', 'crush contact 2'))
    """
    problem = as_problem(problem)
    squeeze_max, zero_rtol, tie_rtol = check_squeeze_keywords(squeeze_max, zero_rtol, tie_rtol)
    steps = check_count(max_steps, "max_steps")

    def squeeze_at(angle_deg: float, load: Load = NOMINAL_LOAD) -> SqueezeInterval:
        """The squeeze interval of this problem at (angle_deg, load): see grasp2f.squeeze_function."""
        return squeeze_interval(problem, angle_deg, load, squeeze_max=squeeze_max, zero_rtol=zero_rtol,
                                tie_rtol=tie_rtol, max_steps=steps)

    return squeeze_at


def _geo_names(problem: GraspProblem) -> tuple[str, ...]:
    return tuple(c.name for c in constraints_of(problem) if c.family in GEOMETRIC)


def _pose_fails(angle_deg, load, problem, geom) -> SqueezeInterval:
    """No squeeze holds: the hand cannot take the pose.  The failing geometric rows are named.

    A nan row belongs to an unreachable finger; its reach row (negative) is named instead.
    """
    bad = [n for n, g in zip(_geo_names(problem), geom) if g < 0]  # nan < 0 is False
    return SqueezeInterval(angle_deg, load, None, None, (), (), tuple(dict.fromkeys(bad)))


def _holds_at(v, x: float) -> bool:
    """The verdict's load rows at λ' = x (floats): every a_k + b_k x ≥ 0."""
    for a, b in zip(v.a, v.b):
        if not a + b * x >= 0:
            return False
    return True


def _settled(v, x: float, other: float, max_steps: int) -> float:
    """``x`` if the verdict holds there, else the nearest holding λ' towards ``other`` (nan: none)."""
    if _holds_at(v, x):
        return x
    y = x
    for _ in range(4):  # the rounding of −a/b: an ulp or two inward decides (settle's first steps, on floats)
        y = math.nextafter(y, other)
        if (y - other) * (x - other) < 0:
            break
        if _holds_at(v, y):
            return y
    a = [np.array([ak]) for ak in v.a]
    b = [np.array([bk]) for bk in v.b]

    def holds(_, pts):
        res = np.ones(len(pts), bool)
        for ak, bk in zip(a, b):
            res &= ak + bk * pts >= 0
        return res

    return float(settle([x], [other], holds, max_steps=max_steps)[0])


def _tied(names, items, v: float, tie_rtol: float) -> tuple:
    """The names of the (value, row) bounds within ``tie_rtol`` of the binding one ``v``, once each, in row order."""
    tol = tie_rtol * (v if v > 1.0 else -v if v < -1.0 else 1.0)  # tie_rtol · max(1, |v|)
    return tuple(dict.fromkeys([names[k] for x, k in items if abs(x - v) <= tol]))


def _interval_from_rows(angle_deg, load, problem, v, squeeze_max, zero_rtol: float, tie_rtol: float,
                        max_steps: int) -> SqueezeInterval:
    """The squeeze interval from every row a_k + b_k λ' ≥ 0 and the geometric margins, ends checked by the verdict.

    One pass over the rows sorts them: rows whose λ'-coefficient is zero to
    ``zero_rtol``·max(1, |a|, |b|) count as constant (a falling one still
    bounds an otherwise unbounded end); a constant row that fails, or one
    that is not finite, never holds.  The binding bound of each end is the
    largest lower / smallest upper −a/b, with every row tied to it within
    ``tie_rtol`` named; the verdict at the ends decides the rest.
    """
    for g in v.geom:
        if not g >= 0:  # nan (a finger cannot reach) fails too
            return _pose_fails(angle_deg, load, problem, v.geom)
    a_rows, b_rows = v.a, v.b
    lows: list = []  # (−a/b, row) of the rows that bound λ' from below
    highs: list = []  # … from above
    falling: list = []  # rows with a falling λ'-coefficient that counts as zero
    never: list = []
    lo = -math.inf
    hi = hi_fall = math.inf
    z = zero_rtol
    # Every row finite (a non-finite one makes a sum non-finite; a sum that overflows only takes the
    # general branch): then |b| > z·max(1, |a|, |b|) is |b| > z and |b| > z|a| exactly (z|b| < |b| for z < 1).
    finite = math.isfinite(sum(a_rows) + sum(b_rows))
    k = -1
    for ak, bk in zip(a_rows, b_rows):
        k += 1
        if finite:
            za = z * (ak if ak >= 0.0 else -ak)
            if bk > z and bk > za:
                x = -ak / bk
                lows.append((x, k))
                if x > lo:
                    lo = x
                continue
            if bk < -z and -bk > za:
                x = -ak / bk
                highs.append((x, k))
                if x < hi:
                    hi = x
                continue
        ta = ak if ak >= 0.0 else -ak
        tb = bk if bk >= 0.0 else -bk
        tk = z * (tb if tb > ta else ta) if ta > 1.0 or tb > 1.0 else z  # zero_rtol·max(1, |a|, |b|)
        if ak - ak != 0.0 or bk - bk != 0.0:  # inf or nan
            never.append(k)
        elif bk > tk:
            x = -ak / bk
            lows.append((x, k))
            if x > lo:
                lo = x
        elif bk < -tk:
            x = -ak / bk
            highs.append((x, k))
            if x < hi:
                hi = x
        elif ak < -tk:
            never.append(k)
        elif bk < 0.0:
            x = -ak / bk
            falling.append((x, k))
            if x < hi_fall:
                hi_fall = x
    names = problem.rows.names
    if never:
        return SqueezeInterval(angle_deg, load, None, None, (), (), tuple(dict.fromkeys([names[k] for k in never])))
    lo_b = _tied(names, lows, lo, tie_rtol) if lows else ()
    if not highs:
        highs, hi = falling, hi_fall
    hi_b = _tied(names, highs, hi, tie_rtol) if highs else ()
    if not lows or lo <= 0.0:
        lo_b = lo_b if lows and lo == 0.0 else ()
        lo = 0.0
    elif lo <= VERDICT_RTOL and _holds_at(v, 0.0):  # λ'min is 0 to rounding, and 0 holds
        lo = 0.0
    if not highs or hi >= squeeze_max:
        hi_b = hi_b if highs and hi == squeeze_max else ()
        hi = squeeze_max
    if lo <= hi:
        # both ends by the verdict, in one pass over the rows (the common case: both hold)
        hi_finite = hi < math.inf
        lo_ok = hi_ok = True
        for ak, bk in zip(a_rows, b_rows):
            if not ak + bk * lo >= 0:
                lo_ok = False
            if hi_finite and not ak + bk * hi >= 0:
                hi_ok = False
        if not lo_ok:
            lo = _settled(v, lo, hi, max_steps)
        if not hi_ok and lo == lo:
            hi = _settled(v, hi, lo, max_steps)
    if not lo <= hi:  # the bounds cross (nan: no λ' between them holds)
        conflict = (lo_b or ("squeeze ≥ 0",)) + (hi_b or ("squeeze ≤ max",))
        return SqueezeInterval(angle_deg, load, None, None, (), (), tuple(dict.fromkeys(conflict)))
    return SqueezeInterval(angle_deg, load, lo, hi, lo_b, hi_b, ())
