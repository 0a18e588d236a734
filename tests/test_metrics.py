"""The quality metrics other tools report, exact (issue 23 §3), checked from first principles.

* ε∞ against its definition: the least support value h(u) = Σ_contacts max(0, u·e⁺, u·e⁻) over unit directions u
  (the distance from the origin to the boundary of the Minkowski sum of conv{0, e⁺, e⁻}); bounds ε1 ≤ ε∞ ≤ 2 ε1.
* the GWS volume against scipy's convex hull of the four edge wrenches.
* the grasp matrix's singular values against the grasp matrix of Eq. (3.18) (`grasp2f.grasp_matrix`, moment row
  divided by r) and its equilibrium G·C = −F_ext with the model's contact forces.
* the least force-closure friction: force closure just above it, not just below (a problem with that μ).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from grasp2f import (
    GraspProblem,
    Hand,
    contact_forces,
    epsilon_l1,
    epsilon_linf,
    force_closure,
    grasp_isotropy,
    grasp_matrix,
    gws_volume,
    least_friction_closure,
    load_config,
    load_vector,
    min_singular,
    optimize,
)
from grasp2f.quality import edge_wrenches, grasp_matrix_svd

from .conftest import random_case

spatial = pytest.importorskip("scipy.spatial")


def _sphere(n: int) -> np.ndarray:
    """n near-uniform unit vectors (Fibonacci sphere)."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = np.pi * (1 + 5**0.5) * k
    r = np.sqrt(1 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], -1)


def _support_min(w: np.ndarray, u: np.ndarray) -> float:
    """min over u of Σ_i max(0, u·e_i⁺, u·e_i⁻), w the four edge wrenches (contact 1, then 2)."""
    d = u @ w.T  # (n, 4)
    h = np.maximum(0, np.maximum(d[:, 0], d[:, 1])) + np.maximum(0, np.maximum(d[:, 2], d[:, 3]))
    return float(h.min())


CASES = [(seed, th) for seed in range(12) for th in (40.0, 75.0, 90.0, 110.0, 150.0)]


@pytest.mark.parametrize("seed, theta", CASES[::3], ids=[f"s{s}-{t:g}" for s, t in CASES[::3]])
def test_epsilon_linf_is_the_least_support_value(seed, theta):
    problem, _, _ = random_case(seed)
    eps = float(epsilon_linf(problem, theta))
    e1 = float(epsilon_l1(problem, theta))
    w = edge_wrenches(problem, theta)
    u = _sphere(200_000)
    h = _support_min(w, u)
    if not force_closure(problem, theta):
        assert eps == 0.0 and e1 == 0.0
        assert h <= 1e-2  # some direction is (nearly) unsupported: the origin is on the boundary
        return
    assert h >= eps - 1e-12  # no direction's support is below ε∞: the ball of radius ε∞ is inside
    assert h <= eps + 2e-2  # and the sampled minimum comes down to it (sampling step ≈ 0.008 rad)
    # refine the sampled minimum locally: within 1e-6 of ε∞
    from scipy.optimize import minimize

    def f(x):
        v = np.array([np.cos(x[1]) * np.cos(x[0]), np.cos(x[1]) * np.sin(x[0]), np.sin(x[1])])
        return _support_min(w, v[None, :])

    d = u @ w.T
    h_all = np.maximum(0, np.maximum(d[:, 0], d[:, 1])) + np.maximum(0, np.maximum(d[:, 2], d[:, 3]))
    starts = u[np.argsort(h_all)[:8]]
    vals = []
    for v0 in starts:
        x0 = [np.arctan2(v0[1], v0[0]), np.arcsin(np.clip(v0[2], -1, 1))]
        vals.append(minimize(f, x0, method="Nelder-Mead", options=dict(xatol=1e-10, fatol=1e-13)).fun)
    assert min(vals) == pytest.approx(eps, abs=1e-6)
    assert e1 - 1e-12 <= eps <= 2 * e1 + 1e-12


@pytest.mark.parametrize("seed", range(10))
def test_gws_volume_is_the_hull_volume(seed):
    problem, _, _ = random_case(seed)
    th = np.array([30.0, 70.0, 95.0, 130.0])
    vol = gws_volume(problem, th)
    for k, t in enumerate(th):
        w = edge_wrenches(problem, t)
        assert_allclose(vol[k], spatial.ConvexHull(w).volume, rtol=1e-10)


