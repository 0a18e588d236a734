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


# ------------------------------------------------------------------ slivers at the edge of a column's domain
def _defined_from(x0, g):
    """g(x) where x ≥ x0, nan below (a torque row where its finger starts to reach at x0)."""
    def f(x):
        with np.errstate(invalid="ignore"):
            return np.where(x >= x0, g(x), np.nan)
    return f


@pytest.mark.parametrize("x0, root", [(3.05, 3.08), (3.01, 3.099), (3.5, 3.51)])
def test_a_sliver_between_the_domain_edge_and_a_failing_grid_point_is_found(x0, root):
    # grid points 3.0 (nan) and 3.1 / 4.0 (failing): the column holds on [x0, root] only, inside one cell
    f = _defined_from(x0, lambda x: root - x)
    (got,) = _sets([f], grid_points=10 if x0 > 3.4 else 100)
    assert len(got) == 1
    assert_allclose(got[0], [x0, root], atol=1e-10)


def test_a_sliver_that_rises_and_falls_inside_the_edge_cell_is_found():
    # nan below 3.01, negative at 3.01, positive on (3.04, 3.06), negative at the grid point 3.1
    f = _defined_from(3.01, lambda x: 1e-4 - (x - 3.05) ** 2)
    (got,) = _sets([f], grid_points=100)
    assert len(got) == 1
    assert_allclose(got[0], [3.04, 3.06], atol=1e-10)


def test_no_sliver_where_the_column_fails_all_the_way_from_its_edge():
    f = _defined_from(3.05, lambda x: -1.0 - x)
    assert _sets([f], grid_points=100) == [[]]


def test_a_column_defined_only_on_an_island_inside_one_cell_is_probed_there():
    # column 0 (the reach): ≥ 0 on [3.02, 3.08] only, between grid points 3.0 and 3.1 (a hidden extremum);
    # column 1 (a row of that finger): nan where column 0 fails, holds on [3.02, 3.05]
    reach = lambda x: 9e-4 - (x - 3.05) ** 2  # noqa: E731
    row = lambda x: np.where(reach(x) >= 0, 3.05 - x, np.nan)  # noqa: E731
    got = _sets([reach, row], grid_points=100)
    assert_allclose(got[0], [[3.02, 3.08]], atol=1e-10)
    assert len(got[1]) == 1
    assert_allclose(got[1][0], [3.02, 3.05], atol=1e-10)


NARROW = {  # configs/three_link_si.toml with its ellipse scaled 100×: a 0.005° window, reach on one side,
    # joint limits (nan where the reach fails) on the other
    "units": {"system": "si"},
    "object": {"shape": "ellipse", "semi_axes": [4.0, 3.0]},
    "hand": {"palm_width": 0.07, "object_height": 3.06, "knuckles": "out", "finger1": [0.06, 0.05, 0.03],
             "finger2": [0.06, 0.05, 0.03], "tip_radius": 0.005, "posture_deg": 20.0,
             "joint_limits_deg": [[20, 170], [-150, 0], [-60, 60], [10, 160], [0, 150], [-60, 60]]},
    "limits": {"friction": 0.8, "crush": 30.0, "torque": 0.6},
    "load": {"mass": 0.3},
}


def test_a_window_bounded_by_reach_and_by_rows_undefined_beyond_it_is_found_on_the_default_grid():
    from grasp2f import evaluate, feasible_angles, load_config

    spec = load_config(NARROW)
    res = feasible_angles(spec.problem, 0.002)
    fine = feasible_angles(spec.problem, 0.002, grid_points=400_000)
    assert len(res.feasible) == 1 and len(fine.feasible) == 1
    iv, ref = res.feasible.intervals[0], fine.feasible.intervals[0]
    assert ref.hi - ref.lo < 0.01  # narrower than a fifth of a default cell (0.05°)
    assert_allclose([iv.lo, iv.hi], [ref.lo, ref.hi], atol=1e-8)
    inside = evaluate(spec.problem, np.array([iv.lo, 0.5 * (iv.lo + iv.hi), iv.hi]), 0.002)
    outside = evaluate(spec.problem, np.array([iv.lo - 1e-7, iv.hi + 1e-7]), 0.002)
    assert np.all(inside.holds) and not np.any(outside.holds)


SECTION_CASES = {  # f(x) with its minimiser c on [a, b] (unimodal there)
    "smooth": (lambda x, c: (x - c) ** 2 + 0.3 * (x - c) ** 4, 0.0, 1.0),
    "kink": (lambda x, c: np.abs(x - c) * np.where(x < c, 3.0, 0.2), 0.0, 1.0),  # a max-min's corner, lopsided
    "wide": (lambda x, c: np.log1p((x - c) ** 2), -90.0, 90.0),
}


@pytest.mark.parametrize("case", list(SECTION_CASES), ids=list(SECTION_CASES))
def test_section_min_brackets_every_minimiser_to_its_tolerance(case):
    f, lo, hi = SECTION_CASES[case]
    c = np.random.default_rng(4).uniform(lo, hi, 200)
    c[:3] = lo, hi, 0.5 * (lo + hi)  # at the ends and the middle too
    calls = [0]

    def g(x, idx):
        calls[0] += 1
        return f(x, c[idx])

    xtol = 1e-12 * (hi - lo)
    a, b = R.section_min(g, np.full(200, lo), np.full(200, hi), xtol=xtol, points=15)
    assert np.all((a <= c) & (c <= b))
    assert np.all(b - a <= xtol)
    assert calls[0] <= math.ceil(math.log(1e-12) / math.log(2.0 / 16.0))  # 14 rounds: 7.5× a round
    aw, bw = R.golden_width_min(g, np.full(200, lo), np.full(200, hi), 80)  # to the floating-point resolution
    assert np.all((aw <= c) & (c <= bw))
    assert np.all(bw - aw <= 8 * np.spacing(np.maximum(np.abs(c), 1.0)) * (hi - lo))
    ag, bg = R.golden_min(g, np.full(200, lo), np.full(200, hi), 30)  # the golden steps it stands for
    a30, b30 = R.golden_width_min(g, np.full(200, lo), np.full(200, hi), 30)
    assert np.all(b30 - a30 <= (bg - ag) * (1 + 1e-9)) and np.all((a30 <= c) & (c <= b30))


def test_section_min_reads_nan_as_failing_and_splits_ties_at_their_middle():
    # nan left of 0.3 (an undefined pose), then the minimum at 0.7
    f = lambda x, _: np.where(x < 0.3, np.nan, (x - 0.7) ** 2)  # noqa: E731
    a, b = R.section_min(f, np.array([0.0]), np.array([1.0]), xtol=1e-13)
    assert a[0] <= 0.7 <= b[0] and b[0] - a[0] <= 1e-13
    flat = lambda x, _: np.where(np.abs(x - 0.5) < 0.2, 0.0, 1.0)  # noqa: E731  a plateau: its middle
    a, b = R.section_min(flat, np.array([0.0]), np.array([1.0]), xtol=1e-12)
    assert_allclose(0.5 * (a + b), 0.5, atol=1e-12)
    a, b = R.section_min(f, np.array([0.2]), np.array([0.2]), xtol=1e-13)  # a closed bracket: nothing to do
    assert a[0] == b[0] == 0.2
