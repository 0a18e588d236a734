"""How hard may I squeeze?  The feasible λ' interval, in closed form.

At a fixed grasp angle and load every constraint row is affine in λ'
(:mod:`grasp2f.constraints`): 2 sin θ · margin_k = a_k + b_k λ'.  Rows with
b_k > 0 bound λ' from below (λ' ≥ −a_k/b_k), rows with b_k < 0 from above,
rows with b_k = 0 either always or never hold.  Intersected with λ' ≥ 0 (and
an optional λ' ≤ λ'max) this is one interval or empty: the feasible squeeze
set is convex.
"""

from __future__ import annotations

__all__ = ["SqueezeInterval", "squeeze_interval", "squeeze_range"]

import math
from dataclasses import dataclass

import numpy as np

from .constraints import margin_model
from .contact import load_vector
from .problem import NOMINAL_LOAD, GraspProblem, Load, as_problem


def _a_b(problem, angle_deg, load_angle_deg, force, moment):
    th = np.deg2rad(np.asarray(angle_deg, float))
    mm = margin_model(problem, th)
    q = load_vector(0.0, load_angle_deg, force, moment)  # (..., 4), λ' = 0
    q1 = np.concatenate([np.ones(q.shape[:-1] + (1,)), q], axis=-1)
    coef = mm.coefficients
    a = (coef @ q1[..., :, None])[..., 0]  # (..., K)
    b = coef[..., 1]
    scale = np.max(np.abs(coef), axis=-1) * np.maximum(1.0, np.max(np.abs(q1), axis=-1))[..., None]
    reach_ok = np.all(mm.reach >= 0, axis=-1) if mm.reach.shape[-1] else np.ones(th.shape, bool)
    return mm, a, b, scale, reach_ok


def squeeze_range(problem: GraspProblem, angle_deg, load_angle_deg=180.0, force=1.0, moment=0.0, *,
                  squeeze_max=math.inf, zero_rtol: float = 1e-12, tie_rtol: float = 1e-9):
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

    Returns
    -------
    (lo, hi) : ndarray, each of the broadcast shape
        The interval, nan where no squeeze holds; hi is inf when unbounded.
    """
    problem = as_problem(problem)
    shape = np.broadcast_shapes(*(np.shape(v) for v in (angle_deg, load_angle_deg, force, moment)))
    angle_deg = np.broadcast_to(np.asarray(angle_deg, float), shape)
    _, a, b, scale, reach_ok = _a_b(problem, angle_deg, load_angle_deg, force, moment)
    tol = zero_rtol * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        x = -a / b
    lower = np.where(b > tol, x, -np.inf)
    upper = np.where(b < -tol, x, np.inf)
    never = ((np.abs(b) <= tol) & (a < -tol)) | ~np.isfinite(a) | ~np.isfinite(b)
    lo = np.maximum(0.0, np.max(lower, axis=-1))
    hi = np.minimum(squeeze_max, np.min(upper, axis=-1))
    lo = np.where(lo <= tie_rtol, 0.0, lo)
    ok = reach_ok & ~np.any(never, axis=-1) & (lo <= hi + tie_rtol * np.maximum(1.0, np.abs(hi)))
    return np.where(ok, lo, np.nan), np.where(ok, np.maximum(lo, hi), np.nan)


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
                     squeeze_max: float = math.inf, zero_rtol: float = 1e-12,
                     tie_rtol: float = 1e-9) -> SqueezeInterval:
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
    """
    problem = as_problem(problem)
    mm, a, b, scale, reach_ok = _a_b(problem, angle_deg, load.angle_deg, load.force, load.moment)
    rows = [c for c in mm.constraints if c.family != "reach"]
    names = [c.name for c in rows]
    if not bool(reach_ok):
        bad = tuple(dict.fromkeys(c.name for c, m in zip(mm.constraints[mm.n_load:], mm.reach) if m < 0))
        return SqueezeInterval(float(angle_deg), load, None, None, (), (), bad)
    tol = zero_rtol * scale
    lows, highs, never = [], [], []
    for k, name in enumerate(names):
        ak, bk, tk = float(a[k]), float(b[k]), float(tol[k])
        if not (math.isfinite(ak) and math.isfinite(bk)):
            never.append(name)
        elif bk > tk:
            lows.append((-ak / bk, name))
        elif bk < -tk:
            highs.append((-ak / bk, name))
        elif ak < -tk:
            never.append(name)
    if never:
        return SqueezeInterval(float(angle_deg), load, None, None, (), (), tuple(dict.fromkeys(never)))

    def pick(items, best):
        if not items:
            return None, ()
        v = best(x for x, _ in items)
        tied = tuple(dict.fromkeys(n for x, n in items if abs(x - v) <= tie_rtol * max(1.0, abs(v))))
        return v, tied

    lo, lo_b = pick(lows, max)
    hi, hi_b = pick(highs, min)
    if lo is None or lo <= tie_rtol:
        lo_b = lo_b if lo is not None and abs(lo) <= tie_rtol else ()
        lo = 0.0
    if hi is None or hi >= squeeze_max:
        hi_b = hi_b if hi is not None and abs(hi - squeeze_max) <= tie_rtol * max(1.0, abs(hi)) else ()
        hi = squeeze_max
    if lo > hi + tie_rtol * max(1.0, abs(hi)):
        conflict = (lo_b or ("squeeze ≥ 0",)) + (hi_b or ("squeeze ≤ max",))
        return SqueezeInterval(float(angle_deg), load, None, None, (), (), tuple(dict.fromkeys(conflict)))
    return SqueezeInterval(float(angle_deg), load, lo, max(lo, hi), lo_b, hi_b, ())
