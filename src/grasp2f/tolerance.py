"""Tolerable load variations at a fixed grasp (Ch. V), in closed form.

θ, λ' and the joint angles are held fixed while the load varies (§5.2).  Each
constraint row is then, by :mod:`grasp2f.constraints`,

    2 sin θ · margin = c0 + cλ λ' + cx L_x + cy L_y + cM M*,
    (L_x, L_y) = F* (−sin α, cos α),

so it is linear in F* (§5.2) and in M* (§5.3), and of the form
A cos α + B sin α + C in α (§5.1).  Each row's set is solved exactly:

* linear  u + v x ≥ 0:  x ≥ −u/v (v > 0), x ≤ −u/v (v < 0), all/none (v = 0);
* sinusoid R cos(α − φ) + C ≥ 0 with R = hypot(A, B), φ = atan2(B, A):
  |α − φ| ≤ arccos(−C/R), all α if −C/R ≤ −1, none if −C/R > 1.

Domains: α ∈ [0°, 360°] (a band through 0° is two intervals), F* ∈ [0, ∞),
M* ∈ (−∞, ∞).
"""

from __future__ import annotations

__all__ = [
    "VARIABLES",
    "ALPHA_DOMAIN",
    "FORCE_DOMAIN",
    "MOMENT_DOMAIN",
    "LoadBand",
    "ToleranceResult",
    "load_tolerance",
    "linear_superlevel",
    "sinusoid_superlevel",
]

import math
from dataclasses import dataclass

import numpy as np

from .constraints import constraints_of, group_sets, margin_model
from .errors import ModelError
from .intervals import Interval, IntervalSet
from .problem import NOMINAL_LOAD, GraspProblem, Load

VARIABLES = ("alpha", "force", "moment")
ALPHA_DOMAIN = (0.0, 360.0)
FORCE_DOMAIN = (0.0, math.inf)
MOMENT_DOMAIN = (-math.inf, math.inf)


def linear_superlevel(u: float, v: float, domain, name: str, *, zero_tol: float = 0.0,
                      merge_tol: float = 1e-9) -> IntervalSet:
    """{x ∈ domain : u + v x ≥ 0}, ends labelled ``name``.

    ``|v| ≤ zero_tol`` (and ``|u| ≤ zero_tol``) count as exact zeros, so that
    rounding in the coefficients never turns "always" into a spurious bound
    at 1e16.  nan coefficients (an undefined margin) give the empty set.
    """
    lo_d, hi_d = domain
    if not (math.isfinite(u) and math.isfinite(v)):
        return IntervalSet.empty(domain, merge_tol)
    if abs(v) <= zero_tol:
        ok = u >= -zero_tol
        return IntervalSet.full(domain, merge_tol) if ok else IntervalSet.empty(domain, merge_tol)
    x0 = -u / v
    if v > 0:
        if x0 > hi_d:
            return IntervalSet.empty(domain, merge_tol)
        if x0 < lo_d and not _near(x0, lo_d, merge_tol):
            return IntervalSet.full(domain, merge_tol)
        iv = Interval(max(x0, lo_d), hi_d, (name,), ())
    else:
        if x0 < lo_d and not _near(x0, lo_d, merge_tol):
            return IntervalSet.empty(domain, merge_tol)
        if x0 > hi_d:
            return IntervalSet.full(domain, merge_tol)
        x0 = max(x0, lo_d)
        iv = Interval(lo_d, x0, (), (name,))
    return IntervalSet((iv,), tuple(domain), merge_tol)


def _near(a: float, b: float, tol: float) -> bool:
    return math.isfinite(b) and abs(a - b) <= tol * max(1.0, abs(b))


