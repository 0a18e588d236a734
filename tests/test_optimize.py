"""Choosing a grasp: optimize vs a dense grid of the same index."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from grasp2f import NOMINAL_LOAD
from grasp2f.optimize import optimize
from grasp2f.quality import disturbance_radius, load_distances


def test_optimize_beats_a_dense_grid(thesis):
    res = optimize(thesis, "disturbance_radius", squeeze_max=3.0)
    th, lam = np.meshgrid(np.linspace(1, 179, 357), np.linspace(0, 3, 121), indexing="ij")
    grid, _ = disturbance_radius(thesis, th, lam)
    assert res.best.value >= grid.max() - 1e-12
    check, _ = disturbance_radius(thesis, res.best.angle_deg, res.best.squeeze)
    assert_allclose(float(check), res.best.value, rtol=1e-9)
    d, _ = load_distances(thesis, res.best.angle_deg, res.best.squeeze)
    nearest = np.sort(d)[:2]
    assert_allclose(nearest, res.best.value, rtol=1e-9)  # a maximin optimum balances several constraints
    assert len(res.best.active) >= 2
    assert res.best.value > float(disturbance_radius(thesis, 135.0, 1.0)[0])  # beats the thesis's choice


def test_optimize_epsilon_prefers_pinching(thesis):
    res = optimize(thesis, "epsilon_l1", squeeze_max=5.0)
    assert_allclose(res.best.angle_deg, 90.0, atol=1e-6)


def test_optimize_band_width(thesis):
    res = optimize(thesis, "alpha_band", squeeze_max=2.0, grid_deg=4.0, squeeze_steps=9, n_optima=1, xtol_deg=1e-5)
    from grasp2f import load_tolerance

    t = load_tolerance(thesis, res.best.angle_deg, res.best.squeeze, vary=["alpha"])
    assert_allclose(t.alpha.deviation.width, res.best.value, rtol=1e-12)
    assert res.best.value > 90.0  # wider than the thesis grasp's ±45°


def _band_width(problem, var, t, lam):
    from grasp2f import NOMINAL_LOAD, load_tolerance

    b = getattr(load_tolerance(problem, t, lam, NOMINAL_LOAD, vary=[var]), var)
    comp = b.deviation if var == "alpha" else b.band.component(b.nominal, tol=1e-12)
    return -np.inf if comp is None else comp.width


def test_optimize_never_reports_a_singular_end():
    """No hand: the force band grows toward θ → 180°; the optimum stays inside [1e-9°, 180° − 1e-9°]."""
    from grasp2f import GraspProblem
    from grasp2f.optimize import INDICES
    from grasp2f.problem import THETA_EDGE_DEG

    p = GraspProblem(0.5, (1.0, 1.0), (1.5, 1.5))
    for index in INDICES:
        res = optimize(p, index, squeeze_max=2.0, grid_deg=6.0, squeeze_steps=5, n_optima=2, xtol_deg=1e-4)
        for o in [res.best, *res.others]:
            assert THETA_EDGE_DEG <= o.angle_deg <= 180.0 - THETA_EDGE_DEG, (index, o)
            assert 0.0 <= o.squeeze <= 2.0


def test_band_optimum_is_refined_in_both_variables(thesis):
    """The reported (θ, λ') beats every nearby point, obliquely too (a ridge), not just the grid's λ' values."""
    res = optimize(thesis, "force_band", squeeze_max=2.0, grid_deg=6.0, squeeze_steps=5, n_optima=1, xtol_deg=1e-7)
    t, lam, v = res.best.angle_deg, res.best.squeeze, res.best.value
    assert_allclose(_band_width(thesis, "force", t, lam), v, rtol=1e-12)
    lam_grid = np.linspace(0.0, 2.0, 5)
    assert np.min(np.abs(lam - lam_grid)) > 1e-6  # not a grid value
    for dt in (-1e-3, 0.0, 1e-3):
        for dl in (-1e-3, 0.0, 1e-3):
            assert _band_width(thesis, "force", t + dt, lam + dl) <= v + 1e-9


def test_radius_runner_ups_are_local_maxima(thesis):
    """`others` holds the other local maxima of the λ'-optimal radius over θ (here one where the load fails)."""
    from grasp2f.optimize import _radius_best_squeeze

    res = optimize(thesis, "disturbance_radius", NOMINAL_LOAD, squeeze_max=5.0)
    assert res.others
    for o in [res.best, *res.others]:
        x = np.array([o.angle_deg - 1e-4, o.angle_deg, o.angle_deg + 1e-4])
        v, _ = _radius_best_squeeze(thesis, x, NOMINAL_LOAD, 5.0)
        assert v[1] >= max(v[0], v[2]) - 1e-12
        assert_allclose(v[1], o.value, rtol=1e-12)
