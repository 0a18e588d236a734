"""Choose the grasp: maximise a quality index over θ and λ'.

Indices (:data:`INDICES`; see :mod:`grasp2f.quality` and :mod:`grasp2f.tolerance`):

``disturbance_radius`` (default)
    For fixed θ the radius is min_k (a_k + b_k λ')/g_k — a concave,
    piecewise-linear function of λ' — so its maximum over λ' ∈ [0, λ'max] is
    found exactly among λ' = 0, λ'max and the pairwise crossings of the
    lines.  What remains is a one-dimensional search over θ.
``epsilon_l1``
    Independent of λ' and the load; only grasps that hold at the nominal
    load with some λ' ∈ [0, λ'max] count, reported with the middle of their
    squeeze interval.
``epsilon_linf``, ``gws_volume``, ``min_singular``, ``grasp_isotropy``
    The other quality indices of θ alone (:mod:`grasp2f.quality`: ε over
    the L∞ grasp wrench space, the L1 wrench-space volume, the least singular
    value of the grasp matrix and σ_min/σ_max), searched as ``epsilon_l1``.
``alpha_band``, ``force_band``, ``moment_band``
    Width of the tolerable band around the nominal load at fixed λ'
    (degrees of α, F*, M*).  For fixed θ every constraint row is affine in
    λ', so the width is a piecewise-smooth function of λ' whose pieces are
    closed forms (lines for F* and M*; arccos of lines for α): its maximum
    over λ' ∈ [0, λ'max] is found exactly among finitely many closed-form
    candidates (:func:`_band_best_squeeze`), all θ and all candidates in one
    vectorised pass (:func:`~grasp2f.tolerance.band_widths`).  What remains
    is, again, a one-dimensional search over θ.

Globally: a vectorised grid in θ, every grid-local maximum's two cells refined
in θ to the floating-point resolution (all candidates at once, 15 points of
every bracket a round in one call: :func:`~grasp2f.roots.golden_width_min`),
the best reported with the next-best distinct local optima.  Where no grid angle holds, the exact θ-sets of
:func:`~grasp2f.feasible_angles_many` at a few squeezes over [0, λ'max] seed
the grid (a window narrower than the grid's spacing, e.g. between a reach and
a joint limit, is found there).

**Posture** (``posture=(lo, hi)``, a hand with a three-link finger): the
posture γ of the three-link fingers is chosen too, one common γ for both
fingers (mirrored: counter-clockwise from the inward normal on finger 1,
clockwise on finger 2, docs/model.md §5).  For each γ the inner answer is the
search above (exact in λ', grid and refinement in θ); the outer search is
a grid in γ over [lo, hi] (at most ``posture_grid_deg`` apart), then golden
section over the two grid cells around the best grid posture
(``posture_iterations`` steps; the maximum over θ and λ' as a function of γ is
taken to be unimodal there, and a refined γ is kept only where it beats the
grid's best by more than 1e-12 of it: values closer than that are equal, as
for the plateau below).  Where the best value is a plateau in γ (three grid postures or more
within 1e-12 of it, e.g. when only base-joint torques and friction bind, which
the posture does not change) the middle of the plateau is reported.  The
result reports the posture chosen.  Every point searched lies in the open θ-domain
[1e-9°, 180° − 1e-9°] (:data:`~grasp2f.problem.THETA_EDGE_DEG`) and in
λ' ∈ [0, λ'max].  A band's reported value is :func:`~grasp2f.load_tolerance`'s
at the reported (θ, λ').
"""

from __future__ import annotations

__all__ = ["INDICES", "Optimum", "OptimizeResult", "optimize"]

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .checks import THETA_EDGE_DEG, check_callable, check_choice, check_count, check_real, check_squeeze_max
from .constraints import margin_model
from .model.grasp import load_vector
from .names import OPTIMIZE_INDICES
from .problem import NOMINAL_LOAD, GraspProblem, Load, as_problem, check_load
from .quality import distance_lines
from .roots import golden_width_min

THETA_LO, THETA_HI = THETA_EDGE_DEG, 180.0 - THETA_EDGE_DEG
"""The searched θ-domain (degrees): the singular ends 0°, 180° are never reported."""


@dataclass(frozen=True)
class Optimum:
    """One (local) optimum.

    Attributes
    ----------
    angle_deg, squeeze : float
        θ (degrees) and λ'.
    value : float
        The index there (≤ 0 for the radius: the nominal load fails; +inf
        for a band that nothing bounds, e.g. F* without a crush limit).
    active : tuple of str
        Constraints that bind there: for the radius, the rows nearest the
        nominal load and those at zero margin (each in row order); for a band, the constraints at
        its two ends; empty for ε (a property of the friction cones alone).
    """

    angle_deg: float
    squeeze: float
    value: float
    active: tuple[str, ...]


