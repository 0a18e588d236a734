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
``alpha_band``, ``force_band``, ``moment_band``
    Width of the tolerable band around the nominal load at fixed λ'
    (degrees of α, F*, M*); a two-dimensional search.

Globally: a vectorised coarse grid, every grid-local maximum refined
(golden section in θ, all candidates at once, for the one-dimensional
indices; a pattern search in (θ, λ') along the axes and the diagonals for the
bands), the best reported with the next-best distinct local optima.  Every
point searched lies in the open θ-domain [1e-9°, 180° − 1e-9°]
(:data:`~grasp2f.problem.THETA_EDGE_DEG`) and in λ' ∈ [0, λ'max].
"""

from __future__ import annotations

__all__ = ["INDICES", "Optimum", "OptimizeResult", "optimize"]

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .constraints import margin_model
from .contact import load_vector
from .errors import ModelError
from .names import OPTIMIZE_INDICES
from .problem import NOMINAL_LOAD, THETA_EDGE_DEG, GraspProblem, Load, as_problem
from .quality import distance_lines
from .roots import GOLD, golden_min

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
        The index there (≤ 0 for the radius: the nominal load fails).
    active : tuple of str
        Constraints that bind there: for the radius, the rows nearest the
        nominal load and those at zero margin; for a band, the constraints at
        its two ends; empty for ε (a property of the friction cones alone).
    """

    angle_deg: float
    squeeze: float
    value: float
    active: tuple[str, ...]


@dataclass(frozen=True)
class OptimizeResult:
    """The best grasp and the runner-up local optima (best first), distinct in θ."""

    index: str
    squeeze_max: float
    load: Load
    best: Optimum | None
    others: list[Optimum]
    evaluations: int


@dataclass(frozen=True)
class _Search:
    """What every per-index search reads (the validated arguments of :func:`optimize`)."""

    problem: GraspProblem
    load: Load
    squeeze_max: float
    grid_deg: float
    squeeze_steps: int
    n_optima: int
    xtol_deg: float
    refine_iterations: int
    max_evaluations: int
    progress: Callable[[int, int], None] | None
    pattern_tol_deg: float = 1e-3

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


def _epsilon_best_squeeze(problem, theta_deg, load, squeeze_max):
    """ε where the nominal load holds for some λ' ∈ [0, λ'max] (−inf elsewhere), and the middle λ'."""
    from .quality import epsilon_l1
    from .squeeze import squeeze_range

    t = np.asarray(theta_deg, float)
    lo, hi = squeeze_range(problem, t, load.angle_deg, load.force, load.moment, squeeze_max=squeeze_max)
    return np.where(np.isnan(lo), -np.inf, epsilon_l1(problem, t)), 0.5 * (lo + hi)


def _local_maxima(vals, k_max):
    """Indices of the grid-local maxima of ``vals`` (finite, not on a plateau's inside), best first."""
    v = np.where(np.isfinite(vals), vals, -np.inf)
    left = np.concatenate([[-np.inf], v[:-1]])
    right = np.concatenate([v[1:], [-np.inf]])
    idx = np.nonzero(np.isfinite(v) & (v >= left) & (v >= right) & ((v > left) | (v > right)))[0]
    return idx[np.argsort(-v[idx], kind="stable")][:k_max]


def _search_1d(s: _Search, best_squeeze) -> tuple[list[tuple[float, float, float]], int]:
    """Grid in θ, then a golden-section search in every grid-local maximum's two cells at once.

    ``best_squeeze(problem, θ, load, λ'max)`` returns (value, λ') per θ.
    The brackets of maxima at the grid's ends reach to the domain's ends.
    """
    theta = s.theta_grid(s.grid_deg)
    vals, _ = best_squeeze(s.problem, theta, s.load, s.squeeze_max)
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

    a, b = golden_min(neg, lo, hi, s.refine_iterations)
    x = 0.5 * (a + b)
    v, lam = best_squeeze(s.problem, x, s.load, s.squeeze_max)
    return [(float(v[k]), float(x[k]), float(lam[k])) for k in range(len(x))], count[0] + len(x)


