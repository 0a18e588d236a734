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

from .constraints import GEOMETRIC, constraints_of, geometry_columns, geometry_margins, row_table
from .contact import contact_forces, load_vector
from .kinematics import torques_at
from .problem import NOMINAL_LOAD, GraspProblem, Load, as_problem, check_grasp_angle


def _a_b(problem, angle_deg, load_angle_deg, force, moment):
    """Rows as a + b λ' (true margins), straight from forces and torques.

    Every load row of :func:`~grasp2f.constraints_of` in order; the forces are
    C' = C'_p + λ' C'_h with C'_h = (sin θ, cos θ, sin θ, −cos θ) (Eq. 3.24)
    and the torques follow linearly.  Returns (rows, a, b, scale, reach_ok).
    """
    th = np.deg2rad(np.asarray(angle_deg, float))
    cp = contact_forces(th, load_vector(0.0, load_angle_deg, force, moment))
    s, c = np.sin(th), np.cos(th)
    ch = np.stack(np.broadcast_arrays(s, c, s, -c), axis=-1)
    shape = np.broadcast_shapes(cp.shape, ch.shape)
    cp, ch = np.broadcast_to(cp, shape), np.broadcast_to(ch, shape)
    rows = [r for r in constraints_of(problem) if r.family not in GEOMETRIC]
    tp = th_ = None
    joints, geom = geometry_columns(problem, np.broadcast_to(th, shape[:-1]))
    reach_ok = np.ones(shape[:-1], bool)
    with np.errstate(invalid="ignore"):
        for g in geom:  # reach and clearance: θ only (nan, an unreachable pose, fails)
            reach_ok &= g >= 0
    if problem.torque is not None:
        tp = torques_at(problem.hand, th, joints, cp)
        th_ = torques_at(problem.hand, th, joints, ch)
    # the rows of row_table with X = X_p + λ' X_h, each divided by its weight (a positive
    # factor: −a/b and every sign stay, and nothing overflows); contiguous columns are fast
    table = row_table(problem)
    xp = [cp[..., k].copy() for k in range(4)]
    xh = [ch[..., k].copy() for k in range(4)]
    if table.n_basis == 8:
        xp += [tp[..., k].copy() for k in range(4)]
        xh += [th_[..., k].copy() for k in range(4)]
    a_cols = table.columns(xp, 1.0, scaled=True)
    b_cols = table.columns(xh, 0.0, scaled=True)
    return rows, a_cols, b_cols, reach_ok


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
    check_grasp_angle(angle_deg, "angle_deg")
    _, a_list, b_list, reach_ok = _a_b(problem, angle_deg, load_angle_deg, force, moment)
    lo = np.zeros(reach_ok.shape)
    hi = np.full(reach_ok.shape, float(squeeze_max))
    ok = reach_ok.copy()
    with np.errstate(divide="ignore", invalid="ignore"):
        for a, b in zip(a_list, b_list):
            tol = zero_rtol * np.maximum(1.0, np.maximum(np.abs(a), np.abs(b)))
            x = -a / b
            lo = np.maximum(lo, np.where(b > tol, x, -np.inf))
            hi = np.minimum(hi, np.where(b < -tol, x, np.inf))
            ok &= ~(((np.abs(b) <= tol) & (a < -tol)) | ~np.isfinite(a) | ~np.isfinite(b))
    lo = np.where(lo <= tie_rtol, 0.0, lo)
    ok &= lo <= hi + tie_rtol * np.maximum(1.0, np.abs(hi))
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
    check_grasp_angle(angle_deg, "angle_deg")
    rows, a, b, reach_ok = _a_b(problem, angle_deg, load.angle_deg, load.force, load.moment)
    names = [c.name for c in rows]
    if not bool(reach_ok):
        _, geom = geometry_margins(problem, math.radians(angle_deg))
        geo_rows = [c for c in constraints_of(problem) if c.family in GEOMETRIC]
        # a nan clearance row belongs to an unreachable finger: its reach row is named
        bad = tuple(dict.fromkeys(c.name for c, m in zip(geo_rows, geom) if np.isfinite(m) and m < 0))
        return SqueezeInterval(float(angle_deg), load, None, None, (), (), bad)
    lows, highs, never = [], [], []
    for k, name in enumerate(names):
        ak, bk = float(a[k]), float(b[k])
        tk = zero_rtol * max(1.0, abs(ak), abs(bk))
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