@dataclass(frozen=True)
class OptimizeResult:
    """The best grasp and the runner-up local optima (best first), distinct in θ.

    ``evaluations`` counts the grasp angles θ at which the index was
    evaluated (each maximised over λ'), over every posture tried.
    ``posture_deg`` is the posture (γ1, γ2) chosen with ``posture=``, degrees
    (one common γ: γ1 = γ2), the optima being those of the hand at that
    posture; None when the posture was the hand's own.
    """

    index: str
    squeeze_max: float
    load: Load
    best: Optimum | None
    others: list[Optimum]
    evaluations: int
    posture_deg: tuple[float, float] | None = None


@dataclass(frozen=True)
class _Search:
    """What every per-index search reads (the validated arguments of :func:`optimize`)."""

    problem: GraspProblem
    load: Load
    squeeze_max: float
    grid_deg: float
    n_optima: int
    refine_iterations: int
    progress: Callable[[int, int], None] | None

    def theta_grid(self, spacing: float) -> np.ndarray:
        n = max(8, round(180.0 / spacing))
        return np.linspace(0.0, 180.0, n + 1)[1:-1]


def _radius_best_squeeze(problem, theta_deg, load, squeeze_max):
    """max over λ' of the disturbance radius at each θ, shape (N,): (value, λ').

    Candidates λ' = 0, λ'max and every pairwise crossing of the lines
    A_k + B_k λ' inside (0, λ'max), all pairs at once.
    """
    th = np.deg2rad(np.asarray(theta_deg, float))
    mm = margin_model(problem, th)
    q0 = load_vector(0.0, load.angle_deg, load.force, load.moment)
    A, B = distance_lines(mm.coefficients, np.broadcast_to(q0, th.shape + (4,)))  # distance = A + B λ'
    i, j = np.triu_indices(A.shape[-1], 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (A[..., j] - A[..., i]) / (B[..., i] - B[..., j])  # (N, pairs)
        x = np.where(np.isfinite(x) & (x > 0) & (x < squeeze_max), x, 0.0)
    C = np.concatenate([np.zeros(th.shape + (1,)), np.full(th.shape + (1,), squeeze_max), x], axis=-1)
    vals = np.min(A[..., None, :] + B[..., None, :] * C[..., :, None], axis=-1)  # (N, P)
    p = np.argmax(vals, axis=-1)
    best = np.take_along_axis(vals, p[..., None], -1)[..., 0]
    lam = np.take_along_axis(C, p[..., None], -1)[..., 0]
    return np.where(mm.geometry_ok(), best, -np.inf), lam  # reach and clearance (nan fails)


def _grasp_index(name: str):
    """``best_squeeze`` of an index of θ alone (:mod:`grasp2f.quality`'s ``name``): its value where the nominal
    load holds for some λ' ∈ [0, λ'max] (−inf elsewhere), and the middle of that squeeze interval."""
    def best(problem, theta_deg, load, squeeze_max):
        from . import quality
        from .squeeze import squeeze_range

        t = np.asarray(theta_deg, float)
        lo, hi = squeeze_range(problem, t, load.angle_deg, load.force, load.moment, squeeze_max=squeeze_max)
        return np.where(np.isnan(lo), -np.inf, getattr(quality, name)(problem, t)), 0.5 * (lo + hi)

    return best


_epsilon_best_squeeze = _grasp_index("epsilon_l1")


def _local_maxima(vals, k_max):
    """Indices of the grid-local maxima of ``vals`` (> −inf), best first; a plateau is one maximum, at its middle.

    +inf (an unbounded band) is a value like any other: the largest.  A run of
    equal values higher than both its neighbours (or the domain's ends) is one
    optimum: its middle grid point, the grasp farthest from where the value
    drops (never a plateau's edge, nor a domain end the plateau runs into).
    """
    v = np.where(np.isnan(vals), -np.inf, vals)
    if not len(v):
        return np.zeros(0, int)
    starts = np.concatenate([[0], np.nonzero(v[1:] != v[:-1])[0] + 1])  # runs of equal values
    stops = np.concatenate([starts[1:], [len(v)]]) - 1
    rv = v[starts]
    left = np.concatenate([[-np.inf], rv[:-1]])
    right = np.concatenate([rv[1:], [-np.inf]])
    keep = (rv > -np.inf) & (rv > left) & (rv > right)
    idx = (starts[keep] + stops[keep]) // 2
    return idx[np.argsort(-v[idx], kind="stable")][:k_max]


def _search_1d(s: _Search, best_squeeze) -> tuple[list[tuple[float, float, float]], int]:
    """Grid in θ, then a search in every grid-local maximum's two cells at once (:func:`golden_width_min`).

    ``best_squeeze(problem, θ, load, λ'max)`` returns (value, λ') per θ.
    The brackets of maxima at the grid's ends reach to the domain's ends.
    The refined point is the final bracket's middle; where that is worse
    than the grid point (the maximum sits at a jump, e.g. where the nominal
    load stops holding, and the middle fell on the wrong side; or the cells
    were not unimodal), the better of the bracket's ends, else the grid
    point, is kept.
    """
    theta = s.theta_grid(s.grid_deg)
    vals, lams = best_squeeze(s.problem, theta, s.load, s.squeeze_max)
    if not np.any(vals > -np.inf):  # no grid angle holds: look where the exact θ-sets say a grasp holds
        seeds = _feasible_seeds(s)
        if len(seeds):
            theta = np.unique(np.concatenate([theta, seeds]))
            vals, lams = best_squeeze(s.problem, theta, s.load, s.squeeze_max)
    if s.progress is not None:
        s.progress(len(theta), len(theta))
    idx = _local_maxima(vals, s.n_optima)
    if not len(idx):
        return [], len(theta)
    lo = np.where(idx > 0, theta[np.maximum(idx - 1, 0)], THETA_LO)
    hi = np.where(idx < len(theta) - 1, theta[np.minimum(idx + 1, len(theta) - 1)], THETA_HI)
    count = [len(theta)]

    def neg(x, _):
        count[0] += len(x)
        return -best_squeeze(s.problem, x, s.load, s.squeeze_max)[0]

    a, b = golden_width_min(neg, lo, hi, s.refine_iterations)
    x = 0.5 * (a + b)
    v, lam = best_squeeze(s.problem, x, s.load, s.squeeze_max)
    n = len(x)
    worse = np.nonzero(~(v >= vals[idx]))[0]
    if len(worse):
        ends = np.concatenate([a[worse], b[worse]])
        ve, le = best_squeeze(s.problem, ends, s.load, s.squeeze_max)
        n += len(ends)
        for k, r in enumerate(worse):
            for xc, vc, lc in ((ends[k], ve[k], le[k]), (ends[k + len(worse)], ve[k + len(worse)], le[k + len(worse)]),
                               (theta[idx[r]], vals[idx[r]], lams[idx[r]])):
                if vc > v[r] or not v[r] > -np.inf:
                    x[r], v[r], lam[r] = xc, vc, lc
    return [(float(v[k]), float(x[k]), float(lam[k])) for k in range(len(x))], count[0] + n


def _feasible_seeds(s: _Search, squeezes: int = 5) -> np.ndarray:
    """θ inside every piece of the exact feasible sets (:func:`~grasp2f.feasible_angles_many`) at a few squeezes.

    When no angle of the coarse grid holds, a window narrower than its spacing may still (a reach on one
    side, a joint limit on the other): the exact θ-sets at ``squeezes`` values spread over [0, λ'max]
    (0, 1, 2, 4, … up to an unbounded λ'max) find it; each piece gives its ends (just inside) and middle.
    """
    from .feasible import feasible_angles_many

    top = s.squeeze_max if math.isfinite(s.squeeze_max) else 8.0
    lams = np.linspace(0.0, top, squeezes)
    out = []
    for res in feasible_angles_many(s.problem, lams.tolist(), s.load):
        for iv in res.feasible.intervals:
            w = iv.hi - iv.lo
            out += [iv.lo + 0.25 * w, 0.5 * (iv.lo + iv.hi), iv.hi - 0.25 * w]
    return np.clip(np.asarray(out, float), THETA_LO, THETA_HI)


def _band_of(s: _Search, var: str, t: float, lam: float):
    """The band component of ``var`` around the nominal load at (θ, λ') by :func:`~grasp2f.load_tolerance`, or None."""
    from .tolerance import load_tolerance

    b = getattr(load_tolerance(s.problem, t, lam, s.load, (var,)), var)
    if var == "alpha":
        return b.deviation
    return b.band.component(b.nominal, tol=1e-12)


def _pairs(k: int) -> tuple[np.ndarray, np.ndarray]:
    return np.triu_indices(k, 1)


def _linear_crossings(a, b):
    """λ' where two lines a_i + b_i λ' and a_j + b_j λ' cross, every pair i < j: shape (N, pairs)."""
    i, j = _pairs(a.shape[-1])
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return (a[..., j] - a[..., i]) / (b[..., i] - b[..., j])


def _quadratic_roots(qa, qb, qc):
    """Both real roots of qa x² + qb x + qc = 0 (stable form), the vertex −qb/(2 qa), and the linear root −qc/qb.

    Extra values are harmless candidates (each is evaluated); a near-double
    root whose discriminant rounds below zero is the vertex.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        disc = np.sqrt(np.maximum(qb * qb - 4.0 * qa * qc, 0.0))
        q = -0.5 * (qb + np.where(qb >= 0, disc, -disc))
        return [q / qa, qc / q, -qb / (2.0 * qa), -qc / qb]


def _alpha_candidates(t):
    """λ' where the α-band width's maximum over λ' can be (besides the domain and nominal-load ends).

    For fixed θ row k's arc is |α − φ_k| ≤ δ_k with cos δ_k = x_k = p_k + q_k λ'
    (:func:`~grasp2f.tolerance.band_widths`), so the width
    min_k (c_k + δ_k) − max_k (c_k − δ_k) is smooth between

    * kinks, where two upper ends (or two lower ends) cross:
      δ_a − δ_b = ±(c_b − c_a), i.e. x_a² + x_b² − 2 cos Δ x_a x_b = sin² Δ
      (Δ = c_b − c_a), a quadratic in λ';
    * the points where an arc becomes the whole circle, x_k = −1 (the width
      jumps up there; the point, and the point where x_k = −1 − 2
      :data:`~grasp2f.tolerance.FULL_RTOL`, just on the whole-circle side);

    and inside a smooth piece U_a − L_b = c_a − c_b + δ_a + δ_b is stationary
    where q_a/√(1 − x_a²) = −q_b/√(1 − x_b²): squared, the λ'² terms
    cancel and λ' = (q_a² − q_b² − q_a² p_b² + q_b² p_a²) / (2 q_a q_b (q_a p_b − q_b p_a)).
    """
    A, B = t["cy"], -t["cx"]  # the row is F*0 (A cos α + B sin α) + C (row_set)
    f0, m0 = t["f0"], t["m0"]
    R = np.hypot(f0 * A, f0 * B)  # F*0 = 0: R = 0, no finite candidate (the band is all or nothing)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        p = -(t["c0"] + t["cm"] * m0) / R
        q = -t["cl"] / R
        c = np.deg2rad(np.mod(np.degrees(np.arctan2(B, A)) - t["a0"] + 180.0, 360.0) - 180.0)
        full = (-1.0 - p) / q
        nudge = (-1.0 - 2.0 * t["full_rtol"] - p) / q  # just on the whole-circle side, as band_widths counts it
        i, j = _pairs(p.shape[-1])
        pa, pb, qa_, qb_ = p[..., i], p[..., j], q[..., i], q[..., j]
        cd = np.cos(c[..., j] - c[..., i])
        sd2 = np.sin(c[..., j] - c[..., i]) ** 2
        kinks = _quadratic_roots(qa_ * qa_ + qb_ * qb_ - 2.0 * cd * qa_ * qb_,
                                 2.0 * (pa * qa_ + pb * qb_ - cd * (pa * qb_ + pb * qa_)),
                                 pa * pa + pb * pb - 2.0 * cd * pa * pb - sd2)
        stat = (qa_ * qa_ - qb_ * qb_ - qa_ * qa_ * pb * pb + qb_ * qb_ * pa * pa) / (
            2.0 * qa_ * qb_ * (qa_ * pb - qb_ * pa))
    return [nudge, full, *kinks, stat]  # the nudged point first: it wins a tie (robustly on the full side)


def _linear_candidates(t, var: str):
    """λ' where the F* (M*) band width's maximum over λ' can be (besides the ends).

    For fixed θ each row bounds the variable at −u_k/v_k, a line in λ'
    (u_k affine in λ', v_k constant), so the width — min of the upper bounds
    minus max of the lower bounds (and of F* ≥ 0) — is concave and piecewise
    linear: its maximum is at a crossing of two bounds or at an end.
    """
    if var == "force":
        u0, v = t["c0"] + t["cm"] * t["m0"], t["v"]
    else:
        u0, v = t["c0"] + t["fx"], t["cm"]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        a, b = -u0 / v, -t["cl"] / v  # the bound a + b λ'
        out = [_linear_crossings(a, b)]
        if var == "force":
            out.append(-a / b)  # a lower bound crossing F* = 0
    return out


def _band_best_squeeze(var: str, nudge_rtol: float = 1e-12, block: int = 64):
    """``best_squeeze`` of a band index for :func:`_search_1d`: the exact max over λ' per θ.

    For fixed θ every row is affine in λ' (§5.1–§5.3), so the band width as a
    function of λ' is piecewise smooth with closed-form pieces; its maximum
    over λ' ∈ [0, λ'max] is at one of finitely many candidates, all computed
    at once (:func:`_alpha_candidates`, :func:`_linear_candidates`, plus
    λ' = 0, λ'max and every row's zero under the nominal load — the squeeze
    interval's ends among them — each also moved by ``nudge_rtol``
    (relative) either way so that an end that rounds to the failing side
    still yields the point just inside it).
    Every candidate is evaluated by :func:`~grasp2f.tolerance.band_widths`
    and the best kept; an unbounded band (nothing limits F* or M* on one
    side) is +inf, the largest value.  Where several candidates are equally
    best (a plateau: the whole circle of α, an unbounded band) the middle of
    their range is taken if its band is as wide — the squeeze farthest from
    where the band shrinks, not the plateau's edge.  Grasp angles are taken
    ``block`` at a time (memory only: O(block × K³) candidates × rows).
    """
    from .tolerance import FULL_RTOL, _load_terms, band_widths

    def best(problem, theta_deg, load, squeeze_max):
        th = np.deg2rad(np.asarray(theta_deg, float))
        value, squeeze = np.full(th.shape[0], -np.inf), np.zeros(th.shape[0])
        for start in range(0, th.shape[0], block):
            value[start:start + block], squeeze[start:start + block] = block_best(problem, th[start:start + block],
                                                                                 load, squeeze_max)
        return value, squeeze

    def block_best(problem, th, load, squeeze_max):
        n = th.shape[0]
        mm = margin_model(problem, th)
        coef = mm.coefficients
        t = _load_terms(coef, load)
        t.update(f0=float(load.force), m0=float(load.moment), a0=float(load.angle_deg), full_rtol=FULL_RTOL)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            ends = -t["nominal"] / t["cl"]  # the nominal load's rows cross zero
            step = nudge_rtol * np.maximum(1.0, np.abs(ends))
            # the nominal load's squeeze interval, widened by the nudge: where candidates are worth evaluating
            lo = np.max(np.where(t["cl"] > 0, ends - 2 * step, -np.inf), axis=-1, initial=0.0)
            hi = np.min(np.where(t["cl"] < 0, ends + 2 * step, np.inf), axis=-1, initial=squeeze_max)
            never = np.any((t["cl"] == 0) & ~(t["nominal"] >= 0), axis=-1) | ~mm.geometry_ok()
        live = np.nonzero((lo <= hi) & ~never)[0]
        value, squeeze = np.full(n, -np.inf), np.zeros(n)
        if not len(live):
            return value, squeeze
        t = {k: (v[live] if isinstance(v, np.ndarray) else v) for k, v in t.items()}
        ends, step, lo, hi = ends[live], step[live], lo[live], hi[live]
        cands = [ends, ends - step, ends + step]
        cands += _alpha_candidates(t) if var == "alpha" else _linear_candidates(t, var)
        m = len(live)
        lam = np.concatenate([np.zeros((m, 1)), np.full((m, 1), squeeze_max)] + [c.reshape(m, -1) for c in cands],
                             axis=-1)
        with np.errstate(invalid="ignore"):
            keep = (lam >= np.maximum(lo, 0.0)[:, None]) & (lam <= np.minimum(hi, squeeze_max)[:, None])
        row, col = np.nonzero(keep)  # row-major: grouped by grasp angle
        x = lam[row, col]
        w = band_widths(coef[live][row], np.ones(len(row), bool), x[:, None], load, var)[:, 0]
        w = np.where(np.isnan(w), -np.inf, w)
        order = np.lexsort((-w, row))  # per grasp angle, the widest first
        first = order[np.r_[True, row[order][1:] != row[order][:-1]]] if len(order) else order
        value[live[row[first]]] = w[first]
        squeeze[live[row[first]]] = x[first]
        # a plateau in λ' (the whole circle of α, an unbounded band: several candidates equally best): its middle,
        # the squeeze farthest from where the band shrinks, where the middle is as good (checked)
        best_w = np.full(m, -np.inf)
        best_w[row[first]] = w[first]
        tied = (w == best_w[row]) & np.isfinite(x)
        lo_t, hi_t = np.full(m, np.inf), np.full(m, -np.inf)
        np.minimum.at(lo_t, row[tied], x[tied])
        np.maximum.at(hi_t, row[tied], x[tied])
        wide = np.nonzero(hi_t > lo_t)[0]
        if len(wide):
            mid = 0.5 * (lo_t[wide] + hi_t[wide])
            wm = band_widths(coef[live][wide], np.ones(len(wide), bool), mid[:, None], load, var)[:, 0]
            ok = wm == best_w[wide]
            squeeze[live[wide[ok]]] = mid[ok]
        return value, squeeze

    return best


def _search_band(s: _Search, var: str) -> tuple[list[tuple[float, float, float]], int]:
    """Band width: max over λ' exact per θ (:func:`_band_best_squeeze`), then the θ search of :func:`_search_1d`."""
    return _search_1d(s, _band_best_squeeze(var))


_SEARCHES: dict[str, Callable[[_Search], tuple[list[tuple[float, float, float]], int]]] = {
    "disturbance_radius": lambda s: _search_1d(s, _radius_best_squeeze),
    "epsilon_l1": lambda s: _search_1d(s, _epsilon_best_squeeze),
    "alpha_band": lambda s: _search_band(s, "alpha"),
    "force_band": lambda s: _search_band(s, "force"),
    "moment_band": lambda s: _search_band(s, "moment"),
    "epsilon_linf": lambda s: _search_1d(s, _grasp_index("epsilon_linf")),
    "gws_volume": lambda s: _search_1d(s, _grasp_index("gws_volume")),
    "min_singular": lambda s: _search_1d(s, _grasp_index("min_singular")),
    "grasp_isotropy": lambda s: _search_1d(s, _grasp_index("grasp_isotropy")),
}
"""One search per index."""

INDICES = OPTIMIZE_INDICES
"""The quality indices :func:`optimize` maximises (:data:`grasp2f.names.OPTIMIZE_INDICES`)."""
assert tuple(_SEARCHES) == INDICES, "one search per index, in the order of the one list"


def optimize(problem: GraspProblem, index: str = "disturbance_radius", load: Load = NOMINAL_LOAD, *,
             squeeze_max: float = 5.0, grid_deg: float = 0.5, n_optima: int = 4, refine_iterations: int = 80,
             progress=None, posture=None, posture_grid_deg: float = 5.0,
             posture_iterations: int = 30) -> OptimizeResult:
    """Globally maximise a grasp quality index.

    Parameters
    ----------
    problem : GraspProblem
    index : str
        One of :data:`INDICES`.
    load : Load
        Nominal load.
    squeeze_max : float
        λ' ∈ [0, squeeze_max]; finite, ≥ 0.
    grid_deg : float
        Coarse θ grid spacing (degrees), in [1e-3, 180] (at most 180 000 grid
        angles).  λ' needs no grid: every index is maximised over λ' exactly
        at each θ.
    n_optima : int
        How many distinct local optima to refine and report, in [1, 1000].
    refine_iterations : int
        The θ refinement per local optimum, in golden-section steps' worth,
        in [1, 1000]: each bracket of two grid cells is refined to 0.618^n of
        its width (0.618^80 ≈ 2e-17: to the floating-point resolution of θ),
        in rounds of :data:`~grasp2f.roots.SECTION_POINTS` points evaluated
        in one call (:func:`~grasp2f.roots.golden_width_min`).
    progress : callable, optional
        ``progress(done, total)`` called during the coarse grid.
    posture : (float, float), optional
        (lo, hi), −180 ≤ lo ≤ hi ≤ 180 degrees: choose the posture γ of the
        three-link fingers in this range too (one common γ, mirrored; see the
        module docstring); needs a hand with a three-link finger.  None
        (default): the hand's own ``posture_deg``.
    posture_grid_deg : float
        Largest spacing of the posture grid, degrees, in [1e-3, 360].
    posture_iterations : int
        Golden-section steps in γ, in [1, 200] (0.618^30 ≈ 5e-7 of two grid cells).

    Returns
    -------
    OptimizeResult
        ``best`` and up to ``n_optima − 1`` runner-ups, distinct in θ by more
        than 1e-3°; a runner-up of value ≤ 0 (the radius: the nominal load
        fails there) is reported too — its value says so.  With ``posture``,
        the optima of the posture chosen (``posture_deg``).

    Raises
    ------
    ModelError
        Any argument outside its range, named in the message.

    Examples
    --------
    The thesis hand's most disturbance-tolerant grasp beats the thesis's own
    choice (θ = 135°, λ' = 1, radius 0.354):

    >>> from grasp2f import load_config, optimize
    >>> spec = load_config("configs/whalen1988.toml")
    >>> res = optimize(spec.problem, "disturbance_radius", spec.load, squeeze_max=5.0)
    >>> round(res.best.angle_deg, 3), round(res.best.squeeze, 3), round(res.best.value, 3)
    (110.893, 0.748, 0.992)

    The widest band of load directions α (176.65°, against the thesis
    grasp's 90°) is found where the squeeze has just made one side of each
    friction cone hold in every direction:

    >>> res = optimize(spec.problem, "alpha_band", spec.load, squeeze_max=5.0)
    >>> round(res.best.angle_deg, 3), round(res.best.squeeze, 4), round(res.best.value, 3)
    (98.408, 0.5796, 176.65)
    """
    problem = as_problem(problem)
    index, load = check_choice(index, "index", INDICES), check_load(load)
    squeeze_max = check_squeeze_max(squeeze_max, finite=True)
    grid_deg = check_real(grid_deg, "grid_deg", lo=1e-3, hi=180.0)
    n_optima = check_count(n_optima, "n_optima", 1, 1000)
    refine_iterations = check_count(refine_iterations, "refine_iterations", 1, 1000)
    progress = check_callable(progress, "progress")
    s = _Search(problem, load, float(squeeze_max), float(grid_deg), int(n_optima), int(refine_iterations), progress)
    if posture is not None:
        return _with_posture(s, index, _check_posture(problem, posture),
                             float(check_real(posture_grid_deg, "posture_grid_deg", lo=1e-3, hi=360.0)),
                             int(check_count(posture_iterations, "posture_iterations", 1, 200)))
    opts, evals = _SEARCHES[index](s)
    return _finish(s, index, opts, evals)


def _check_posture(problem: GraspProblem, posture) -> tuple[float, float]:
    """(lo, hi) of a posture range, checked; the hand must have a three-link finger."""
    from .errors import ModelError

    try:
        lo, hi = (check_real(v, "posture", lo=-180.0, hi=180.0) for v in posture)
    except (TypeError, ValueError):
        raise ModelError(f"posture must be (lo, hi) in degrees (got {posture!r})") from None
    if not lo <= hi:
        raise ModelError(f"posture must be (lo, hi) with lo ≤ hi (got ({lo!r}, {hi!r}))")
    if problem.hand is None or not problem.hand.three_link:
        raise ModelError("posture: only a hand with a three-link finger has a posture to choose (hand.finger1 or "
                         "hand.finger2 of 3 link lengths)")
    return float(lo), float(hi)


PLATEAU_RTOL = 1e-12
"""Posture values within this of the best (relative, at least absolute) are equal: a plateau in γ, and a
refined γ kept only where it is better by more."""


def _with_posture(s: _Search, index: str, span: tuple[float, float], step: float,
                  iterations: int) -> OptimizeResult:
    """The best posture γ ∈ span (one for both fingers) and its optima: a grid in γ, then golden section.

    Each γ's value is the inner search's best (exact in λ', searched in θ), −inf where nothing holds.
    """
    import dataclasses

    from .roots import GOLD

    hand = s.problem.hand
    assert hand is not None  # _check_posture
    done: dict[float, OptimizeResult] = {}
    count = [0]

    def inner(gamma: float) -> float:
        if gamma not in done:
            p = dataclasses.replace(s.problem, hand=dataclasses.replace(hand, posture_deg=(gamma, gamma)))
            si = dataclasses.replace(s, problem=p, progress=None)
            opts, evals = _SEARCHES[index](si)
            count[0] += evals
            done[gamma] = _finish(si, index, opts, evals)
        best = done[gamma].best
        return -math.inf if best is None else best.value

    lo, hi = span
    n = max(1, math.ceil((hi - lo) / step))
    grid = [lo + (hi - lo) * k / n for k in range(n + 1)] if hi > lo else [lo]
    vals = [inner(g) for g in grid]
    if s.progress is not None:
        s.progress(len(grid), len(grid))
    k = max(range(len(grid)), key=lambda i: (vals[i], -i))  # the first of the best
    top = vals[k]
    near = [i for i in range(len(grid)) if top > -math.inf and vals[i] >= top - PLATEAU_RTOL * max(1.0, abs(top))]
    run_end = k
    while run_end + 1 in near:
        run_end += 1
    if run_end - k >= 2:  # a plateau (the index does not depend on γ there): its middle, as for θ
        k = (k + run_end) // 2
    best_g = grid[k]
    if len(grid) > 1 and vals[k] > -math.inf and run_end - k < 1:
        a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        c, d = b - GOLD * (b - a), a + GOLD * (b - a)
        fc, fd = inner(c), inner(d)
        for _ in range(iterations):
            if fc >= fd:
                b, d, fd = d, c, fc
                c = b - GOLD * (b - a)
                fc = inner(c)
            else:
                a, c, fc = c, d, fd
                d = a + GOLD * (b - a)
                fd = inner(d)
        for g in (0.5 * (a + b), c, d):  # a refined γ only where it is better beyond the plateau tolerance
            if inner(g) > inner(best_g) + PLATEAU_RTOL * max(1.0, abs(inner(best_g))):
                best_g = g
    res = done[best_g]
    return dataclasses.replace(res, evaluations=count[0], posture_deg=(best_g, best_g))


def _active(s: _Search, index: str, x: float, y: float, v: float) -> tuple[str, ...]:
    """The constraints that bind at a radius optimum (see :class:`Optimum`); () for ε."""
    from .constraints import constraints_of
    from .evaluate import evaluate
    from .model.rows import GEOMETRIC
    from .quality import load_distances

    load = s.load
    if index != "disturbance_radius":
        return ()
    ev = evaluate(s.problem, x, y, load.angle_deg, load.force, load.moment)
    at_zero = [n for n, m in zip(ev.names, ev.margins) if abs(m) < 1e-6]  # in row order: ties in ulps never reorder
    d, _ = load_distances(s.problem, x, y, load.angle_deg, load.force, load.moment)
    rows = [c for c in constraints_of(s.problem) if c.family not in GEOMETRIC]
    near = [c.name for c, dk in zip(rows, d) if abs(dk - v) <= 1e-6 * max(1.0, abs(v))]
    return tuple(dict.fromkeys(near + at_zero))


def _holding(s: _Search, index: str, opts):
    """The candidates where :func:`~grasp2f.evaluate` says the grasp holds under the load.

    A candidate whose λ' lies just outside its θ's squeeze interval (it was
    picked from a crossing of two bounds, or where the load stops holding)
    moves to the nearest end of that interval, whose ends hold by the
    verdict (:func:`~grasp2f.squeeze_interval`), and its value is taken
    there; a candidate where no squeeze holds, or a maximum of the radius
    that is negative (the load fails there), is dropped.
    """
    from .evaluate import evaluate
    from .quality import disturbance_radius
    from .squeeze import squeeze_interval

    if not opts:
        return opts
    load = s.load
    v, x, y = (np.array(c, float) for c in zip(*opts))
    ok = evaluate(s.problem, x, y, load.angle_deg, load.force, load.moment).holds
    out = []
    for k in range(len(opts)):
        if not ok[k] and index == "disturbance_radius" and v[k] < 0:
            continue  # a maximum of the radius where the load fails: no grasp
        if not ok[k]:
            si = squeeze_interval(s.problem, float(x[k]), load, squeeze_max=s.squeeze_max)
            if si.lo is None or si.hi is None:
                continue
            y[k] = min(max(float(y[k]), si.lo), si.hi)
            if index == "disturbance_radius":
                v[k] = float(disturbance_radius(s.problem, x[k], y[k], load.angle_deg, load.force, load.moment)[0])
        out.append((float(v[k]), float(x[k]), float(y[k])))
    return out


def _finish(s: _Search, index: str, opts, evals: int) -> OptimizeResult:
    """Sort, keep the optima distinct in θ, name what binds.

    A band optimum's value and bindings are :func:`~grasp2f.load_tolerance`'s
    at its (θ, λ') (:func:`_band_of`; one call per optimum).
    """
    opts = [o for o in opts if o[0] > -math.inf]  # nan and −inf: nothing holds there
    opts = _holding(s, index, opts)
    binds: dict[tuple[float, float], tuple[str, ...]] = {}
    if index.endswith("_band"):
        confirmed = []
        for _, x, y in opts:
            comp = _band_of(s, index.split("_")[0], x, y)
            if comp is not None:
                confirmed.append((comp.width, x, y))
                binds[(x, y)] = tuple(dict.fromkeys(comp.lo_binding + comp.hi_binding))
        opts = confirmed
    opts.sort(key=lambda o: -o[0])
    distinct: list[tuple[float, float, float]] = []
    for v, x, y in opts:
        if all(abs(x - d[1]) > 1e-3 for d in distinct):
            distinct.append((v, x, y))
    out = [Optimum(float(x), float(y), float(v), binds[(x, y)] if (x, y) in binds else _active(s, index, x, y, v))
           for v, x, y in distinct]
    return OptimizeResult(index, s.squeeze_max, s.load, out[0] if out else None, out[1:], evals)