def _band_of(s: _Search, var: str, t: float, lam: float):
    """The band component of ``var`` around the nominal load at (θ, λ'), or None (the load fails)."""
    from .tolerance import load_tolerance

    b = getattr(load_tolerance(s.problem, t, lam, s.load, (var,)), var)
    if var == "alpha":
        return b.deviation
    return b.band.component(b.nominal, tol=1e-12)


def _interval(si) -> tuple[float, float]:
    """(λ'min, λ'max) of a :class:`~grasp2f.squeeze.SqueezeInterval`, nan when no squeeze holds."""
    return (si.lo, si.hi) if si.holds else (math.nan, math.nan)


def _search_band(s: _Search, var: str) -> tuple[list[tuple[float, float, float]], int]:
    """Band width: a (θ, λ') grid, then a pattern search from each grid-local maximum.

    The pattern search tries the four axis steps, then the four diagonal
    steps (a maximum on a ridge where two constraints balance is reached
    along the ridge), halving the step when none improves, until the θ-step
    is below ``xtol_deg``; λ' is refined with it at the same relative step.
    """
    from .squeeze import squeeze_interval, squeeze_range

    seen: dict[tuple[float, float], float] = {}
    slack = 1e-9  # screen: a band exists only where the nominal load holds, λ' in the squeeze interval

    def width(t: float, lam: float, interval=None) -> float:
        if not (THETA_LO <= t <= THETA_HI) or not (0.0 <= lam <= s.squeeze_max):
            return -math.inf
        key = (t, lam)
        if key not in seen:
            lo, hi = interval if interval is not None else _interval(squeeze_interval(s.problem, t, s.load))
            if not (lo - slack * max(1.0, abs(lo)) <= lam <= hi + slack * max(1.0, abs(hi))):
                return -math.inf  # the nominal load fails: no band (not counted: no band computed)
            comp = _band_of(s, var, t, lam)
            seen[key] = -math.inf if comp is None else comp.width
        return seen[key]

    th2 = s.theta_grid(max(s.grid_deg, 2.0))
    lam2 = np.linspace(0.0, s.squeeze_max, max(2, s.squeeze_steps))
    grid = np.full((len(th2), len(lam2)), -np.inf)
    lo2, hi2 = squeeze_range(s.problem, th2, s.load.angle_deg, s.load.force, s.load.moment)
    for i, t in enumerate(th2):
        for j, lam in enumerate(lam2):
            grid[i, j] = width(float(t), float(lam), (lo2[i], hi2[i]))
        if s.progress is not None:
            s.progress((i + 1) * len(lam2), grid.size)
    flat = [(grid[i, j], i, j) for i in range(len(th2)) for j in range(len(lam2)) if np.isfinite(grid[i, j])
            and grid[i, j] >= np.max(grid[max(i - 1, 0):i + 2, max(j - 1, 0):j + 2])]
    flat.sort(reverse=True)
    dt, dl = th2[1] - th2[0], lam2[1] - lam2[0]
    steps = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, -1), (1, -1), (-1, 1))
    opts = []
    for v, i, j in flat[:s.n_optima]:
        x, y, h = float(th2[i]), float(lam2[j]), 1.0
        while h * dt > s.pattern_tol_deg and len(seen) < s.max_evaluations:
            for ddx, ddy in steps:
                cand = width(x + ddx * h * dt, y + ddy * h * dl)
                if cand > v:
                    x, y, v = x + ddx * h * dt, y + ddy * h * dl, cand
                    break
            else:
                h /= 2
        opts.append(_ridge_max(s, width, x, y, v, dt, dl))
    return opts, len(seen)


def _golden_scalar_max(f, a: float, b: float, tol: float) -> tuple[float, float]:
    """max of f on [a, b] by golden section (:func:`~grasp2f.roots.golden_min`) to a bracket ≤ tol: (x, f(x))."""
    if not b - a > tol:
        return 0.5 * (a + b), f(0.5 * (a + b))
    n = max(1, math.ceil(math.log(tol / (b - a)) / math.log(GOLD)))
    lo, hi = golden_min(lambda x, _: np.array([-f(float(t)) for t in x]), np.array([a]), np.array([b]), n)
    x = 0.5 * float(lo[0] + hi[0])
    return x, f(x)