def sinusoid_superlevel(A: float, B: float, C: float, name: str, *, zero_tol: float = 0.0,
                        merge_tol: float = 1e-9) -> IntervalSet:
    """{α ∈ [0°, 360°] : A cos α + B sin α + C ≥ 0}, ends labelled ``name``.

    A band that wraps through 0° comes back as two intervals, [lo, 360] and
    [0, hi], whose 0°/360° ends are unlabelled (domain) ends.
    """
    dom = ALPHA_DOMAIN
    if not (math.isfinite(A) and math.isfinite(B) and math.isfinite(C)):
        return IntervalSet.empty(dom, merge_tol)
    R = math.hypot(A, B)
    if R <= zero_tol:
        return IntervalSet.full(dom, merge_tol) if C >= -zero_tol else IntervalSet.empty(dom, merge_tol)
    ratio = -C / R
    if ratio <= -1.0:
        return IntervalSet.full(dom, merge_tol)
    if ratio > 1.0:
        if ratio - 1.0 > zero_tol / R:
            return IntervalSet.empty(dom, merge_tol)
        ratio = 1.0  # tangency: a single direction
    phi = math.degrees(math.atan2(B, A))
    delta = math.degrees(math.acos(ratio))
    lo = (phi - delta) % 360.0
    hi = lo + 2.0 * delta
    if hi <= 360.0:
        ivs = [Interval(lo, hi, (name,), (name,))]
    else:
        ivs = [Interval(0.0, hi - 360.0, (), (name,)), Interval(lo, 360.0, (name,), ())]
    return IntervalSet.from_intervals(ivs, dom, merge_tol)


@dataclass(frozen=True)
class LoadBand:
    """The tolerable range of one load variable, others at their nominal.

    Attributes
    ----------
    variable : {"alpha", "force", "moment"}
    nominal : float
        The nominal value (α0 in degrees, F*0, M*0).
    band : IntervalSet
        Where every constraint holds (α in degrees, F*, M*).
    families, constraints : dict of str to IntervalSet
        Where each family / each single constraint holds.
    deviation : Interval or None
        α only: the connected band around α0 as deviations α − α0 in degrees
        (may span the 0°/360° cut); None when α0 itself fails.  A full circle
        is [−180, 180] with unlabelled ends.
    """

    variable: str
    nominal: float
    band: IntervalSet
    families: dict
    constraints: dict
    deviation: Interval | None = None


@dataclass(frozen=True)
class ToleranceResult:
    """Load-variation bands of one candidate grasp (θ, λ').

    ``reachable`` is False when a finger cannot reach its contact at θ: then
    every band is empty (a result, not an error).  ``violated`` lists the
    constraints that fail under the nominal load itself.
    """

    angle_deg: float
    squeeze: float
    load: Load
    reachable: bool
    violated: tuple
    alpha: LoadBand | None
    force: LoadBand | None
    moment: LoadBand | None

    @property
    def holds_at_nominal(self) -> bool:
        return not self.violated


def _alpha_deviation(band: IntervalSet, alpha0: float) -> Interval | None:
    a0 = alpha0 % 360.0
    comp = band.component(a0, tol=1e-12)
    if comp is None:
        return None
    if comp.lo == 0.0 and comp.hi == 360.0:
        return Interval(-180.0, 180.0)
    lo, hi, lb, hb = comp.lo, comp.hi, comp.lo_binding, comp.hi_binding
    ivs = band.intervals
    if lo == 0.0 and not lb and ivs[-1].hi == 360.0 and ivs[-1] is not comp:
        lo, lb = ivs[-1].lo - 360.0, ivs[-1].lo_binding
    if hi == 360.0 and not hb and ivs[0].lo == 0.0 and ivs[0] is not comp:
        hi, hb = ivs[0].hi + 360.0, ivs[0].hi_binding
    if hi - lo >= 360.0:
        return Interval(-180.0, 180.0)
    return Interval(lo - a0, hi - a0, lb, hb)


