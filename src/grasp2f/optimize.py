"""Choose the grasp: maximise a quality index over θ and λ'.

Indices (see :mod:`grasp2f.quality`):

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
(golden-section in θ, compass search in (θ, λ')), the best reported with
the next-best distinct local optima.
"""

from __future__ import annotations

__all__ = ["INDICES", "Optimum", "OptimizeResult", "optimize"]

import math
from dataclasses import dataclass

import numpy as np

from .constraints import margin_model
from .contact import load_vector
from .errors import ModelError
from .problem import NOMINAL_LOAD, GraspProblem, Load, as_problem

INDICES = ("disturbance_radius", "epsilon_l1", "alpha_band", "force_band", "moment_band")
_GOLD = (math.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True)
class Optimum:
    """One (local) optimum."""

    angle_deg: float
    squeeze: float
    value: float
    active: tuple


@dataclass(frozen=True)
class OptimizeResult:
    index: str
    squeeze_max: float
    load: Load
    best: Optimum | None
    others: list
    evaluations: int


def _radius_best_squeeze(problem, theta_deg, load, squeeze_max):
    """max over λ' of the disturbance radius at each θ: (value, λ', active rows)."""
    th = np.deg2rad(np.asarray(theta_deg, float))
    mm = margin_model(problem, th)
    q = load_vector(0.0, load.angle_deg, load.force, load.moment)
    q1 = np.concatenate([[1.0], q])
    coef = mm.coefficients  # (N, K, 5)
    a = coef @ q1  # (N, K) at λ' = 0
    b = coef[..., 1]
    g = np.linalg.norm(coef[..., 2:], axis=-1)
    ok_g = g > 1e-12 * np.max(np.abs(coef), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        A = np.where(ok_g, a / g, np.where(a >= 0, np.inf, -np.inf))  # ratio = A + B λ'
        B = np.where(ok_g, b / g, 0.0)
    A = np.where(np.isnan(A), -np.inf, A)
    B = np.where(np.isnan(B), 0.0, B)
    lam_max = squeeze_max  # finite: checked by optimize()
    cands = [np.zeros(th.shape), np.full(th.shape, lam_max)]
    K = A.shape[-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(K):
            for j in range(i + 1, K):
                x = (A[..., j] - A[..., i]) / (B[..., i] - B[..., j])
                cands.append(np.where(np.isfinite(x) & (x > 0) & (x < lam_max), x, 0.0))
    C = np.stack(cands, -1)  # (N, P)
    vals = np.min(A[..., None, :] + B[..., None, :] * C[..., :, None], axis=-1)  # (N, P)
    p = np.argmax(vals, axis=-1)
    best = np.take_along_axis(vals, p[..., None], -1)[..., 0]
    lam = np.take_along_axis(C, p[..., None], -1)[..., 0]
    # reach and clearance (nan: unreachable counts as failing)
    best = np.where(mm.geometry_ok(), best, -np.inf)
    return best, lam, (A, B)


def _golden_max(f, a, b, iters=80):
    for _ in range(iters):
        c = b - _GOLD * (b - a)
        d = a + _GOLD * (b - a)
        if f(c) >= f(d):
            b = d
        else:
            a = c
    x = 0.5 * (a + b)
    return x, f(x)


def _local_maxima(vals, k_max):
    v = np.where(np.isfinite(vals), vals, -np.inf)
    idx = []
    for i in range(len(v)):
        left = v[i - 1] if i > 0 else -np.inf
        right = v[i + 1] if i + 1 < len(v) else -np.inf
        if np.isfinite(v[i]) and v[i] >= left and v[i] >= right and (v[i] > left or v[i] > right):
            idx.append(i)
    idx.sort(key=lambda i: -v[i])
    return idx[:k_max]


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
        Coarse θ grid spacing (degrees).
    squeeze_steps : int
        Coarse λ' grid points (two-dimensional indices).
    n_optima : int
        How many distinct local optima to refine and report.
    xtol_deg : float
        Final θ step of the compass search (two-dimensional indices).
    refine_iterations : int
        Golden-section steps per local optimum (one-dimensional indices):
        0.618^80 ≈ 2e-17 of two grid cells.
    max_evaluations : int
        Budget of index evaluations for the compass search.
    progress : callable, optional
        ``progress(done, total)`` called during the coarse grid.

    Returns
    -------
    OptimizeResult
    """
    problem = as_problem(problem)
    if index not in INDICES:
        raise ModelError(f"unknown index {index!r}: use one of {', '.join(INDICES)}")
    if not (squeeze_max >= 0 and math.isfinite(squeeze_max)):
        raise ModelError(f"squeeze_max must be a finite number ≥ 0 (got {squeeze_max})")
    n = max(8, int(round(180.0 / grid_deg)))
    theta = np.linspace(0.0, 180.0, n + 1)[1:-1]
    evals = 0

    if index == "disturbance_radius":
        def f1(t):
            v, lam, _ = _radius_best_squeeze(problem, np.atleast_1d(t), load, squeeze_max)
            return float(v[0]), float(lam[0])

        vals, lams, _ = _radius_best_squeeze(problem, theta, load, squeeze_max)
        evals += len(theta)
        opts = []
        for i in _local_maxima(vals, n_optima):
            lo, hi = theta[max(i - 1, 0)], theta[min(i + 1, len(theta) - 1)]
            x, v = _golden_max(lambda t: f1(t)[0], lo, hi, refine_iterations)
            evals += 2 * refine_iterations
            opts.append((v, x, f1(x)[1]))
        return _finish(problem, index, load, squeeze_max, opts, evals)

    if index == "epsilon_l1":
        from .quality import epsilon_l1
        from .squeeze import squeeze_range

        def f1(t):
            t = np.atleast_1d(np.asarray(t, float))
            lo, hi = squeeze_range(problem, t, load.angle_deg, load.force, load.moment, squeeze_max=squeeze_max)
            e = epsilon_l1(problem, t)
            return np.where(np.isnan(lo), -np.inf, e), 0.5 * (lo + hi)

        vals, _ = f1(theta)
        evals += len(theta)
        opts = []
        for i in _local_maxima(vals, n_optima):
            lo, hi = theta[max(i - 1, 0)], theta[min(i + 1, len(theta) - 1)]
            x, v = _golden_max(lambda t: float(f1(t)[0][0]), lo, hi, refine_iterations)
            evals += 2 * refine_iterations
            opts.append((v, x, float(f1(x)[1][0])))
        return _finish(problem, index, load, squeeze_max, opts, evals)

    # band widths: two-dimensional
    from .tolerance import load_tolerance

    var = index.split("_")[0]
    var = {"alpha": "alpha", "force": "force", "moment": "moment"}[var]

    def width(t, lam):
        if not (0.0 < t < 180.0) or not (0.0 <= lam <= squeeze_max):
            return -math.inf
        res = load_tolerance(problem, t, lam, load, (var,))
        b = getattr(res, var)
        if var == "alpha":
            return -math.inf if b.deviation is None else b.deviation.width
        comp = b.band.component(b.nominal, tol=1e-12)
        return -math.inf if comp is None else comp.width

    th2 = np.linspace(0.0, 180.0, max(8, int(round(180.0 / max(grid_deg, 2.0)))) + 1)[1:-1]
    lam2 = np.linspace(0.0, squeeze_max, max(2, squeeze_steps))
    grid = np.full((len(th2), len(lam2)), -np.inf)
    total = grid.size
    for i, t in enumerate(th2):
        for j, lam in enumerate(lam2):
            grid[i, j] = width(float(t), float(lam))
        if progress is not None:
            progress((i + 1) * len(lam2), total)
    evals += total
    flat = [(grid[i, j], i, j) for i in range(len(th2)) for j in range(len(lam2)) if np.isfinite(grid[i, j])
            and grid[i, j] >= np.max(grid[max(i - 1, 0):i + 2, max(j - 1, 0):j + 2])]
    flat.sort(reverse=True)
    opts = []
    dt, dl = th2[1] - th2[0], (lam2[1] - lam2[0]) if len(lam2) > 1 else 0.0
    for v, i, j in flat[:n_optima]:
        x, y, step = float(th2[i]), float(lam2[j]), 1.0
        while step * dt > xtol_deg and evals < max_evaluations:
            moved = False
            for ddx, ddy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                cand = width(x + ddx * step * dt, y + ddy * step * dl)
                evals += 1
                if cand > v:
                    x, y, v, moved = x + ddx * step * dt, y + ddy * step * dl, cand, True
                    break
            if not moved:
                step /= 2
        opts.append((v, x, y))
    return _finish(problem, index, load, squeeze_max, opts, evals)


def _finish(problem, index, load, squeeze_max, opts, evals):
    from .evaluate import evaluate
    from .quality import load_distances

    opts = [o for o in opts if np.isfinite(o[0])]
    opts.sort(key=lambda o: -o[0])
    distinct = []
    for v, x, y in opts:
        if distinct and v <= 0:
            continue  # a non-positive runner-up is no grasp worth choosing
        if all(abs(x - d[1]) > 1e-3 for d in distinct):
            distinct.append((v, x, y))
    out = []
    for v, x, y in distinct:
        ev = evaluate(problem, x, y, load.angle_deg, load.force, load.moment)
        order = np.argsort(ev.margins)
        active = tuple(ev.names[k] for k in order if abs(ev.margins[k]) < 1e-6)
        if index == "disturbance_radius":
            from .constraints import GEOMETRIC, constraints_of

            d, _ = load_distances(problem, x, y, load.angle_deg, load.force, load.moment)
            rows = [c for c in constraints_of(problem) if c.family not in GEOMETRIC]
            near = [rows[k].name for k in np.argsort(d) if abs(d[k] - v) <= 1e-6 * max(1.0, abs(v))]
            active = tuple(dict.fromkeys(near + list(active)))
        out.append(Optimum(float(x), float(y), float(v), active))
    return OptimizeResult(index, float(squeeze_max), load, out[0] if out else None, out[1:], evals)
