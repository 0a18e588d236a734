"""Quality indices: ε (L1) vs scipy's ConvexHull, the disturbance ball at its boundary."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial import ConvexHull

from grasp2f import GraspProblem
from grasp2f.quality import disturbance_radius, edge_wrenches, epsilon_l1, force_closure

from . import reference as ref
from .conftest import random_case


@pytest.mark.parametrize("mu", [0.3, 0.7, 1.0, 1.8])
def test_epsilon_matches_convex_hull(mu):
    p = GraspProblem(0.5, (mu, mu * 1.1))
    for theta in np.linspace(5, 175, 35):
        w = edge_wrenches(p, theta)
        eps = float(epsilon_l1(p, theta))
        try:
            hull = ConvexHull(w)
            d = -hull.equations[:, -1]  # normal·x + offset ≤ 0 inside; origin distance = −offset
            expect = max(0.0, float(np.min(d))) if np.all(d > 0) else 0.0
        except Exception:  # flat hull
            expect = 0.0
        assert_allclose(eps, expect, atol=1e-12)
        assert (eps > 0) == bool(force_closure(p, theta))


def test_epsilon_is_zero_on_the_force_closure_boundary():
    p = GraspProblem(0.5, (1.0, 1.0))
    assert float(epsilon_l1(p, 135.0)) == 0.0 and not force_closure(p, 135.0)
    assert float(epsilon_l1(p, 134.999)) > 0 and float(epsilon_l1(p, 134.999)) < 1e-4


@pytest.mark.parametrize("seed", range(8))
def test_disturbance_ball_holds_inside_and_fails_just_outside(seed):
    problem, r, lam = random_case(seed, torque=False)
    theta = 100.0 + 4 * seed
    rad, k = disturbance_radius(problem, theta, lam)
    if not np.isfinite(rad) or rad <= 0:
        return
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(2000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    L = np.array([0.0, -1.0, 0.0]) + 0.999999 * float(rad) * d
    F, A = np.hypot(L[:, 0], L[:, 1]), np.degrees(np.arctan2(-L[:, 0], L[:, 1]))
    _, ok = ref.holds(r, np.full(len(F), theta), lam, A, F, L[:, 2])
    assert ok.all()
    from grasp2f.constraints import margin_model

    g = margin_model(problem, math.radians(theta)).coefficients[int(k), 2:]
    out = np.array([0.0, -1.0, 0.0]) - 1.000001 * float(rad) * g / np.linalg.norm(g)
    Fo, Ao = math.hypot(out[0], out[1]), math.degrees(math.atan2(-out[0], out[1]))
    assert not ref.holds(r, theta, lam, Ao, Fo, out[2])[1]