@pytest.mark.parametrize("seed", range(10))
def test_grasp_matrix_singular_values_and_equilibrium(seed):
    problem, _, lam = random_case(seed)
    th = np.array([35.0, 80.0, 120.0, 160.0])
    r = problem.radius
    W = grasp_matrix(np.deg2rad(th), r)  # (…, 3, 4), Eq. (3.18): moment row in force × length
    G = W / np.array([1.0, 1.0, r])[:, None]  # moment row divided by r: (f_x, f_y, m/r)
    assert_allclose(grasp_matrix_svd(problem, th), np.linalg.svd(G, compute_uv=False), rtol=1e-12, atol=1e-14)
    sv = np.linalg.svd(G, compute_uv=False)
    assert_allclose(min_singular(problem, th), sv[..., -1], rtol=1e-12)
    assert_allclose(grasp_isotropy(problem, th), sv[..., -1] / sv[..., 0], rtol=1e-12)
    # the same matrix carries equilibrium: W·C' = −(L_x, L_y, M*) with the model's contact forces (r = 1 for C')
    q = load_vector(lam, 200.0, 1.3, 0.2)
    C = contact_forces(np.deg2rad(th), np.broadcast_to(q, (len(th), 4)))
    assert_allclose(np.einsum("...ij,...j->...i", grasp_matrix(np.deg2rad(th), 1.0), C),
                    np.broadcast_to(-q[1:], (len(th), 3)), atol=1e-12)


@pytest.mark.parametrize("theta", [20.0, 60.0, 89.0, 91.0, 135.0, 170.0])
def test_least_friction_closure_is_the_force_closure_threshold(theta):
    mu = float(least_friction_closure(GraspProblem(0.5), theta))
    above = GraspProblem(0.5, (mu * (1 + 1e-9),) * 2)
    below = GraspProblem(0.5, (mu * (1 - 1e-9),) * 2)
    assert bool(force_closure(above, theta)) and not bool(force_closure(below, theta))


@pytest.mark.parametrize("theta", [45.0, 135.0, 30.0, 150.0, 100.0, 1e-9, 180 - 1e-9])
def test_every_friction_above_the_least_closes_the_grasp_in_floats(theta):
    """The least μ agrees with force_closure's own float test: it closes the grasp, the float below does not."""
    mu = float(least_friction_closure(GraspProblem(0.5), theta))
    below = float(np.nextafter(mu, -np.inf))
    assert bool(force_closure(GraspProblem(0.5, (mu, mu)), theta))
    assert not bool(force_closure(GraspProblem(0.5, (below, below)), theta))
    assert mu == pytest.approx(np.tan(np.deg2rad(abs(90.0 - theta))), rel=1e-5)  # the exact infimum, tan|90° − θ|


def test_least_friction_closure_at_90_is_the_least_positive_float():
    assert float(least_friction_closure(GraspProblem(0.5), 90.0)) == 5e-324  # any μ > 0 closes
    assert bool(force_closure(GraspProblem(0.5, (5e-324, 5e-324)), 90.0))
    assert not bool(force_closure(GraspProblem(0.5, (0.0, 0.0)), 90.0))


def test_the_thesis_pinch_closed_forms():
    spec = load_config("configs/whalen1988.toml")
    # θ = 90°, μ = 1: the edges are (±1, ±1, ∓1)/√2 ... ε∞ = 1/√3 (the support value along (0, 1, 1)/√2 etc.)
    assert_allclose(float(epsilon_linf(spec, 90.0)), 1 / np.sqrt(3), rtol=1e-12)
    assert_allclose(float(min_singular(spec, 90.0)), np.sqrt(2), rtol=1e-12)
    assert_allclose(float(grasp_isotropy(spec, 90.0)), 1.0, rtol=1e-12)


@pytest.mark.parametrize("index", ["epsilon_linf", "gws_volume", "min_singular", "grasp_isotropy"])
def test_optimize_takes_each_metric_and_its_optimum_holds(index):
    from grasp2f import evaluate

    p = GraspProblem(0.5, (0.8, 0.6), (1.5, 1.5), (1.0,) * 4, Hand(1.0, 1.0, (1.0, 1.0), (1.0, 1.0), 10.0))
    res = optimize(p, index, squeeze_max=3.0)
    assert res.best is not None and res.index == index
    assert bool(evaluate(p, res.best.angle_deg, res.best.squeeze).holds)
    import grasp2f.quality as q

    grid = np.linspace(1.0, 179.0, 1781)
    from grasp2f import squeeze_range

    lo, _ = squeeze_range(p, grid, squeeze_max=3.0)
    vals = np.where(np.isnan(lo), -np.inf, getattr(q, index)(p, grid))
    assert res.best.value >= vals.max() - 1e-6 * max(1.0, abs(vals.max()))
