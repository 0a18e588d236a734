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

:func:`band_widths` is the same band's width around the nominal load, for
many (θ, λ') at once, as arrays (what :func:`grasp2f.optimize` searches).
"""

from __future__ import annotations

__all__ = [
    "load_tolerances",
    "VARIABLES",
    "ALPHA_DOMAIN",
    "FORCE_DOMAIN",
    "MOMENT_DOMAIN",
    "LoadBand",
    "ToleranceResult",
    "load_tolerance",
    "linear_superlevel",
    "sinusoid_superlevel",
    "row_set",
    "eliminate_squeeze",
    "AdaptiveBand",
    "adaptive_tolerance",
    "load_envelope",
]

import math
from dataclasses import dataclass

import numpy as np

from .checks import check_names, check_real, check_rtol, check_squeeze, check_squeeze_max, check_theta
from .constraints import constraints_of, group_sets, margin_model
from .errors import ModelError
from .evaluate import evaluate
from .intervals import Interval, IntervalSet
from .model.grasp import sincos_deg, sincos_deg_scalar
from .model.rows import GEOMETRIC
from .problem import NOMINAL_LOAD, VERDICT_RTOL, GraspProblem, Load, as_problem, check_load

VARIABLES = ("alpha", "force", "moment")
ALPHA_DOMAIN = (0.0, 360.0)
FORCE_DOMAIN = (0.0, math.inf)
MOMENT_DOMAIN = (-math.inf, math.inf)


def _label(name) -> tuple:
    return (name,) if isinstance(name, str) else tuple(name)


def linear_superlevel(u: float, v: float, domain, name, *, zero_tol: float = 0.0,
                      slope_tol: float | None = None, merge_tol: float = 1e-9) -> IntervalSet:
    """{x ∈ domain : u + v x ≥ 0}, ends labelled ``name`` (a str or a tuple of names).

    ``|u| ≤ zero_tol`` and ``|v| ≤ slope_tol`` (default ``zero_tol``) count as
    exact zeros, so that rounding in the coefficients never turns "always"
    into a spurious bound at 1e16.  nan coefficients (an undefined margin)
    give the empty set; a root beyond the largest float (−u/v overflows) is no
    bound.
    """
    lo_d, hi_d = domain
    slope_tol = zero_tol if slope_tol is None else slope_tol
    if not (math.isfinite(u) and math.isfinite(v)):
        return IntervalSet.empty(domain, merge_tol)
    if abs(v) <= slope_tol:
        ok = u >= -zero_tol
        return IntervalSet.full(domain, merge_tol) if ok else IntervalSet.empty(domain, merge_tol)
    with np.errstate(over="ignore"):
        x0 = float(np.float64(-u) / np.float64(v))
    if not math.isfinite(x0):  # |root| beyond the largest float: the sign of v decides at every finite x
        return IntervalSet.full(domain, merge_tol) if (x0 > 0) == (v < 0) else IntervalSet.empty(domain, merge_tol)
    if v > 0:
        if x0 > hi_d:
            return IntervalSet.empty(domain, merge_tol)
        if x0 < lo_d and not _near(x0, lo_d, merge_tol):
            return IntervalSet.full(domain, merge_tol)
        iv = Interval(max(x0, lo_d), hi_d, _label(name), ())
    else:
        if x0 < lo_d and not _near(x0, lo_d, merge_tol):
            return IntervalSet.empty(domain, merge_tol)
        if x0 > hi_d:
            return IntervalSet.full(domain, merge_tol)
        x0 = lo_d if _near(x0, lo_d, merge_tol) else max(x0, lo_d)
        iv = Interval(lo_d, x0, (), _label(name))
    return IntervalSet((iv,), tuple(domain), merge_tol)


def _near(a: float, b: float, tol: float) -> bool:
    return math.isfinite(b) and abs(a - b) <= tol * max(1.0, abs(b))


def sinusoid_superlevel(A: float, B: float, C: float, name, *, zero_tol: float = 0.0,
                        amplitude_tol: float | None = None, merge_tol: float = 1e-9) -> IntervalSet:
    """{α ∈ [0°, 360°] : A cos α + B sin α + C ≥ 0}, ends labelled ``name``.

    ``|C| ≤ zero_tol`` and ``hypot(A, B) ≤ amplitude_tol`` (default
    ``zero_tol``) count as exact zeros.  A band that wraps through 0° comes
    back as two intervals, [lo, 360] and [0, hi], whose 0°/360° ends are
    unlabelled (domain) ends; a set holding 0° also holds 360° (one
    direction), as a point [360, 360] if need be, and vice versa.
    """
    dom = ALPHA_DOMAIN
    amplitude_tol = zero_tol if amplitude_tol is None else amplitude_tol
    if not (math.isfinite(A) and math.isfinite(B) and math.isfinite(C)):
        return IntervalSet.empty(dom, merge_tol)
    R = math.hypot(A, B)
    if R <= amplitude_tol:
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
    lab = _label(name)
    if hi <= 360.0:
        ivs = [Interval(lo, hi, lab, lab)]
    else:
        ivs = [Interval(0.0, hi - 360.0, (), lab), Interval(lo, 360.0, lab, ())]
    # 0° and 360° are one direction: a set holding one holds the other (else an intersection with a set that
    # reaches the cut from the other side loses that direction)
    if ivs[0].lo == 0.0 and ivs[-1].hi < 360.0:
        ivs.append(Interval(360.0, 360.0, (), ()))
    elif ivs[-1].hi == 360.0 and ivs[0].lo > 0.0:
        ivs.insert(0, Interval(0.0, 0.0, (), ()))
    return IntervalSet.from_intervals(ivs, dom, merge_tol)


DOMAINS = {"alpha": ALPHA_DOMAIN, "force": FORCE_DOMAIN, "moment": MOMENT_DOMAIN}


def _slope_tol(row, big: float, zero_rtol: float) -> float:
    """Zero tolerance of a row's load coefficients.

    A load coefficient is compared with the row's other load coefficients,
    not with its constant: a crush limit of 1e15 makes the constant 1e15
    times the load terms, and the bound at F* ≈ 1e15 it gives is real.
    """
    return zero_rtol * big * max(abs(float(row[2])), abs(float(row[3])), abs(float(row[4])))


def row_set(var: str, row, name, squeeze: float, load: Load, *, zero_rtol: float = 1e-12,
            merge_tol: float = 1e-9) -> IntervalSet:
    """Where one constraint row holds as ``var`` varies, the rest at ``load``.

    Parameters
    ----------
    var : {"alpha", "force", "moment"}
    row : array_like, shape (5,)
        Coefficients over (1, λ', L_x, L_y, M*) (any positive scale).
    name : str or tuple of str
        Binding label of the row's ends.
    squeeze : float
        λ'.
    load : Load
        Values of the variables not varied.
    """
    sa, ca = sincos_deg_scalar(load.angle_deg)  # exact at multiples of 90°
    f0, m0 = float(load.force), float(load.moment)
    big = max(1.0, abs(squeeze), abs(f0), abs(m0))
    c0, cl, cx, cy, cm = (float(v) for v in row)
    slope = _slope_tol(row, big, zero_rtol)
    dom = DOMAINS[var]
    # a value counts as zero within zero_rtol of the summands it is made of (its rounding
    # scale): near θ → 0°, 180° every term is O(sin θ) and a fixed tolerance would hide signs
    const = (c0, cl * squeeze, cm * m0)
    tol = zero_rtol * sum(abs(t) for t in const)
    if var == "force":
        return linear_superlevel(sum(const), -cx * sa + cy * ca, dom, name,
                                 zero_tol=tol, slope_tol=slope, merge_tol=merge_tol)
    if var == "moment":
        terms = (c0, cl * squeeze, -f0 * cx * sa, f0 * cy * ca)
        return linear_superlevel(sum(terms), cm, dom, name, zero_tol=zero_rtol * sum(abs(t) for t in terms),
                                 slope_tol=slope, merge_tol=merge_tol)
    return sinusoid_superlevel(f0 * cy, -f0 * cx, sum(const), name,
                               zero_tol=tol, amplitude_tol=slope, merge_tol=merge_tol)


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
    families: dict[str, IntervalSet]
    constraints: dict[str, IntervalSet]
    deviation: Interval | None = None


@dataclass(frozen=True)
class ToleranceResult:
    """Load-variation bands of one candidate grasp (θ, λ').

    ``reachable`` is False when a finger cannot reach its contact at θ, and
    ``clear`` is False when the pose is not clear (a link through the object,
    the palm or the other finger): then every band is empty (a result, not an
    error).  ``violated`` lists the
    constraints that fail under the nominal load itself.
    """

    angle_deg: float
    squeeze: float
    load: Load
    reachable: bool
    clear: bool
    violated: tuple[str, ...]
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
        θ in [1e-9°, 180° − 1e-9°] (:data:`~grasp2f.problem.THETA_EDGE_DEG`).
    squeeze : float
        λ' ≥ 0, finite, held fixed while the load varies (Ch. V).
    load : Load
        The nominal load (α0, F*0, M*0); each band varies one of them.
    vary : {"alpha", "force", "moment"} or iterable of them
        Which bands to compute.
    zero_rtol : float
        A coefficient smaller than ``zero_rtol`` times the row's largest term
        counts as an exact zero, in [0, 1) (default 1e-12).
    merge_tol : float
        Relative tolerance under which coincident ends share their labels, in [0, 1)
        (default 1e-9).

    Returns
    -------
    ToleranceResult
        Every band's ends hold by the verdict of :func:`~grasp2f.evaluate`
        (:mod:`grasp2f.certify`); ``violated`` is that verdict at the
        nominal load.

    Raises
    ------
    ModelError
        Any argument outside its range, named in the message.

    Examples
    --------
    The thesis's candidate grasp θ = 135°, λ' = 1: α may swing ±45°, F* may
    grow to 3√2 − 2 before the crush limit binds:

    >>> from grasp2f import load_config, load_tolerance
    >>> res = load_tolerance(load_config("configs/whalen1988.toml"), 135.0, 1.0)
    >>> res.alpha.band.as_lists(), (res.alpha.deviation.lo, res.alpha.deviation.hi)
    ([[135.0, 225.0]], (-45.0, 45.0))
    >>> round(res.force.band.intervals[0].hi, 9), res.force.band.intervals[0].hi_binding
    (2.242640687, ('crush contact 1', 'crush contact 2'))
    """
    return load_tolerances(problem, angle_deg, squeeze, (load,), vary, zero_rtol=zero_rtol,
                           merge_tol=merge_tol)[0]


def load_tolerances(
    problem: GraspProblem,
    angle_deg: float,
    squeeze: float,
    loads,
    vary=VARIABLES,
    *,
    zero_rtol: float = 1e-12,
    merge_tol: float = 1e-9,
) -> list[ToleranceResult]:
    """:func:`load_tolerance` of one grasp (θ, λ') around each of several nominal loads, certified together.

    The grasp's row coefficients are found once; each load's bands are the
    closed forms of :func:`load_tolerance`, and their ends are checked by the
    verdict of :func:`~grasp2f.evaluate` for all loads in one pass per round
    (a move's samples: ``grasp2f motion --plot``).  Each result is the one
    :func:`load_tolerance` gives for that load alone.

    Parameters
    ----------
    problem, angle_deg, squeeze, vary, zero_rtol, merge_tol
        As for :func:`load_tolerance`.
    loads : sequence of Load
        The nominal loads (α0, F*0, M*0).

    Returns
    -------
    list of ToleranceResult
        One per load, in order.

    Raises
    ------
    ModelError
        Any argument outside its range, named in the message.
    """
    problem = as_problem(problem)
    vary = check_names(vary, "vary", VARIABLES, "load variable")
    angle_deg, squeeze = check_theta(angle_deg), check_squeeze(squeeze)
    loads = [check_load(ld) for ld in loads]
    zero_rtol, merge_tol = check_rtol(zero_rtol, "zero_rtol"), check_rtol(merge_tol, "merge_tol")
    if not loads:
        return []
    rows = constraints_of(problem)
    mm = margin_model(problem, math.radians(angle_deg))
    lam, th = float(squeeze), float(angle_deg)
    raw = [[_band_sets(var, rows, mm, lam, ld, zero_rtol, merge_tol) for ld in loads] for var in vary]
    certified = {var: _certified(problem, th, lam, loads, var, rows, sets, merge_tol) for var, sets in zip(vary, raw)}
    al0 = np.array([float(ld.angle_deg) for ld in loads])
    f0 = np.array([float(ld.force) for ld in loads])
    m0 = np.array([float(ld.moment) for ld in loads])
    devs: dict[int, Interval | None] = {}
    if "alpha" in vary:
        for i, (_, _, combined) in enumerate(certified["alpha"]):
            devs[i] = _alpha_deviation(combined, loads[i].angle_deg)
        _certify_deviations(problem, th, lam, al0, f0, m0, devs)
    nominal_ev = evaluate(problem, th, lam, al0, f0, m0)
    with np.errstate(invalid="ignore"):
        holds_at = nominal_ev.margins >= 0.0
    geo = [(row, mm.reach[k - mm.n_load]) for k, row in enumerate(rows) if row.family in GEOMETRIC]
    reachable = all(bool(m >= 0) for row, m in geo if row.family == "reach")
    clear = all(bool(m >= 0) for row, m in geo if row.family == "clearance")
    out = []
    for i, load in enumerate(loads):
        bands = {}
        for var in vary:
            by_name, by_family, combined = certified[var][i]
            nominal = {"alpha": load.angle_deg % 360.0, "force": float(load.force), "moment": float(load.moment)}[var]
            bands[var] = LoadBand(var, nominal, combined, by_family, by_name, devs.get(i) if var == "alpha" else None)
        violated = tuple(nm for nm, ok in zip(nominal_ev.names, holds_at[i]) if not ok)
        out.append(ToleranceResult(
            angle_deg=th, squeeze=lam, load=load, reachable=reachable, clear=clear, violated=violated,
            alpha=bands.get("alpha"), force=bands.get("force"), moment=bands.get("moment")))
    return out


def _certify_deviations(problem: GraspProblem, angle_deg: float, lam: float, al0, f0, m0,
                        devs: dict[int, Interval | None]) -> None:
    """Each α deviation (narrower than the circle) with its ends checked by the verdict at α0 + deviation, as a
    user adds them up; in place (None where nothing of it holds)."""
    from .certify import certify_sets

    todo = [(i, d) for i, d in devs.items() if d is not None and d.width < 360.0]
    if not todo:
        return
    which = [i for i, _ in todo]
    sel = np.array(which, int)

    def holds(k, d):
        j = sel[np.asarray(k, int)]
        return evaluate(problem, angle_deg, lam, al0[j] + d, f0[j], m0[j]).holds

    got = certify_sets([IntervalSet((d,), (-math.inf, math.inf)) for _, d in todo], holds, grow=0)
    for i, g in zip(which, got):
        devs[i] = g.intervals[0] if len(g) == 1 else None


def _certified(problem: GraspProblem, angle_deg: float, lam: float, loads, var: str, rows, sets, merge_tol: float):
    """One variable's bands around each load, checked at their ends by the verdict of :func:`~grasp2f.evaluate`
    (one group per load, all loads evaluated together)."""
    from .certify import certify_groups

    base = {"alpha": np.array([float(ld.angle_deg) for ld in loads]),
            "force": np.array([float(ld.force) for ld in loads]),
            "moment": np.array([float(ld.moment) for ld in loads])}

    def margins_ok(group, pts):
        g = np.asarray(group, int)
        al, f, m = (pts if v == var else base[v][g] for v in ("alpha", "force", "moment"))
        ev = evaluate(problem, angle_deg, lam, al, f, m)
        with np.errstate(invalid="ignore"):
            return ev.margins >= 0.0

    return certify_groups(sets, rows, margins_ok, DOMAINS[var], merge_tol)


def _check_vary(vary) -> tuple[str, ...]:
    out = (vary,) if isinstance(vary, str) else tuple(vary)
    for v in out:
        if v not in VARIABLES:
            raise ModelError(f"vary: unknown load variable {v!r}; use one of {', '.join(VARIABLES)}")
    return out


def _band_sets(var: str, rows, mm, lam: float, load: Load, zero_rtol: float, merge_tol: float) -> dict:
    """One variable's sets: each row's (closed form), intersected per constraint name."""
    dom = DOMAINS[var]
    sets = []
    for k, row in enumerate(rows):
        if row.family in GEOMETRIC:  # θ only: all or nothing (nan, an unreachable pose, fails)
            ok = bool(mm.reach[k - mm.n_load] >= 0)
            sets.append(IntervalSet.full(dom, merge_tol) if ok else IntervalSet.empty(dom, merge_tol))
        else:
            sets.append(row_set(var, mm.coefficients[k], row.name, lam, load, zero_rtol=zero_rtol,
                                merge_tol=merge_tol))
    return group_sets(rows, sets, dom, merge_tol)[0]


# ------------------------------------------------- band widths, vectorised
FULL_RTOL = 1e-13
"""How far past −C/R = −1 a row's arc must be to count as the whole circle in :func:`band_widths`."""


def _load_terms(coef, load: Load):
    """Per row the load-independent parts at the nominal load, for :func:`band_widths` and optimize.

    Parameters
    ----------
    coef : ndarray, shape (..., K, 5)
        :attr:`~grasp2f.constraints.MarginModel.coefficients` over (1, λ', L_x, L_y, M*).
    load : Load

    Returns
    -------
    dict of ndarray, each shape (..., K)
        ``c0``, ``cl``, ``cx``, ``cy``, ``cm`` (the columns); ``v`` =
        −c_x sin α0 + c_y cos α0 (the coefficient of F*); ``fx`` = F*0 v (the
        nominal force's term); ``nominal`` = c0 + fx + cm M*0 (the row at the
        nominal load and λ' = 0: the row there is ``nominal + cl λ'``).
    """
    sa, ca = sincos_deg_scalar(load.angle_deg)  # exact at multiples of 90°, as in row_set
    f0, m0 = float(load.force), float(load.moment)
    c0, cl, cx, cy, cm = (coef[..., j] for j in range(5))
    with np.errstate(invalid="ignore", over="ignore"):
        v = -cx * sa + cy * ca
        fx = f0 * v
        return dict(c0=c0, cl=cl, cx=cx, cy=cy, cm=cm, v=v, fx=fx, nominal=c0 + fx + cm * m0)


def band_widths(coef, geometry_ok, squeeze, load: Load, var: str, *, zero_rtol: float = 1e-12,
                verdict_rtol: float = VERDICT_RTOL, full_rtol: float = FULL_RTOL) -> np.ndarray:
    """Width of the band of ``var`` around the nominal load, for many (θ, λ') at once.

    The same band as ``load_tolerance(problem, θ, λ', load, (var,))`` — the
    component that holds the nominal value (``deviation`` for α) — from the
    same closed forms (§5.1–§5.3), as arrays instead of interval sets: every
    row's set is one interval of the variable (a half-line in F* or M*, an
    arc |α − φ_k| ≤ δ_k in α, or everything / nothing), so the band around
    the nominal value is [max of the lower ends, min of the upper ends].
    For α the arcs are written as deviations from α0: with
    c_k = φ_k − α0 wrapped into [−180°, 180°] the band is
    [max_k (c_k − δ_k), min_k (c_k + δ_k)] over the rows whose arc is not
    the whole circle (R_k ≤ −C_k: a row that holds in every direction).

    Parameters
    ----------
    coef : ndarray, shape (N, K, 5)
        :attr:`~grasp2f.constraints.MarginModel.coefficients` at N grasp angles.
    geometry_ok : ndarray of bool, shape (N,)
        Reach and clearance hold (:meth:`~grasp2f.constraints.MarginModel.geometry_ok`).
    squeeze : ndarray, shape (N, P)
        P values of λ' per grasp angle.
    load : Load
        The nominal load (α0, F*0, M*0).
    var : {"alpha", "force", "moment"}
    zero_rtol : float
        As in :func:`load_tolerance` (a coefficient below ``zero_rtol``
        times the row's terms is an exact zero).
    verdict_rtol : float
        Rounding allowance of "the nominal load holds": a row at the nominal
        load counts as holding when ≥ −verdict_rtol × the sum of its terms'
        sizes (:data:`~grasp2f.problem.VERDICT_RTOL`).
    full_rtol : float
        α only: a row holds in every direction when −C_k/R_k ≤ −1 − full_rtol
        (:data:`FULL_RTOL`).  Exactly at −1 rounding decides whether a gap of
        ~1e-6° remains (:func:`load_tolerance` may see one), so there the
        width is the smaller, gapped one: every width returned is one
        :func:`load_tolerance` confirms (or exceeds, by its merging of ends
        within ``merge_tol``).

    Returns
    -------
    ndarray, shape (N, P)
        The width (degrees of α — 360 when every direction holds — or units
        of F*, M*); −inf where the pose fails or the nominal load fails;
        +inf where nothing bounds F* (M*) above or below.

    Examples
    --------
    The thesis grasp θ = 135°, λ' = 1 tolerates α ∈ 180° ± 45° (as
    :func:`load_tolerance` says):

    >>> import numpy as np
    >>> from grasp2f import NOMINAL_LOAD, load_config
    >>> from grasp2f.constraints import margin_model
    >>> mm = margin_model(load_config("configs/whalen1988.toml").problem, np.radians([135.0]))
    >>> band_widths(mm.coefficients, mm.geometry_ok(), [[1.0]], NOMINAL_LOAD, "alpha").round(9).tolist()
    [[90.0]]
    """
    if var not in VARIABLES:
        raise ModelError(f"var: unknown load variable {var!r}; use one of {', '.join(VARIABLES)}")
    coef = np.asarray(coef, float)
    t = _load_terms(coef[:, None, :, :], load)  # (N, 1, K)
    lam = np.asarray(squeeze, float)[..., None]  # (N, P, 1)
    f0, m0 = float(load.force), float(load.moment)
    c0, cl, cx, cy, cm = t["c0"], t["cl"], t["cx"], t["cy"], t["cm"]
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        cll = cl * lam
        # the nominal load holds (within rounding of the summands, as load_tolerance's ``violated``)
        sa, ca = sincos_deg_scalar(load.angle_deg)
        size = np.abs(c0) + np.abs(cll) + np.abs(cx * (-f0 * sa)) + np.abs(cy * (f0 * ca)) + np.abs(cm * m0)
        holds = np.all(t["nominal"] + cll >= -verdict_rtol * size, axis=-1)
        big = np.maximum(np.maximum(1.0, np.abs(lam)), max(abs(f0), abs(m0)))
        slope = zero_rtol * big * np.maximum(np.abs(cx), np.maximum(np.abs(cy), np.abs(cm)))
        if var == "alpha":
            width = _alpha_widths(t, lam, load, slope, zero_rtol, full_rtol)
        else:
            if var == "force":
                u = c0 + cll + cm * m0
                v = t["v"]
            else:
                u = c0 + cll + t["fx"]
                v = cm
            v = np.broadcast_to(v, u.shape)
            bound = -u / v
            lo = np.max(np.where(v > slope, bound, -np.inf), axis=-1)
            hi = np.min(np.where(v < -slope, bound, np.inf), axis=-1)
            if var == "force":
                lo = np.maximum(lo, 0.0)  # F* ≥ 0
            width = np.maximum(hi - lo, 0.0)
    ok = holds & np.asarray(geometry_ok, bool)[:, None]
    return np.where(ok & ~np.isnan(width), width, -np.inf)


def _alpha_widths(t, lam, load: Load, slope, zero_rtol: float, full_rtol: float):
    """α-band widths (degrees) for :func:`band_widths`; rows as in :func:`row_set` (A cos α + B sin α + C)."""
    f0, m0 = float(load.force), float(load.moment)
    A, B = f0 * t["cy"], -f0 * t["cx"]
    R = np.hypot(A, B)
    C = t["c0"] + t["cl"] * lam + t["cm"] * m0
    tol = zero_rtol * (np.abs(t["c0"]) + np.abs(t["cl"] * lam) + np.abs(t["cm"] * m0))
    flat = R <= slope  # α-independent: everywhere or nowhere (nowhere fails the nominal verdict too)
    x = -C / R
    full = (flat & (C >= -tol)) | (~flat & (x <= -1.0 - full_rtol))
    delta = np.degrees(np.arccos(np.clip(x, -1.0, 1.0)))
    c = np.mod(np.degrees(np.arctan2(B, A)) - float(load.angle_deg) + 180.0, 360.0) - 180.0
    hi = np.min(np.where(full, np.inf, c + delta), axis=-1)
    lo = np.max(np.where(full, -np.inf, c - delta), axis=-1)
    every = np.all(full, axis=-1)
    return np.where(every, 360.0, np.clip(hi - lo, 0.0, 360.0))


# ----------------------------------------------------------- adaptive squeeze
SQUEEZE_MIN = "squeeze ≥ 0"
SQUEEZE_MAX = "squeeze ≤ max"


def eliminate_squeeze(rows5, names, squeeze_max: float = math.inf, *, zero_rtol: float = 1e-12):
    """Fourier–Motzkin elimination of λ' from rows affine in λ'.

    A load admits *some* λ' ∈ [0, squeeze_max] satisfying every row
    a_k + b_k λ' ≥ 0 exactly when every pair of a lower-bounding row i
    (b_i > 0) and an upper-bounding row j (b_j < 0) satisfies
    a_j b_i + a_i |b_j| ≥ 0, and every λ'-free row (b_k = 0) has a_k ≥ 0.
    The a's are affine in the load, so the result is again a set of rows over
    (1, λ', L_x, L_y, M*) — with a zero λ' column — and every band solver
    applies unchanged.

    Parameters
    ----------
    rows5 : ndarray, shape (K, 5)
    names : sequence of str
    squeeze_max : float
        Upper limit of λ' (inf: none).

    Returns
    -------
    (rows, labels) : ndarray (M, 5) and list of tuple of str
        Each label names the rows whose pair the new row encodes.
    """
    rows5 = np.asarray(rows5, float)
    lower: list[tuple[np.ndarray, float, str]] = []
    upper: list[tuple[np.ndarray, float, str]] = []
    out: list[np.ndarray] = []
    labels: list[tuple[str, ...]] = []
    e0 = np.zeros(5)
    e0[0] = 1.0
    for row, name in zip(rows5, names):
        a = row.copy()
        b = a[1]
        a[1] = 0.0
        tol = zero_rtol * np.max(np.abs(row))
        if not np.all(np.isfinite(row)):
            out.append(np.full(5, np.nan))
            labels.append((name,))
        elif b > tol:
            lower.append((a, b, name))
        elif b < -tol:
            upper.append((a, -b, name))
        else:
            out.append(a)
            labels.append((name,))
    lower.append((np.zeros(5), 1.0, SQUEEZE_MIN))  # λ' ≥ 0
    if math.isfinite(squeeze_max):
        upper.append((squeeze_max * e0, 1.0, SQUEEZE_MAX))  # λ' ≤ λ'max
    # each bound −a/b divided through by max(|a|, b) > 0 first: the same bound, and the
    # products below stay ≤ 1 in size (λ'max = 1e308 would overflow them)
    lower = [_unit(a, b, n) for a, b, n in lower]
    upper = [_unit(a, b, n) for a, b, n in upper]
    for ai, bi, ni in lower:
        for aj, bj, nj in upper:
            out.append(aj * bi + ai * bj)
            labels.append((ni, nj))
    return (np.array(out) if out else np.zeros((0, 5))), labels


def _unit(a: np.ndarray, b: float, name: str) -> tuple[np.ndarray, float, str]:
    """(a, b) divided by max(max|a|, b): the bound −a/b unchanged, every entry ≤ 1 in size."""
    n = max(float(np.max(np.abs(a))), float(b))
    return (a / n, b / n, name) if n > 0 else (a, b, name)


@dataclass(frozen=True)
class AdaptiveBand:
    """A load band when the squeeze may be re-chosen for each load.

    Attributes
    ----------
    variable : {"alpha", "force", "moment"}
    band : IntervalSet
        Loads for which *some* λ' ∈ [0, squeeze_max] satisfies every
        constraint; each end names the pair of constraints that squeeze
        between them there.
    end_squeeze : list of (float, float or None, float or None)
        For each finite band end x: (x, λ'min, λ'max) needed there.
    """

    variable: str
    band: IntervalSet
    end_squeeze: list[tuple[float, float | None, float | None]]


def adaptive_tolerance(problem: GraspProblem, angle_deg: float, load: Load = NOMINAL_LOAD, vary=VARIABLES, *,
                       squeeze_max: float = math.inf, zero_rtol: float = 1e-12,
                       merge_tol: float = 1e-9) -> dict:
    """Exact α, F*, M* bands with the squeeze re-chosen per load.

    θ and the joint angles stay fixed (Ch. V); λ' may take any value in
    [0, squeeze_max] for each load (see :func:`eliminate_squeeze`).

    Parameters
    ----------
    problem : GraspProblem or Spec
    angle_deg : float
        θ in [1e-9°, 180° − 1e-9°].
    load : Load
        The nominal load.
    vary : {"alpha", "force", "moment"} or iterable of them
    squeeze_max : float
        λ'max ≥ 0, or inf (default: unbounded).
    zero_rtol, merge_tol : float
        As in :func:`load_tolerance`, each in [0, 1).

    Returns
    -------
    dict of str to AdaptiveBand

    Raises
    ------
    ModelError
        Any argument outside its range, named in the message.

    Examples
    --------
    Re-choosing λ' ∈ [0, 5] per load widens the F* band from 2.2426 to 2.2442:

    >>> from grasp2f import adaptive_tolerance, load_config
    >>> bands = adaptive_tolerance(load_config("configs/whalen1988.toml"), 135.0, squeeze_max=5.0)
    >>> [[round(x, 4) for x in iv] for iv in bands["force"].band.as_lists()]
    [[0.0, 2.2442]]
    """
    problem = as_problem(problem)
    angle_deg, load = check_theta(angle_deg), check_load(load)
    vary = check_names(vary, "vary", VARIABLES, "load variable")
    squeeze_max = check_squeeze_max(squeeze_max)
    zero_rtol, merge_tol = check_rtol(zero_rtol, "zero_rtol"), check_rtol(merge_tol, "merge_tol")
    from .certify import certify_sets
    from .squeeze import SqueezeInterval, squeeze_interval

    mm = margin_model(problem, math.radians(angle_deg))
    names = [c.name for c in mm.constraints[: mm.n_load]]
    rows, labels = eliminate_squeeze(mm.coefficients, names, squeeze_max, zero_rtol=zero_rtol)
    reach_ok = bool(mm.geometry_ok())  # reach and clearance
    out = {}
    for var in tuple(vary):
        dom = DOMAINS[var]
        band = IntervalSet.full(dom, merge_tol) if reach_ok else IntervalSet.empty(dom, merge_tol)
        for row, lab in zip(rows, labels):
            band = band & row_set(var, row, lab, 0.0, load, zero_rtol=zero_rtol, merge_tol=merge_tol)

        def squeeze_at(x: float, var=var) -> SqueezeInterval:
            kw = {"alpha": "angle_deg", "force": "force", "moment": "moment"}[var]
            at = Load(**{**{"angle_deg": load.angle_deg, "force": load.force, "moment": load.moment}, kw: x})
            return squeeze_interval(problem, angle_deg, at, squeeze_max=squeeze_max)

        # the verdict: some squeeze holds there (squeeze_interval's own ends hold by evaluate's verdict)
        band = certify_sets([band], lambda _, pts: np.array([squeeze_at(float(x)).holds for x in pts], bool))[0]
        ends = []
        for x in band.ends():
            if not math.isfinite(x) or (var != "alpha" and x == dom[0]):
                continue
            si = squeeze_at(x)
            ends.append((x, si.lo, si.hi))
        out[var] = AdaptiveBand(var, band, ends)
    return out


def load_envelope(problem: GraspProblem, angle_deg: float, squeeze: float, *, step_deg: float = 15.0,
                  moment: float = 0.0, zero_rtol: float = 1e-12, merge_tol: float = 1e-9) -> list:
    """Load capacity envelope: the exact F* band for each load direction, in one vectorised pass.

    Every row is u + v(α) F* ≥ 0 with u = c0 + cλ λ' + cM M* (independent of
    α) and v(α) = −c_x sin α + c_y cos α (§5.2), so each direction's band is
    [max of the lower bounds, min of the upper bounds] ∩ [0, ∞) — the same
    set, ends and bindings as ``load_tolerance(…, Load(α, 1, M*), ("force",))``
    (which :func:`row_set` computes one direction at a time), here for all
    directions at once.

    Parameters
    ----------
    problem : GraspProblem or Spec
    angle_deg, squeeze : float
        The grasp (θ in [1e-9°, 180° − 1e-9°], λ' ≥ 0 finite), held fixed.
    step_deg : float
        Directions α = 0, step, 2 step, … < 360 (degrees), step in [1e-4, 360].
    moment : float
        M* held at this value (finite).
    zero_rtol, merge_tol : float
        As in :func:`load_tolerance`, each in [0, 1).

    Returns
    -------
    list of (float, IntervalSet)
        (α, tolerable F* set) per direction.

    Examples
    --------
    >>> from grasp2f import load_config, load_envelope
    >>> spec = load_config("configs/whalen1988.toml")
    >>> env = dict(load_envelope(spec.problem, 135.0, 1.0, step_deg=30.0))
    >>> for a in (150.0, 180.0, 210.0):
    ...     print(a, round(env[a].intervals[0].hi, 4), env[a].intervals[0].hi_binding)
    150.0 1.2018 ('crush contact 1',)
    180.0 2.2426 ('crush contact 1', 'crush contact 2')
    210.0 1.2018 ('crush contact 2',)

    Outside α = 180° ± 45° no load at all is tolerable (friction is tight at F* = 0):

    >>> env[120.0].as_lists(), env[120.0].intervals[0].hi_binding
    ([[0.0, 0.0]], ('friction contact 2',))
    """
    problem = as_problem(problem)
    angle_deg, squeeze = check_theta(angle_deg), check_squeeze(squeeze)
    step_deg = check_real(step_deg, "step_deg", lo=1e-4, hi=360.0)
    moment = check_real(moment, "moment")
    zero_rtol, merge_tol = check_rtol(zero_rtol, "zero_rtol"), check_rtol(merge_tol, "merge_tol")
    alphas = np.round(np.arange(0.0, 360.0 - 1e-9, step_deg), 12)  # k·step as written: 1197 × 0.3 is 359.1
    alphas = alphas[alphas < 360.0]
    mm = margin_model(problem, math.radians(angle_deg))
    names = [c.name for c in mm.constraints[: mm.n_load]]
    dom = FORCE_DOMAIN
    if not bool(mm.geometry_ok()):
        return [(float(a), IntervalSet.empty(dom, merge_tol)) for a in alphas]
    lo, hi, lo_rows, hi_rows, empty = _force_bounds(mm.coefficients, float(squeeze), float(moment), alphas,
                                                   zero_rtol, merge_tol)
    out = []
    for k, a in enumerate(alphas):
        if empty[k]:
            out.append((float(a), IntervalSet.empty(dom, merge_tol)))
            continue
        lb = tuple(dict.fromkeys(names[r] for r in np.nonzero(lo_rows[k])[0]))
        hb = tuple(dict.fromkeys(names[r] for r in np.nonzero(hi_rows[k])[0]))
        x, y = float(lo[k]), float(hi[k])
        ivs = (Interval(x, y, lb, hb),) if x <= y else ()
        out.append((float(a), IntervalSet(ivs, dom, merge_tol)))
    from .certify import certify_sets

    def holds(k, pts):
        return evaluate(problem, float(angle_deg), float(squeeze), alphas[k], pts, float(moment)).holds

    return list(zip((a for a, _ in out), certify_sets([b for _, b in out], holds)))


def _force_bounds(coef, lam: float, m0: float, alphas, zero_rtol: float, merge_tol: float):
    """Per direction the F* band's ends and which rows bind them (vectorised :func:`row_set`).

    Returns (lo, hi, lo_rows, hi_rows, empty): arrays over the directions, the
    row masks of shape (n_alpha, K).  Tolerances as in :func:`row_set` and
    :func:`linear_superlevel`; ties within ``merge_tol`` merge bindings, as
    :meth:`IntervalSet.intersection` does.
    """
    c0, cl, cx, cy, cm = (coef[:, j] for j in range(5))
    sin_a, cos_a = sincos_deg(alphas)
    big = max(1.0, abs(lam), 1.0, abs(m0))
    slope = zero_rtol * big * np.maximum(np.abs(cx), np.maximum(np.abs(cy), np.abs(cm)))
    u = c0 + cl * lam + cm * m0
    tol = zero_rtol * (np.abs(c0) + np.abs(cl * lam) + np.abs(cm * m0))
    v = -cx * sin_a[:, None] + cy * cos_a[:, None]  # (n_alpha, K)
    finite = np.isfinite(u) & np.isfinite(v)
    flat = finite & (np.abs(v) <= slope)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        x0 = -u / v
    near0 = np.isfinite(x0) & (np.abs(x0) <= merge_tol)
    rising, falling = finite & ~flat & (v > 0), finite & ~flat & (v < 0)
    # a row that fails for every F*: u < −tol with v ≈ 0, undefined, a falling root below 0, or rising to ∞
    never = ~finite | (flat & (u < -tol)) | (falling & (x0 < 0) & ~near0) | (rising & (x0 == np.inf))
    never |= falling & (x0 == -np.inf)
    lower = np.where(rising & np.isfinite(x0) & ((x0 >= 0) | near0), np.maximum(x0, 0.0), -np.inf)
    upper = np.where(falling & np.isfinite(x0) & ~((x0 < 0) & ~near0), np.where(near0, 0.0, np.maximum(x0, 0.0)),
                     np.inf)
    lo = np.max(lower, axis=1, initial=-np.inf)
    hi = np.min(upper, axis=1, initial=np.inf)
    lo_rows = np.isfinite(lower) & _close_to(lower, lo[:, None], merge_tol)
    hi_rows = np.isfinite(upper) & _close_to(upper, hi[:, None], merge_tol)
    lo = np.maximum(lo, 0.0)
    empty = np.any(never, axis=1) | ((lo > hi) & ~_close_to(lo, hi, merge_tol))
    return lo, hi, lo_rows, hi_rows, empty


def _close_to(a, b, tol: float):
    """Elementwise :func:`grasp2f.intervals._close`: equal, or within tol × max(1, |a|, |b|) when finite."""
    with np.errstate(invalid="ignore"):
        return (a == b) | (np.isfinite(a) & np.isfinite(b)
                           & (np.abs(a - b) <= tol * np.maximum(1.0, np.maximum(np.abs(a), np.abs(b)))))