def _walking_max(f, x0: float, half: float, lo: float, hi: float, tol: float) -> tuple[float, float]:
    """Golden-section max of f in [x0 − half, x0 + half] ∩ [lo, hi], the bracket walking on while the max is at its end.

    A maximum found within a few ``tol`` of a bracket end that is not a
    domain end lies (for a unimodal f) beyond it: the bracket moves by
    ``half`` that way and the search repeats.  Returns (x, f(x)).
    """
    c = x0
    x, v = _golden_scalar_max(f, max(lo, c - half), min(hi, c + half), tol)
    while True:
        a, b = max(lo, c - half), min(hi, c + half)
        step = half if (x > b - 4 * tol and b < hi) else -half if (x < a + 4 * tol and a > lo) else 0.0
        if step == 0.0:
            return x, v
        c += step
        x2, v2 = _golden_scalar_max(f, max(lo, c - half), min(hi, c + half), tol)
        if not v2 > v:
            return x, v
        x, v = x2, v2


def _ridge_max(s: _Search, width, x: float, y: float, v: float, dt: float, dl: float):
    """Refine a band optimum in both variables: max over θ of (max over λ' of the width).

    The maximum of a band usually sits on a ridge where constraints binding
    the two ends balance, oblique to both axes, where axis and diagonal
    steps stall short of it.  Nested golden sections (λ' inside, θ outside),
    each over a grid cell either side that walks on while the maximum sits
    at its end, find it to ``xtol_deg`` in θ and the same relative step in
    λ'.  Returns (value, θ, λ').
    """
    lam_tol = s.xtol_deg * dl / dt
    best: dict[float, float] = {}

    def over_lambda(t: float) -> float:
        lam, val = _walking_max(lambda u: width(t, u), best.get(t, y), dl, 0.0, s.squeeze_max, lam_tol)
        best[t] = lam
        return val

    t, val = _walking_max(over_lambda, x, dt, THETA_LO, THETA_HI, s.xtol_deg)
    if val >= v:
        return val, t, best[t]
    return v, x, y  # the cell holds a better point than its ridge (a non-unimodal cell): keep the search's


_SEARCHES: dict[str, Callable[[_Search], tuple[list[tuple[float, float, float]], int]]] = {
    "disturbance_radius": lambda s: _search_1d(s, _radius_best_squeeze),
    "epsilon_l1": lambda s: _search_1d(s, _epsilon_best_squeeze),
    "alpha_band": lambda s: _search_band(s, "alpha"),
    "force_band": lambda s: _search_band(s, "force"),
    "moment_band": lambda s: _search_band(s, "moment"),
}
"""One search per index."""

INDICES = OPTIMIZE_INDICES
"""The quality indices :func:`optimize` maximises (:data:`grasp2f.names.OPTIMIZE_INDICES`)."""
assert tuple(_SEARCHES) == INDICES, "one search per index, in the order of the one list"


