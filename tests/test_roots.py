"""roots.superlevel_sets: hidden extrema decided early give the same sets as the full golden search.

The early end of a hidden-extremum search (:func:`grasp2f.roots._locate_extrema`)
is a saving, never a different answer: every piece of every column must be the
one the full 64-step golden-section search gives, on synthetic functions with
known extrema just below, at and just above zero, and on random grasps.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import grasp2f.roots as R
from grasp2f import GraspProblem, Load, feasible_angles_many

from .conftest import random_case


def _sets(funcs, lo=0.0, hi=10.0, grid_points=10, full=False):
    """superlevel_sets of callables f_k(x); ``full``: every hidden-extremum search runs all its steps."""
    def scan(x):
        vals = np.stack([f(x) for f in funcs], axis=1)
        return lambda c0, c1: vals[:, c0:c1]

    def at(x, cols):
        return np.array([funcs[c](np.array([xi]))[0] for xi, c in zip(x, cols)])

    saved = R._locate_extrema.__defaults__
    if full:
        R._locate_extrema.__defaults__ = (10**9, saved[1], 10**9)
    try:
        pieces = R.superlevel_sets(scan, at, lo, hi, len(funcs), grid_points=grid_points)
    finally:
        R._locate_extrema.__defaults__ = saved
    return [[(p.lo, p.hi) for p in ps] for ps in pieces]


# (x − 3.3)² + depth, a dip between grid points 3 and 4: below zero splits the set, above does not,
# exactly zero (a product of two equal factors, no cancellation) touches; and the mirrored bumps
DEPTHS = [-1e-3, -1e-9, -2e-13, 0.0, 1e-15, 1e-9, 1e-3]
DIPS = [lambda x, d=d: (x - 3.3) ** 2 + d for d in DEPTHS]
BUMPS = [lambda x, d=d: -((x - 3.3) ** 2) - d for d in DEPTHS]


@pytest.mark.parametrize("depth", DEPTHS, ids=[f"{d:g}" for d in DEPTHS])
def test_a_dip_splits_exactly_when_it_crosses(depth):
    f = lambda x: (x - 3.3) ** 2 + depth  # noqa: E731
    (got,) = _sets([f])
    (full,) = _sets([f], full=True)
    assert got == full
    if depth < -1e-13:  # the exact roots 3.3 ± √−depth
        assert len(got) == 2
        assert_allclose([got[0][1], got[1][0]], [3.3 - math.sqrt(-depth), 3.3 + math.sqrt(-depth)], atol=1e-10)
    else:
        assert got == [(0.0, 10.0)]


@pytest.mark.parametrize("depth", DEPTHS, ids=[f"{d:g}" for d in DEPTHS])
def test_a_bump_gives_a_piece_a_point_or_nothing(depth):
    f = lambda x: -((x - 3.3) ** 2) - depth  # noqa: E731
    (got,) = _sets([f])
    (full,) = _sets([f], full=True)
    assert got == full
    if depth < 0:
        assert len(got) == 1
        assert_allclose(got[0], [3.3 - math.sqrt(-depth), 3.3 + math.sqrt(-depth)], atol=1e-10)
    elif depth <= 1e-13:  # touching zero: the isolated point where it holds
        assert len(got) == 1 and got[0][1] - got[0][0] < 1e-6
        assert_allclose(np.mean(got[0]), 3.3, atol=1e-7)
    else:
        assert got == []


def test_many_columns_at_once_are_decided_like_one_at_a_time():
    together = _sets(DIPS + BUMPS)
    alone = [_sets([f])[0] for f in DIPS + BUMPS]
    assert together == alone


def test_random_grasps_have_the_same_sets_as_with_full_searches():
    rng = np.random.default_rng(7)
    for seed in range(40):
        p, _, lam = random_case(seed, crush=seed % 3 != 0, torque=seed % 2 == 0)
        load = Load(float(rng.uniform(0, 360)), float(rng.uniform(0, 2)), float(rng.uniform(-1, 1)))
        saved = R._locate_extrema.__defaults__
        R._locate_extrema.__defaults__ = (10**9, saved[1], 10**9)
        try:
            full = feasible_angles_many(p, [0.0, lam], load, grid_points=600)
        finally:
            R._locate_extrema.__defaults__ = saved
        fast = feasible_angles_many(p, [0.0, lam], load, grid_points=600)
        for a, b in zip(full, fast):
            assert {k: s.as_lists() for k, s in a.constraints.items()} == \
                   {k: s.as_lists() for k, s in b.constraints.items()}


def test_the_early_end_saves_evaluations_on_the_thesis_hand():
    from grasp2f import load_config

    spec = load_config("configs/whalen1988.toml")
    calls = {"n": 0}
    real = R._batched

    def counting(*a):
        calls["n"] += 1
        return real(*a)

    R._batched = counting
    try:
        feasible_angles_many(spec.problem, spec.feasible_squeezes, spec.load)
    finally:
        R._batched = real
    # the thesis hand's one hidden extremum (fingers 1–2 touching at 143.13°, a double zero) is decided
    # by its parabolic probes within a few steps, long before the 64 golden steps a full search makes
    assert calls["n"] < 15


def test_touching_from_outside_still_gives_the_point_exactly():
    res = feasible_angles_many(GraspProblem(0.5, (1.0, 1.0)), [0.5], Load(270.0))
    pts = res[0].constraints["unisense contact 1"].as_lists()
    assert len(pts) == 1
    assert_allclose(np.mean(pts[0]), 90.0, atol=1e-9)