def load_tolerance(
    problem: GraspProblem,
    angle_deg: float,
    squeeze: float,
    load: Load = NOMINAL_LOAD,
    vary=VARIABLES,
    *,
    zero_rtol: float = 1e-12,
    merge_tol: float = 1e-9,
) -> ToleranceResult:
    """Exact α, F* and M* bands of the grasp (θ, λ') around ``load``.

    Parameters
    ----------
    problem : GraspProblem
    angle_deg : float
        θ ∈ (0°, 180°).
    squeeze : float
        λ' ≥ 0, held fixed while the load varies (Ch. V).
    load : Load
        The nominal load (α0, F*0, M*0); each band varies one of them.
    vary : iterable of {"alpha", "force", "moment"}
        Which bands to compute.
    zero_rtol : float
        A coefficient smaller than ``zero_rtol`` times the row's largest term
        counts as an exact zero (default 1e-12).
    merge_tol : float
        Relative tolerance for merging coincident ends.

    Returns
    -------
    ToleranceResult
    """
    vary = tuple(vary)
    for v in vary:
        if v not in VARIABLES:
            raise ModelError(f"unknown load variable {v!r}: use one of {', '.join(VARIABLES)}")
    if not (math.isfinite(angle_deg) and 0.0 < angle_deg < 180.0):
        raise ModelError(f"grasp angle must be in (0°, 180°) (got {angle_deg})")
    if not (math.isfinite(squeeze) and squeeze >= 0):
        raise ModelError(f"squeeze must be a finite number ≥ 0 (got {squeeze})")

    rows = constraints_of(problem)
    mm = margin_model(problem, math.radians(angle_deg))
    coef = mm.coefficients  # (n_load, 5)
    reach = mm.reach
    a0 = math.radians(load.angle_deg)
    sa, ca = math.sin(a0), math.cos(a0)
    lam, f0, m0 = float(squeeze), float(load.force), float(load.moment)
    big = max(1.0, abs(lam), abs(f0), abs(m0))

    def row_terms(k):
        c0, cl, cx, cy, cm = (float(v) for v in coef[k])
        tol = zero_rtol * big * max(abs(c0), abs(cl), abs(cx), abs(cy), abs(cm))
        return c0, cl, cx, cy, cm, tol

    bands: dict = {}
    for var in vary:
        dom = {"alpha": ALPHA_DOMAIN, "force": FORCE_DOMAIN, "moment": MOMENT_DOMAIN}[var]
        sets = []
        for k, row in enumerate(rows):
            if row.family == "reach":
                ok = bool(reach[k - mm.n_load] >= 0)
                sets.append(IntervalSet.full(dom, merge_tol) if ok else IntervalSet.empty(dom, merge_tol))
                continue
            c0, cl, cx, cy, cm, tol = row_terms(k)
            if var == "force":
                s = linear_superlevel(c0 + cl * lam + cm * m0, -cx * sa + cy * ca, dom, row.name,
                                      zero_tol=tol, merge_tol=merge_tol)
            elif var == "moment":
                s = linear_superlevel(c0 + cl * lam + f0 * (-cx * sa + cy * ca), cm, dom, row.name,
                                      zero_tol=tol, merge_tol=merge_tol)
            else:
                s = sinusoid_superlevel(f0 * cy, -f0 * cx, c0 + cl * lam + cm * m0, row.name,
                                        zero_tol=tol, merge_tol=merge_tol)
            sets.append(s)
        by_name, by_family, combined = group_sets(rows, sets, dom, merge_tol)
        nominal = {"alpha": load.angle_deg % 360.0, "force": f0, "moment": m0}[var]
        dev = _alpha_deviation(combined, load.angle_deg) if var == "alpha" else None
        bands[var] = LoadBand(var, nominal, combined, by_family, by_name, dev)

    from .contact import load_vector

    q = load_vector(lam, load.angle_deg, f0, m0)
    scaled = mm.scaled(q)
    violated = []
    for k, row in enumerate(rows):
        val = scaled[k]
        tol = row_terms(k)[5] if k < mm.n_load else 0.0
        if not (np.isfinite(val) and val >= -tol) and row.name not in violated:
            violated.append(row.name)
    reachable = bool(np.all(reach >= 0)) if reach.size else True
    return ToleranceResult(
        angle_deg=float(angle_deg), squeeze=lam, load=load, reachable=reachable,
        violated=tuple(violated), alpha=bands.get("alpha"), force=bands.get("force"),
        moment=bands.get("moment"),
    )