def optimize(problem: GraspProblem, index: str = "disturbance_radius", load: Load = NOMINAL_LOAD, *,
             squeeze_max: float = 5.0, grid_deg: float = 0.5, squeeze_steps: int = 21, n_optima: int = 4,
             xtol_deg: float = 1e-9, refine_iterations: int = 80, max_evaluations: int = 200_000,
             progress=None) -> OptimizeResult:
    """Globally maximise a grasp quality index.

    Parameters
    ----------
    problem : GraspProblem
    index : str
        One of :data:`INDICES`.
    load : Load
        Nominal load.
    squeeze_max : float
        λ' ∈ [0, squeeze_max].
    grid_deg : float
        Coarse θ grid spacing (degrees); the band indices use at least 2°.
    squeeze_steps : int
        Coarse λ' grid points (two-dimensional indices).
    n_optima : int
        How many distinct local optima to refine and report.
    xtol_deg : float
        Final θ step of the pattern search (two-dimensional indices).
    refine_iterations : int
        Golden-section steps per local optimum (one-dimensional indices):
        0.618^80 ≈ 2e-17 of two grid cells.
    max_evaluations : int
        Budget of band evaluations for the pattern search.
    progress : callable, optional
        ``progress(done, total)`` called during the coarse grid.

    Returns
    -------
    OptimizeResult
        ``best`` and up to ``n_optima − 1`` runner-ups, distinct in θ by more
        than 1e-3°; a runner-up of value ≤ 0 (the radius: the nominal load
        fails there) is reported too — its value says so.

    Examples
    --------
    The thesis hand's most disturbance-tolerant grasp beats the thesis's own
    choice (θ = 135°, λ' = 1, radius 0.354):

    >>> from grasp2f import load_config, optimize
    >>> spec = load_config("configs/whalen1988.toml")
    >>> res = optimize(spec.problem, "disturbance_radius", spec.load, squeeze_max=5.0)
    >>> round(res.best.angle_deg, 3), round(res.best.squeeze, 3), round(res.best.value, 3)
    (110.893, 0.748, 0.992)
    """
    problem = as_problem(problem)
    if index not in _SEARCHES:
        raise ModelError(f"index: unknown index {index!r}: use one of {', '.join(INDICES)}")
    if not (squeeze_max >= 0 and math.isfinite(squeeze_max)):
        raise ModelError(f"squeeze_max must be a finite number ≥ 0 (got {squeeze_max})")
    for name, v in (("grid_deg", grid_deg), ("xtol_deg", xtol_deg)):
        if not (math.isfinite(v) and v > 0):
            raise ModelError(f"{name} must be a finite number > 0 (got {v!r})")
    for name, n in (("squeeze_steps", squeeze_steps), ("n_optima", n_optima), ("refine_iterations", refine_iterations)):
        if not (isinstance(n, (int, np.integer)) and n >= 1):
            raise ModelError(f"{name} must be an integer ≥ 1 (got {n!r})")
    s = _Search(problem, load, float(squeeze_max), float(grid_deg), int(squeeze_steps), int(n_optima),
                float(xtol_deg), int(refine_iterations), int(max_evaluations), progress)
    opts, evals = _SEARCHES[index](s)
    return _finish(s, index, opts, evals)


def _active(s: _Search, index: str, x: float, y: float, v: float) -> tuple[str, ...]:
    """The constraints that bind at an optimum (see :class:`Optimum`)."""
    from .constraints import GEOMETRIC, constraints_of
    from .evaluate import evaluate
    from .quality import load_distances

    load = s.load
    if index.endswith("_band"):
        comp = _band_of(s, index.split("_")[0], x, y)
        return () if comp is None else tuple(dict.fromkeys(comp.lo_binding + comp.hi_binding))
    if index != "disturbance_radius":
        return ()
    ev = evaluate(s.problem, x, y, load.angle_deg, load.force, load.moment)
    order = np.argsort(ev.margins)
    at_zero = [ev.names[k] for k in order if abs(ev.margins[k]) < 1e-6]
    d, _ = load_distances(s.problem, x, y, load.angle_deg, load.force, load.moment)
    rows = [c for c in constraints_of(s.problem) if c.family not in GEOMETRIC]
    near = [rows[k].name for k in np.argsort(d) if abs(d[k] - v) <= 1e-6 * max(1.0, abs(v))]
    return tuple(dict.fromkeys(near + at_zero))


def _finish(s: _Search, index: str, opts, evals: int) -> OptimizeResult:
    """Sort, keep the optima distinct in θ, name what binds."""
    opts = sorted((o for o in opts if np.isfinite(o[0])), key=lambda o: -o[0])
    distinct: list[tuple[float, float, float]] = []
    for v, x, y in opts:
        if all(abs(x - d[1]) > 1e-3 for d in distinct):
            distinct.append((v, x, y))
    out = [Optimum(float(x), float(y), float(v), _active(s, index, x, y, v)) for v, x, y in distinct]
    return OptimizeResult(index, s.squeeze_max, s.load, out[0] if out else None, out[1:], evals)
