"""Invariants that must hold for any problem (hypothesis over random problems)."""

from __future__ import annotations

import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from grasp2f import evaluate, feasible_angles, load_tolerance

from .conftest import random_case

seeds = st.integers(0, 10_000)


def _subset(a, b, tol=1e-7):
    """Every interval of a lies inside b (up to tol)."""
    return all(any(j.lo - tol <= i.lo and i.hi <= j.hi + tol for j in b) for i in a)


@settings(max_examples=25, deadline=None)
@given(seeds)
def test_feasible_set_is_inside_every_family(seed):
    problem, _, lam = random_case(seed)
    res = feasible_angles(problem, lam, grid_points=720)
    for fam in res.families.values():
        assert _subset(res.feasible, fam)
    for name, s in res.constraints.items():
        assert _subset(res.families[name.split()[0]], s)


@settings(max_examples=20, deadline=None)
@given(seeds, st.floats(1.05, 3.0))
def test_looser_limits_never_shrink_a_family(seed, k):
    problem, _, lam = random_case(seed)
    looser = dataclasses.replace(problem, friction=tuple(k * m for m in problem.friction),
                                 crush=tuple(k * c for c in problem.crush),
                                 torque=tuple(k * t for t in problem.torque))
    a = feasible_angles(problem, lam, grid_points=720)
    b = feasible_angles(looser, lam, grid_points=720)
    for fam in ("friction", "crush", "torque"):
        assert _subset(a.families[fam], b.families[fam])
    assert _subset(a.feasible, b.feasible)


@settings(max_examples=30, deadline=None)
@given(seeds, st.floats(10, 170))
def test_bands_contain_the_nominal_load_exactly_when_it_holds(seed, theta):
    problem, _, lam = random_case(seed)
    res = load_tolerance(problem, theta, lam)
    ev = evaluate(problem, theta, lam)
    margins = ev.margins[np.isfinite(ev.margins)]
    if margins.size and np.min(np.abs(margins)) < 1e-9:
        return  # on a boundary: either answer is within rounding
    holds = bool(ev.holds)
    assert res.holds_at_nominal == holds
    assert res.force.band.contains(1.0) == holds
    assert res.moment.band.contains(0.0) == holds
    assert res.alpha.band.contains(180.0) == holds
