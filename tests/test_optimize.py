"""Choosing a grasp: optimize vs a dense grid of the same index."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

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
    assert len(res.best.active) >= 2  # a maximin optimum balances several constraints
    assert res.best.value > float(disturbance_radius(thesis, 135.0, 1.0)[0])  # beats the thesis's choice


def test_optimize_epsilon_prefers_pinching(thesis):
    res = optimize(thesis, "epsilon_l1", squeeze_max=5.0)
    assert_allclose(res.best.angle_deg, 90.0, atol=1e-6)


def test_optimize_band_width(thesis):
    res = optimize(thesis, "alpha_band", squeeze_max=2.0, grid_deg=4.0, squeeze_steps=9)
    from grasp2f import load_tolerance

    t = load_tolerance(thesis, res.best.angle_deg, res.best.squeeze, vary=["alpha"])
    assert_allclose(t.alpha.deviation.width, res.best.value, rtol=1e-12)
    assert res.best.value > 90.0  # wider than the thesis grasp's ±45°
